# cutpoint_studio_lib: the GLFW + Dear ImGui application object, its panels
# and the VTK view (drawn by the shared scene library). The executable is
# app/studio_main.cpp.
find_package(glfw3 REQUIRED)
find_package(OpenGL REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's static libimgui.a holds the GLFW and OpenGL3 backends too.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(VTK REQUIRED COMPONENTS RenderingOpenGL2 RenderingCore)

file(GLOB CUTPOINT_STUDIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(cutpoint_studio_lib STATIC ${CUTPOINT_STUDIO_SOURCES})
cutpoint_target_defaults(cutpoint_studio_lib)
target_link_libraries(cutpoint_studio_lib
  PUBLIC cutpoint_render cutpoint_scene cutpoint_core PkgConfig::IMGUI glfw OpenGL::GL ${VTK_LIBRARIES}
  PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_imgproc Threads::Threads)
target_include_directories(cutpoint_studio_lib PRIVATE ${OpenCV_INCLUDE_DIRS})
vtk_module_autoinit(TARGETS cutpoint_studio_lib MODULES ${VTK_LIBRARIES})
