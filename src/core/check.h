// peakcast — checks on paths the code proves unreachable. A reference renderer must not carry
// on with a made-up value where its reasoning failed: PEAKCAST_CHECK prints the file, line,
// condition and the values it is given, then aborts (in every build type).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

namespace peakcast::detail {

[[noreturn]] inline void checkFailed(const char* file, int line, const char* condition, const std::string& values) {
  std::fprintf(stderr, "peakcast: internal error at %s:%d: check '%s' failed: %s\n", file, line, condition,
               values.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace peakcast::detail

/// PEAKCAST_CHECK(x > 0, "x " << x): aborts with the streamed values when the condition is false.
#define PEAKCAST_CHECK(condition, values)                                                  \
  do {                                                                                     \
    if (!(condition)) {                                                                    \
      std::ostringstream peakcast_check_values_;                                           \
      peakcast_check_values_ << values;                                                    \
      ::peakcast::detail::checkFailed(__FILE__, __LINE__, #condition, peakcast_check_values_.str()); \
    }                                                                                      \
  } while (false)

/// A path the code proves unreachable: aborts with the streamed values.
#define PEAKCAST_UNREACHABLE(values) PEAKCAST_CHECK(false, values)
