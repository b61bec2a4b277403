add_executable(peakcast_bench render_bench.cpp)
target_link_libraries(peakcast_bench PRIVATE peakcast_io benchmark::benchmark benchmark::benchmark_main)
