cmake_minimum_required(VERSION 3.25)
project(robomill VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2")

# AddressSanitizer + UndefinedBehaviorSanitizer build (tools/ci-sanitize.sh, its own build dir);
# with clang also libFuzzer's coverage and the fuzz_inputs target (tools/ci-fuzz.sh).
option(ROBOMILL_SANITIZE "build with -fsanitize=address,undefined" OFF)
if(ROBOMILL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(GINAC REQUIRED IMPORTED_TARGET ginac)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(Threads REQUIRED)
find_package(urdfdom REQUIRED)
find_package(benchmark QUIET)
# MPI (OpenMPI on Debian) spreads a sweep over processes and machines; without it a sweep is one
# process (threads, or shards of a job array).
find_package(MPI COMPONENTS C)

# Python with matplotlib draws the PNGs (tools/*.py); Debian's interpreter is preferred.
find_program(ROBOMILL_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT ROBOMILL_PYTHON)
  find_program(ROBOMILL_PYTHON NAMES python3 REQUIRED)
endif()

# ---------------------------------------------------------------- generator
file(GLOB GENERATOR_SOURCES CONFIGURE_DEPENDS generator/*.cpp)
list(FILTER GENERATOR_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(robomill_generator STATIC ${GENERATOR_SOURCES})
target_include_directories(robomill_generator PUBLIC generator runtime runtime/include)
target_link_libraries(robomill_generator PUBLIC PkgConfig::GINAC tomlplusplus::tomlplusplus Eigen3::Eigen
  urdfdom::urdfdom_model)
add_compile_definitions(ROBOMILL_VERSION="${PROJECT_VERSION}")

add_executable(robomill-gen generator/main.cpp)
target_link_libraries(robomill-gen PRIVATE robomill_generator)

# ---------------------------------------------------------------- shipped models
# Every models/*.toml is generated at build time and compiled in; a new model needs no edit here.
file(GLOB MODEL_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/models/*.toml)
set(GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
set(GENERATED_SOURCES)
set(MODEL_NAMES)
# Each model in two translation units (NAME.cpp, NAME_2.cpp: the parts of its long functions spread
# over both by size), so that a big model compiles on two cores at once; a small model's second
# unit is empty. Two, because the build runs -j2 on the machines this is made for; the committed
# generated/ copy is written the same way (tests/generator/codegen_test.cpp).
set(ROBOMILL_MODEL_UNITS 2)
foreach(model_file ${MODEL_FILES})
  get_filename_component(model_name ${model_file} NAME_WE)
  list(APPEND MODEL_NAMES ${model_name})
  set(outs ${GENERATED_DIR}/${model_name}.cpp)
  foreach(unit RANGE 2 ${ROBOMILL_MODEL_UNITS})
    list(APPEND outs ${GENERATED_DIR}/${model_name}_${unit}.cpp)
  endforeach()
  add_custom_command(
    OUTPUT ${outs}
    COMMAND robomill-gen ${model_file} --out ${GENERATED_DIR} --units ${ROBOMILL_MODEL_UNITS} --quiet
    DEPENDS robomill-gen ${model_file}
    COMMENT "Generating equations of motion of ${model_name}"
    VERBATIM)
  list(APPEND GENERATED_SOURCES ${outs})
endforeach()
set(REGISTRY_SOURCE ${CMAKE_BINARY_DIR}/shipped_models.cpp)
set(registry_text "// Written by CMake: the models compiled into robomill.\n#include \"robomill/model_abi.h\"\n#include <cstddef>\n")
foreach(model_name ${MODEL_NAMES})
  string(APPEND registry_text "extern \"C\" const robomill_model_desc* robomill_model_${model_name}();\n")
endforeach()
string(APPEND registry_text "namespace robomill {\nusing DescriptionFunction = const robomill_model_desc* (*)();\nextern const DescriptionFunction shipped_models[] = {\n")
foreach(model_name ${MODEL_NAMES})
  string(APPEND registry_text "  robomill_model_${model_name},\n")
endforeach()
string(APPEND registry_text "  nullptr};\n")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/runtime/include/robomill/model_abi.h)
file(READ ${CMAKE_SOURCE_DIR}/runtime/include/robomill/model_abi.h abi_text)
string(APPEND registry_text "extern const char* const model_abi_header_text = R\"robomill_abi(${abi_text})robomill_abi\";\n")
string(APPEND registry_text "}  // namespace robomill\n")
file(CONFIGURE OUTPUT ${REGISTRY_SOURCE} CONTENT "${registry_text}" @ONLY)

add_library(robomill_models STATIC ${GENERATED_SOURCES} ${REGISTRY_SOURCE})
target_include_directories(robomill_models PUBLIC runtime/include)
# Generated code gets the same flags as a model compiled by `robomill compile`: -O2 and the
# building machine's instructions (FMA above all: the equations are chains of a*b + c*d; the iiwa's
# M and f take 0.45 of the time of plain -O2). Off for a binary meant for other machines.
option(ROBOMILL_NATIVE_MODELS "compile the equations of motion with -march=native" ON)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native ROBOMILL_COMPILER_HAS_MARCH_NATIVE)
set(ROBOMILL_MODEL_ARCH_FLAG "")
if(ROBOMILL_NATIVE_MODELS AND ROBOMILL_COMPILER_HAS_MARCH_NATIVE)
  set(ROBOMILL_MODEL_ARCH_FLAG "-march=native")
endif()
target_compile_options(robomill_models PRIVATE -O2 ${ROBOMILL_MODEL_ARCH_FLAG})

add_custom_target(update-generated
  COMMAND ${CMAKE_COMMAND} -E copy ${GENERATED_SOURCES} ${CMAKE_SOURCE_DIR}/generated/
  DEPENDS ${GENERATED_SOURCES}
  COMMENT "Refreshing the committed copy in generated/")

# ---------------------------------------------------------------- runtime
# The runtime does not see the generator (no GiNaC): model files reach it through the loader.
file(GLOB_RECURSE RUNTIME_SOURCES CONFIGURE_DEPENDS runtime/*.cpp)
list(FILTER RUNTIME_SOURCES EXCLUDE REGEX ".*/cli/.*\\.cpp$")
if(NOT MPI_C_FOUND)
  list(FILTER RUNTIME_SOURCES EXCLUDE REGEX ".*/batch/sweep_mpi\\.cpp$")
endif()
add_library(robomill_runtime STATIC ${RUNTIME_SOURCES})
if(MPI_C_FOUND)
  target_link_libraries(robomill_runtime PUBLIC MPI::MPI_C)
  target_compile_definitions(robomill_runtime PUBLIC ROBOMILL_HAVE_MPI=1)
endif()
target_include_directories(robomill_runtime PUBLIC runtime runtime/include)
target_link_libraries(robomill_runtime PUBLIC
  robomill_models Eigen3::Eigen
  SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
  nlohmann_json::nlohmann_json CLI11::CLI11 tomlplusplus::tomlplusplus Threads::Threads ${CMAKE_DL_LIBS})
# three.js for the replay page (Debian's libjs-three), read when a page is written
find_path(ROBOMILL_THREE_DIR three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH)
if(NOT ROBOMILL_THREE_DIR)
  set(ROBOMILL_THREE_DIR /usr/share/javascript/three)
endif()
target_compile_definitions(robomill_runtime PUBLIC ROBOMILL_THREE_DIR="${ROBOMILL_THREE_DIR}")
target_compile_definitions(robomill_runtime PUBLIC
  ROBOMILL_PYTHON="${ROBOMILL_PYTHON}"
  ROBOMILL_TOOLS_DIR="${CMAKE_SOURCE_DIR}/tools"
  ROBOMILL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# ---------------------------------------------------------------- loader and CLI
# Above both: generates and compiles a model file on first use (the CLI and the tests install it).
file(GLOB LOADER_SOURCES CONFIGURE_DEPENDS loader/*.cpp)
add_library(robomill_loader STATIC ${LOADER_SOURCES})
target_include_directories(robomill_loader PUBLIC loader)
target_link_libraries(robomill_loader PUBLIC robomill_generator robomill_runtime)
# The generator's own sources, hashed, are part of a compiled model's cache key: a generator that
# writes other code (same version, edited sources) never picks up a library an older one wrote.
file(GLOB generator_key_files CONFIGURE_DEPENDS generator/*.cpp generator/*.hpp)
list(SORT generator_key_files)
set(generator_key_text "")
foreach(f ${generator_key_files})
  file(READ ${f} text)
  string(APPEND generator_key_text "${text}")
endforeach()
string(SHA256 ROBOMILL_GENERATOR_HASH "${generator_key_text}")
string(SUBSTRING ${ROBOMILL_GENERATOR_HASH} 0 8 ROBOMILL_GENERATOR_HASH)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${generator_key_files})
target_compile_definitions(robomill_loader PRIVATE ROBOMILL_CXX_COMPILER="${CMAKE_CXX_COMPILER}"
  ROBOMILL_GENERATOR_HASH="${ROBOMILL_GENERATOR_HASH}" ROBOMILL_MODEL_ARCH_FLAG="${ROBOMILL_MODEL_ARCH_FLAG}")

file(GLOB CLI_SOURCES CONFIGURE_DEPENDS runtime/cli/*.cpp)
add_executable(robomill ${CLI_SOURCES})
target_link_libraries(robomill PRIVATE robomill_loader robomill_runtime)

# ---------------------------------------------------------------- benchmarks
# MuJoCo (Debian's libmujoco-dev), the peer engine of bench/bench_vs_mujoco.cpp and of the tests in
# tests/mujoco/; without it both are skipped. Found by its header and library: Debian 12's
# mujocoConfig.cmake names an include directory (libqhull_r) that the package does not install.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
if(MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY)
  set(mujoco_FOUND TRUE)
  add_library(robomill_mujoco INTERFACE)
  target_include_directories(robomill_mujoco INTERFACE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(robomill_mujoco INTERFACE ${MUJOCO_LIBRARY})
endif()
if(benchmark_FOUND)
  file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
  list(FILTER BENCH_SOURCES EXCLUDE REGEX ".*/bench_vs_mujoco\\.cpp$")
  foreach(src ${BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE robomill_loader robomill_runtime benchmark::benchmark)
  endforeach()
endif()

if(mujoco_FOUND)
  add_executable(bench_vs_mujoco bench/bench_vs_mujoco.cpp)
  target_link_libraries(bench_vs_mujoco PRIVATE robomill_loader robomill_runtime robomill_mujoco)
else()
  message(STATUS "MuJoCo not found (libmujoco-dev): bench_vs_mujoco and tests/mujoco/ are not built")
endif()

# ---------------------------------------------------------------- tests
enable_testing()
include(CTest)
include(Catch)
add_library(catch_main OBJECT tests/catch_main.cpp)
target_link_libraries(catch_main PUBLIC Catch2::Catch2 robomill_loader)
file(GLOB_RECURSE TEST_SOURCES CONFIGURE_DEPENDS tests/*_test.cpp)
if(NOT mujoco_FOUND)
  list(FILTER TEST_SOURCES EXCLUDE REGEX ".*/tests/mujoco/.*")
endif()
add_executable(robomill_tests ${TEST_SOURCES} $<TARGET_OBJECTS:catch_main>)
target_link_libraries(robomill_tests PRIVATE robomill_loader robomill_runtime Catch2::Catch2)
target_include_directories(robomill_tests PRIVATE tests)
if(mujoco_FOUND)
  target_link_libraries(robomill_tests PRIVATE robomill_mujoco)
endif()
target_compile_definitions(robomill_tests PRIVATE
  ROBOMILL_BINARY_DIR="${CMAKE_BINARY_DIR}"
  ROBOMILL_CLI="$<TARGET_FILE:robomill>"
  ROBOMILL_GEN="$<TARGET_FILE:robomill-gen>")
add_dependencies(robomill_tests robomill robomill-gen)
catch_discover_tests(robomill_tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
# Tests that compile very large generated models (minutes): only with `ctest -C Large`.
add_test(NAME large_models COMMAND robomill_tests "[.large]" CONFIGURATIONS Large WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(large_models PROPERTIES LABELS large)
# the sweep's kill-and-resume and its three ways of running (threads, shards, MPI ranks)
add_test(NAME sweep_kill_and_resume
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/batch/resume_test.sh $<TARGET_FILE:robomill>
                 ${CMAKE_SOURCE_DIR}/tests/batch/pendulum_sweep.toml)
if(MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  set(sweep_mpiexec ${MPIEXEC_EXECUTABLE})
endif()
add_test(NAME sweep_threads_shards_mpi
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/batch/mpi_shard_test.sh $<TARGET_FILE:robomill>
                 ${CMAKE_SOURCE_DIR}/tests/batch/pendulum_sweep.toml ${sweep_mpiexec})
# seconds each; a hung mpirun must not hold CI
set_tests_properties(sweep_kill_and_resume sweep_threads_shards_mpi PROPERTIES TIMEOUT 180)
# the replay page in headless Chromium (software WebGL): frames drawn, no console errors, a screenshot
add_test(NAME replay_page_browser
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/replay/browser_test.sh $<TARGET_FILE:robomill> ${ROBOMILL_PYTHON}
                 ${CMAKE_SOURCE_DIR}/tests/replay/milling_flexible_short.toml ${CMAKE_BINARY_DIR}/replay_test)
set_tests_properties(replay_page_browser PROPERTIES TIMEOUT 300)

# ---------------------------------------------------------------- library use
include(cmake/install.cmake)  # cmake --install, find_package(robomill), examples/cmake/
include(cmake/python.cmake)   # import robomill (build/python), tests/python/

# the bad-input suite: misuses with the exit code and message each must give, nothing left behind
add_test(NAME bad_input
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/bad_input/run_bad_input.sh $<TARGET_FILE:robomill>
                 $<TARGET_FILE:robomill-gen> ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/tests/bad_input/cases.tsv)
set_tests_properties(bad_input PROPERTIES TIMEOUT 600)

# ---------------------------------------------------------------- sanitizers, fuzzing
if(ROBOMILL_SANITIZE)
  # the generated models are straight-line arithmetic checked by their own tests; instrumenting
  # 2 MB of it would double the build for nothing the sanitizers could find there
  target_compile_options(robomill_models PRIVATE -fno-sanitize=all)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    add_executable(fuzz_inputs tests/fuzz/fuzz_inputs.cpp)
    target_link_libraries(fuzz_inputs PRIVATE robomill_loader robomill_runtime)
    target_compile_options(fuzz_inputs PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_inputs PRIVATE -fsanitize=fuzzer)
  endif()
endif()
