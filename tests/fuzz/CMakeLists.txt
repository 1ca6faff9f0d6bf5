# Fuzz targets: one LLVMFuzzerTestOneInput per loader and one for
# the detector. Each is built as fuzz_replay_<name> (a plain main, any
# compiler) that CTest runs over the seed corpus and every saved crash in
# regressions/<name>/, and with CUTPOINT_FUZZ=ON as fuzz_<name>, linked to
# libFuzzer. `.ci/fuzz` runs the latter; README "Fuzzing" says how.
set(CUTPOINT_FUZZ_TARGETS pcd ply intrinsics labels config detect image)

add_executable(make_fuzz_corpus make_corpus.cpp)
cutpoint_target_defaults(make_fuzz_corpus)
target_include_directories(make_fuzz_corpus PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(make_fuzz_corpus PRIVATE cutpoint_core opencv_imgcodecs)

set(CUTPOINT_FUZZ_CORPUS ${CMAKE_BINARY_DIR}/fuzz-corpus)
add_test(NAME fuzz_seed_corpus COMMAND make_fuzz_corpus ${CUTPOINT_FUZZ_CORPUS})
set_tests_properties(fuzz_seed_corpus PROPERTIES FIXTURES_SETUP fuzz_seed_corpus)

foreach(target ${CUTPOINT_FUZZ_TARGETS})
  set(harness_libs cutpoint_core nlohmann_json::nlohmann_json)
  add_executable(fuzz_replay_${target} fuzz_${target}.cpp replay_main.cpp)
  cutpoint_target_defaults(fuzz_replay_${target})
  target_link_libraries(fuzz_replay_${target} PRIVATE ${harness_libs})
  set(inputs ${CUTPOINT_FUZZ_CORPUS}/${target})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
    list(APPEND inputs --any ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
  endif()
  add_test(NAME fuzz_replay_${target} COMMAND fuzz_replay_${target} --valid ${inputs})
  set_tests_properties(fuzz_replay_${target} PROPERTIES FIXTURES_REQUIRED fuzz_seed_corpus TIMEOUT 600)
  if(CUTPOINT_FUZZ)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    cutpoint_target_defaults(fuzz_${target})
    target_link_libraries(fuzz_${target} PRIVATE ${harness_libs})
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
