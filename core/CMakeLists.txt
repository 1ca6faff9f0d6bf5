# The core library: the method and its file formats, no GUI.
# PCD and PLY are read and written by our own code (core/io): linking PCL's
# io would load VTK into every `cutpoint` process. LZF (binary_compressed
# PCD) comes from Debian's liblzf.
find_package(liblzf REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)

add_library(cutpoint_core
  io/assets.cpp
  io/atomic_file.cpp
  io/cloud_io.cpp
  io/cloud_writer.cpp
  io/ground_truth.cpp
  io/image_file.cpp
  io/json_file.cpp
  io/pcd_ascii.cpp
  io/pcd_header.cpp
  io/pcd_io.cpp
  io/ply_io.cpp
  pipeline/band_count.cpp
  pipeline/color_model.cpp
  pipeline/config.cpp
  pipeline/cut_selection.cpp
  pipeline/cut_surroundings.cpp
  pipeline/depth_smoothing.cpp
  pipeline/detector.cpp
  pipeline/far_cut_depth.cpp
  pipeline/expansion.cpp
  pipeline/fruit_tops.cpp
  pipeline/geometry.cpp
  pipeline/layers_baseline.cpp
  pipeline/peduncle_stats.cpp
  pipeline/peduncle_chain.cpp
  pipeline/peduncle_trace.cpp
  pipeline/slice_graph.cpp
  pipeline/stem_model.cpp
  pipeline/tomato_clusters.cpp
  pipeline/trace.cpp
  pipeline/voxel_chroma.cpp
  pipeline/voxel_grid.cpp
  pipeline/voxel_grid_build_hash.cpp
  pipeline/voxel_grid_build_sort.cpp
  pipeline/voxel_grid_keys.cpp
  pipeline/voxel_neighbours.cpp
  labels/annotation.cpp
  labels/annotation_detection.cpp
  labels/annotation_document.cpp
  labels/color_samples.cpp
  eval/color_validation.cpp
  eval/eval_report.cpp
  eval/evaluation.cpp
  eval/in_view.cpp
  eval/miss_reasons.cpp
  eval/stats_fit.cpp)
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
