// peakcast CLI — one way to report an error: "peakcast: error: <message>" on stderr, and the
// Status's documented exit code (2 bad input, 1 other failure, 128 + signal when interrupted).
#pragma once

#include <iostream>
#include <string>

#include "core/interrupt.h"
#include "peakcast/status.h"

namespace peakcast::cli {

inline int fail(const Status& s) {
  if (s.code() == ErrorCode::kInterrupted) {
    std::cerr << "peakcast: " << s.message() << "\n";
    return interruptExitCode();
  }
  std::cerr << "peakcast: error: " << s.message() << "\n";
  return s.exitCode();
}
/// Before committing outputs: an interrupted command writes nothing.
inline bool interruptedBeforeCommit(int& code) {
  if (!interruptRequested()) return false;
  code = fail(interruptedStatus());
  return true;
}
inline int badInput(const std::string& message) { return fail(Status::badInput(message)); }

}  // namespace peakcast::cli
