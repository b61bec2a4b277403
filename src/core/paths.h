// peakcast — file-system queries that never throw. std::filesystem's one-argument forms throw
// on paths the system refuses to look up (a name too long, a component not a directory);
// a path a user typed is an input, and such a path simply does not exist for these.
#pragma once

#include <filesystem>
#include <system_error>

namespace peakcast {

inline bool pathExists(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::exists(p, ec);
}
inline bool isDirectory(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_directory(p, ec);
}
inline bool isRegularFile(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec);
}

}  // namespace peakcast
