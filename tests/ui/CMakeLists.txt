# GUI and render tests: every test_<name>.cpp listed here is one GoogleTest
# executable linked to the scene library (and, but for test_scene, the VTK
# render library); test_studio_*.cpp also link the
# studio library (and are skipped when it is not built). They need an X
# display: without one, run_headless.sh runs them under
# `xvfb-run -a -s "-screen 0 1920x1080x24"`.
if(NOT TARGET cutpoint_scene)
  return()
endif()
set(CUTPOINT_UI_TESTS
  test_render
  test_render_cli
  test_render_matches_studio
  test_render_pictures
  test_scene
  test_scene_pictures
  test_studio_app
  test_studio_capture
  test_studio_image
  test_studio_image_render
  test_studio_label_session
  test_studio_labels
  test_studio_pictures
  test_studio_refit
  test_studio_script_runner)
# A test file missing from the list would never build or run: refuse it.
file(GLOB CUTPOINT_UI_TEST_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(file ${CUTPOINT_UI_TEST_FILES})
  string(REPLACE ".cpp" "" listed ${file})
  if(NOT listed IN_LIST CUTPOINT_UI_TESTS)
    message(FATAL_ERROR "tests/ui/${file} is not in CUTPOINT_UI_TESTS (tests/ui/CMakeLists.txt)")
  endif()
endforeach()
foreach(name ${CUTPOINT_UI_TESTS})
  if(name MATCHES "^test_studio_" AND NOT TARGET cutpoint_studio_lib)
    continue()
  endif()
  add_executable(${name} ${name}.cpp)
  cutpoint_target_defaults(${name})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_link_libraries(${name} PRIVATE cutpoint_scene cutpoint_core GTest::gtest GTest::gtest_main
                                        nlohmann_json::nlohmann_json)
  # The scene model's tests need neither VTK nor a display; the studio's
  # GUI-free sessions link the studio library but open no window.
  set(needs_display ON)
  if(name STREQUAL "test_scene" OR name STREQUAL "test_scene_pictures")
    set(needs_display OFF)
  else()
    target_link_libraries(${name} PRIVATE cutpoint_render)
  endif()
  if(name STREQUAL "test_studio_label_session" OR name STREQUAL "test_studio_script_runner")
    set(needs_display OFF)
  endif()
  if(name MATCHES "^test_studio_")
    target_link_libraries(${name} PRIVATE cutpoint_studio_lib)
  endif()
  if(TARGET cutpoint_synth)
    target_link_libraries(${name} PRIVATE cutpoint_synth)
  endif()
  target_compile_definitions(${name} PRIVATE
    CUTPOINT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CUTPOINT_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
    CUTPOINT_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  add_dependencies(${name} cutpoint)  # the render and studio tests run the command line
  if(needs_display)
    set_target_properties(${name} PROPERTIES
      CROSSCOMPILING_EMULATOR ${CMAKE_CURRENT_SOURCE_DIR}/run_headless.sh)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ui)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endforeach()
