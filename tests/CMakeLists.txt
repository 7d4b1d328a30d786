include(GoogleTest)

# Node types for the tests only (fault injection): not in the production registry.
add_library(graspflow_test_nodes SHARED support/test_nodes.cc)
graspflow_target_options(graspflow_test_nodes)
target_include_directories(graspflow_test_nodes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(graspflow_test_nodes PUBLIC graspflow_core)

# A library that loads but registers nothing (a plug-in built wrong).
add_library(graspflow_empty_plugin MODULE support/empty_plugin.cc)
graspflow_target_options(graspflow_empty_plugin)

# The ThreadSanitizer build (scripts/tsan.sh) holds the tests of the
# concurrent parts only: the executor, the gate's switching, tracking, nodes
# and sinks, graph building, and the CLI's runs (the perception, source and
# evaluation tests are single-threaded algorithms, covered by the other passes).
set(test_sources cli_test.cc executor_test.cc nodes_test.cc switching_test.cc tracking_test.cc
                 validation_test.cc)
if(NOT GRASPFLOW_TSAN)
  list(APPEND test_sources eval_test.cc live_test.cc params_test.cc perception_test.cc sources_test.cc)
endif()
add_executable(graspflow_tests ${test_sources})
if(GRASPFLOW_FAKENECT_LIBRARY)
  # freenect_source's replay test loads libfreenect's fakenect from here.
  get_filename_component(fakenect_dir ${GRASPFLOW_FAKENECT_LIBRARY} DIRECTORY)
  target_compile_definitions(graspflow_tests PRIVATE GRASPFLOW_FAKENECT_DIR="${fakenect_dir}")
endif()
graspflow_target_options(graspflow_tests)
if(GRASPFLOW_HAVE_VIEWER AND NOT GRASPFLOW_TSAN)
  # The live viewer: its WebSocket client (ws_client.cc) is C++17, as the server is.
  graspflow_cxx17_objects(graspflow_test_ws SOURCES support/ws_client.cc INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}
                          SYSTEM_INCLUDES ${GRASPFLOW_WEBSOCKETPP_INCLUDE} ${GRASPFLOW_BOOST_ASIO_INCLUDE})
  target_sources(graspflow_tests PRIVATE viewer_test.cc $<TARGET_OBJECTS:graspflow_test_ws>)
  target_link_libraries(graspflow_tests PRIVATE graspflow_viewer Threads::Threads)
endif()
if(GRASPFLOW_HAVE_ROSBAG AND NOT GRASPFLOW_TSAN)
  # realsense_bag_source: bags written by the tests (odd_bags.cc is C++17, as
  # nodes/io/realsense_bag.cc).
  graspflow_cxx17_objects(graspflow_test_bags SOURCES support/odd_bags.cc INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}
                          SYSTEM_INCLUDES ${GRASPFLOW_ROSBAG_INCLUDES})
  target_sources(graspflow_tests PRIVATE realsense_bag_test.cc $<TARGET_OBJECTS:graspflow_test_bags>)
  target_link_libraries(graspflow_tests PRIVATE ${GRASPFLOW_ROSBAG_LIBRARIES})
endif()
if(OPENNI2_FOUND AND NOT GRASPFLOW_TSAN)
  # openni2_source: OpenNI2 over a replay driver of the tests' own (a TUM
  # recording as a live camera) and .oni files its Recorder writes.
  add_library(graspflow_oni_replay MODULE support/oni_replay_driver.cc)
  graspflow_target_options(graspflow_oni_replay)
  target_include_directories(graspflow_oni_replay SYSTEM PRIVATE ${OPENNI2_INCLUDE_DIRS})
  target_link_libraries(graspflow_oni_replay PRIVATE graspflow_io Threads::Threads)
  add_executable(graspflow_oni_record support/oni_record.cc)
  graspflow_target_options(graspflow_oni_record)
  target_include_directories(graspflow_oni_record SYSTEM PRIVATE ${OPENNI2_INCLUDE_DIRS})
  target_link_libraries(graspflow_oni_record PRIVATE ${OPENNI2_LINK_LIBRARIES})
  find_file(GRASPFLOW_OPENNI2_LIBRARY libOpenNI2.so.0 PATHS ${OPENNI2_LIBRARY_DIRS}
            /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE})
  target_sources(graspflow_tests PRIVATE openni2_test.cc)
  target_compile_definitions(graspflow_tests PRIVATE
    GRASPFLOW_ONI_REPLAY_DRIVER="$<TARGET_FILE:graspflow_oni_replay>"
    GRASPFLOW_ONI_RECORD="$<TARGET_FILE:graspflow_oni_record>"
    GRASPFLOW_OPENNI2_LIBRARY="${GRASPFLOW_OPENNI2_LIBRARY}")
  add_dependencies(graspflow_tests graspflow_oni_replay graspflow_oni_record)
endif()
if(GRASPFLOW_HAVE_DDS AND NOT GRASPFLOW_TSAN)
  # dds_sink / dds_source: the test subscribes as a ROS 2 node would, with the generated types.
  target_sources(graspflow_tests PRIVATE dds_test.cc)
  target_include_directories(graspflow_tests PRIVATE ${PROJECT_BINARY_DIR}/nodes)
  target_link_libraries(graspflow_tests PRIVATE CycloneDDS::ddsc)
