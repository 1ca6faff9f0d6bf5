# cutpoint_render: the VTK backend that draws a Scene, off-screen rendering
# to PNG/SVG/PDF, figures by name, VTK charts of the Mahalanobis curves and
# the Xvfb-on-demand display helper.
find_package(VTK REQUIRED COMPONENTS
  CommonCore CommonDataModel FiltersSources
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  RenderingContext2D RenderingContextOpenGL2 RenderingGL2PSOpenGL2
  InteractionStyle IOImage IOExport IOExportGL2PS
  ChartsCore ViewsContext2D)
find_package(X11 REQUIRED)

add_library(cutpoint_render STATIC
  curve_chart.cpp
  display.cpp
  figure.cpp
  image_io.cpp
  offscreen.cpp
  vtk_geometry.cpp
  vtk_scene.cpp)
cutpoint_target_defaults(cutpoint_render)
target_link_libraries(cutpoint_render
  PUBLIC cutpoint_scene cutpoint_core ${VTK_LIBRARIES}
  PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_imgproc X11::X11)
set_target_properties(cutpoint_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Registers the OpenGL2 / FreeType / GL2PS / context-2D object factories in
# every executable that links this library.
vtk_module_autoinit(TARGETS cutpoint_render MODULES ${VTK_LIBRARIES})
