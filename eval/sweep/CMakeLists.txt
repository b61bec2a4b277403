# peakcast_eval: sweeps, ground truth, results tables and reports (DESIGN.md "eval/").
add_library(peakcast_eval STATIC
  sweep.cpp
  ground_truth.cpp
  results_table.cpp
  report.cpp
  mosaic.cpp
  claims.cpp
  segment_stats.cpp
)
target_include_directories(peakcast_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(peakcast_eval PUBLIC peakcast_io)
