# libFuzzer targets; built only with -DGRASPFLOW_FUZZ=ON (clang). Run them with
# scripts/fuzz.sh SECONDS (seed corpora from tests/data, crashes reported).
foreach(target fuzz_graph fuzz_set fuzz_tum fuzz_png fuzz_pcd fuzz_scene)
  add_executable(${target} ${target}.cc)
  graspflow_target_options(${target})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/nodes)
  target_link_libraries(${target} PRIVATE graspflow_core graspflow_nodes)
  target_compile_definitions(${target} PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
