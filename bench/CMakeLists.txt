add_executable(framework_bench framework_bench.cc)
graspflow_target_options(framework_bench)
target_link_libraries(framework_bench PRIVATE graspflow_core graspflow_nodes benchmark::benchmark)

add_executable(sim_bench sim_bench.cc)
graspflow_target_options(sim_bench)
target_link_libraries(sim_bench PRIVATE graspflow_nodes benchmark::benchmark)
target_compile_definitions(sim_bench PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(perception_bench perception_bench.cc)
graspflow_target_options(perception_bench)
target_link_libraries(perception_bench PRIVATE graspflow_nodes benchmark::benchmark)
target_compile_definitions(perception_bench PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The plain PCL tutorial pipeline on the same frames, for the comparison.
find_package(PCL 1.13 REQUIRED COMPONENTS common segmentation surface sample_consensus search kdtree
             filters)
add_executable(pcl_pipeline_bench pcl_pipeline_bench.cc)
graspflow_target_options(pcl_pipeline_bench)
target_include_directories(pcl_pipeline_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(pcl_pipeline_bench PRIVATE graspflow_nodes benchmark::benchmark ${PCL_LIBRARIES})
target_compile_definitions(pcl_pipeline_bench PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Resident memory over a long run of the paper graph (with and without a trace).
add_executable(soak_bench soak_bench.cc)
graspflow_target_options(soak_bench)
target_link_libraries(soak_bench PRIVATE graspflow_core graspflow_nodes fmt::fmt spdlog::spdlog
                      nlohmann_json::nlohmann_json)
target_compile_definitions(soak_bench PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One-way latency of a depth frame over DDS (dds_sink's writers, dds_source's reader), two processes.
if(GRASPFLOW_HAVE_DDS)
  add_executable(dds_latency_bench dds_latency_bench.cc)
  graspflow_target_options(dds_latency_bench)
  target_link_libraries(dds_latency_bench PRIVATE graspflow_nodes)
  target_compile_definitions(dds_latency_bench PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
