# The libraries under nodes/, one job each, bottom to top (docs/architecture.md):
#
#   graspflow_messages    message types (header only)
#   graspflow_perception  the perception algorithms, free of the framework; installed
#   graspflow_io          file formats: 16-bit PNG, TUM sequences, PCD, camera files
#                         (config files through core's ConfigFile: graph-file diagnostics)
#   graspflow_sim         the depth + IMU simulator and `record`
#   graspflow_nodes       the built-in node types and mode rules (registered)
#   graspflow_eval        evaluation, suites, plots: linked by apps and tests only
# All libraries share the include root nodes/: "perception/ransac.h", "io/png16.h".
set(nodes_include $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/graspflow/nodes>)

function(graspflow_library name)
  add_library(${name} SHARED ${ARGN})
  graspflow_target_options(${name})
  # Calls between a library's own functions may be inlined (no interposition
  # of our symbols is supported): the perception algorithms are split into
  # files by job, and a shared library otherwise pays a PLT call for each.
  target_compile_options(${name} PRIVATE -fno-semantic-interposition)
  target_include_directories(${name} PUBLIC ${nodes_include})
  string(REPLACE "graspflow_" "" short ${name})
  add_library(graspflow::${short} ALIAS ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${short}
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  install(TARGETS ${name} EXPORT graspflowTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

add_library(graspflow_messages INTERFACE)
add_library(graspflow::messages ALIAS graspflow_messages)
target_include_directories(graspflow_messages INTERFACE ${nodes_include})
target_link_libraries(graspflow_messages INTERFACE graspflow_core_headers)
set_target_properties(graspflow_messages PROPERTIES EXPORT_NAME messages)
install(TARGETS graspflow_messages EXPORT graspflowTargets)

graspflow_library(graspflow_perception
  perception/boxes.cc
  perception/cloud.cc
  perception/grid.cc
  perception/handle.cc
  perception/hull.cc
  perception/ransac.cc
  perception/relief.cc
  perception/support.cc
  perception/tabletop.cc
  perception/tracking.cc)
target_link_libraries(graspflow_perception PUBLIC graspflow_messages Eigen3::Eigen)

graspflow_library(graspflow_io
  io/camera_model.cc
  io/fakenect_dump.cc
  io/pcd_frame.cc
  io/png16.cc
  io/tum_sequence.cc)
if(GRASPFLOW_HAVE_ROSBAG)
  # The ROS 1 message headers do not compile as C++20 (std::allocator<void>::rebind):
  # the one file that includes them is C++17, behind a plain header.
  graspflow_cxx17_objects(graspflow_rosbag_io SOURCES io/realsense_bag.cc
                          INCLUDES ${CMAKE_CURRENT_SOURCE_DIR} SYSTEM_INCLUDES ${GRASPFLOW_ROSBAG_INCLUDES})
  target_sources(graspflow_io PRIVATE $<TARGET_OBJECTS:graspflow_rosbag_io>)
  target_link_libraries(graspflow_io PRIVATE ${GRASPFLOW_ROSBAG_LIBRARIES})
  target_compile_definitions(graspflow_io PUBLIC GRASPFLOW_HAVE_ROSBAG=1)
endif()
target_link_libraries(graspflow_io PUBLIC graspflow_core graspflow_messages yaml-cpp
  PRIVATE PNG::PNG nlohmann_json::nlohmann_json ${PCL_LIBRARIES})
target_include_directories(graspflow_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(graspflow_io PRIVATE ${PCL_DEFINITIONS}
  GRASPFLOW_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}"
  GRASPFLOW_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/graspflow")

graspflow_library(graspflow_sim
  sim/record.cc
  sim/scene.cc
  sim/simulator.cc)
target_link_libraries(graspflow_sim PUBLIC graspflow_io graspflow_messages Eigen3::Eigen
  PRIVATE fmt::fmt TBB::tbb)

# Shared, so their static registrars run when the library is loaded.
graspflow_library(graspflow_nodes
  builtin/builtin.cc
  builtin/depth_stats.cc
  builtin/external_source.cc
  builtin/overlay_sink.cc
  builtin/paper_modes.cc
  builtin/perception_nodes.cc
  builtin/result_sinks.cc
  builtin/scalar_band_mode.cc
  builtin/scalar_nodes.cc
  builtin/source_nodes.cc)
target_link_libraries(graspflow_nodes
  PUBLIC graspflow_core graspflow_messages graspflow_perception graspflow_io graspflow_sim
  PRIVATE spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json PNG::PNG)
if(OPENNI2_FOUND)
  target_sources(graspflow_nodes PRIVATE builtin/openni2_source.cc)
  # OpenNI2's headers are not held to our warnings.
  target_include_directories(graspflow_nodes SYSTEM PRIVATE ${OPENNI2_INCLUDE_DIRS})
  target_link_libraries(graspflow_nodes PRIVATE ${OPENNI2_LINK_LIBRARIES})
  target_compile_definitions(graspflow_nodes PUBLIC GRASPFLOW_HAVE_OPENNI2=1)
endif()
if(FREENECT_FOUND)
  target_sources(graspflow_nodes PRIVATE builtin/freenect_source.cc)
  target_link_libraries(graspflow_nodes PRIVATE PkgConfig::FREENECT)
  target_compile_definitions(graspflow_nodes PUBLIC GRASPFLOW_HAVE_FREENECT=1)
endif()

if(GRASPFLOW_HAVE_ROSBAG)
  target_sources(graspflow_nodes PRIVATE builtin/realsense_bag_source.cc)
endif()

if(GRASPFLOW_HAVE_DDS)
  # The ROS 2 message types, generated C (idlc) in an object library of their
  # own: generated code is not held to our warnings.
  idlc_generate(TARGET graspflow_ros2_idl FILES dds/ros2_msgs.idl DEFAULT_EXTENSIBILITY final)
  add_library(graspflow_ros2_types OBJECT)
  target_link_libraries(graspflow_ros2_types PUBLIC graspflow_ros2_idl CycloneDDS::ddsc)
  set_target_properties(graspflow_ros2_types PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_sources(graspflow_nodes PRIVATE dds/dds_bridge.cc builtin/dds_nodes.cc $<TARGET_OBJECTS:graspflow_ros2_types>)
  target_include_directories(graspflow_nodes PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(graspflow_nodes PRIVATE CycloneDDS::ddsc)
  target_compile_definitions(graspflow_nodes PUBLIC GRASPFLOW_HAVE_DDS=1)
endif()

if(GRASPFLOW_HAVE_VIEWER)
  # websocketpp 0.8 does not compile as C++20: the server is the one C++17
  # file, behind a plain header. The page is built into the library.
  graspflow_cxx17_objects(graspflow_foxglove_server SOURCES viewer/foxglove_server.cc
                          INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}
                          SYSTEM_INCLUDES ${GRASPFLOW_WEBSOCKETPP_INCLUDE} ${GRASPFLOW_BOOST_ASIO_INCLUDE})
  target_link_libraries(graspflow_foxglove_server PRIVATE nlohmann_json::nlohmann_json)
  file(READ viewer/page.html GRASPFLOW_VIEWER_PAGE)
  configure_file(viewer/page.cc.in ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cc @ONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS viewer/page.html)
  graspflow_library(graspflow_viewer viewer/live_view.cc ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cc
                    $<TARGET_OBJECTS:graspflow_foxglove_server>)
  target_link_libraries(graspflow_viewer PUBLIC graspflow_core graspflow_nodes graspflow_messages
    PRIVATE graspflow_io nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
  target_compile_definitions(graspflow_viewer PUBLIC GRASPFLOW_HAVE_VIEWER=1)
endif()

graspflow_library(graspflow_eval
  eval/evaluation.cc
  eval/noise.cc
  eval/plot.cc
  eval/suite.cc)
target_link_libraries(graspflow_eval
  PUBLIC graspflow_core graspflow_nodes graspflow_messages graspflow_perception graspflow_sim
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json yaml-cpp)

install(FILES builtin/builtin.h builtin/scalar_nodes.h builtin/scalar_band_mode.h
              builtin/result_sinks.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/graspflow/nodes/builtin)
install(FILES messages/messages.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/graspflow/nodes/messages)
install(DIRECTORY perception/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/graspflow/nodes/perception
        FILES_MATCHING PATTERN "*.h")
