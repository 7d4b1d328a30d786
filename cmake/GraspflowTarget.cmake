# One place that sets the standard, warnings, -Werror and sanitizers on a target.
function(graspflow_target_options target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  graspflow_build_flags(${target})
endfunction()

# Warnings, -Werror and the sanitizer of the build, without the language
# standard (for the C++17 objects below).
function(graspflow_build_flags target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                         -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
  if(GRASPFLOW_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(GRASPFLOW_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                           -fno-sanitize=vptr -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined -fno-sanitize=vptr)
  elseif(GRASPFLOW_TSAN)
    target_compile_options(${target} PRIVATE -fsanitize=thread -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=thread)
  elseif(GRASPFLOW_SANITIZE)
    # vptr is off: oneTBB 2021.8's graph_task::destruct_and_deallocate runs the
    # destructor and then static_casts `this` (flow_graph_impl.h:368), which the
    # vptr check reports on every flow-graph task. Every other UB check stays on.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-sanitize=vptr
                           -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined -fno-sanitize=vptr)
  endif()
endfunction()

# An object library of C++17 files, with the build's warnings and sanitizers:
# for the few files whose third-party headers do not compile as C++20 (the
# ROS 1 message types, websocketpp 0.8), each behind a plain C++17 header.
#   graspflow_cxx17_objects(NAME SOURCES a.cc ... INCLUDES dir ... SYSTEM_INCLUDES dir ...)
function(graspflow_cxx17_objects name)
  cmake_parse_arguments(arg "" "" "SOURCES;INCLUDES;SYSTEM_INCLUDES" ${ARGN})
  add_library(${name} OBJECT ${arg_SOURCES})
  graspflow_build_flags(${name})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  target_include_directories(${name} PRIVATE ${arg_INCLUDES})
  target_include_directories(${name} SYSTEM PRIVATE ${arg_SYSTEM_INCLUDES})
endfunction()
