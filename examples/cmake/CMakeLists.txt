# A program of your own that uses robomill as a library:
#   cmake --install build --prefix ~/robomill            (in robomill's tree)
#   cmake -S examples/cmake -B build-example -DCMAKE_PREFIX_PATH=~/robomill
#   cmake --build build-example && build-example/arm_example
cmake_minimum_required(VERSION 3.25)
project(robomill_example LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)

find_package(robomill 0.1 REQUIRED)

add_executable(arm_example arm_example.cpp)
robomill_add_model(arm_example arm2r.toml)  # generated and compiled in at build time
target_compile_definitions(arm_example PRIVATE EXAMPLE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