endif()
target_link_libraries(graspflow_tests PRIVATE graspflow_core graspflow_nodes graspflow_eval
                      graspflow_test_nodes GTest::gtest_main
                      GTest::gmock nlohmann_json::nlohmann_json yaml-cpp Eigen3::Eigen spdlog::spdlog fmt::fmt)
target_include_directories(graspflow_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(graspflow_tests PRIVATE
  GRASPFLOW_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GRASPFLOW_CLI="$<TARGET_FILE:graspflow>"
  GRASPFLOW_EMPTY_PLUGIN="$<TARGET_FILE:graspflow_empty_plugin>")
add_dependencies(graspflow_tests graspflow graspflow_empty_plugin)
# 300 s per test: the scenario tests (a recorded approach through the paper
# graph) take 2-9 s in the release build and 8-12 times that under ASan+UBSan.
set(test_environment)
if(GRASPFLOW_SANITIZE)
  # Third-party leaks LeakSanitizer is told to skip (each with its reason).
  set(test_environment ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
endif()
gtest_discover_tests(graspflow_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 ${test_environment})

if(GRASPFLOW_TSAN)
  return()
endif()

# The out-of-tree plug-in example, built against the *installed* package.
set(example_prefix ${CMAKE_BINARY_DIR}/_install)
set(example_build ${CMAKE_BINARY_DIR}/_example_plugin)
add_test(NAME example_plugin_build
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DPREFIX=${example_prefix}
          -DEXAMPLE_SRC=${PROJECT_SOURCE_DIR}/examples/plugin -DEXAMPLE_BUILD=${example_build}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build_example_plugin.cmake)
set_tests_properties(example_plugin_build PROPERTIES FIXTURES_SETUP example_plugin TIMEOUT 600)

add_executable(graspflow_plugin_tests plugin_test.cc)
graspflow_target_options(graspflow_plugin_tests)
target_link_libraries(graspflow_plugin_tests PRIVATE graspflow_core graspflow_nodes
                      graspflow_test_nodes GTest::gtest_main GTest::gmock)
target_include_directories(graspflow_plugin_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(graspflow_plugin_tests PRIVATE
  GRASPFLOW_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  GRASPFLOW_EXAMPLE_PLUGIN="${example_build}/libgraspflow_example_plugin.so"
  GRASPFLOW_EXAMPLE_DIR="${PROJECT_SOURCE_DIR}/examples/plugin"
  GRASPFLOW_CLI="$<TARGET_FILE:graspflow>")
gtest_discover_tests(graspflow_plugin_tests DISCOVERY_TIMEOUT 60
  PROPERTIES FIXTURES_REQUIRED example_plugin TIMEOUT 120)

# The Python module, tested with the interpreter it was built for.
if(GRASPFLOW_PYTHON_MODULE_DIR)
  add_test(NAME python_pipeline
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${GRASPFLOW_PYTHON_MODULE_DIR}
            GRASPFLOW_SOURCE_DIR=${PROJECT_SOURCE_DIR}
            ${GRASPFLOW_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_pipeline.py -v)
  set_tests_properties(python_pipeline PROPERTIES TIMEOUT 120)
endif()

# The live viewer's page in a real browser (headless Chromium, Debian's
# `chromium`; the test reads the page over the DevTools protocol and compares
# a screenshot with tests/data/golden, with python3-pil). Not under the
# sanitizers: the browser is the subject, the C++ side is covered by
# viewer_test.cc there. GRASPFLOW_REQUIRE_BROWSER_TEST (scripts/test.sh sets
# it) turns a missing browser into a configure error instead of a skipped test.
option(GRASPFLOW_REQUIRE_BROWSER_TEST "Fail when the browser test cannot be registered" OFF)
if(GRASPFLOW_HAVE_VIEWER AND NOT GRASPFLOW_SANITIZE)
  find_program(GRASPFLOW_CHROMIUM chromium PATHS /usr/lib/chromium NO_DEFAULT_PATH)
  find_program(GRASPFLOW_BROWSER_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  set(have_pil FALSE)
  if(GRASPFLOW_BROWSER_PYTHON)
    execute_process(COMMAND ${GRASPFLOW_BROWSER_PYTHON} -c "import PIL" RESULT_VARIABLE pil_rc
                    OUTPUT_QUIET ERROR_QUIET)
    if(pil_rc EQUAL 0)
      set(have_pil TRUE)
    endif()
  endif()
  if(GRASPFLOW_CHROMIUM AND have_pil)
    add_test(NAME viewer_in_chromium
      COMMAND ${CMAKE_COMMAND} -E env GRASPFLOW_SOURCE_DIR=${PROJECT_SOURCE_DIR}
              ${GRASPFLOW_BROWSER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/browser/test_viewer.py
              $<TARGET_FILE:graspflow> ${GRASPFLOW_CHROMIUM})
    set_tests_properties(viewer_in_chromium PROPERTIES TIMEOUT 180 PASS_REGULAR_EXPRESSION "PASS")
  elseif(GRASPFLOW_REQUIRE_BROWSER_TEST)
    message(FATAL_ERROR "the viewer's browser test needs chromium and python3-pil "
                        "(apt-get install chromium python3-pil)")
  else()
    message(STATUS "no chromium or python3-pil: the viewer's browser test is not registered")
  endif()
endif()
