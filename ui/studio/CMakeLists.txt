# cutpoint_studio_lib: the GLFW + Dear ImGui application object, its panels
# and the VTK view (drawn by the shared scene library). The executable is
# app/studio_main.cpp.
find_package(glfw3 REQUIRED)
find_package(OpenGL REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's static libimgui.a holds the GLFW and OpenGL3 backends too.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(VTK REQUIRED COMPONENTS RenderingOpenGL2 RenderingCore)

add_library(cutpoint_studio_lib STATIC
  camera_controls.cpp
  detection_runner.cpp
  gl_window.cpp
  image.cpp
  image_view.cpp
  inspect.cpp
  label_session.cpp
  label_tools.cpp
  panel_curves.cpp
  panel_dag.cpp
  panels_files.cpp
  panels_image.cpp
  panels_inspect.cpp
  panels_labels.cpp
  panels_params.cpp
  panels_refit.cpp
  panels_view.cpp
  preferences.cpp
  refit.cpp
  scene_view.cpp
  script.cpp
  script_runner.cpp
  studio_app.cpp
  target_list.cpp)
cutpoint_target_defaults(cutpoint_studio_lib)
target_link_libraries(cutpoint_studio_lib
  PUBLIC cutpoint_render cutpoint_scene cutpoint_core PkgConfig::IMGUI glfw OpenGL::GL ${VTK_LIBRARIES}
  PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_imgproc Threads::Threads)
target_include_directories(cutpoint_studio_lib PRIVATE ${OpenCV_INCLUDE_DIRS})
vtk_module_autoinit(TARGETS cutpoint_studio_lib MODULES ${VTK_LIBRARIES})
