# The glTF loader's fuzz target. shadelab_fuzz_replay (any compiler) runs the entry point over the
# corpus and deterministic mutations of it in the normal suite; shadelab_fuzz_gltf (clang,
# SHADELAB_FUZZ=ON, which the sanitize preset sets) is the libFuzzer binary, with a 30 s run
# registered as a test. Both link only the scene library; with SHADELAB_FUZZ that library is built
# with -fsanitize=fuzzer-no-link (renderer/CMakeLists.txt), so libFuzzer's coverage reaches it.

add_executable(shadelab_fuzz_replay fuzz_gltf.cpp replay_main.cpp)
target_link_libraries(shadelab_fuzz_replay PRIVATE shadelab::scene shadelab::warnings)
add_test(NAME fuzz_gltf_replay COMMAND shadelab_fuzz_replay ${SHADELAB_CORPUS_DIR}/gltf ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
set_tests_properties(fuzz_gltf_replay PROPERTIES TIMEOUT 300 LABELS loader)

if(SHADELAB_FUZZ)
  add_executable(shadelab_fuzz_gltf fuzz_gltf.cpp)
  target_link_libraries(shadelab_fuzz_gltf PRIVATE shadelab::scene shadelab::warnings)
  # address and undefined come from SHADELAB_SANITIZE; fuzzer adds libFuzzer's main.
  target_compile_options(shadelab_fuzz_gltf PRIVATE -fsanitize=fuzzer)
  target_link_options(shadelab_fuzz_gltf PRIVATE -fsanitize=fuzzer)
  # New inputs go to a scratch folder in the build tree; the seeds are only read.
  # Seeds: the shared corpus when it is there at configure time (libFuzzer exits on a missing
  # folder), and the kept regression inputs.
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus)
  set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
  if(IS_DIRECTORY ${SHADELAB_CORPUS_DIR}/gltf)
    list(PREPEND seeds ${SHADELAB_CORPUS_DIR}/gltf)
  else()
    message(STATUS "fuzz_gltf_short: no ${SHADELAB_CORPUS_DIR}/gltf; seeded with tests/fuzz/regressions only")
  endif()
  # A crash input lands in fuzz-artifacts/ (named in the test's output); keep it in
  # tests/fuzz/regressions with the fix.
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz-artifacts)
  # A fixed seed and run count: the suite's run is the same every time, so CI cannot turn red on
  # a bug found by chance (longer, randomly seeded runs find new ones: see docs/gltf.md);
  # -max_total_time only bounds it on a slow machine.
  add_test(NAME fuzz_gltf_short COMMAND shadelab_fuzz_gltf -seed=1 -runs=60000 -max_total_time=60 -timeout=10 -rss_limit_mb=2048
    -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/fuzz-artifacts/ ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus ${seeds})
  set_tests_properties(fuzz_gltf_short PROPERTIES TIMEOUT 120 LABELS loader)
endif()
