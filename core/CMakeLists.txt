# graspflow_core: the framework (messages, contracts, registry, loader,
# validator, TBB executor, gate, profiler, plug-in loader). Shared, so that
# the CLI and every plug-in see one registry.
add_library(graspflow_core SHARED
  src/admission.cc
  src/builder.cc
  src/config.cc
  src/context.cc
  src/describe.cc
  src/diagnostics.cc
  src/executor.cc
  src/graph.cc
  src/loader.cc
  src/mode_switch.cc
  src/output_file.cc
  src/params.cc
  src/profile.cc
  src/testing.cc
  src/trace_file.cc
  src/registry.cc)
add_library(graspflow::core ALIAS graspflow_core)
graspflow_target_options(graspflow_core)
# The contract headers alone (messages, ports, params): what the framework-free
# libraries (messages, perception) need to declare messages and options.
add_library(graspflow_core_headers INTERFACE)
add_library(graspflow::core_headers ALIAS graspflow_core_headers)
target_include_directories(graspflow_core_headers INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(graspflow_core_headers INTERFACE cxx_std_20)
set_target_properties(graspflow_core_headers PROPERTIES EXPORT_NAME core_headers)
install(TARGETS graspflow_core_headers EXPORT graspflowTargets)
target_link_libraries(graspflow_core
  PUBLIC graspflow_core_headers
  PRIVATE fmt::fmt TBB::tbb yaml-cpp spdlog::spdlog nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
set_target_properties(graspflow_core PROPERTIES OUTPUT_NAME graspflow_core EXPORT_NAME core
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
install(TARGETS graspflow_core EXPORT graspflowTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/graspflow DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
