// Interruption without data loss, progress on stderr, and the memory budget: the CLI run as a
// child process (signals, exit codes, what is left on disk) and src/core/memory_budget.h.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "core/memory_budget.h"
#include "eval/sweep/results_table.h"
#include "test_util.h"

extern char** environ;

namespace peakcast {
namespace {

namespace fs = std::filesystem;

/// A peakcast child with stdout and stderr sent to files.
struct Child {
  pid_t pid = -1;
  std::chrono::steady_clock::time_point started;
};

Child spawnPeakcast(const std::vector<std::string>& args, const std::string& stdoutPath, const std::string& stderrPath) {
  std::vector<std::string> all{PEAKCAST_BIN};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdoutPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderrPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  Child c;
  c.started = std::chrono::steady_clock::now();
  if (posix_spawn(&c.pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) c.pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  return c;
}

/// waitpid's status as "exit code", or 128 + the signal when the child was killed.
int waitExit(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 1000 + WTERMSIG(status);  // killed: distinguishable from exit(130)
  return -1;
}

std::string bytesOf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Files whose names show a temporary of AtomicOutputs (".NAME.tmpPID_K.ext").
int countTemporaries(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos) ++n;
  return n;
}

// ---------------------------------------------------------------------------------------------
// Memory budget: sizes and checked arithmetic.

TEST(MemoryBudget, ParsesSizesWithBinarySuffixes) {
  EXPECT_EQ(*memory::parseSize("1073741824"), 1073741824ull);
  EXPECT_EQ(*memory::parseSize("512M"), 512ull << 20);
  EXPECT_EQ(*memory::parseSize("8G"), 8ull << 30);
  EXPECT_EQ(*memory::parseSize("8gib"), 8ull << 30);
  EXPECT_EQ(*memory::parseSize("64k"), 64ull << 10);
  EXPECT_EQ(*memory::parseSize("2T"), 2ull << 40);
  EXPECT_EQ(*memory::parseSize("100B"), 100ull);
  for (const char* bad : {"", "abc", "0", "-1", "1.5G", "12Q", "16E", "99999999999999999999", "17179869184G", "G"}) {
    const Expected<std::uint64_t> r = memory::parseSize(bad);
    ASSERT_FALSE(r.hasValue()) << bad;
    EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
    EXPECT_NE(r.status().message().find("--max-memory"), std::string::npos) << r.status().message();
  }
}

TEST(MemoryBudget, CheckedArithmeticAndRefusalMessage) {
  EXPECT_FALSE(memory::checkedMul(1ull << 32, 1ull << 32).has_value());
  EXPECT_EQ(*memory::checkedMul(1ull << 31, 1ull << 32), 1ull << 63);
  EXPECT_FALSE(memory::checkedAdd(~0ull, 1).has_value());
  EXPECT_FALSE(memory::checkedProduct({2000000000ull, 2000000000ull, 2000000000ull}).has_value());
  EXPECT_GT(memory::defaultBudget(), 0ull);
  EXPECT_LE(memory::defaultBudget(), memory::physicalBytes());
  memory::setBudget(1000);
  EXPECT_TRUE(memory::check(1000, "x").isOk());
  const Status s = memory::check(1500, "thing.json: field");
  EXPECT_EQ(s.code(), ErrorCode::kBadInput);
  EXPECT_NE(s.message().find("thing.json: field"), std::string::npos);
  EXPECT_NE(s.message().find("by 500 bytes"), std::string::npos) << s.message();
  EXPECT_EQ(memory::check(std::nullopt, "y").code(), ErrorCode::kBadInput);
  memory::setBudget(0);
  EXPECT_EQ(memory::budget(), memory::defaultBudget());
}

// ---------------------------------------------------------------------------------------------
// Refusals: exit 2, the field named, no output file.

void expectRefused(const test::TempDir& dir, const std::string& args, const std::vector<std::string>& named) {
  const test::CliResult r = test::runCli(args);
  EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.output;
  for (const std::string& n : named) EXPECT_NE(r.output.find(n), std::string::npos) << "'" << n << "' not in: " << r.output;
  EXPECT_FALSE(fs::exists(dir.file("out.exr"))) << args;
  EXPECT_EQ(countTemporaries(dir.path()), 0) << args;
}

TEST(MemoryBudget, CliRefusesBadSizesFilmsTexturesAndVolumes) {
  test::TempDir dir;
  const std::string out = " -o " + dir.file("out.exr");
  for (const char* bad : {"abc", "0", "12Q", "1.5G"})
    expectRefused(dir, std::string("demo") + out + " --max-memory " + bad, {"--max-memory", bad});
  expectRefused(dir, "demo" + out + " --max-memory", {"--max-memory"});

  // The film: 2000 × 2000 × 44 bytes = 168 MiB.
  expectRefused(dir, "demo" + out + " --size 2000x2000 --max-memory 100M", {"film", "exceeds the memory budget", "by "});

  // A TF texture: 1024 RGBA float texels = 16 KiB.
  test::writeText(dir.file("tf.json"), R"({"peakcast": 1,
    "volume": {"generator": "sphere", "dims": [17, 17, 17], "centre": [8, 8, 8]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "gaussian", "rasterize": 1024,
      "lobes": [{"mean": [0.4], "sigma": [0.08], "height": 0.4, "color": [1, 0.6, 0.2]}]},
    "camera": {"eye": [40, 30, 25], "target": [8, 8, 8], "up": [0, 0, 1], "fov_deg": 30, "size": [8, 8]}})");
  expectRefused(dir, "render " + dir.file("tf.json") + out + " --max-memory 8K", {"tf.json", "rasterize", "TF texture"});
  const test::CliResult fits = test::runCli("render " + dir.file("tf.json") + out + " --max-memory 1M -q");
  EXPECT_EQ(fits.exitCode, 0) << fits.output;
  fs::remove(dir.file("out.exr"));
  fs::remove(dir.file("out.png"));
  fs::remove(dir.file("out.json"));

