find_package(doctest REQUIRED)

add_executable(diskify_tests
  main.cpp
  test_io.cpp
  test_repair.cpp
  test_repair_uv.cpp
  test_topology.cpp
  test_segment.cpp
  test_smooth_seams.cpp
  test_cut.cpp
  test_parameterize.cpp
  test_methods.cpp
  test_metrics.cpp
  test_pack.cpp
  test_export.cpp
  test_render.cpp
  test_shared_meshes.cpp
  test_batch.cpp
  test_plot.cpp
  test_squeeze.cpp
  test_atlas.cpp
  test_cone_cuts.cpp
  test_slim.cpp
  test_amg.cpp
  test_zero_area.cpp
  test_threads.cpp
  test_fuzz_regressions.cpp
)
target_link_libraries(diskify_tests PRIVATE diskify::diskify diskify_tools_common doctest::doctest TinyGLTF::TinyGLTF ${DISKIFY_STB_LIBRARY})
target_include_directories(diskify_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/fuzz
  ${PROJECT_SOURCE_DIR}/lib)  # white-box tests of private solvers (test_amg.cpp)
diskify_set_warnings(diskify_tests)
target_compile_definitions(diskify_tests PRIVATE
  DISKIFY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DISKIFY_SEGMENT_TOOL="$<TARGET_FILE:diskify-segment>"
  DISKIFY_CUT_TOOL="$<TARGET_FILE:diskify-cut>"
  DISKIFY_EVAL_TOOL="$<TARGET_FILE:diskify-eval>"
  DISKIFY_BATCH_TOOL="$<TARGET_FILE:diskify-batch>"
  DISKIFY_BENCH_TOOL="$<TARGET_FILE:diskify-bench>"
  DISKIFY_PLOT_TOOL="$<TARGET_FILE:diskify-plot>")
add_dependencies(diskify_tests diskify-segment diskify-cut diskify-eval diskify-batch diskify-bench diskify-plot)

# One CTest test per doctest TEST_CASE.
include(${doctest_DIR}/doctest.cmake)
doctest_discover_tests(diskify_tests PROPERTIES TIMEOUT 1200)
