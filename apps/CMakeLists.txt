add_executable(graspflow graspflow.cc eval_command.cc)
graspflow_target_options(graspflow)
target_link_libraries(graspflow PRIVATE graspflow_core graspflow_nodes graspflow_eval CLI11::CLI11 spdlog::spdlog
                      fmt::fmt nlohmann_json::nlohmann_json)
install(TARGETS graspflow EXPORT graspflowTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
