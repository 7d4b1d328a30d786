add_executable(graspflow graspflow.cc eval_command.cc)
graspflow_target_options(graspflow)
target_link_libraries(graspflow PRIVATE graspflow_core graspflow_nodes graspflow_eval CLI11::CLI11 spdlog::spdlog
                      fmt::fmt nlohmann_json::nlohmann_json)
if(GRASPFLOW_HAVE_VIEWER)
  target_link_libraries(graspflow PRIVATE graspflow_viewer)
endif()
# The version recorded with outputs: the project's, and the commit when built from git.
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} describe --always --dirty --abbrev=12
                OUTPUT_VARIABLE GRASPFLOW_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
target_compile_definitions(graspflow PRIVATE GRASPFLOW_VERSION="${PROJECT_VERSION}"
                           GRASPFLOW_GIT="${GRASPFLOW_GIT}")
install(TARGETS graspflow EXPORT graspflowTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