  // Raw volumes: dims that overflow, a truncated file, and one above the budget.
  const auto rawScene = [&](const std::string& sidecar) {
    test::writeText(dir.file("scene.json"), R"({"peakcast": 1, "volume": {"file": ")" + sidecar + R"("},
      "tf_space": [{"channel": "value", "range": [0, 1]}],
      "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.4], "sigma": [0.08], "height": 0.4, "color": [1, 1, 1]}]},
      "camera": {"eye": [40, 30, 25], "target": [8, 8, 8], "up": [0, 0, 1], "fov_deg": 30, "size": [8, 8]}})");
    return "render " + dir.file("scene.json") + out;
  };
  const auto sidecar = [&](const std::string& name, const std::string& dims) {
    test::writeText(dir.file(name), R"({"peakcast_raw": 1, "dims": )" + dims +
                                        R"(, "dtype": "float32", "channels": [{"name": "value", "file": "v.raw"}]})");
  };
  sidecar("huge.json", "[2000000000, 2000000000, 2000000000]");
  test::writeText(dir.file("v.raw"), std::string(64, '\0'));
  expectRefused(dir, rawScene("huge.json"), {"huge.json", "dims", "overflows"});

  sidecar("short.json", "[16, 16, 16]");  // 16 KiB declared, 64 bytes present
  expectRefused(dir, rawScene("short.json"), {"short.json", "channels[0].file", "truncated"});

  sidecar("big.json", "[256, 256, 256]");  // 64 MiB of float32 (a sparse file)
  fs::resize_file(dir.file("v.raw"), std::uintmax_t(256) * 256 * 256 * 4);
  expectRefused(dir, rawScene("big.json") + " --max-memory 16M", {"big.json", "channels[0].file", "value", "exceeds the memory budget"});
}

// ---------------------------------------------------------------------------------------------
// Interruption of a render.

void interruptRender(int sig, int expectedExit) {
  test::TempDir dir;
  const std::string out = dir.file("out.exr");
  ASSERT_EQ(test::runCli("demo --single -q --size 16x16 -o " + out).exitCode, 0);
  const std::string before = bytesOf(out), pngBefore = bytesOf(dir.file("out.png"));
  ASSERT_FALSE(before.empty());
  // About 2·10^5 segments per ray over 128×128 rays: minutes of work.
  Child c = spawnPeakcast({"demo", "--single", "-q", "--progress", "--size", "128x128", "--dt", "0.0005", "-o", out},
                          dir.file("stdout.txt"), dir.file("stderr.txt"));
  ASSERT_GT(c.pid, 0);
  // Once the first tiles are reported the render is under way (and the handlers installed,
  // however slowly a loaded machine starts the process); then about half a second more.
  for (int k = 0; k < 600 && bytesOf(dir.file("stderr.txt")).find("peakcast: render") == std::string::npos; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto sent = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(c.pid, sig), 0);
  const int code = waitExit(c.pid);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  EXPECT_EQ(code, expectedExit) << bytesOf(dir.file("stderr.txt"));
  // No timed assertion (shared machines): the exit code says it stopped; the time is printed.
  std::cerr << "stopped " << seconds << " s after the signal\n";
  EXPECT_NE(bytesOf(dir.file("stderr.txt")).find("interrupted by"), std::string::npos);
  EXPECT_EQ(countTemporaries(dir.path()), 0);
  EXPECT_EQ(bytesOf(out), before);  // the previous output, byte for byte
  EXPECT_EQ(bytesOf(dir.file("out.png")), pngBefore);
}

