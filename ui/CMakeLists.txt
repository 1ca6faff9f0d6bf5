# The studio's scene model, render backend and panels. ui/scene: the scene
# model and builder (Trace -> structures), no VTK; ui/render: the VTK backend
# shared by the studio and `cutpoint render`; ui/studio: the GLFW + Dear ImGui
# application.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/scene/CMakeLists.txt)
  add_subdirectory(scene)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/studio/CMakeLists.txt)
  add_subdirectory(studio)
endif()
