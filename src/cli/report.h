// peakcast CLI — one way to report an error: "peakcast: error: <message>" on stderr, and the
// Status's documented exit code (2 bad input, 1 other failure).
#pragma once

#include <iostream>
#include <string>

#include "peakcast/status.h"

namespace peakcast::cli {

inline int fail(const Status& s) {
  std::cerr << "peakcast: error: " << s.message() << "\n";
  return s.exitCode();
}
inline int badInput(const std::string& message) { return fail(Status::badInput(message)); }

}  // namespace peakcast::cli
