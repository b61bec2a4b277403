// peakcast — perceptual error, LDR-FLIP of 8-bit sRGB previews (docs/algorithms.md §13.1
// "Perceptual"), through NVIDIA's reference implementation: the PyPI package flip-evaluator,
// run by eval/flip/flip_metric.py in a Python process (no FLIP code of our own).
//
// The interpreter is $PEAKCAST_PYTHON if set, else the build's PEAKCAST_FLIP_PYTHON (CMake
// cache variable, default /opt/peakcast/venv/bin/python3, where scripts/install-deps.sh puts
// the package; "python3" from PATH when that file does not exist); the script is
// $PEAKCAST_FLIP_SCRIPT if set, else the source tree's eval/flip/flip_metric.py.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "peakcast/status.h"

namespace peakcast::eval {

/// Mean LDR-FLIP of each (reference, test) pair of PNG paths, in order: 0 for identical
/// images, at most 1. One Python process evaluates the whole list (an empty list starts none).
/// Fails with badInput when a file is missing, unreadable, not a PNG, or the two images of a
/// pair differ in size (the message names the file), and with failure when the interpreter
/// cannot be run, flip-evaluator is not installed for it (the message says how to install
/// it), or the script fails otherwise; every message names the interpreter and the script.
Expected<std::vector<double>> meanFlip(const std::vector<std::pair<std::string, std::string>>& pngPairs);

/// Ok when the interpreter runs the script and imports numpy and flip_evaluator; else the
/// reason, as meanFlip would give it. Probed once per process, on the first call
/// (thread-safe); later changes to the environment variables do not change the answer.
Status flipAvailable();

/// flip-evaluator's version ("1.7") as the probe of flipAvailable() found it; empty when
/// unavailable.
std::string flipVersion();

}  // namespace peakcast::eval
