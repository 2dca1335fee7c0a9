# `cmake --install build --prefix P`: the CLI, the generator, the runtime as static libraries and
# its headers, and the CMake package `find_package(robomill)` (robomill::runtime and
# robomill_add_model(), see cmake/robomill-functions.cmake and examples/cmake/).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(ROBOMILL_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/robomill)
set(ROBOMILL_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/robomill)

# The targets name source-tree include directories and the source tree's tools/ (for plots): that
# is for the build tree only. The installed targets see the installed headers instead:
# <prefix>/include/robomill (runtime headers, "core/model.hpp") and <prefix>/include
# ("robomill/model_abi.h").
function(robomill_build_interface_only target property)
  get_target_property(values ${target} ${property})
  if(NOT values)
    return()
  endif()
  set(wrapped)
  foreach(v IN LISTS values)
    if(v MATCHES "^\\$<" OR v MATCHES "^ROBOMILL_HAVE_MPI")
      list(APPEND wrapped "${v}")
    else()
      list(APPEND wrapped "$<BUILD_INTERFACE:${v}>")
    endif()
  endforeach()
  set_property(TARGET ${target} PROPERTY ${property} "${wrapped}")
endfunction()
foreach(target robomill_models robomill_runtime)
  robomill_build_interface_only(${target} INTERFACE_INCLUDE_DIRECTORIES)
  robomill_build_interface_only(${target} INTERFACE_COMPILE_DEFINITIONS)
  target_include_directories(${target} INTERFACE
    $<INSTALL_INTERFACE:${ROBOMILL_INSTALL_INCLUDEDIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
set_target_properties(robomill_runtime PROPERTIES EXPORT_NAME runtime)
set_target_properties(robomill_models PROPERTIES EXPORT_NAME shipped_models)
# Under `robomill::` the generator keeps its name: robomill_add_model() runs robomill::robomill-gen.
install(TARGETS robomill robomill-gen DESTINATION ${CMAKE_INSTALL_BINDIR} EXPORT robomill-targets)
install(TARGETS robomill_runtime robomill_models EXPORT robomill-targets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

install(DIRECTORY runtime/ DESTINATION ${ROBOMILL_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp"
  PATTERN "cli" EXCLUDE PATTERN "include" EXCLUDE)
install(FILES runtime/include/robomill/model_abi.h DESTINATION ${ROBOMILL_INSTALL_INCLUDEDIR})
file(GLOB ROBOMILL_DOCS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/docs/*.md)
install(FILES README.md ${ROBOMILL_DOCS} DESTINATION ${CMAKE_INSTALL_DOCDIR})

# the plot scripts and the replay page's template, which the installed CLI runs (core/tools_dir.hpp)
install(DIRECTORY tools/ DESTINATION ${CMAKE_INSTALL_DATADIR}/robomill/tools
  FILES_MATCHING PATTERN "*.py" PATTERN "*.html")

install(EXPORT robomill-targets NAMESPACE robomill:: DESTINATION ${ROBOMILL_INSTALL_CMAKEDIR})
# What the exported targets link, found again by find_package(robomill) through find_dependency.
set(ROBOMILL_PACKAGE_NEEDS_MPI ${MPI_C_FOUND})
set(ROBOMILL_PACKAGE_SHIPPED_MODELS ${MODEL_NAMES})
configure_package_config_file(cmake/robomill-config.cmake.in ${CMAKE_BINARY_DIR}/robomill-config.cmake
  INSTALL_DESTINATION ${ROBOMILL_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/robomill-config-version.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/robomill-config.cmake ${CMAKE_BINARY_DIR}/robomill-config-version.cmake
  cmake/robomill-functions.cmake DESTINATION ${ROBOMILL_INSTALL_CMAKEDIR})

# The example project, built and run against a tree installed into the build directory.
add_test(NAME cmake_package_example
  COMMAND bash ${CMAKE_SOURCE_DIR}/tests/package/cmake_example_test.sh ${CMAKE_BINARY_DIR}
          ${CMAKE_SOURCE_DIR}/examples/cmake ${CMAKE_CXX_COMPILER} ${ROBOMILL_PYTHON})
set_tests_properties(cmake_package_example PROPERTIES TIMEOUT 300)

# The interface-version test builds a model library itself, with the build's compiler.
set_property(SOURCE tests/runtime/core/registry_test.cpp TARGET_DIRECTORY robomill_tests APPEND PROPERTY
  COMPILE_DEFINITIONS ROBOMILL_TEST_CXX="${CMAKE_CXX_COMPILER}")
