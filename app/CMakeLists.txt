# Executables. `cutpoint` is main.cpp plus one cmd_<name>.cpp per subcommand
# (each registers itself), but not cmd_render.cpp: `cutpoint render` executes
# `cutpoint-render` beside it (render_exec.cpp), the only command-line
# executable that links VTK, so the other commands start without loading it.
# Without the studio build there is no cutpoint-render and `cutpoint render`
# says so.
add_executable(cutpoint main.cpp cli_common.cpp render_exec.cpp
  cmd_convert.cpp
  cmd_detect.cpp
  cmd_eval.cpp
  cmd_fit_stats.cpp
  cmd_generate.cpp
  cmd_train_svm.cpp)
target_compile_definitions(cutpoint PRIVATE CUTPOINT_VERSION="${PROJECT_VERSION}")
cutpoint_target_defaults(cutpoint)
target_include_directories(cutpoint PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cutpoint PRIVATE cutpoint_core CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
if(TARGET cutpoint_synth)
  target_link_libraries(cutpoint PRIVATE cutpoint_synth)
endif()
if(TARGET cutpoint_render)
  add_executable(cutpoint-render render_main.cpp cli_common.cpp cmd_render.cpp)
  cutpoint_target_defaults(cutpoint-render)
  target_include_directories(cutpoint-render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(cutpoint-render PRIVATE cutpoint_render cutpoint_core CLI11::CLI11
                                                nlohmann_json::nlohmann_json Threads::Threads)
  # Whatever builds `cutpoint` (tests that run `cutpoint render`) gets both.
  add_dependencies(cutpoint cutpoint-render)
endif()

if(TARGET cutpoint_studio_lib AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/studio_main.cpp)
  add_executable(cutpoint-studio studio_main.cpp)
  cutpoint_target_defaults(cutpoint-studio)
  target_link_libraries(cutpoint-studio PRIVATE cutpoint_studio_lib CLI11::CLI11)
endif()

if(CUTPOINT_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_detect.cpp)
  find_package(benchmark REQUIRED)
  find_package(PCL 1.12 REQUIRED COMPONENTS common filters search segmentation)
  add_executable(bench_detect bench_detect.cpp cli_common.cpp)  # useHugePageHeap, as cutpoint
  cutpoint_target_defaults(bench_detect)
  target_include_directories(bench_detect PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(bench_detect PRIVATE CUTPOINT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_libraries(bench_detect PRIVATE cutpoint_core benchmark::benchmark nlohmann_json::nlohmann_json ${PCL_LIBRARIES})
  if(TARGET cutpoint_synth)
    target_link_libraries(bench_detect PRIVATE cutpoint_synth)
  endif()
endif()
