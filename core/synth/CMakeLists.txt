# The synthetic greenhouse generator (`cutpoint generate`): procedural
# single-view RGB-D captures of tomato trusses with ground truth.
file(GLOB CUTPOINT_SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(cutpoint_synth STATIC ${CUTPOINT_SYNTH_SOURCES})
cutpoint_target_defaults(cutpoint_synth)
target_link_libraries(cutpoint_synth
  PUBLIC cutpoint_core
  PRIVATE nlohmann_json::nlohmann_json opencv_imgproc Threads::Threads)
target_include_directories(cutpoint_synth PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(cutpoint_synth PROPERTIES POSITION_INDEPENDENT_CODE ON)