TEST(Interrupt, SigintStopsARenderAndKeepsThePreviousOutput) { interruptRender(SIGINT, 130); }
TEST(Interrupt, SigtermStopsARenderWithExit143) { interruptRender(SIGTERM, 143); }

// ---------------------------------------------------------------------------------------------
// Progress.

TEST(Progress, ShownWithTheFlagAndNotOtherwiseWhenStderrIsAFile) {
  test::TempDir dir;
  Child c = spawnPeakcast({"demo", "--single", "--progress", "--size", "48x48", "-o", dir.file("a.exr")}, dir.file("o1.txt"),
                          dir.file("e1.txt"));
  ASSERT_EQ(waitExit(c.pid), 0);
  const std::string with = bytesOf(dir.file("e1.txt"));
  EXPECT_NE(with.find("peakcast: render 100% (9/9 tiles)"), std::string::npos) << with;
  EXPECT_NE(with.find("ETA"), std::string::npos) << with;
  c = spawnPeakcast({"demo", "--single", "--size", "48x48", "-o", dir.file("b.exr")}, dir.file("o2.txt"), dir.file("e2.txt"));
  ASSERT_EQ(waitExit(c.pid), 0);
  const std::string without = bytesOf(dir.file("e2.txt"));
  EXPECT_EQ(without.find('%'), std::string::npos) << without;
  EXPECT_EQ(without.find("peakcast: render"), std::string::npos) << without;
  // Progress never changes a pixel.
  EXPECT_EQ(test::runCli("compare " + dir.file("a.exr") + " " + dir.file("b.exr") + " --threshold 0 -q").exitCode, 0);
}

// ---------------------------------------------------------------------------------------------
// Sweeps killed at seeded pseudo-random moments resume to the uninterrupted table.

const char* kSweepScene = R"({"peakcast": 1,
  "volume": {"generator": "sphere", "dims": [17, 17, 17], "centre": [8, 8, 8]},
  "tf_space": [{"channel": "value", "range": [0, 1]}],
  "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.4], "sigma": [0.08], "height": 0.4, "color": [1, 0.6, 0.2]}]},
  "camera": {"eye": [40, 30, 25], "target": [8, 8, 8], "up": [0, 0, 1], "fov_deg": 30, "size": [64, 48]},
  "render": {"mode": "postclass"}})";

std::string writeSweepSpec(const test::TempDir& dir) {
  test::writeText(dir.file("scene.json"), kSweepScene);
  test::writeText(dir.file("spec.json"), R"({"peakcast_sweep": 1, "name": "kill", "scenes": ["scene.json"],
    "modes": ["postclass", "peak-chord", "chord-integrate"], "dt": [0.25, 0.375, 0.5, 0.75, 1.0, 2.0], "repeats": 2, "warmup": 0,
    "threads": 2, "ground_truth": {"method": "halving", "tolerance": 1e-3, "max_levels": 8}})");
  return dir.file("spec.json");
}

/// The rows of a results.csv by key; fails the test on a duplicate key or a bad line.
std::map<std::string, eval::ResultRow> rowsByKey(const std::string& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  std::map<std::string, eval::ResultRow> rows;
  while (std::getline(in, line)) {
    const std::optional<eval::ResultRow> r = eval::parseRow(line);
    EXPECT_TRUE(r.has_value()) << line;
    if (!r) continue;
    EXPECT_TRUE(rows.emplace(r->key, *r).second) << "duplicate row " << r->key;
  }
  return rows;
}

