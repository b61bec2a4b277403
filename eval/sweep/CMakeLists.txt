# peakcast_eval: sweeps, ground truth, results tables and reports (DESIGN.md "eval/").
add_library(peakcast_eval STATIC
  sweep.cpp
  tune.cpp
  ground_truth.cpp
  results_table.cpp
  report.cpp
  mosaic.cpp
  claims.cpp
  segment_stats.cpp
  ambiguity.cpp
  feature_truth.cpp
  flip.cpp
  figure.cpp
  shard.cpp
  cache_lock.cpp
)
target_include_directories(peakcast_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(peakcast_eval PUBLIC peakcast_io peakcast_oracle)
# FLIP (flip.h): the Python that has flip-evaluator (scripts/install-deps.sh's venv; the
# environment variable PEAKCAST_PYTHON overrides it at run time) and the script it runs. On
# this one file only: a compiler cache reuses the others across clones.
set(PEAKCAST_FLIP_PYTHON "/opt/peakcast/venv/bin/python3" CACHE STRING
  "Python interpreter with the flip-evaluator package (eval/flip/flip_metric.py)")
set_property(SOURCE flip.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  PEAKCAST_FLIP_PYTHON="${PEAKCAST_FLIP_PYTHON}"
  PEAKCAST_FLIP_SCRIPT="${PROJECT_SOURCE_DIR}/eval/flip/flip_metric.py")
