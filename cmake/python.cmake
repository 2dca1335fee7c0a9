# `import robomill`: the Python module (pybind11), built into build/python (PYTHONPATH=build/python)
# and installed by `cmake --install` into lib/pythonX.Y/site-packages; with the interpreter the build
# found (ROBOMILL_PYTHON, the system one), never the first python3 on PATH.
include(GNUInstallDirs)
option(ROBOMILL_BUILD_PYTHON "Build the Python module (needs pybind11-dev, python3-dev, python3-numpy)" ON)
if(ROBOMILL_BUILD_PYTHON)
  set(Python_EXECUTABLE ${ROBOMILL_PYTHON})
  find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "pybind11 not found: install Debian's pybind11-dev and python3-pybind11 "
                        "(tools/install-deps.sh), or configure with -DROBOMILL_BUILD_PYTHON=OFF")
  endif()
  set(ROBOMILL_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
  file(GLOB PYTHON_MODULE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/python/*.cpp)
  pybind11_add_module(robomill_python ${PYTHON_MODULE_SOURCES})
  set_target_properties(robomill_python PROPERTIES OUTPUT_NAME _robomill
    LIBRARY_OUTPUT_DIRECTORY ${ROBOMILL_PYTHON_DIR}/robomill)
  target_link_libraries(robomill_python PRIVATE robomill_loader robomill_runtime)
  file(GLOB PYTHON_PACKAGE_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/python/robomill/*.py)
  foreach(f ${PYTHON_PACKAGE_FILES})
    get_filename_component(n ${f} NAME)
    configure_file(${f} ${ROBOMILL_PYTHON_DIR}/robomill/${n} COPYONLY)
  endforeach()
  set(ROBOMILL_PYTHON_INSTALL_DIR
      ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages
      CACHE STRING "Where `cmake --install` puts the robomill Python package (under the prefix)")
  install(TARGETS robomill_python LIBRARY DESTINATION ${ROBOMILL_PYTHON_INSTALL_DIR}/robomill)
  install(FILES ${PYTHON_PACKAGE_FILES} DESTINATION ${ROBOMILL_PYTHON_INSTALL_DIR}/robomill)

  add_test(NAME python_module
    COMMAND ${ROBOMILL_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(python_module PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${ROBOMILL_PYTHON_DIR};ROBOMILL_CLI=$<TARGET_FILE:robomill>;ROBOMILL_BINARY_DIR=${CMAKE_BINARY_DIR}")
endif()
