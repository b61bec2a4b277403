#include "test_util.h"

#include <sys/wait.h>

#include <array>
#include <cstring>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

namespace peakcast::test {

const char* sourceDir() { return PEAKCAST_SOURCE_DIR_PATH; }
const char* binPath() { return PEAKCAST_BIN_PATH; }

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  auto base = std::filesystem::temp_directory_path();
  for (int attempt = 0; attempt < 100; ++attempt) {
    auto p = base / ("peakcast_test_" + std::to_string(::getpid()) + "_" +
                     std::to_string(counter++));
    if (std::filesystem::create_directory(p)) {
      path_ = p;
      return;
    }
  }
  throw std::runtime_error("cannot create a temp dir");
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CliResult runCli(const std::string& args) {
  CliResult r;
  std::string cmd = std::string(PEAKCAST_BIN) + " " + args + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  int status = ::pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

int filmBitDifferences(const Film& a, const Film& b) {
  if (a.rgba.size() != b.rgba.size() || a.depth.size() != b.depth.size()) return -1;
  int diff = 0;
  for (std::size_t i = 0; i < a.depth.size(); ++i) {
    bool same = std::memcmp(&a.depth[i], &b.depth[i], sizeof(double)) == 0;
    for (int c = 0; c < 4; ++c) same = same && std::memcmp(&a.rgba[4 * i + c], &b.rgba[4 * i + c], sizeof(double)) == 0;
    diff += same ? 0 : 1;
  }
  return diff;
}

int countFiles(const std::filesystem::path& dir) {
  int n = 0;
  for (auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) ++n;
  return n;
}

std::string num(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

}  // namespace peakcast::test
