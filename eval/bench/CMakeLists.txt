add_executable(peakcast_bench bench_main.cpp bench_scenes.cpp segment_bench.cpp march_bench.cpp frame_bench.cpp
  layout_bench.cpp)
target_link_libraries(peakcast_bench PRIVATE peakcast_io benchmark::benchmark)

# Smoke test: every segment and march row (so every mode's scene and tables are built), the
# roofline pair and the postclass frames run one short iteration each. It checks only that
# they run without error (Google Benchmark prints "ERROR OCCURRED" for a row that skipped
# with one); it asserts nothing about time. This directory is added before the top level's
# enable_testing(), hence the call here.
if(PEAKCAST_BUILD_TESTS)
  enable_testing()
  add_test(NAME bench.smoke
           COMMAND peakcast_bench --benchmark_min_time=0.001 --benchmark_min_warmup_time=0
                   "--benchmark_filter=^(segment/|march/|roofline/.*/float|frame/postclass/float/)")
  set_tests_properties(bench.smoke PROPERTIES LABELS bench TIMEOUT 60 FAIL_REGULAR_EXPRESSION "ERROR OCCURRED")
endif()