/// Same keys and the same deterministic columns (timings differ from run to run).
void expectSameTable(const std::string& a, const std::string& b) {
  const auto ra = rowsByKey(a), rb = rowsByKey(b);
  ASSERT_EQ(ra.size(), rb.size());
  for (const auto& [key, x] : ra) {
    ASSERT_TRUE(rb.count(key)) << key;
    const eval::ResultRow& y = rb.at(key);
    EXPECT_EQ(x.sceneHash, y.sceneHash) << key;
    EXPECT_EQ(x.samples, y.samples) << key;
    EXPECT_EQ(x.segments, y.segments) << key;
    EXPECT_EQ(x.capHits, y.capHits) << key;
    EXPECT_EQ(x.rmse, y.rmse) << key;
    EXPECT_EQ(x.maxAbs, y.maxAbs) << key;
    EXPECT_EQ(x.ssim, y.ssim) << key;
    EXPECT_EQ(x.fracAbove, y.fracAbove) << key;
    EXPECT_EQ(x.featureRecall, y.featureRecall) << key;
    EXPECT_EQ(x.gtKey, y.gtKey) << key;
    EXPECT_EQ(x.gtDt, y.gtDt) << key;
  }
}

TEST(Interrupt, SweepKilledAtRandomMomentsResumesToTheSameTable) {
  test::TempDir dir;
  const std::string spec = writeSweepSpec(dir);
  const auto t0 = std::chrono::steady_clock::now();
  const test::CliResult full = test::runCli("sweep " + spec + " -q -o " + dir.file("full"));
  const double fullSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(full.exitCode, 0) << full.output;
  ASSERT_EQ(rowsByKey(dir.file("full/results.csv")).size(), 18u);

  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> fraction(0.01, 0.12);
  const int signals[] = {SIGINT, SIGTERM, SIGKILL, SIGINT, SIGTERM, SIGINT, SIGKILL, SIGTERM};
  int interrupted = 0, killed = 0;
  bool finished = false;
  std::cerr << "uninterrupted sweep: " << fullSeconds << " s\n";
  for (int round = 0; round < 8 && !finished; ++round) {
    Child c = spawnPeakcast({"sweep", spec, "-o", dir.file("killed")}, dir.file("so.txt"), dir.file("se.txt"));
    ASSERT_GT(c.pid, 0);
    // Past start-up (a signal before main() installs its handlers kills at once, harmlessly):
    // the first progress line comes once the sweep runs.
    for (int k = 0; k < 600 && bytesOf(dir.file("se.txt")).find("peakcast sweep: [") == std::string::npos; ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::duration<double>(fraction(rng) * fullSeconds));
    const int sig = signals[round];
    ::kill(c.pid, sig);
    const int code = waitExit(c.pid);
    if (code == 0) {
      finished = true;  // it finished before the signal
    } else if (sig == SIGKILL || code == 1000 + sig) {
      // SIGKILL, or a signal that came before main() installed its handlers (nothing written yet)
      EXPECT_EQ(code, 1000 + sig);
      ++killed;
    } else {
      EXPECT_EQ(code, 128 + sig) << bytesOf(dir.file("se.txt"));
      EXPECT_NE(bytesOf(dir.file("se.txt")).find("results.csv is kept"), std::string::npos);
      ++interrupted;
    }
    if (fs::exists(dir.file("killed"))) {
      EXPECT_EQ(countTemporaries(dir.file("killed")), 0) << "round " << round;
    }
    if (fs::exists(dir.file("killed/results.csv"))) rowsByKey(dir.file("killed/results.csv"));  // no duplicates so far
  }
  std::cerr << interrupted << " runs interrupted (SIGINT/SIGTERM), " << killed << " killed\n";
  EXPECT_GE(interrupted, 1);
  EXPECT_GE(interrupted + killed, 3);
  const test::CliResult rest = test::runCli("sweep " + spec + " -q -o " + dir.file("killed"));
  ASSERT_EQ(rest.exitCode, 0) << rest.output;
  expectSameTable(dir.file("full/results.csv"), dir.file("killed/results.csv"));

  // A torn last row (as a kill -9 in the middle of a write would leave) is dropped with a
  // warning and rerun.
  std::string text = bytesOf(dir.file("killed/results.csv"));
  const std::size_t last = text.rfind('\n', text.size() - 2);
  text = text.substr(0, last + 1) + text.substr(last + 1, 40);
  test::writeText(dir.file("killed/results.csv"), text);
  const test::CliResult repaired = test::runCli("sweep " + spec + " -q -o " + dir.file("killed"));
  ASSERT_EQ(repaired.exitCode, 0) << repaired.output;
  EXPECT_NE(repaired.output.find("dropped a partial last row (40 bytes"), std::string::npos) << repaired.output;
  expectSameTable(dir.file("full/results.csv"), dir.file("killed/results.csv"));
}

}  // namespace
}  // namespace peakcast
