// eval/plot_sweep.py on a real sweep: every plot is written and the Pareto front is correct.
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "eval/sweep/results_table.h"
#include "core/json_reader.h"
#include "test_util.h"

namespace peakcast {
namespace {

namespace fs = std::filesystem;
using io::Json;

std::string python() { return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3"; }

TEST(PlotSweep, WritesEveryPlotAndTheParetoFront) {
  test::TempDir dir;
  test::writeText(dir.file("scene.json"), R"({"peakcast": 1,
    "volume": {"generator": "sphere", "dims": [17, 17, 17], "centre": [8, 8, 8]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.4], "sigma": [0.08], "height": 0.4}]},
    "camera": {"eye": [40, 30, 25], "target": [8, 8, 8], "up": [0, 0, 1], "size": [8, 8]}})");
  test::writeText(dir.file("spec.json"), R"({"peakcast_sweep": 1, "scenes": ["scene.json"],
    "modes": ["postclass", "peak-chord"], "dt": [1, 2], "ds": [1, 4], "repeats": 1, "warmup": 0,
    "ground_truth": {"method": "halving", "tolerance": 0.002}})");
  const test::CliResult s = test::runCli("sweep " + dir.file("spec.json") + " -o " + dir.file("out") + " -q");
  ASSERT_EQ(s.exitCode, 0) << s.output;
  const std::string cmd = python() + " " + PEAKCAST_SOURCE_DIR + "/eval/plot_sweep.py " + dir.file("out") + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  ASSERT_EQ(pclose(p), 0) << out;
  const Json summary = Json::parse(out);
  for (const char* f : {"scene_pareto.png", "scene_error_dt.png", "scene_time_ds.png"}) {
    EXPECT_GT(fs::file_size(dir.file(std::string("out/figures/") + f)), 1000u) << f;
  }
  EXPECT_EQ(summary["points"]["scene_pareto.png"], 6);  // postclass 2 Δt + peak-chord 2 Δt × 2 Δs
  EXPECT_FALSE(fs::exists(dir.file("out/figures/scene_time_w.png")));  // W was not swept
  // The front, recomputed here: a row is on it iff no other row is both faster and better.
  auto rows = eval::readResults(dir.file("out/results.csv"));
  ASSERT_TRUE(rows.hasValue());
  std::size_t onFront = 0;
  for (const auto& a : *rows) {
    bool dominated = false;
    for (const auto& b : *rows)
      if (&a != &b && b.timeMedian <= a.timeMedian && b.rmse < a.rmse) dominated = true;
    onFront += dominated ? 0 : 1;
  }
  EXPECT_EQ(summary["pareto_front"]["scene.json"].size(), onFront);
}

// Without matplotlib the script says so in one line, naming the package (#24), exit 1: run
// with the import made to fail (sys.modules entry None) so the test does not depend on what
// the machine has installed.
TEST(PlotSweep, MissingMatplotlibIsOneLine) {
  const std::string cmd = python() + " -c \"import sys, runpy; sys.modules['matplotlib'] = None; sys.argv = ['plot_sweep.py', '.']; runpy.run_path('" +
                          std::string(PEAKCAST_SOURCE_DIR) + "/eval/plot_sweep.py', run_name='__main__')\" 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int rc = pclose(p);
  EXPECT_NE(rc, 0) << out;
  EXPECT_NE(out.find("needs matplotlib"), std::string::npos) << out;
  EXPECT_NE(out.find("python3-matplotlib"), std::string::npos) << out;
  EXPECT_EQ(out.find("Traceback"), std::string::npos) << out;
  EXPECT_LE(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

}  // namespace
}  // namespace peakcast
