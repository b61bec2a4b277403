// The mistakes a new user makes (#24), end to end through the `peakcast` binary: each is
// refused before any work with exit 2 and nothing written, or warned about, and the message
// names the field or option the user typed. Also the work estimate (`--dry-run`, `--max-work`).
#include <gtest/gtest.h>

#include <zlib.h>

#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "eval/sweep/claims.h"
#include "eval/sweep/results_table.h"
#include "io/scene_io.h"
#include "test_util.h"

namespace peakcast {
namespace {

namespace fs = std::filesystem;
using io::Json;
using test::CliResult;
using test::countFiles;
using test::runCli;
using test::TempDir;
using test::writeText;

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }
std::string quote(const std::string& s) { return "'" + s + "'"; }

Json smallDemo() {
  Json j = Json::parse(io::demoSceneJson());
  j["camera"]["size"] = {16, 16};
  return j;
}

struct UserMistakes : ::testing::Test {
  TempDir dir;
  std::string scene() const { return dir.file("scene.json"); }
  std::string out() const { return dir.file("out.exr"); }

  /// Runs `args` and expects exit 2, each needle, none of `absent`, and no new file.
  CliResult expectRefused(const std::string& args, const std::vector<std::string>& needles,
                          const std::vector<std::string>& absent = {}) {
    const int before = countFiles(dir.path());
    const CliResult r = runCli(args);
    EXPECT_EQ(r.exitCode, 2) << r.output;
    for (const auto& n : needles) EXPECT_TRUE(contains(r.output, n)) << "no '" << n << "' in:\n" << r.output;
    for (const auto& n : absent) EXPECT_FALSE(contains(r.output, n)) << "'" << n << "' in:\n" << r.output;
    EXPECT_EQ(countFiles(dir.path()), before) << "a refused command left files behind:\n" << r.output;
    return r;
  }
  std::string renderArgs(const Json& j, const std::string& extra = "") {
    writeText(scene(), j.dump(2));
    return "render " + quote(scene()) + " -o " + quote(out()) + " " + extra;
  }
};

// ---------------------------------------------------------------------------------------
// The work estimate: --dry-run prints it and renders nothing; --max-work refuses above it.

double field(const std::string& text, const std::string& key) {
  std::smatch m;
  const std::regex re("(^|\\n)" + key + ": ([0-9.e+-]+)");
  if (!std::regex_search(text, m, re)) return -1.0;
  return std::stod(m[2]);
}

TEST_F(UserMistakes, DryRunPrintsTheEstimateAndWritesNothing) {
  writeText(scene(), smallDemo().dump());
  const int before = countFiles(dir.path());
  const CliResult r = runCli("render " + quote(scene()) + " -o " + quote(out()) + " --dry-run --dt 0.5");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(countFiles(dir.path()), before);
  EXPECT_EQ(field(r.output, "rays"), 256.0) << r.output;
  const double segments = field(r.output, "segments"), samples = field(r.output, "tf_samples");
  EXPECT_GT(segments, 256.0) << r.output;
  EXPECT_GE(samples, segments) << r.output;
  EXPECT_GT(field(r.output, "seconds"), 0.0) << r.output;
  // Halving Δt doubles the segments (every pixel traced at 16×16: counts, not guesses).
  const CliResult half = runCli("render " + quote(scene()) + " --dry-run --dt 0.25");
  ASSERT_EQ(half.exitCode, 0) << half.output;
  EXPECT_NEAR(field(half.output, "segments") / segments, 2.0, 0.02) << half.output;
  // The issue's 16384² render: estimated, not run (the film alone would be 14 GB).
  const CliResult huge = runCli("demo --dry-run --size 16384x16384");
  ASSERT_EQ(huge.exitCode, 0) << huge.output;
  EXPECT_EQ(field(huge.output, "rays"), 16384.0 * 16384.0) << huge.output;
  EXPECT_GT(field(huge.output, "seconds"), 60.0) << huge.output;
}

TEST_F(UserMistakes, WorkAboveTheLimitIsRefusedNamingTheOptions) {
  const CliResult r = expectRefused(renderArgs(smallDemo(), "--dt 0.01 --max-work 1000"),
                                    {"--dt (render.dt)", "camera.size = 16x16", "estimated", "TF samples",
                                     "above --max-work 1e+03", "--dry-run"});
  // The same render under the default limit runs.
  EXPECT_EQ(runCli(renderArgs(smallDemo(), "--dt 0.5 -q")).exitCode, 0);
  // Δt 10^-6 on the 512² demo: ~1.6·10^13 samples, above the default 10^12.
  fs::remove_all(dir.path() / "out.exr");
  fs::remove_all(dir.path() / "out.png");
  fs::remove_all(dir.path() / "out.json");
  expectRefused("demo -o " + quote(out()) + " --dt 1e-6", {"--dt (render.dt)", "above --max-work 1e+12"});
}

// ---------------------------------------------------------------------------------------
// Messages name the field or option the user typed.

TEST_F(UserMistakes, OptionsAreNamedAsTyped) {
  expectRefused(renderArgs(smallDemo(), "--threads 100000"), {"--threads (render.threads) = 100000", "[0, 4096]"},
                {": = "});
  expectRefused(renderArgs(smallDemo(), "--size 100000x100000"), {"--size (camera.size)", "65536"});
  Json bad = smallDemo();
  bad["render"]["threads"] = 100000;  // in the scene, not on the command line: the field
  expectRefused(renderArgs(bad), {"render.threads = 100000"}, {"--threads", ": = "});
  Json version = smallDemo();
  version["peakcast"] = 2;
  expectRefused(renderArgs(version), {"peakcast = 2"}, {": = "});
}

TEST_F(UserMistakes, AChannelTypoBlamesTheFieldThatHoldsIt) {
  Json shading = smallDemo();
  shading["render"]["shading"]["gradient"] = "valeu";
  expectRefused(renderArgs(shading), {"render.shading.gradient", "has no channel 'valeu'", "it has: value"},
                {"volume.file:", "volume:"});
  Json axis = smallDemo();
  axis["tf_space"][0]["channel"] = "valeu";
  expectRefused(renderArgs(axis), {"tf_space[0].channel", "has no channel 'valeu'"}, {"volume:"});
  // A raw volume file: its reader's message, re-attributed the same way.
  std::vector<char> bytes(4 * 4 * 4, 7);
  std::ofstream(dir.file("v.raw"), std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
  writeText(dir.file("v.json"), R"({"peakcast_raw": 1, "dims": [4, 4, 4], "dtype": "uint8",
                                     "channels": [{"name": "density", "file": "v.raw"}]})");
  Json raw = smallDemo();
  raw["volume"] = {{"file", "v.json"}};
  raw["tf_space"][0] = {{"channel", "densty"}, {"range", {0, 255}}};
  raw["render"]["shading"] = {{"model", "none"}};
  raw["camera"] = {{"eye", {10, 10, 10}}, {"target", {1.5, 1.5, 1.5}}, {"size", {8, 8}}};
  expectRefused(renderArgs(raw), {"tf_space[0].channel", "has no channel 'densty'", "it has: density"}, {"volume.file:"});
}

// ---------------------------------------------------------------------------------------
// A truncated NRRD says how many bytes it needs and has, in its own words (not VTK's).

std::string gzipped(const std::string& data) {
  z_stream z{};
  deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&z, uLong(data.size())) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = uInt(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = uInt(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

TEST_F(UserMistakes, ATruncatedNrrdSaysWhatItNeedsAndHas) {
  const std::string header = "NRRD0004\ntype: float\ndimension: 3\nsizes: 8 8 8\nencoding: raw\n\n";
  const std::string data(8 * 8 * 8 * 4, '\0');
  writeText(dir.file("raw.nrrd"), header + data.substr(0, 1000));
  expectRefused("info " + quote(dir.file("raw.nrrd")),
                {"raw.nrrd", "truncated: needs 2048 bytes", "has 1000 after its header"}, {"GetHeaderSize", "FilePos"});
  std::string gzHeader = header;
  gzHeader.replace(gzHeader.find("raw"), 3, "gzip");
  const std::string gz = gzipped(data);
  writeText(dir.file("gz.nrrd"), gzHeader + gz.substr(0, gz.size() / 2));
  expectRefused("info " + quote(dir.file("gz.nrrd")), {"gz.nrrd", "truncated: needs 2048 bytes", "inflates to"},
                {"GetHeaderSize", "FilePos"});
  // Whole, both read.
  writeText(dir.file("raw.nrrd"), header + data);
  EXPECT_EQ(runCli("info " + quote(dir.file("raw.nrrd"))).exitCode, 0);
  writeText(dir.file("gz.nrrd"), gzHeader + gz);
  EXPECT_EQ(runCli("info " + quote(dir.file("gz.nrrd"))).exitCode, 0);
}

// ---------------------------------------------------------------------------------------
// Accepted, with a word: piecewise-linear points out of order.

TEST_F(UserMistakes, PiecewiseLinearPointsOutOfOrderAreNamed) {
  Json j = smallDemo();
  j["transfer_function"] = Json::parse(R"({"type": "piecewise-linear", "resolution": 64,
      "points": [[0.0, 0.0, [1, 1, 1]], [0.6, 0.8, [1, 1, 1]], [0.4, 0.2, [1, 1, 1]], [1.0, 0.0, [1, 1, 1]]]})");
  const CliResult r = runCli(renderArgs(j));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "warning")) << r.output;
  EXPECT_TRUE(contains(r.output, "transfer_function.points: points[2] (u = 0.4) comes after points[1] (u = 0.6)"))
      << r.output;
  // In order: no warning.
  std::swap(j["transfer_function"]["points"][1], j["transfer_function"]["points"][2]);
  const CliResult sorted = runCli(renderArgs(j));
  ASSERT_EQ(sorted.exitCode, 0) << sorted.output;
  EXPECT_FALSE(contains(sorted.output, "comes after")) << sorted.output;
}

