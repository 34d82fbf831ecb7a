# libFuzzer targets (DISKIFY_BUILD_FUZZERS, clang only): the four readers and the whole
# pipeline, instrumented with ASan + UBSan like the library they link. scripts/fuzz.sh builds
# and runs them; make_seeds writes their seed corpora from the test fixtures.
add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE diskify::diskify)
target_include_directories(make_seeds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
diskify_set_warnings(make_seeds)

foreach(target fuzz_obj fuzz_off fuzz_ply fuzz_stl fuzz_pipeline)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE diskify::diskify)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  diskify_set_warnings(${target})
endforeach()
