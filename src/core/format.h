// peakcast — numbers as text that reads back to the same double (17 significant digits): keys,
// hashes and records that must not depend on how a value was printed.
#pragma once

#include <sstream>
#include <string>

namespace peakcast {

inline std::string exactNumber(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

}  // namespace peakcast
