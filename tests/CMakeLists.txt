# Every tests/test_*.cpp is one GoogleTest executable linked to the core
# (and the generator, when it is built). GUI and render tests live in
# tests/ui/ with their own CMakeLists (they run under xvfb-run).
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB CUTPOINT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${CUTPOINT_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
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
  if(name MATCHES "^test_(cli_.*|evaluation)$" AND TARGET cutpoint)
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
