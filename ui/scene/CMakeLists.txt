# cutpoint_scene: the one scene builder (Trace -> Scene) shared by the studio
# and `cutpoint render`, its VTK backend, off-screen rendering and the
# Xvfb-on-demand display helper.
find_package(VTK REQUIRED COMPONENTS
  CommonCore CommonDataModel FiltersSources
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  RenderingContext2D RenderingContextOpenGL2 RenderingGL2PSOpenGL2
  InteractionStyle IOImage IOExport IOExportGL2PS
  ChartsCore ViewsContext2D)
find_package(X11 REQUIRED)

file(GLOB CUTPOINT_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../render/*.cpp)
add_library(cutpoint_scene STATIC ${CUTPOINT_SCENE_SOURCES})
cutpoint_target_defaults(cutpoint_scene)
target_link_libraries(cutpoint_scene
  PUBLIC cutpoint_core ${VTK_LIBRARIES}
  PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs X11::X11)
set_target_properties(cutpoint_scene PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Registers the OpenGL2 / FreeType / GL2PS / context-2D object factories in
# every executable that links this library.
vtk_module_autoinit(TARGETS cutpoint_scene MODULES ${VTK_LIBRARIES})
