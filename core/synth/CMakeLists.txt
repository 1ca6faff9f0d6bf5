# The synthetic greenhouse generator (`cutpoint generate`): procedural
# single-view RGB-D captures of tomato trusses with ground truth.
add_library(cutpoint_synth STATIC
  camera.cpp
  foliage.cpp
  fruit.cpp
  generator.cpp
  greenhouse.cpp
  palette.cpp
  presets.cpp
  primitives.cpp
  render.cpp
  scene.cpp
  scene_builder.cpp
  truss.cpp)
cutpoint_target_defaults(cutpoint_synth)
target_link_libraries(cutpoint_synth
  PUBLIC cutpoint_core
  PRIVATE nlohmann_json::nlohmann_json opencv_imgproc Threads::Threads)
target_include_directories(cutpoint_synth PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(cutpoint_synth PROPERTIES POSITION_INDEPENDENT_CODE ON)
