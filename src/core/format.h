// peakcast — numbers as text that reads back to the same double (17 significant digits): keys,
// hashes and records that must not depend on how a value was printed.
#pragma once

#include <cstdio>
#include <sstream>
#include <string>

namespace peakcast {

inline std::string exactNumber(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

/// The shortest decimal that reads back to the same double (0.4, not 0.40000000000000002): for
/// messages people read and may copy back into a scene.
inline std::string shortestNumber(double x) {
  for (int p = 1; p < 17; ++p) {
    std::ostringstream s;
    s.precision(p);
    s << x;
    if (std::stod(s.str()) == x) return s.str();
  }
  return exactNumber(x);
}

/// Three significant digits ("%.3g": 1.64e+13, 0.42), for estimates and progress lines.
inline std::string threeDigits(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

}  // namespace peakcast