// ---------------------------------------------------------------------------------------
// histogram on a gradient-magnitude axis: g_norm and where the nodes lie are printed, and
// --range auto bins over the nodes' 0.5–99.5 % quantiles.

TEST_F(UserMistakes, HistogramOnAGradientAxisSaysWhereTheNodesAre) {
  Json j = Json::parse(R"({"peakcast": 1, "volume": {"generator": "marschner-lobb", "dims": [33, 33, 33]},
    "tf_space": [{"channel": "value"}, {"gradient_magnitude_of": "value"}],
    "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.5, 0.5], "sigma": [0.1, 0.1]}]},
    "camera": {"eye": [80, 70, 60], "size": [8, 8]}})");
  writeText(scene(), j.dump());
  const CliResult r = runCli("histogram " + quote(scene()) + " --axes 0,1 -o " + quote(dir.file("h.exr")));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "axis 1: range [0, ")) << r.output;
  EXPECT_TRUE(contains(r.output, "(g_norm ")) << r.output;
  EXPECT_TRUE(contains(r.output, "99 % of the nodes in [")) << r.output;
  const CliResult a = runCli("histogram " + quote(scene()) + " --axes 0,1 --range auto -o " + quote(dir.file("a.exr")));
  ASSERT_EQ(a.exitCode, 0) << a.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(a.output, m, std::regex("put \"range\": \\[([0-9.e+-]+), ([0-9.e+-]+)\\] in tf_space\\[1\\]")))
      << a.output;
  std::smatch g;
  ASSERT_TRUE(std::regex_search(a.output, g, std::regex("g_norm ([0-9.e+-]+)"))) << a.output;
  EXPECT_LT(std::stod(m[2]), std::stod(g[1])) << "the quantile lies below the largest node gradient";
  EXPECT_GE(std::stod(m[1]), 0.0);
  // That range, put in the scene, gives the same histogram with --range data.
  j["tf_space"][1]["range"] = {std::stod(m[1]), std::stod(m[2])};
  // Axis 0 normalises axis 1's gradient: auto keeps it (and says so).
  EXPECT_TRUE(contains(a.output, "kept at its range")) << a.output;
  writeText(scene(), j.dump());
  const CliResult d = runCli("histogram " + quote(scene()) + " --axes 0,1 -o " + quote(dir.file("d.exr")));
  ASSERT_EQ(d.exitCode, 0) << d.output;
  const auto maxCount = [](const std::string& s) {
    std::smatch mc;
    return std::regex_search(s, mc, std::regex("max count: ([0-9]+)")) ? std::stoll(mc[1]) : -1LL;
  };
  EXPECT_EQ(maxCount(d.output), maxCount(a.output)) << a.output << "\n" << d.output;
  expectRefused("histogram " + quote(scene()) + " --axes 0,1 --range percentiles -o " + quote(dir.file("x.exr")),
                {"--range"});
}

