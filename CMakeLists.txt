cmake_minimum_required(VERSION 3.18)
# C as well as CXX: Debian's VTK 9.1 config looks up MPI::MPI_C.
project(cutpoint VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(CUTPOINT_BUILD_STUDIO "Build the GLFW/ImGui/VTK studio and renderer" ON)
option(CUTPOINT_BUILD_TESTS "Build the tests" ON)
option(CUTPOINT_BUILD_BENCH "Build the benchmarks" ON)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tsl-robin-map REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs ml)
find_package(Threads REQUIRED)

# Where the shipped default statistics, SVM model and fonts live; the
# binaries also look next to themselves (../assets) so a build tree works
# when moved together with the source.
set(CUTPOINT_ASSETS_DIR ${CMAKE_SOURCE_DIR}/assets)

add_subdirectory(core)
if(CUTPOINT_BUILD_STUDIO)
  add_subdirectory(ui)
endif()
add_subdirectory(app)
if(CUTPOINT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
