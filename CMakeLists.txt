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
# Hardening (`.ci/sanitize`): the whole build under AddressSanitizer
# and UndefinedBehaviorSanitizer, and libFuzzer targets (clang only).
option(CUTPOINT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(CUTPOINT_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; use with CUTPOINT_SANITIZE)" OFF)
if(CUTPOINT_SANITIZE)
  # Any undefined behaviour stops the program, so a test that hits it fails.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(CUTPOINT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CUTPOINT_FUZZ needs clang (libFuzzer): configure with CXX=clang++-14 CC=clang-14")
  endif()
  if(NOT CUTPOINT_SANITIZE)
    message(FATAL_ERROR "CUTPOINT_FUZZ needs CUTPOINT_SANITIZE=ON (the sanitizer runtime provides the coverage hooks)")
  endif()
  # Coverage feedback in every library; only the fuzz_* executables link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Warnings every target of ours is built with: the tree builds clean with
# them, and -Werror keeps it so.
function(cutpoint_target_defaults target)
  # -Werror on the GCC (Release) build, the gate; the Clang sanitizer build
  # reports its own further warnings without failing on them.
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Wconversion $<$<CXX_COMPILER_ID:GNU>:-Werror>
    # GCC's C++ -Wconversion has no sign conversion and Clang's has: off there, so both check the same.
    $<$<CXX_COMPILER_ID:Clang>:-Wno-sign-conversion>
    # GCC 12 at -O3 reports std::variant's own storage as maybe-uninitialized
    # when a variant is assigned in a loop (tests/test_annotation.cpp): a
    # known false positive of that warning, so it stays a warning there.
    $<$<CXX_COMPILER_ID:GNU>:-Wno-error=maybe-uninitialized>)
endfunction()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tsl-robin-map REQUIRED)
# imgcodecs only for tests, which write images as other tools do; the
# libraries and programs read and write PNG/JPEG with libpng and libjpeg
# (core/io/image_file.h).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs ml)
find_package(Threads REQUIRED)

# Where the shipped default statistics, SVM model and fonts live; the
# binaries also look next to themselves (../assets) so a build tree works
# when moved together with the source.
set(CUTPOINT_ASSETS_DIR ${CMAKE_SOURCE_DIR}/assets)

# Every header is included with its module's prefix
# ("cutpoint/pipeline/trace.h", "cutpoint/scene/scene.h"), so two modules can
# have headers of the same name. The build tree maps cutpoint/<module> to the
# module's folder; libraries put this root on their public include path.
set(CUTPOINT_INCLUDE_ROOT ${CMAKE_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${CUTPOINT_INCLUDE_ROOT}/cutpoint)
foreach(module_dir core/io core/pipeline core/labels core/eval core/synth ui/scene ui/render ui/studio)
  get_filename_component(module ${module_dir} NAME)
  set(link ${CUTPOINT_INCLUDE_ROOT}/cutpoint/${module})
  if(NOT IS_SYMLINK ${link})
    file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${module_dir} ${link} SYMBOLIC)
  endif()
endforeach()

add_subdirectory(core)
if(CUTPOINT_BUILD_STUDIO)
  add_subdirectory(ui)
endif()
add_subdirectory(app)
if(CUTPOINT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
