# The `graspflow` Python module (python/graspflow_py.cc). Debian's interpreter
# is preferred to one earlier on PATH (pyenv): the module is built for, and
# tested with, the python3 that has python3-dev and python3-numpy.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "graspflow: pybind11 not found, no Python module (apt-get install pybind11-dev python3-dev)")
  return()
endif()
pybind11_add_module(graspflow_python MODULE graspflow_py.cc)
set_target_properties(graspflow_python PROPERTIES OUTPUT_NAME graspflow
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
graspflow_target_options(graspflow_python)
target_link_libraries(graspflow_python PRIVATE graspflow_core graspflow_nodes)
set(GRASPFLOW_PYTHON_MODULE_DIR ${CMAKE_BINARY_DIR}/python PARENT_SCOPE)
set(GRASPFLOW_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
