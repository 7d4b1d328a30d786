# graspflow_nodes: the built-in node types and mode rules. Shared, so their
# static registrars run when the library is loaded.
add_library(graspflow_nodes SHARED
  builtin.cc
  eval/evaluation.cc
  eval/noise.cc
  eval/plot.cc
  eval/suite.cc
  demo/scalar_band_mode.cc
  demo/scalar_nodes.cc
  perception/depth_stats.cc
  perception/geometry.cc
  perception/paper_modes.cc
  perception/perception_nodes.cc
  sinks/overlay_sink.cc
  sinks/result_sinks.cc
  sources/camera_model.cc
  sources/pcd_frame.cc
  sources/png16.cc
  sources/record.cc
  sources/scene.cc
  sources/simulator.cc
  sources/source_nodes.cc
  sources/tum_sequence.cc)
add_library(graspflow::nodes ALIAS graspflow_nodes)
graspflow_target_options(graspflow_nodes)
target_include_directories(graspflow_nodes PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/graspflow/nodes>)
target_link_libraries(graspflow_nodes
  PUBLIC graspflow_core
  PRIVATE spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json yaml-cpp PNG::PNG
          ${PCL_LIBRARIES})
target_link_libraries(graspflow_nodes PUBLIC Eigen3::Eigen)
target_include_directories(graspflow_nodes SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(graspflow_nodes PRIVATE ${PCL_DEFINITIONS}
  GRASPFLOW_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}"
  GRASPFLOW_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/graspflow")
set_target_properties(graspflow_nodes PROPERTIES EXPORT_NAME nodes
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
install(TARGETS graspflow_nodes EXPORT graspflowTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES builtin.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/graspflow/nodes)
install(FILES demo/scalar_nodes.h demo/scalar_band_mode.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/graspflow/nodes/demo)
install(FILES sinks/result_sinks.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/graspflow/nodes/sinks)
install(FILES perception/messages.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/graspflow/nodes/perception)
