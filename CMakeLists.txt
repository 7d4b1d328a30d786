cmake_minimum_required(VERSION 3.25)
# C is enabled because PCL's VTK config links MPI::MPI_C (see docs/DESIGN notes).
project(graspflow VERSION 0.1.0 LANGUAGES C CXX)

option(GRASPFLOW_WERROR "Treat warnings as errors" OFF)
option(GRASPFLOW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRASPFLOW_TSAN "Build with ThreadSanitizer (executor and graph tests)" OFF)
option(GRASPFLOW_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GRASPFLOW_BUILD_BENCH "Build the Google Benchmark programs" ON)
# libFuzzer targets (tests/fuzz, scripts/fuzz.sh): clang only; the libraries
# get coverage instrumentation with ASan+UBSan, and only the fuzzers are built.
option(GRASPFLOW_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(GRASPFLOW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GRASPFLOW_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  set(GRASPFLOW_BUILD_TESTS OFF)
  set(GRASPFLOW_BUILD_BENCH OFF)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# RelWithDebInfo keeps line tables only (-g1): profilers, backtraces and
# sanitizer reports still give file:line, and a build is about a quarter
# faster than with full debug info (apps/graspflow.cc: 35.7 -> 25.7 s). Set
# -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g -DNDEBUG" for a debugger's
# variables; a value the user gave is kept.
foreach(lang C CXX)
  if(CMAKE_${lang}_FLAGS_RELWITHDEBINFO STREQUAL "-O2 -g -DNDEBUG")
    set(CMAKE_${lang}_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG" CACHE STRING
        "Flags used by the compiler during RelWithDebInfo builds." FORCE)
  endif()
endforeach()

include(GNUInstallDirs)
include(cmake/GraspflowTarget.cmake)

find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
# PCL for point types, PCD I/O and (later) hulls/PCA. Its VTK config needs C enabled.
find_package(PCL 1.13 REQUIRED COMPONENTS common io)
# Live Kinect v1 through libfreenect (libfreenect-dev): the freenect_source
# node, built when the library is there; its hardware-free test needs
# libfreenect's replay library (fakenect, in libfreenect0.5).
option(GRASPFLOW_FREENECT "Build the freenect_source node when libfreenect is found" ON)
if(GRASPFLOW_FREENECT)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(FREENECT IMPORTED_TARGET libfreenect)
  find_file(GRASPFLOW_FAKENECT_LIBRARY libfreenect.so.0.5
            PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/fakenect NO_DEFAULT_PATH)
endif()

# OpenNI2 cameras (PrimeSense, Xtion, Astra) and .oni recordings through
# Debian's libopenni2-dev: the openni2_source node. Its hardware-free test
# runs OpenNI2 over a replay driver of the tests' own (tests/support).
option(GRASPFLOW_OPENNI2 "Build the openni2_source node when OpenNI2 is found" ON)
if(GRASPFLOW_OPENNI2)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(OPENNI2 IMPORTED_TARGET libopenni2)
  find_package(Threads REQUIRED)
endif()

# RealSense recordings (.bag, ROS 1 bags) through Debian's rosbag_storage
# (librosbag-storage-dev) and the ROS 1 message types (libsensor-msgs-dev):
# the realsense_bag_source node and `record --format realsense`. Its
# pkg-config file names a pluginlib.pc that Debian does not ship, so the
# pieces are found one by one; rosbag's headers include pluginlib's, which
# Debian installs one folder deeper (the ROS 2 layout).
option(GRASPFLOW_ROSBAG "Build the RealSense .bag reader when rosbag_storage is found" ON)
set(GRASPFLOW_HAVE_ROSBAG OFF)
if(GRASPFLOW_ROSBAG)
  find_path(GRASPFLOW_ROSBAG_INCLUDE rosbag/bag.h)
  find_path(GRASPFLOW_SENSOR_MSGS_INCLUDE sensor_msgs/Image.h)
  set(GRASPFLOW_ROSBAG_INCLUDES ${GRASPFLOW_ROSBAG_INCLUDE} ${GRASPFLOW_SENSOR_MSGS_INCLUDE})
  set(GRASPFLOW_ROSBAG_OK TRUE)
  foreach(probe pluginlib/class_loader.hpp class_loader/class_loader.hpp rcutils/allocator.h
                rcpputils/env.hpp ament_index_cpp/get_package_prefix.hpp)
    string(REGEX REPLACE "/.*" "" dir ${probe})
    find_path(GRASPFLOW_ROS_${dir}_INCLUDE ${probe} PATH_SUFFIXES ${dir})
    if(NOT GRASPFLOW_ROS_${dir}_INCLUDE)
      set(GRASPFLOW_ROSBAG_OK FALSE)
    endif()
    list(APPEND GRASPFLOW_ROSBAG_INCLUDES ${GRASPFLOW_ROS_${dir}_INCLUDE})
  endforeach()
  set(GRASPFLOW_ROSBAG_LIBRARIES)
  foreach(lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge)
    find_library(GRASPFLOW_ROS_${lib}_LIBRARY ${lib})
    if(NOT GRASPFLOW_ROS_${lib}_LIBRARY)
      set(GRASPFLOW_ROSBAG_OK FALSE)
    endif()
    list(APPEND GRASPFLOW_ROSBAG_LIBRARIES ${GRASPFLOW_ROS_${lib}_LIBRARY})
  endforeach()
  if(GRASPFLOW_ROSBAG_OK AND GRASPFLOW_ROSBAG_INCLUDE AND GRASPFLOW_SENSOR_MSGS_INCLUDE)
    set(GRASPFLOW_HAVE_ROSBAG ON)
  else()
    message(STATUS "rosbag_storage or sensor_msgs not found: no realsense_bag_source "
                   "(apt-get install librosbag-storage-dev libsensor-msgs-dev)")
  endif()
endif()

# The live viewer (`run --view`): a Foxglove WebSocket server on websocketpp
# (libwebsocketpp-dev, header-only, over Boost.Asio from Boost's headers).
# Not in the ThreadSanitizer build: Boost.Asio's atomic_thread_fence is one
# TSan cannot model (GCC's -Wtsan, an error with -Werror); the viewer's tests
# run in the release and ASan builds.
option(GRASPFLOW_VIEWER "Build the live viewer when websocketpp is found" ON)
set(GRASPFLOW_HAVE_VIEWER OFF)
if(GRASPFLOW_VIEWER AND NOT GRASPFLOW_TSAN)
  find_path(GRASPFLOW_WEBSOCKETPP_INCLUDE websocketpp/server.hpp)
  find_path(GRASPFLOW_BOOST_ASIO_INCLUDE boost/asio.hpp)
  find_package(Threads REQUIRED)
  if(GRASPFLOW_WEBSOCKETPP_INCLUDE AND GRASPFLOW_BOOST_ASIO_INCLUDE)
    set(GRASPFLOW_HAVE_VIEWER ON)
  else()
    message(STATUS "websocketpp or Boost.Asio not found: no live viewer (apt-get install libwebsocketpp-dev libboost-dev)")
  endif()
endif()

# ROS 2 over DDS without rclcpp: dds_sink / dds_source on Cyclone DDS
# (cyclonedds-dev, and idlc from cyclonedds-tools for the message types), the
# line ROS 2 Humble's rmw_cyclonedds uses.
option(GRASPFLOW_DDS "Build dds_sink / dds_source when Cyclone DDS is found" ON)
set(GRASPFLOW_HAVE_DDS OFF)
if(GRASPFLOW_DDS)
  find_package(CycloneDDS QUIET)
  find_program(GRASPFLOW_IDLC idlc)
  if(CycloneDDS_FOUND AND GRASPFLOW_IDLC)
    set(GRASPFLOW_HAVE_DDS ON)
  else()
    message(STATUS "Cyclone DDS or idlc not found: no dds_sink / dds_source (apt-get install cyclonedds-dev cyclonedds-tools)")
  endif()
endif()

# Installed layout: the CLI finds libgraspflow_* beside it in ../lib.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

add_subdirectory(core)
add_subdirectory(nodes)
if(GRASPFLOW_FUZZ)
  add_subdirectory(tests/fuzz)
else()
  add_subdirectory(apps)
endif()

# Python bindings (pybind11-dev, python3-dev; the test needs python3-numpy):
# not in sanitizer or fuzz builds (an instrumented module cannot be loaded by
# an uninstrumented interpreter).
option(GRASPFLOW_PYTHON "Build the Python module when pybind11 is found" ON)
if(GRASPFLOW_PYTHON AND NOT GRASPFLOW_SANITIZE AND NOT GRASPFLOW_TSAN AND NOT GRASPFLOW_FUZZ)
  add_subdirectory(python)
endif()

if(GRASPFLOW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(GRASPFLOW_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# ---- install + exported CMake package -------------------------------------
include(CMakePackageConfigHelpers)
install(EXPORT graspflowTargets NAMESPACE graspflow::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graspflow)
configure_package_config_file(cmake/graspflowConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/graspflowConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graspflow)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/graspflowConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/graspflowConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/graspflowConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graspflow)
install(DIRECTORY graphs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/graspflow/graphs)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/graspflow/configs)
