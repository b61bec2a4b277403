// Shared helpers for the peakcast test suite.
#pragma once

#include <filesystem>
#include <string>

namespace peakcast::test {

/// A fresh, empty directory under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// `x` in shortest-safe decimal (%.17g, round-trips), for numbers spliced into scene JSON.
std::string num(double x);

/// Writes `text` to `path` (overwriting).
void writeText(const std::string& path, const std::string& text);
std::string readText(const std::string& path);

/// Result of running the peakcast binary.
struct CliResult {
  int exitCode = -1;
  std::string output;  ///< stdout and stderr together
};
/// Runs `peakcast <args>` through the shell (args are passed verbatim) and captures output.
CliResult runCli(const std::string& args);

/// Number of regular files in `dir` (to check that a failed command left nothing behind).
int countFiles(const std::filesystem::path& dir);

}  // namespace peakcast::test
