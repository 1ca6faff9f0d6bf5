# cutpoint_scene: the scene model, the one builder (Trace -> Scene) shared by
# the studio and `cutpoint render`, cameras, picking, SVG export and the 2D
# image overlay model. No VTK,
# so its tests need neither VTK nor a display.
add_library(cutpoint_scene STATIC
  camera.cpp
  curve.cpp
  dag_layout.cpp
  image_figure.cpp
  image_overlay.cpp
  label_placement.cpp
  palette.cpp
  picking.cpp
  scene.cpp
  scene_builder.cpp
  scene_graph_layers.cpp
  scene_layers.cpp
  scene_overlays.cpp
  shapes.cpp
  stage.cpp
  svg_export.cpp)
cutpoint_target_defaults(cutpoint_scene)
target_link_libraries(cutpoint_scene
  PUBLIC cutpoint_core
  PRIVATE nlohmann_json::nlohmann_json opencv_imgproc)
# The image overlay model reads organ label PNGs and draws `render --stage image` with OpenCV.
target_include_directories(cutpoint_scene PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(cutpoint_scene PROPERTIES POSITION_INDEPENDENT_CODE ON)
