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
