# The core library: the method and its file formats, no GUI.
# PCD and PLY are read and written by our own code (core/io): linking PCL's
# io would load VTK into every `cutpoint` process. LZF (binary_compressed
# PCD) comes from Debian's liblzf.
find_package(liblzf REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)

file(GLOB CUTPOINT_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/labels/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/eval/*.cpp)
add_library(cutpoint_core ${CUTPOINT_CORE_SOURCES})
cutpoint_target_defaults(cutpoint_core)
target_include_directories(cutpoint_core PUBLIC ${CUTPOINT_INCLUDE_ROOT})
target_compile_definitions(cutpoint_core PRIVATE CUTPOINT_ASSETS_DIR="${CUTPOINT_ASSETS_DIR}")
target_link_libraries(cutpoint_core
  PUBLIC Eigen3::Eigen tsl::robin_map opencv_core
  PRIVATE nlohmann_json::nlohmann_json opencv_imgproc opencv_ml PNG::PNG JPEG::JPEG
          liblzf::liblzf Threads::Threads)
target_include_directories(cutpoint_core PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(cutpoint_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/synth/CMakeLists.txt)
  add_subdirectory(synth)
endif()
