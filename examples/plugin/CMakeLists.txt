# An out-of-tree graspflow plug-in: a new node type (`clamp`) and a new mode
# rule (`parity`), built as a MODULE library against the installed package.
#
#   cmake -S examples/plugin -B build-plugin -DCMAKE_PREFIX_PATH=/path/to/graspflow/prefix
#   cmake --build build-plugin
#   graspflow run examples/plugin/graphs/parity.yaml   # loads it via `plugins:`
cmake_minimum_required(VERSION 3.25)
project(graspflow_example_plugin LANGUAGES CXX)

find_package(graspflow 0.1 REQUIRED)

add_library(graspflow_example_plugin MODULE parity_plugin.cc)
target_compile_features(graspflow_example_plugin PRIVATE cxx_std_20)
target_link_libraries(graspflow_example_plugin PRIVATE graspflow::core)
