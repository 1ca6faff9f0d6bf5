# cutpoint_scene: the scene model, the one builder (Trace -> Scene) shared by
# the studio and `cutpoint render`, cameras, picking and SVG export. No VTK,
# so its tests need neither VTK nor a display.
file(GLOB CUTPOINT_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(cutpoint_scene STATIC ${CUTPOINT_SCENE_SOURCES})
cutpoint_target_defaults(cutpoint_scene)
target_link_libraries(cutpoint_scene
  PUBLIC cutpoint_core
  PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(cutpoint_scene PROPERTIES POSITION_INDEPENDENT_CODE ON)
