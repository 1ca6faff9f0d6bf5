# Every test_<name>.cpp listed here is one GoogleTest executable linked to the core
# (and the generator, when it is built). GUI and render tests live in
# tests/ui/ with their own CMakeLists (they run under xvfb-run).
find_package(GTest REQUIRED)
include(GoogleTest)
set(CUTPOINT_TESTS
  test_adversarial
  test_annotation
  test_cli_conventions
  test_cli_detect
  test_cli_eval
  test_cloud_writer
  test_config
  test_detector
  test_evaluation
  test_image_file
  test_interop
  test_layers_baseline
  test_loaders
  test_pipeline_steps
  test_real_frames
  test_render_dispatch
  test_stats_fit
  test_stem_trace
  test_synth
  test_train_svm)
# A test file missing from the list would never build or run: refuse it.
file(GLOB CUTPOINT_TEST_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(file ${CUTPOINT_TEST_FILES})
  string(REPLACE ".cpp" "" listed ${file})
  if(NOT listed IN_LIST CUTPOINT_TESTS)
    message(FATAL_ERROR "tests/${file} is not in CUTPOINT_TESTS (tests/CMakeLists.txt)")
  endif()
endforeach()
foreach(name ${CUTPOINT_TESTS})
  add_executable(${name} ${name}.cpp)
  cutpoint_target_defaults(${name})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE cutpoint_core GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
  if(TARGET cutpoint_synth)
    target_link_libraries(${name} PRIVATE cutpoint_synth)
  endif()
  target_compile_definitions(${name} PRIVATE
    CUTPOINT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CUTPOINT_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
    CUTPOINT_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  # OpenCV writes and reads test images as another tool would, independently
  # of our own codec (core/io/image_file.h).
  target_link_libraries(${name} PRIVATE opencv_imgcodecs)
  # Tests that run the `cutpoint` binary fail without it: build it first.
  if(name MATCHES "^test_(adversarial|cli_.*|evaluation|interop|real_frames|render_dispatch)$")
    add_dependencies(${name} cutpoint)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
add_subdirectory(fuzz)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ui/CMakeLists.txt AND CUTPOINT_BUILD_STUDIO)
  add_subdirectory(ui)
endif()

# Table 1 on the 150-scene table1 preset: proposed vs layers baseline.
add_test(NAME table1_eval COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/table1_eval.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR}/table1)
set_tests_properties(table1_eval PROPERTIES TIMEOUT 1800)
