# cutpoint_scene: the scene model, the one builder (Trace -> Scene) shared by
# the studio and `cutpoint render`, cameras, picking, SVG export and the 2D
# image overlay model. No VTK,
# so its tests need neither VTK nor a display.
file(GLOB CUTPOINT_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(cutpoint_scene STATIC ${CUTPOINT_SCENE_SOURCES})
cutpoint_target_defaults(cutpoint_scene)
target_link_libraries(cutpoint_scene
  PUBLIC cutpoint_core
  PRIVATE nlohmann_json::nlohmann_json opencv_imgproc)
# The image overlay model reads organ label PNGs and draws `render --stage image` with OpenCV.
target_include_directories(cutpoint_scene PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(cutpoint_scene PROPERTIES POSITION_INDEPENDENT_CODE ON)