// ---------------------------------------------------------------------------------------
// A verdict on errors against a truth that did not converge carries a caveat.

eval::ResultRow row(const std::string& mode, double dt, double rmse, double time, bool converged) {
  eval::ResultRow r;
  r.scene = "s.json";
  r.mode = mode;
  r.precision = "double";
  r.backend = "cpu";
  r.dt = dt;
  if (mode == "peak-chord") {
    r.ds = 2.0;
    r.peakOpacity = "corrected";
  }
  r.width = r.height = 16;
  r.rmse = rmse;
  r.timeMedian = time;
  r.gtKey = "gt";
  r.gtConverged = converged;
  r.gtLastDiff = converged ? 1e-7 : 3e-3;
  r.featF1 = 0.9;
  return r;
}

TEST(ClaimCaveats, VerdictsOnAnUnconvergedTruthSaySo) {
  for (bool converged : {true, false}) {
    std::vector<eval::ResultRow> rows{row("peak-chord", 1.0, 0.01, 1.0, converged)};
    for (int k : {1, 2, 4, 8, 16}) rows.push_back(row("postclass", 1.0 / k, 0.04 / k, 0.5 * k, converged));
    const std::vector<eval::ClaimResult> claims = eval::evaluateClaims(rows);
    int onTruth = 0, caveated = 0;
    for (const eval::ClaimResult& c : claims) {
      if (c.metric.find("vs gt") == std::string::npos || c.verdict == eval::Verdict::kNotMeasurable) continue;
      ++onTruth;
      caveated += c.caveat.empty() ? 0 : 1;
      if (!converged) {
        EXPECT_NE(c.caveat.find("s.json"), std::string::npos) << c.id << ": " << c.caveat;
        EXPECT_NE(c.why.find("did not converge"), std::string::npos) << c.id << ": " << c.why;
      }
    }
    EXPECT_GT(onTruth, 0);
    EXPECT_EQ(caveated, converged ? 0 : onTruth);
    const std::string md = eval::renderClaims(claims);
    EXPECT_EQ(md.find("truth not converged") != std::string::npos, !converged);
    for (const eval::ClaimResult& c : claims)  // a feature-truth metric rests on the oracle, not the gt
      if (c.metric.find("feature F1") != std::string::npos && c.metric.find("vs gt") == std::string::npos)
        EXPECT_TRUE(c.caveat.empty()) << c.id;
  }
}

}  // namespace
}  // namespace peakcast
