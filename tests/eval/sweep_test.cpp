// Sweeps (eval/sweep): expansion, strict specs, ground-truth convergence and caching, the
// resumable results table, equal-quality speedup, and the CLI.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "eval/sweep/ambiguity.h"
#include "eval/sweep/claims.h"
#include "eval/sweep/ground_truth.h"
#include "eval/sweep/report.h"
#include "eval/sweep/results_table.h"
#include "eval/sweep/segment_stats.h"
#include "eval/sweep/sweep.h"
#include "render/scene_builders.h"
#include "test_util.h"

namespace peakcast::eval {
namespace {

namespace fs = std::filesystem;
using io::Json;

// A small smooth scene: a sphere field with a soft 1-D TF, 10×8 pixels.
const char* kScene = R"({"peakcast": 1,
  "volume": {"generator": "sphere", "dims": [17, 17, 17], "centre": [8, 8, 8]},
  "tf_space": [{"channel": "value", "range": [0, 1]}],
  "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.4], "sigma": [0.08], "height": 0.4, "color": [1, 0.6, 0.2]}]},
  "camera": {"eye": [40, 30, 25], "target": [8, 8, 8], "up": [0, 0, 1], "fov_deg": 30, "size": [10, 8]},
  "render": {"mode": "postclass"}})";

std::string writeSpec(const test::TempDir& dir, const Json& extra = Json::object()) {
  test::writeText(dir.file("scene.json"), kScene);
  Json spec{{"peakcast_sweep", 1}, {"name", "t"}, {"scenes", {"scene.json"}}, {"modes", {"postclass", "peak-chord"}},
            {"dt", {1.0, 2.0}}, {"repeats", 1}, {"warmup", 0},
            {"ground_truth", {{"bound", 1e-5}}}};
  spec.merge_patch(extra);
  test::writeText(dir.file("spec.json"), spec.dump());
  return dir.file("spec.json");
}

TEST(Sweep, ExpansionDropsParametersAModeDoesNotUse) {
  test::TempDir dir;
  auto spec = loadSweepSpec(writeSpec(dir, Json{{"modes", {"postclass", "peak-chord", "peak1d"}},
                                                 {"ds", {0.5, 2.0}},
                                                 {"peak_opacity", {"constant", "corrected"}}}));
  ASSERT_TRUE(spec.hasValue()) << spec.status().message();
  const std::vector<SweepConfig> c = expandSweep(*spec);
  // postclass: 2 Δt; peak-chord: 2 Δt × 2 Δs × 2 rules; peak1d: 2 Δt × 2 rules (no Δs).
  EXPECT_EQ(c.size(), 2u + 8u + 4u);
  std::set<std::string> keys;
  for (const SweepConfig& x : c) {
    keys.insert(x.key());
    EXPECT_EQ(x.ds.has_value(), x.mode == "peak-chord");
    EXPECT_EQ(x.peakOpacity.has_value(), x.mode != "postclass");
    EXPECT_EQ(x.key().find(dir.path().string()), std::string::npos);  // keys name the scene as the spec does
  }
  EXPECT_EQ(keys.size(), c.size());
}

// Backend "gpu" renders in float, keys its rows apart from the CPU's (whose keys are
// unchanged), and needs a GLSL renderer: without one the spec is refused before any work.
TEST(Sweep, GpuBackendRowsAreFloatAndKeyedApart) {
  test::TempDir dir;
  auto spec = loadSweepSpec(writeSpec(dir, Json{{"backend", {"cpu", "gpu"}}, {"precision", {"double", "float"}}}));
  ASSERT_TRUE(spec.hasValue()) << spec.status().message();
  const std::vector<SweepConfig> c = expandSweep(*spec);
  // postclass, peak-chord × 2 Δt × (cpu double, cpu float, gpu float).
  EXPECT_EQ(c.size(), 2u * 2u * 3u);
  for (const SweepConfig& x : c) {
    if (x.backend == "gpu") {
      EXPECT_EQ(x.precision, "float");
      EXPECT_NE(x.key().find("|backend=gpu"), std::string::npos);
    } else {
      EXPECT_EQ(x.key().find("backend"), std::string::npos) << x.key();
    }
  }
  auto bad = loadSweepSpec(writeSpec(dir, Json{{"backend", {"vulkan"}}}));
  ASSERT_FALSE(bad.hasValue());
  EXPECT_NE(bad.status().message().find("backend"), std::string::npos);
  Expected<SweepSummary> run = runSweep(*spec, dir.file("out"), SweepRunOptions{});
  ASSERT_FALSE(run);
  EXPECT_EQ(run.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(run.status().message().find("GLSL path"), std::string::npos) << run.status().message();
}

// Results tables of earlier peakcasts open, upgraded: rows before the backend column are marked
// cpu; rows before the feature and FLIP columns get them empty (read as NaN); a warning says so.
TEST(Sweep, TablesOfEarlierVersionsAreUpgraded) {
  ResultRow r;
  r.key = "k";
  r.mode = "postclass";
  r.precision = "double";
  const std::vector<std::string>& cols = resultColumns();
  const std::size_t backendAt = std::size_t(std::find(cols.begin(), cols.end(), "backend") - cols.begin());
  auto firstFields = [](const std::string& line, std::size_t n) {
    std::size_t pos = 0;
    for (std::size_t k = 0; k < n; ++k) pos = line.find(',', pos) + 1;
    return line.substr(0, pos - 1);
  };
  std::string header;
  for (const std::string& col : cols) header += (header.empty() ? "" : ",") + col;
  for (std::size_t keep : {backendAt, backendAt + 1}) {
    test::TempDir dir;
    test::writeText(dir.file("results.csv"), firstFields(header, keep) + "\n" + firstFields(formatRow(r), keep) + "\n");
    ResultsTable t;
    std::string warned;
    ASSERT_TRUE(t.open(dir.file("results.csv"), [&](const std::string& w) { warned += w; }));
    EXPECT_TRUE(t.has("k"));
    EXPECT_NE(warned.find("1 rows from an earlier peakcast"), std::string::npos) << warned;
    Expected<std::vector<ResultRow>> rows = readResults(dir.file("results.csv"));
    ASSERT_TRUE(rows) << rows.status().message();
    ASSERT_EQ(rows->size(), 1u);
    EXPECT_EQ((*rows)[0].backend, "cpu");
    EXPECT_TRUE(std::isnan((*rows)[0].featF1));
    EXPECT_TRUE(std::isnan((*rows)[0].flipGt));
    EXPECT_EQ((*rows)[0].ftSelfCheckChanged, -1);
    // Rewritten with this version's header, and opened again without another upgrade.
    EXPECT_EQ(test::readText(dir.file("results.csv")).substr(0, header.size() + 1), header + "\n");
    warned.clear();
    ResultsTable again;
    ASSERT_TRUE(again.open(dir.file("results.csv"), [&](const std::string& w) { warned += w; }));
    EXPECT_TRUE(warned.empty()) << warned;
  }
}

// dt_by_mode replaces the Δt list for the modes it names only.
TEST(Sweep, DtByModeReplacesTheListForThoseModes) {
  test::TempDir dir;
  auto spec = loadSweepSpec(writeSpec(dir, Json{{"ds", {2.0, 4.0}}, {"dt_by_mode", {{"postclass", {0.125, 0.25, 0.5, 1.0}}}}}));
  ASSERT_TRUE(spec.hasValue()) << spec.status().message();
  const std::vector<SweepConfig> c = expandSweep(*spec);
  std::set<double> post, peak;
  for (const SweepConfig& x : c) (x.mode == "postclass" ? post : peak).insert(x.dt);
  EXPECT_EQ(post, (std::set<double>{0.125, 0.25, 0.5, 1.0}));
  EXPECT_EQ(peak, (std::set<double>{1.0, 2.0}));
  EXPECT_EQ(c.size(), 4u + 2u * 2u);
}

// A grid adds its own product on a subset of the scenes; a configuration the main product
// already has is not rendered twice; grid rows are judged against the scene's own truth.
TEST(Sweep, GridsAddTheirProductJudgedAgainstTheScenesTruth) {
  test::TempDir dir;
  const Json grid{{"name", "H4"}, {"scenes", {"scene.json"}}, {"modes", {"peak-chord", "postclass"}},
                  {"dt", {1.0, 2.0}}, {"ds", {1.0, 2.0}}, {"tf_res", {nullptr, 16}}};
  auto spec = loadSweepSpec(writeSpec(dir, Json{{"ds", {2.0}}, {"grids", {grid}}}));
  ASSERT_TRUE(spec.hasValue()) << spec.status().message();
  ASSERT_EQ(spec->grids.size(), 1u);
  EXPECT_EQ(spec->grids[0].name, "H4");
  const std::vector<SweepConfig> c = expandSweep(*spec);
  // Main: postclass and peak-chord at Δt 1, 2 (Δs 2) = 4. Grid: peak-chord 2 Δt × 2 Δs × 2 W = 8,
  // of which (W scene's, Δs 2) × 2 Δt are the main rows; postclass 2 Δt × 2 W = 4, of which the
  // 2 at the scene's W are main rows. New: 6 + 2.
  ASSERT_EQ(c.size(), 4u + 6u + 2u);
  std::size_t gridRows = 0;
  for (const SweepConfig& x : c) {
    if (x.truthAtRowTfRes) continue;
    ++gridRows;
    EXPECT_TRUE(x.tfRes || (x.ds && *x.ds == 1.0)) << x.key();
  }
  EXPECT_EQ(gridRows, 8u);
}

// A grid may name a scene file the main product does not sweep: only the grid's product
// renders it (H9's one-channel scene in the paper spec).
TEST(Sweep, AGridOnlySceneGetsOnlyTheGridsRows) {
  test::TempDir dir;
  test::writeText(dir.file("extra.json"), kScene);
  const Json grid{{"name", "one"}, {"scenes", {"extra.json"}}, {"modes", {"postclass"}}, {"dt", {0.5, 1.0, 2.0}}};
  auto spec = loadSweepSpec(writeSpec(dir, Json{{"ds", {2.0}}, {"grids", {grid}}}));
  ASSERT_TRUE(spec.hasValue()) << spec.status().message();
  EXPECT_EQ(spec->mainScenes, 1u);
  ASSERT_EQ(spec->scenes.size(), 2u);
  const std::vector<SweepConfig> c = expandSweep(*spec);
  ASSERT_EQ(c.size(), 4u + 3u);  // main: 2 modes × 2 Δt on scene.json; grid: postclass × 3 Δt on extra.json
  std::size_t extra = 0;
  for (const SweepConfig& x : c)
    if (x.sceneName == "extra.json") {
      ++extra;
      EXPECT_EQ(x.mode, "postclass");
      EXPECT_FALSE(x.truthAtRowTfRes);
    }
  EXPECT_EQ(extra, 3u);
}

TEST(Sweep, BadSpecsNameTheField) {
  test::TempDir dir;
  const std::vector<std::pair<Json, std::string>> cases{
      {Json{{"modes", Json::array()}}, "modes"},
      {Json{{"modes", {"postclass", "isosurface-mesh"}}}, "modes"},
      {Json{{"dt", {1.0, -2.0}}}, "dt"},
      {Json{{"dt", nullptr}}, "dt"},  // merge patch: no "dt" at all
      {Json{{"ds", {0.0}}}, "ds"},
      {Json{{"tf_res", {0}}}, "tf_res"},
      {Json{{"scenes", {"missing.json"}}}, "scenes"},
      {Json{{"size", {0, 4}}}, "size"},
      {Json{{"colour", 1}}, "colour"},
      {Json{{"dt_by_mode", {{"peak1d", {1.0}}}}}, "dt_by_mode"},
      {Json{{"dt_by_mode", {{"postclass", {0.0}}}}}, "dt_by_mode"},
      {Json{{"ground_truth", {{"method", "halving"}, {"tolerance", -1.0}}}}, "tolerance"},
      {Json{{"ground_truth", {{"tolerance", 1e-3}}}}, "tolerance"},  // a halving key under the adaptive default
      {Json{{"ground_truth", {{"bound", 0.0}}}}, "bound"},
      {Json{{"ground_truth", {{"method", "halving"}, {"bound", 1e-6}}}}, "bound"},
      {Json{{"figures", {{"repeats", 0}}}}, "repeats"},
      {Json{{"figures", {{"size", {4, 4}}}}}, "size"},  // the spec's size applies; no key of its own
      {Json{{"figures", 3}}, "figures"},
      {Json{{"feature_truth", {{"tau_z", "loose"}}}}, "tau_z"},
      {Json{{"grids", Json::array()}}, "grids"},
      {Json{{"grids", {{{"scenes", {"other.json"}}, {"modes", {"peak-chord"}}, {"dt", {1.0}}}}}}, "grids[0].scenes"},
      {Json{{"grids", {{{"scenes", {"scene.json"}}, {"modes", {"peak-chord"}}}}}}, "grids[0].dt"},
      {Json{{"grids", {{{"scenes", {"scene.json"}}, {"modes", {"peak-chord"}}, {"dt", {1.0}}, {"tf_res", {0}}}}}},
       "grids[0].tf_res"},
      {Json{{"grids", {{{"scenes", {"scene.json"}}, {"modes", {"peak-chord"}}, {"dt", {1.0}}, {"colour", 1}}}}},
       "colour"},
  };
  for (const auto& [patch, field] : cases) {
    auto spec = loadSweepSpec(writeSpec(dir, patch));
    ASSERT_FALSE(spec.hasValue()) << patch.dump();
    EXPECT_EQ(spec.status().code(), ErrorCode::kBadInput);
    EXPECT_NE(spec.status().message().find(field), std::string::npos) << spec.status().message();
    EXPECT_NE(spec.status().message().find("spec.json"), std::string::npos) << spec.status().message();
  }
}

TEST(Sweep, GroundTruthConvergesAndIsCached) {
  test::TempDir dir;
  writeSpec(dir);
  GroundTruthOptions o;
  o.method = GtMethod::kHalving;
  o.tolerance = 1e-3;
  o.cacheDir = dir.file("cache");
  auto a = groundTruth(dir.file("scene.json"), Json::object(), 1.0, o, 0, nullptr);
  ASSERT_TRUE(a.hasValue()) << a.status().message();
  EXPECT_TRUE(a->converged);
  EXPECT_FALSE(a->cached);
  ASSERT_GE(a->levels.size(), 3u);
  // Two consecutive differences within the tolerance, Δt halving from δ0 = min(dt_ref, Δt)/2.
  const std::size_t n = a->levels.size();
  EXPECT_LE(a->levels[n - 1].diffToPrevious, 1e-3);
  EXPECT_LE(a->levels[n - 2].diffToPrevious, 1e-3);
  EXPECT_EQ(a->levels[0].dt, 0.5);
  for (std::size_t i = 1; i < n; ++i) EXPECT_EQ(a->levels[i].dt, a->levels[i - 1].dt / 2);
  // The midpoint rule is second order on this smooth scene: the differences shrink ~4× per halving.
  EXPECT_LT(a->levels[n - 1].diffToPrevious, 0.5 * a->levels[n - 2].diffToPrevious);
  EXPECT_EQ(a->nonConvergedPixels, 0u);
  auto b = groundTruth(dir.file("scene.json"), Json::object(), 1.0, o, 0, nullptr);
  ASSERT_TRUE(b.hasValue());
  EXPECT_TRUE(b->cached);
  EXPECT_EQ(b->key, a->key);
  EXPECT_EQ(b->image.rgba, a->image.rgba);  // the fresh truth is stored exactly as the cache holds it
  // A different size is a different truth.
  auto c = groundTruth(dir.file("scene.json"), Json{{"camera", {{"size", {6, 5}}}}}, 1.0, o, 0, nullptr);
  ASSERT_TRUE(c.hasValue());
  EXPECT_NE(c->key, a->key);
  EXPECT_FALSE(c->cached);
}

// The adaptive truth (the default): one render on the δ0 lattice that certifies its per-pixel
// bound, records it, keeps it through the cache, and agrees with a halving truth to within the
// halving's own tolerance.
TEST(Sweep, AdaptiveGroundTruthCertifiesItsBound) {
  test::TempDir dir;
  writeSpec(dir);
  GroundTruthOptions o;
  o.bound = 1e-6;
  o.cacheDir = dir.file("cache");
  auto a = groundTruth(dir.file("scene.json"), Json::object(), 1.0, o, 0, nullptr);
  ASSERT_TRUE(a.hasValue()) << a.status().message();
  EXPECT_EQ(a->method, GtMethod::kAdaptive);
  EXPECT_TRUE(a->converged);
  EXPECT_GT(a->achievedBound, 0.0);
  EXPECT_LE(a->achievedBound, 1e-6);
  ASSERT_EQ(a->levels.size(), 1u);
  EXPECT_EQ(a->levels[0].dt, 0.5);
  const Json rec = a->record();
  EXPECT_EQ(rec.at("method"), "adaptive");
  EXPECT_EQ(rec.at("bound").get<double>(), 1e-6);
  EXPECT_EQ(rec.at("achieved_bound").get<double>(), a->achievedBound);
  auto b = groundTruth(dir.file("scene.json"), Json::object(), 1.0, o, 0, nullptr);
  ASSERT_TRUE(b.hasValue());
  EXPECT_TRUE(b->cached);
  EXPECT_EQ(b->achievedBound, a->achievedBound);
  GroundTruthOptions h;
  h.method = GtMethod::kHalving;
  h.tolerance = 1e-4;
  h.cacheDir = dir.file("cache");
  auto c = groundTruth(dir.file("scene.json"), Json::object(), 1.0, h, 0, nullptr);
  ASSERT_TRUE(c.hasValue());
  EXPECT_NE(c->key, a->key);
  ASSERT_TRUE(c->converged);
  double worst = 0.0;
  for (std::size_t i = 0; i < a->image.rgba.size(); ++i) worst = std::max(worst, std::abs(a->image.rgba[i] - c->image.rgba[i]));
  EXPECT_LE(worst, 1e-4 + 1e-6 + 1e-6);  // halving's tolerance, the bound, float storage
}

// The ground truth is its own announced step (#24): a progress line names it before it starts
// and after it ends (converged or not), before the first row's; a second run reads it from the
// cache and says so; rows whose truth is done do not announce it again.
TEST(Sweep, TheGroundTruthIsAnnouncedAsItsOwnStep) {
  test::TempDir dir;
  auto spec = loadSweepSpec(writeSpec(dir));
  ASSERT_TRUE(spec.hasValue()) << spec.status().message();
  for (int run = 0; run < 2; ++run) {
    std::vector<std::string> said;
    SweepRunOptions o;
    o.progress = [&](const SweepProgress& p) { said.push_back(p.what); };
    const std::string out = dir.file(run == 0 ? "a" : "b");
    auto r = runSweep(*spec, out, o);
    ASSERT_TRUE(r.hasValue()) << r.status().message();
    std::size_t starts = 0, ends = 0, firstStart = said.size(), firstEnd = said.size();
    for (std::size_t i = 0; i < said.size(); ++i) {
      if (said[i].rfind("ground truth: ", 0) != 0) continue;
      const bool end = said[i].find(" in ") != std::string::npos && said[i].find(" s") != std::string::npos &&
                       (said[i].find(" done") != std::string::npos || said[i].find("read from the cache") != std::string::npos);
      (end ? ends : starts) += 1;
      (end ? firstEnd : firstStart) = std::min(end ? firstEnd : firstStart, i);
    }
    EXPECT_EQ(starts, 1u) << run;  // one scene at one size and W: one truth
    EXPECT_EQ(ends, 1u) << run;
    EXPECT_LT(firstStart, firstEnd);
    ASSERT_LT(firstStart, said.size());
    EXPECT_NE(said[firstStart].find("adaptive, bound 1e-05"), std::string::npos) << said[firstStart];
    EXPECT_EQ(said[firstEnd].find("read from the cache") != std::string::npos, false) << "a fresh output folder";
    EXPECT_NE(std::find(said.begin(), said.end(), "done"), said.end());
  }
}

std::vector<ResultRow> runAndRead(const std::string& spec, const std::string& out, long long stopAfter = -1) {
  auto s = loadSweepSpec(spec);
  EXPECT_TRUE(s.hasValue()) << s.status().message();
  SweepRunOptions o;
  o.stopAfterRows = stopAfter;
  auto r = runSweep(*s, out, o);
  EXPECT_TRUE(r.hasValue()) << r.status().message();
  auto rows = readResults((fs::path(out) / "results.csv").string());
  EXPECT_TRUE(rows.hasValue());
  return rows.hasValue() ? *rows : std::vector<ResultRow>{};
}

// τ_z (§13.1 [S]): max(Δt, 1 voxel) by default, 1 voxel for every row with tau_z "voxel"; the
// column records the value each row was matched with.
TEST(Sweep, FeatureDepthToleranceRule) {
  test::TempDir dir;
  const Json oneMode{{"modes", {"peak-chord"}}, {"dt", {2.0}}, {"ds", {2.0}}};
  const std::vector<ResultRow> byDt = runAndRead(writeSpec(dir, oneMode), dir.file("dt"));
  ASSERT_EQ(byDt.size(), 1u);
  EXPECT_DOUBLE_EQ(byDt[0].tauZ, 2.0);  // Δt 2 world units, voxel 1
  Json voxel = oneMode;
  voxel["feature_truth"] = {{"tau_z", "voxel"}};
  const std::vector<ResultRow> byVoxel = runAndRead(writeSpec(dir, voxel), dir.file("voxel"));
  ASSERT_EQ(byVoxel.size(), 1u);
  EXPECT_DOUBLE_EQ(byVoxel[0].tauZ, 1.0);
  // A tighter tolerance can only turn hits into misses.
  EXPECT_LE(byVoxel[0].featRecall, byDt[0].featRecall);
}

// one_segment.json: each mode of the spec at one segment per ray (Δt longer than every ray):
// at most two segments per ray that hits (one lattice point inside the box at most).
TEST(Sweep, OneSegmentCostIsMeasuredPerMode) {
  test::TempDir dir;
  runAndRead(writeSpec(dir, Json{{"ds", {2.0}}}), dir.file("out"));
  const Json one = io::parseJsonFile(dir.file("out/one_segment.json"));
  ASSERT_EQ(one.size(), 2u);  // postclass and peak-chord on the one scene
  for (const Json& o : one) {
    EXPECT_GT(o["rays_hit"].get<std::uint64_t>(), 0u) << o.dump();
    EXPECT_LE(o["segments"].get<std::uint64_t>(), 2 * o["rays_hit"].get<std::uint64_t>()) << o.dump();
    EXPECT_GT(o["time_median_s"].get<double>(), 0.0);
  }
  EXPECT_EQ(one[1]["mode"], "peak-chord");
  EXPECT_EQ(one[1]["ds"].get<double>(), 2.0);  // the spec's first Δs
}

TEST(Sweep, ResumesWithoutLosingOrDuplicatingRows) {
  test::TempDir dir;
  const std::string spec = writeSpec(dir);
  const std::vector<ResultRow> full = runAndRead(spec, dir.file("full"));
  ASSERT_EQ(full.size(), 4u);
  for (const ResultRow& r : full) {
    EXPECT_TRUE(r.gtConverged);
    EXPECT_GT(r.rmse, 0.0);
    EXPECT_GT(r.samples, 0u);
    EXPECT_GE(r.ssim, -1.0);
    EXPECT_LE(r.ssim, 1.0);
  }
  // Stopped after one row, then after one more, then finished; plus a row cut off mid-write.
  runAndRead(spec, dir.file("part"), 1);
  runAndRead(spec, dir.file("part"), 1);
  {
    std::ofstream f(dir.file("part/results.csv"), std::ios::app | std::ios::binary);
    f << "scene.json|peak-chord|double|dt=2|ds=-|W=-|opacity=constant,t,scene.json,12";  // no newline
  }
  const std::vector<ResultRow> resumed = runAndRead(spec, dir.file("part"));
  ASSERT_EQ(resumed.size(), full.size());
  std::set<std::string> keys;
  for (std::size_t i = 0; i < full.size(); ++i) {
    keys.insert(resumed[i].key);
    EXPECT_EQ(resumed[i].key, full[i].key);  // same order: configurations run in spec order
    EXPECT_EQ(resumed[i].rmse, full[i].rmse);  // deterministic quality
    EXPECT_EQ(resumed[i].samples, full[i].samples);
  }
  EXPECT_EQ(keys.size(), full.size());
  // A finished sweep rerun writes nothing new.
  EXPECT_EQ(runAndRead(spec, dir.file("part")).size(), full.size());
  EXPECT_TRUE(fs::exists(dir.file("part/report.md")));
  // Mosaic inputs: a preview and an error heat map per row, and the truth's and the feature
  // image's previews once (FLIP's references).
  EXPECT_EQ(test::countFiles(dir.file("part/images")), 2 * int(full.size()) + 2);
  EXPECT_TRUE(fs::exists(dir.file("part/images/ft_" + full[0].ftKey + ".png")));
  EXPECT_GT(fs::file_size(dir.file("part/figures/scene_mosaic.png")), 1000u);
  EXPECT_GT(fs::file_size(dir.file("part/figures/scene_errors.png")), 1000u);
  EXPECT_NE(test::readText(dir.file("part/report.md")).find("peak-chord"), std::string::npos);
}

TEST(Sweep, ModesThatCannotRenderTheSceneAreListedNotFatal) {
  test::TempDir dir;
  const std::string spec = writeSpec(dir, Json{{"modes", {"postclass", "peak-dda"}}, {"dt", {2.0}}});
  const std::vector<ResultRow> rows = runAndRead(spec, dir.file("out"));
  ASSERT_EQ(rows.size(), 1u);  // peak-dda scans texels: the Gaussian-lobe TF is analytic
  const Json na = Json::parse(test::readText(dir.file("out/not_applicable.json")));
  ASSERT_EQ(na.size(), 1u);
  EXPECT_NE(na[0]["reason"].get<std::string>().find("peak-dda"), std::string::npos);
}

// A constructed results row: scene "s", 4×4, double; Δs = 2 for the modes that step in TF space.
ResultRow row(const std::string& mode, double dt, double rmse, double t) {
  ResultRow r;
  r.scene = "s";
  r.mode = mode;
  r.precision = "double";
  r.dt = dt;
  r.rmse = rmse;
  r.timeMedian = t;
  r.width = r.height = 4;
  if (modeUsesDs(mode)) r.ds = 2.0;
  return r;
}

TEST(Sweep, EqualQualitySpeedupInterpolatesLogLog) {
  const std::vector<ResultRow> rows{row("postclass", 1.0, 0.1, 1.0), row("postclass", 0.5, 0.05, 2.0),
                                    row("postclass", 0.25, 0.025, 4.0)};
  const EqualQuality q = equalQualitySpeedup(row("peak-chord", 2.0, 0.07, 0.5), rows);
  ASSERT_EQ(q.kind, EqualQuality::Kind::kInterpolated);
  const double s = std::log(0.07 / 0.1) / std::log(0.05 / 0.1);
  EXPECT_NEAR(q.postclassDt, std::pow(0.5, s), 1e-12);
  EXPECT_NEAR(q.postclassTime, std::pow(2.0, s), 1e-12);
  EXPECT_NEAR(q.speedup, std::pow(2.0, s) / 0.5, 1e-12);
  const EqualQuality better = equalQualitySpeedup(row("peak-chord", 2.0, 0.01, 0.5), rows);
  EXPECT_EQ(better.kind, EqualQuality::Kind::kBeyondFinest);
  EXPECT_DOUBLE_EQ(better.speedup, 8.0);  // a lower bound: postclass at its finest Δt is still worse
  EXPECT_EQ(equalQualitySpeedup(row("peak-chord", 2.0, 0.5, 0.5), rows).kind, EqualQuality::Kind::kBeyondCoarsest);
}

TEST(Sweep, ResultRowsRoundTrip) {
  ResultRow r;
  r.key = "a,b|\"q\"";
  r.scene = "x.json";
  r.mode = "peak-chord";
  r.precision = "float";
  r.dt = 0.1;
  r.ds = 1.0 / 3.0;
  r.tfRes = 256;
  r.peakOpacity = "corrected";
  r.psnr = HUGE_VAL;
  r.rmse = 1e-300;
  r.gtConverged = true;
  r.backend = "gpu";
  const auto back = parseRow(formatRow(r));
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->backend, "gpu");
  EXPECT_EQ(back->key, r.key);
  EXPECT_EQ(back->ds, r.ds);
  EXPECT_EQ(back->tfRes, r.tfRes);
  EXPECT_EQ(back->peakOpacity, r.peakOpacity);
  EXPECT_EQ(back->psnr, HUGE_VAL);
  EXPECT_EQ(back->rmse, 1e-300);
  EXPECT_TRUE(back->gtConverged);
  EXPECT_FALSE(parseRow("too,few,fields").has_value());
}

TEST(Sweep, CliRunsAndRefusesABadSpec) {
  test::TempDir dir;
  const std::string spec = writeSpec(dir, Json{{"dt", {2.0}}});
  const test::CliResult ok = test::runCli("sweep " + spec + " -o " + dir.file("out"));
  ASSERT_EQ(ok.exitCode, 0) << ok.output;
  EXPECT_NE(ok.output.find("ETA"), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("2 new rows"), std::string::npos) << ok.output;
  test::writeText(dir.file("bad.json"), R"({"peakcast_sweep": 1, "scenes": ["scene.json"], "modes": ["nope"], "dt": [1]})");
  const test::CliResult bad = test::runCli("sweep " + dir.file("bad.json") + " -o " + dir.file("out2"));
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  EXPECT_NE(bad.output.find("modes"), std::string::npos) << bad.output;
}

// Per-segment statistics (H6, H12) on the conformance scene with a 64² nearest texture: the
// dense reference against itself recalls everything with no false peak; per segment
// ρ̄_dda ≤ ρ̄_slab ≤ ρ̄_wu (docs/modes.md, "peak-dda"), so the recalls are ordered the same way.
TEST(SegmentStats, DenseReferenceAndScanlineOrdering) {
  Expected<io::LoadedScene> l =
      io::loadScene(std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/peak_dda_2d_nearest.json");
  ASSERT_TRUE(l) << l.status().message();
  SegmentStatsOptions o;
  o.raysPerAxis = 8;
  const double dt = l->scene.render.dt;
  Expected<SegmentStats> self = segmentPeakStats(l->scene, "s", "peak-chord", dt, o.denseDs, o);
  ASSERT_TRUE(self) << self.status().message();
  EXPECT_GT(self->featureSegments, 50u);
  EXPECT_EQ(self->recalled, self->featureSegments);
  EXPECT_EQ(self->falsePeaks, 0u);
  Expected<SegmentStats> dda = segmentPeakStats(l->scene, "s", "peak-dda", dt, std::nullopt, o);
  Expected<SegmentStats> slab = segmentPeakStats(l->scene, "s", "peak-slab", dt, std::nullopt, o);
  Expected<SegmentStats> wu = segmentPeakStats(l->scene, "s", "peak-wu", dt, std::nullopt, o);
  Expected<SegmentStats> chord = segmentPeakStats(l->scene, "s", "peak-chord", dt, 4.0, o);
  ASSERT_TRUE(dda && slab && wu && chord);
  EXPECT_EQ(dda->featureSegments, self->featureSegments);
  EXPECT_LE(dda->recalled, slab->recalled);
  EXPECT_LE(slab->recalled, wu->recalled);
  EXPECT_LE(dda->falsePeaks, slab->falsePeaks);
  EXPECT_LE(chord->recall(), 1.0);
  EXPECT_EQ(chord->tfRes, 64);
  // A mode the scene cannot render is an error, not a statistic.
  EXPECT_FALSE(segmentPeakStats(l->scene, "s", "peak1d", dt, std::nullopt, o));
}

// Claim evidence with one part filled.
ClaimEvidence withSegments(std::vector<SegmentStats> s) {
  ClaimEvidence e;
  e.segments = std::move(s);
  return e;
}
ClaimEvidence withFigures(std::vector<FigureEvidence> f) {
  ClaimEvidence e;
  e.figures = std::move(f);
  return e;
}
ClaimEvidence withBandwidths(std::vector<SceneBandwidth> b) {
  ClaimEvidence e;
  e.bandwidths = std::move(b);
  return e;
}
ClaimEvidence withAmbiguity(std::vector<AmbiguityStats> a) {
  ClaimEvidence e;
  e.ambiguity = std::move(a);
  return e;
}

// H2 and H3 get one verdict per metric and peak-opacity rule (docs/algorithms.md §13.1): the
// headline is F1 for `constant` and RMSE for `corrected`; every verdict names its metric.
ClaimResult claimOf(const std::vector<ClaimResult>& c, const std::string& id, const std::string& metric) {
  for (const ClaimResult& x : c)
    if (x.id == id && x.metric.rfind(metric, 0) == 0) return x;
  ADD_FAILURE() << "no claim " << id << " under " << metric;
  return ClaimResult{};
}

TEST(Claims, H2AndH3HaveOneVerdictPerMetricAndRule) {
  std::vector<ResultRow> rows;
  for (double dt : {0.125, 0.25, 0.5, 1.0, 2.0}) {
    ResultRow p = row("postclass", dt, 0.1 * dt, 1.0 / dt);
    p.featF1 = 1.0 - 0.1 * dt;   // 0.8 at Δt 2 … 0.9875 at Δt 0.125
    p.flipGt = 0.05 * dt;        // 0.1 at Δt 2 … 0.00625 at Δt 0.125
    rows.push_back(p);
  }
  ResultRow constant = row("peak-chord", 2.0, 0.1, 0.6), corrected = row("peak-chord", 2.0, 0.025, 0.6);
  constant.peakOpacity = "constant";    // RMSE of postclass at Δt 1: k_eq 2
  corrected.peakOpacity = "corrected";  // RMSE of postclass at Δt 0.25: k_eq 8
  constant.featF1 = 0.949;              // postclass F1 ≥ 0.949 first at Δt 0.5: k_eq 4
  corrected.featF1 = 0.999;             // better than every postclass row: k_eq > 16
  constant.flipGt = 0.02;               // postclass FLIP ≤ 0.02 first at Δt 0.25: k_eq 8
  corrected.flipGt = 0.05;              // at Δt 1: k_eq 2
  rows.push_back(constant);
  rows.push_back(corrected);
  const std::vector<ClaimResult> c = evaluateClaims(rows);
  EXPECT_EQ(claimOf(c, "H2", "feature F1, peak_opacity constant (headline)").verdict, Verdict::kConfirmed);
  EXPECT_NE(claimOf(c, "H2", "feature F1, peak_opacity constant").measured.find("k 4"), std::string::npos);
  const ClaimResult f1Corrected = claimOf(c, "H2", "feature F1, peak_opacity corrected");
  EXPECT_EQ(f1Corrected.verdict, Verdict::kRefuted);
  EXPECT_NE(f1Corrected.measured.find("k > 16"), std::string::npos) << f1Corrected.measured;
  EXPECT_NE(f1Corrected.why.find("better than claimed"), std::string::npos) << f1Corrected.why;
  EXPECT_EQ(claimOf(c, "H2", "FLIP vs gt, peak_opacity constant").verdict, Verdict::kConfirmed);
  EXPECT_EQ(claimOf(c, "H2", "FLIP vs gt, peak_opacity corrected").verdict, Verdict::kRefuted);
  EXPECT_EQ(claimOf(c, "H2", "RMSE vs gt, peak_opacity constant").verdict, Verdict::kRefuted);
  EXPECT_EQ(claimOf(c, "H2", "RMSE vs gt, peak_opacity corrected (headline)").verdict, Verdict::kConfirmed);
  // H3: speed-up t_post(Δt/k) / 0.6: F1 constant 2 / 0.6 = 3.3 (refuted); F1 corrected ≥ 8 / 0.6
  // (a lower bound that already holds); RMSE corrected 4 / 0.6 = 6.7 (refuted).
  EXPECT_EQ(claimOf(c, "H3", "feature F1, peak_opacity constant").verdict, Verdict::kRefuted);
  EXPECT_EQ(claimOf(c, "H3", "feature F1, peak_opacity corrected").verdict, Verdict::kConfirmed);
  EXPECT_EQ(claimOf(c, "H3", "RMSE vs gt, peak_opacity corrected").verdict, Verdict::kRefuted);
  // Rows without the metric leave it unmeasured, never judged.
  for (ResultRow& r : rows) r.flipGt = std::nan("");
  EXPECT_EQ(claimOf(evaluateClaims(rows), "H2", "FLIP vs gt, peak_opacity constant").verdict, Verdict::kNotMeasurable);
  const std::string md = renderClaims(c);
  EXPECT_NE(md.find("| feature F1, peak_opacity constant (headline) |"), std::string::npos);
}

// H6 and H12 from constructed statistics and rows.
TEST(Claims, H6AndH12FollowSegmentStatistics) {
  std::vector<ResultRow> rows{row("peak-chord", 2.0, 0.02, 1.0), row("peak-dda", 2.0, 0.021, 0.8),
                              row("peak-wu", 2.0, 0.021, 1.1), row("peak-slab", 2.0, 0.03, 0.9)};
  auto st = [](const std::string& mode, std::size_t recalled, std::size_t falsePeaks) {
    SegmentStats s;
    s.scene = "s";
    s.mode = mode;
    s.dt = 2.0;
    s.segments = 200;
    s.featureSegments = 100;
    s.recalled = recalled;
    s.falsePeaks = falsePeaks;
    return s;
  };
  std::vector<SegmentStats> seg{st("peak-chord", 90, 0), st("peak-dda", 95, 0), st("peak-slab", 97, 4)};
  auto byId = [](const std::vector<ClaimResult>& c, const std::string& id) {
    for (const ClaimResult& x : c)
      if (x.id == id) return x;
    return ClaimResult{};
  };
  std::vector<ClaimResult> c = evaluateClaims(rows, withSegments(seg));
  EXPECT_EQ(byId(c, "H6").verdict, Verdict::kConfirmed) << byId(c, "H6").measured;
  EXPECT_NE(byId(c, "H6").measured.find("recall dda 0.95 vs chord 0.9"), std::string::npos) << byId(c, "H6").measured;
  EXPECT_EQ(byId(c, "H12").verdict, Verdict::kConfirmed) << byId(c, "H12").measured;
  seg[1].recalled = 80;  // DDA misses more peaks than chord
  seg[2].falsePeaks = 0;  // and slab finds no false peak
  c = evaluateClaims(rows, withSegments(seg));
  EXPECT_EQ(byId(c, "H6").verdict, Verdict::kRefuted);
  EXPECT_EQ(byId(c, "H12").verdict, Verdict::kRefuted);
  EXPECT_EQ(byId(evaluateClaims(rows), "H6").verdict, Verdict::kNotMeasurable);
}

}  // namespace
}  // namespace peakcast::eval

#include "eval/sweep/claims.h"

namespace peakcast::eval {
namespace {

// claims.md on constructed rows: H1 from the equal-Δt time ratio, H2/H3 from the
// equal-quality interpolation, H14 from equal-Δt errors; the rest not measurable.
// The figure claims (H8, H10, H11, H13, H15) from constructed rows of the scenes that stand for
// the paper's figures, and H17 from constructed segment statistics.
TEST(Claims, FigureClaimsReadTheirScenesRows) {
  auto on = [](const std::string& scene, ResultRow r) {
    r.scene = scene;
    return r;
  };
  auto f1 = [](ResultRow r, double f) {
    r.featF1 = f;
    r.featRecall = f;
    return r;
  };
  std::vector<ResultRow> rows;
  // ftle_pair (Fig. 5): b = postclass Δt 0.25 at 10 s, the Δt 4 frames at 0.5–1 s: ratios 10–20.
  const std::string ftle = "ftle_pair.json";
  rows.push_back(on(ftle, row("postclass", 0.25, 0.01, 10.0)));
  rows.push_back(on(ftle, row("postclass", 4.0, 0.2, 0.5)));
  rows.push_back(on(ftle, row("peak-separable", 4.0, 0.1, 0.6)));
  rows.push_back(on(ftle, f1(row("peak-chord", 4.0, 0.1, 0.8), 0.95)));
  rows.push_back(on(ftle, f1(row("peak-chord", 1.0, 0.09, 3.0), 0.954)));  // 1 − F1: 0.05 ≤ 1.1 × 0.046
  rows.push_back(on(ftle, row("peak-spline", 4.0, 0.1, 1.0)));
  // cosmo_pair (Fig. 7): c = peak-chord Δt 2 at 1 s; b = postclass Δt 0.125 at 11 s.
  const std::string cosmo = "cosmo_pair.json";
  rows.push_back(on(cosmo, f1(row("peak-chord", 2.0, 0.05, 1.0), 0.9)));
  rows.push_back(on(cosmo, f1(row("postclass", 0.125, 0.04, 11.0), 0.85)));
  rows.push_back(on(cosmo, row("chord-integrate", 2.0, 0.1, 1.0 / 0.83)));
  rows.push_back(on(cosmo, f1(row("peak-spline", 2.0, 0.03, 1.0 / 0.59), 0.95)));
  rows.push_back(on(cosmo, row("peak-dda", 2.0, 0.05, 1.0 / 0.98)));
  rows.push_back(on(cosmo, row("peak-slab", 2.0, 0.05, 1.0 / 0.4)));  // 0.4 vs the paper's 0.66: off by 39%
  // vortex_jet (smooth): spline Δt 2 at 2 s; chord Δt 2 at 1 s and Δt 1 at 3 s → at 2 s chord
  // runs Δt ≈ 1.29 with RMSE between 0.04 and 0.02, below the spline's 0.05.
  const std::string jet = "vortex_jet.json";
  rows.push_back(on(jet, row("peak-spline", 2.0, 0.05, 2.0)));
  rows.push_back(on(jet, row("peak-chord", 2.0, 0.04, 1.0)));
  rows.push_back(on(jet, row("peak-chord", 1.0, 0.02, 3.0)));
  // ct_phantom (Fig. 8): DDA costs 1.2× and 1.5× postclass.
  const std::string ct = "ct_phantom_u8.json";
  rows.push_back(on(ct, row("postclass", 1.0, 0.1, 1.0)));
  rows.push_back(on(ct, row("peak-dda", 1.0, 0.1, 1.2)));
  rows.push_back(on(ct, row("postclass", 2.0, 0.1, 1.0)));
  rows.push_back(on(ct, row("peak-dda", 2.0, 0.1, 1.5)));
  // combustion4 (Fig. 9): peak-chord Δt 1 at 1.05× postclass Δt 0.5, recall 0.9 vs 0.6.
  const std::string comb = "combustion4_blocks.json";
  rows.push_back(on(comb, f1(row("peak-chord", 1.0, 0.1, 1.05), 0.9)));
  rows.push_back(on(comb, f1(row("postclass", 0.5, 0.1, 1.0), 0.6)));
  // H17: n = 1 + texels/Δs within 25% at Δt 1 and 4, n − 1 falling with Δt.
  auto chordStats = [](double dt, double n, double texels) {
    SegmentStats s;
    s.scene = "vortex_jet.json";
    s.mode = "peak-chord";
    s.dt = dt;
    s.ds = 2.0;
    s.dense = false;
    s.chordSegments = 100;
    s.meanN = n;
    s.meanTexels = texels;
    return s;
  };
  std::vector<SegmentStats> seg{chordStats(1.0, 1.6, 1.0), chordStats(4.0, 3.4, 4.0)};
  std::vector<ClaimResult> c = evaluateClaims(rows, withSegments(seg));
  const ClaimResult h8 = claimOf(c, "H8", "feature F1, peak_opacity constant (headline)");
  EXPECT_EQ(h8.verdict, Verdict::kConfirmed) << h8.measured;
  EXPECT_NE(h8.measured.find("t_b / t(a postclass Δt 4) 20"), std::string::npos) << h8.measured;
  EXPECT_EQ(claimOf(c, "H8", "RMSE vs gt, peak_opacity constant").verdict, Verdict::kRefuted);  // 0.1 > 1.1 × 0.09
  const ClaimResult h10 = claimOf(c, "H10", "feature F1, peak_opacity constant");
  EXPECT_EQ(h10.verdict, Verdict::kRefuted) << h10.measured;  // only the slab ratio fails
  EXPECT_EQ(h10.measured.find("fps(peak-dda) / fps(c) 0.98 (paper 0.98) ✗"), std::string::npos) << h10.measured;
  EXPECT_NE(h10.measured.find("fps(peak-slab) / fps(c) 0.4 (paper 0.66) ✗"), std::string::npos) << h10.measured;
  EXPECT_NE(h10.measured.find("t_b / t_c 11 ✓"), std::string::npos) << h10.measured;
  const ClaimResult h11 = claimOf(c, "H11", "RMSE vs gt, peak_opacity constant");
  EXPECT_EQ(h11.verdict, Verdict::kConfirmed) << h11.measured;  // cosmo 0.03 < 0.05; jet chord ≈ 0.027 < 0.05
  EXPECT_NE(h11.measured.find("chord at equal time (Δt ≈ 1.29)"), std::string::npos) << h11.measured;
  const ClaimResult h13 = claimOf(c, "H13", "median frame time");
  EXPECT_EQ(h13.verdict, Verdict::kRefuted) << h13.measured;  // 1.5 > 1.43
  EXPECT_NE(h13.measured.find("1 satisfy it"), std::string::npos) << h13.measured;
  EXPECT_EQ(claimOf(c, "H15", "median frame time").verdict, Verdict::kConfirmed);
  const ClaimResult h17 = claimOf(c, "H17", "mean n");
  EXPECT_EQ(h17.verdict, Verdict::kConfirmed) << h17.measured;  // 1.6/1.5, 3.4/3
  seg[1].meanN = 4.0;  // 4 / 3 = 1.33: outside 25%
  EXPECT_EQ(claimOf(evaluateClaims(rows, withSegments(seg)), "H17", "mean n").verdict, Verdict::kRefuted);
  // Without the scenes' rows every figure claim is unmeasured.
  for (ResultRow& r : rows) r.scene = "other.json";
  c = evaluateClaims(rows);
  for (const char* id : {"H8", "H10", "H11", "H13", "H15", "H17"})
    for (const ClaimResult& x : c)
      if (x.id == id) {
        EXPECT_EQ(x.verdict, Verdict::kNotMeasurable) << id << " " << x.measured;
      }
}

TEST(Claims, VerdictsFollowTheMeasuredRatios) {
  // postclass: error ∝ Δt, time ∝ 1/Δt; peak-chord at Δt 2 costs 1.2× postclass at Δt 2 and
  // has postclass's error at Δt 0.25 (k_eq = 8), so the speedup is 8/1.2.
  std::vector<ResultRow> rows;
  for (double dt : {0.125, 0.25, 0.5, 1.0, 2.0}) rows.push_back(row("postclass", dt, 0.1 * dt, 1.0 / dt));
  rows.push_back(row("peak-chord", 2.0, 0.025, 0.6));
  rows.push_back(row("chord-integrate", 2.0, 0.05, 0.5));
  std::vector<ClaimResult> c = evaluateClaims(rows);
  // H2, H3, H4, H8, H10, H11 three times each (F1, FLIP, RMSE; one rule), H18 twice (RMSE, FLIP).
  ASSERT_EQ(c.size(), 32u);
  auto byId = [&](const std::string& id) {
    for (const ClaimResult& x : c)
      if (x.id == id) return x;
    return ClaimResult{};
  };
  EXPECT_EQ(byId("H1").verdict, Verdict::kConfirmed) << byId("H1").measured;  // 0.6 / 0.5 = 1.2
  const ClaimResult h2 = claimOf(c, "H2", "RMSE vs gt");
  EXPECT_EQ(h2.verdict, Verdict::kConfirmed) << h2.measured;  // k_eq = 8
  EXPECT_NE(h2.measured.find("median 8"), std::string::npos) << h2.measured;
  EXPECT_EQ(claimOf(c, "H3", "RMSE vs gt").verdict, Verdict::kRefuted);  // 4 / 0.6 = 6.67 < 8
  EXPECT_EQ(claimOf(c, "H2", "feature F1").verdict, Verdict::kNotMeasurable);  // the rows carry no F1
  EXPECT_EQ(byId("H14").verdict, Verdict::kConfirmed) << byId("H14").measured;
  EXPECT_EQ(byId("H5").verdict, Verdict::kNotMeasurable);
  EXPECT_EQ(byId("H19").verdict, Verdict::kNotMeasurable);
  // Slower peak finding refutes H1.
  rows[5].timeMedian = 1.0;
  EXPECT_EQ(evaluateClaims(rows)[0].verdict, Verdict::kRefuted);
  const std::string md = renderClaims(c);
  EXPECT_NE(md.find("| H1 |"), std::string::npos);
  EXPECT_NE(md.find("**confirmed**"), std::string::npos);
  // A '|' in a cell is escaped (H12's |E_dda − E_chord|): every row has the table's 6 columns.
  EXPECT_NE(md.find("\\|E_dda − E_chord\\|"), std::string::npos);
  std::istringstream lines(md);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("| H", 0) != 0) continue;
    std::size_t bars = 0;
    for (std::size_t i = 0; i < line.size(); ++i) bars += line[i] == '|' && (i == 0 || line[i - 1] != '\\');
    EXPECT_EQ(bars, 7u) << line;
  }
}

// H18's knee: the largest Δt up to which E(Δt) converges (log-log slope ≥ 0.75) from the smallest.
ClaimResult byIdOf(const std::vector<ClaimResult>& c, const std::string& id) {
  for (const ClaimResult& x : c)
    if (x.id == id) return x;
  ADD_FAILURE() << "no claim " << id;
  return ClaimResult{};
}

TEST(Claims, ErrorKneeFindsTheEndOfTheConvergingRange) {
  const std::vector<double> dt{0.25, 0.5, 1.0, 2.0, 4.0};
  ErrorKnee k = errorKnee(dt, {0.25, 0.5, 1.0, 1.0, 1.0});  // E = min(Δt, 1): slopes 1, 1, 0, 0
  EXPECT_EQ(k.where, ErrorKnee::Where::kInside);
  EXPECT_DOUBLE_EQ(k.dt, 1.0);
  ASSERT_EQ(k.slopes.size(), 4u);
  EXPECT_NEAR(k.slopes[0], 1.0, 1e-12);
  EXPECT_NEAR(k.slopes[3], 0.0, 1e-12);
  EXPECT_EQ(errorKnee(dt, {0.25, 0.5, 1.0, 2.0, 4.0}).where, ErrorKnee::Where::kAbove);  // E = Δt everywhere
  EXPECT_EQ(errorKnee(dt, {1.0, 1.0, 1.0, 1.0, 1.0}).where, ErrorKnee::Where::kBelow);   // never converges
  EXPECT_EQ(errorKnee({1.0}, {1.0}).where, ErrorKnee::Where::kUnknown);
  // Unordered input and a non-finite error (left out) give the same knee.
  k = errorKnee({4.0, 1.0, 0.25, 2.0, 0.5, 8.0}, {1.0, 1.0, 0.25, 1.0, 0.5, std::nan("")});
  EXPECT_EQ(k.where, ErrorKnee::Where::kInside);
  EXPECT_DOUBLE_EQ(k.dt, 1.0);
}

// H4 from grid rows, H7 and H16 from figure frames, H18 from postclass rows and a bandwidth.
TEST(Claims, GridFigureAndBandwidthClaims) {
  std::vector<ResultRow> rows;
  auto on = [](const std::string& scene, ResultRow r) {
    r.scene = scene;
    return r;
  };
  // H4: the recommended row (W 1024, Δt 2, Δs 2) at 1 s with F1 0.9 (E 0.1); a cheaper row at
  // 0.5 s with F1 0.905 (E 0.095): 0.1 ≤ 1.1 × 0.095 holds. A slower, better row does not count.
  ResultRow rec = on("cosmo_pair.json", row("peak-chord", 2.0, 0.1, 1.0));
  rec.tfRes = 1024;
  rec.peakOpacity = "constant";
  rec.featF1 = 0.9;
  ResultRow cheap = rec;
  cheap.tfRes = 256;
  cheap.timeMedian = 0.5;
  cheap.featF1 = 0.905;
  ResultRow slow = rec;
  slow.ds = 0.5;
  slow.timeMedian = 4.0;
  slow.featF1 = 0.99;
  rows = {rec, cheap, slow};
  EXPECT_EQ(claimOf(evaluateClaims(rows), "H4", "feature F1").verdict, Verdict::kConfirmed);
  rows[1].featF1 = 0.95;  // E 0.05: the recommended 0.1 > 1.1 × 0.05
  const ClaimResult h4 = claimOf(evaluateClaims(rows), "H4", "feature F1");
  EXPECT_EQ(h4.verdict, Verdict::kRefuted);
  EXPECT_NE(h4.measured.find("best of 2 rows"), std::string::npos) << h4.measured;
  EXPECT_EQ(claimOf(evaluateClaims({cheap, slow}), "H4", "feature F1").verdict, Verdict::kNotMeasurable);

  // H7: chord on the analytic TF faster and no worse than DDA on the rasterised TF.
  FigureEvidence fig;
  fig.scene = "ftle_pair.json";
  fig.reference = "b";
  FigureFrameEvidence chord{"e", "peak-chord", 4.0, 2.0, false, 0.3, 0.02, {}};
  FigureFrameEvidence dda{"f", "peak-dda", 4.0, std::nullopt, true, 0.6, 0.03, {}};
  fig.frames = {chord, dda};
  EXPECT_EQ(byIdOf(evaluateClaims({}, withFigures({fig})), "H7").verdict, Verdict::kConfirmed);
  fig.frames[0].timeMedian = 0.9;   // slower and better by a third: a trade
  EXPECT_EQ(byIdOf(evaluateClaims({}, withFigures({fig})), "H7").verdict, Verdict::kNotMeasurable);
  fig.frames[0].rmseVsReference = 0.0295;  // slower, and within 5 % of DDA's error: slower at equal error
  EXPECT_EQ(byIdOf(evaluateClaims({}, withFigures({fig})), "H7").verdict, Verdict::kRefuted);
  fig.frames[0].rmseVsReference = 0.05;  // slower and worse
  EXPECT_EQ(byIdOf(evaluateClaims({}, withFigures({fig})), "H7").verdict, Verdict::kRefuted);
  EXPECT_EQ(byIdOf(evaluateClaims({}), "H7").verdict, Verdict::kNotMeasurable);

  // H16: masks of 100 pixels; Δs 2 has 50 set, Δs 1 the same plus 2 more: IoU 50/52 = 0.96.
  FigureEvidence c4;
  c4.scene = "combustion4_blocks.json";
  c4.reference = "post";
  FigureFrameEvidence coarse{"peak", "peak-chord", 1.0, 2.0, false, 1.0, 0.0, std::vector<std::uint8_t>(100, 0)};
  FigureFrameEvidence fine = coarse;
  fine.label = "peak-ds1";
  fine.ds = 1.0;
  for (int i = 0; i < 50; ++i) coarse.mask[std::size_t(i)] = fine.mask[std::size_t(i)] = 1;
  fine.mask[60] = fine.mask[61] = 1;
  c4.frames = {coarse, fine};
  ClaimResult h16 = byIdOf(evaluateClaims({}, withFigures({c4})), "H16");
  EXPECT_EQ(h16.verdict, Verdict::kConfirmed) << h16.measured;
  EXPECT_NE(h16.measured.find("0.962"), std::string::npos) << h16.measured;
  for (int i = 62; i < 66; ++i) c4.frames[1].mask[std::size_t(i)] = 1;  // 50/56 = 0.89
  EXPECT_EQ(byIdOf(evaluateClaims({}, withFigures({c4})), "H16").verdict, Verdict::kRefuted);

  // H18: postclass on ftle_pair with E = min(Δt, 1): knee at Δt 1; ν = 0.5 predicts 1/(2·0.5) = 1.
  std::vector<ResultRow> post;
  for (double dt : {0.25, 0.5, 1.0, 2.0, 4.0}) post.push_back(on("ftle_pair.json", row("postclass", dt, std::min(dt, 1.0), 1.0 / dt)));
  SceneBandwidth bw{"ftle_pair.json", 0.5, 107.0, 0.5 / 107.0, 1.0};
  EXPECT_EQ(claimOf(evaluateClaims(post, withBandwidths({bw})), "H18", "RMSE vs gt").verdict, Verdict::kConfirmed);
  bw.bandwidth = 0.05;  // predicts Δt 10: a factor 10 off the measured knee
  const ClaimResult h18 = claimOf(evaluateClaims(post, withBandwidths({bw})), "H18", "RMSE vs gt");
  EXPECT_EQ(h18.verdict, Verdict::kRefuted);
  EXPECT_NE(h18.measured.find("predicted knee Δt 10"), std::string::npos) << h18.measured;
  EXPECT_EQ(claimOf(evaluateClaims(post), "H18", "RMSE vs gt").verdict, Verdict::kNotMeasurable);
}

}  // namespace
}  // namespace peakcast::eval

namespace peakcast::eval {
namespace {

// The truth's measured order from its levels: differences halving per level are first order,
// quartering second order; the remaining error at order p is d_last / (2^p − 1).
TEST(Report, TruthConvergenceOrderAndRemainingError) {
  Json first{{"levels", Json::array({{{"dt", 0.5}, {"max_abs_diff_to_previous", nullptr}},
                                      {{"dt", 0.25}, {"max_abs_diff_to_previous", 0.08}},
                                      {{"dt", 0.125}, {"max_abs_diff_to_previous", 0.04}},
                                      {{"dt", 0.0625}, {"max_abs_diff_to_previous", 0.02}}})}};
  TruthConvergence cv = truthConvergence(first);
  ASSERT_EQ(cv.orders.size(), 2u);
  EXPECT_NEAR(cv.orders[0], 1.0, 1e-12);
  EXPECT_NEAR(cv.remaining, 0.02, 1e-12);  // d / (2 − 1)
  first["levels"][3]["max_abs_diff_to_previous"] = 0.01;  // 0.04 → 0.01: order 2
  cv = truthConvergence(first);
  EXPECT_NEAR(cv.orders[1], 2.0, 1e-12);
  EXPECT_NEAR(cv.remaining, 0.01 / 3.0, 1e-12);
  EXPECT_TRUE(std::isnan(truthConvergence(Json::object()).remaining));
}

// t(Δt) = a + b/Δt is recovered exactly from rows on that curve; fewer than 3 Δt give no fit.
TEST(Report, FixedFrameCostFitsTheInterceptOfTimeAgainstOneOverDt) {
  std::vector<ResultRow> rows;
  for (double dt : {0.5, 1.0, 2.0, 4.0}) rows.push_back(row("postclass", dt, 0.1, 0.03 + 0.2 / dt));
  rows.push_back(row("peak-chord", 1.0, 0.1, 1.0));
  rows.push_back(row("peak-chord", 2.0, 0.1, 0.6));
  const std::vector<FixedCost> f = fixedFrameCosts(rows);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].mode, "postclass");
  EXPECT_EQ(f[0].points, 4);
  EXPECT_NEAR(f[0].a, 0.03, 1e-12);
  EXPECT_NEAR(f[0].b, 0.2, 1e-12);
  EXPECT_NEAR(f[0].shareAtLargestDt, 0.03 / 0.08, 1e-9);
  EXPECT_LT(f[0].maxRelResidual, 1e-9);
}

// H9's counts from constructed masks: 10 hit pixels, 4 in the double-crossing mask; 3 differ
// inside it and 1 outside: P(double | differ) = 3/4, lift (3/4) / (1/6) = 4.5.
TEST(Ambiguity, CountsFromMasks) {
  AmbiguityMasks m;
  m.hit = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0};
  m.doubleCrossing = {1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 1, 0};
  m.differs = {1, 1, 1, 0, 1, 0, 0, 0, 0, 0, 1, 1};  // the last two are not hit: not counted
  const AmbiguityStats s = ambiguityFromMasks(m);
  EXPECT_EQ(s.pixels, 10u);
  EXPECT_EQ(s.doublePixels, 4u);
  EXPECT_EQ(s.differPixels, 4u);
  EXPECT_EQ(s.differInDouble, 3u);
  EXPECT_DOUBLE_EQ(s.shareInDouble(), 0.75);
  EXPECT_DOUBLE_EQ(s.lift(), 0.75 / (1.0 / 6.0));
  m.differs[4] = 0;  // nothing differs outside: lift +∞
  EXPECT_TRUE(std::isinf(ambiguityFromMasks(m).lift()));
  m.differs.assign(m.differs.size(), 0);  // nothing differs: neither is defined
  EXPECT_TRUE(std::isnan(ambiguityFromMasks(m).shareInDouble()));
  EXPECT_TRUE(std::isnan(ambiguityFromMasks(m).lift()));
}

// The double-crossing mask on a known geometry: the ramp f = z/63 seen along +z from z = −10
// (t = z + 10) by a 3×3 orthographic camera; tf_space axis 0 crosses ½ at z 17.5 (t 27.5), axis 1
// at z 26 (t 36). At Δt 20 both lie in the segment [20, 40]: every ray has a double crossing.
// At Δt 8 they fall in [24, 32] and [32, 40], each ≥ 4 from a segment end (so peak-separable's
// regular sample at t1 adds no opacity): no ray has one, and with one crossing per segment
// peak-separable and peak-chord agree (I17), so no pixel differs.
TEST(Ambiguity, DoubleCrossingMaskOnARamp) {
  const double f0 = 17.5 / 63.0, f1 = 26.0 / 63.0;
  const auto axis = [](double c) {
    return R"({"channel": "value", "range": [)" + test::num(c - 0.5) + ", " + test::num(c + 0.5) + "]}";
  };
  const Scene scene = test::sceneFromJson(R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [0, 0, 1], "dims": [8, 8, 64]},
    "tf_space": [)" + axis(f0) + ", " + axis(f1) + R"(],
    "transfer_function": {"type": "sup-gaussian"},
    "camera": {"projection": "orthographic", "eye": [3.5, 3.5, -10], "target": [3.5, 3.5, 0], "up": [0, 1, 0],
               "height": 1, "size": [3, 3]},
    "render": {"mode": "peak-separable", "dt": 1}})");
  AmbiguityMasks masks;
  Expected<AmbiguityStats> shared = separableAmbiguity(scene, "ramp", 20.0, {}, &masks);
  ASSERT_TRUE(shared) << shared.status().message();
  EXPECT_EQ(shared->pixels, 9u);
  EXPECT_EQ(shared->doublePixels, 9u);
  EXPECT_EQ(shared->doubleSegments, 9u);  // one such segment per ray
  EXPECT_EQ(masks.doubleCrossing.size(), 9u);
  Expected<AmbiguityStats> apart = separableAmbiguity(scene, "ramp", 8.0);
  ASSERT_TRUE(apart) << apart.status().message();
  EXPECT_EQ(apart->pixels, 9u);
  EXPECT_EQ(apart->doublePixels, 0u);
  EXPECT_EQ(apart->differPixels, 0u);
  EXPECT_EQ(apart->regularPixels, 0u);
  // At Δt 5.51 the lattice point 5 · 5.51 = 27.55 lies 0.05 past axis 0's crossing: the
  // regular sample there has a = 1 − e^{−0.99} ≈ 0.63, every ray is in the regular-sample mask
  // and none in the double-crossing one (axis 1's crossing is in [33.06, 38.57]).
  Expected<AmbiguityStats> near = separableAmbiguity(scene, "ramp", 5.51);
  ASSERT_TRUE(near) << near.status().message();
  EXPECT_EQ(near->doublePixels, 0u);
  EXPECT_EQ(near->regularPixels, 9u);
  EXPECT_EQ(near->differInRegularOnly, near->differPixels);
  // A TF that is not a sup of Gaussians over M ≥ 2 has no double crossings to find.
  Scene one = scene;
  one.tf = TransferFunction(LobesTf{});
  Expected<AmbiguityStats> bad = separableAmbiguity(one, "ramp", 20.0);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.status().message().find("sup-gaussian"), std::string::npos);
}

// H9 from constructed rows and statistics: the one-channel time ratio (≤ 1.1) and the
// concentration (P(double | differ) ≥ 0.5 and lift ≥ 2).
TEST(Claims, H9ReadsTheOneChannelTimesAndTheAmbiguity) {
  auto on = [](ResultRow r) {
    r.scene = "ftle_forward.json";
    return r;
  };
  std::vector<ResultRow> rows{on(row("peak1d", 2.0, 0.1, 1.0)), on(row("peak-separable", 2.0, 0.1, 1.05)),
                              on(row("peak1d", 4.0, 0.1, 0.5)), on(row("peak-separable", 4.0, 0.1, 0.54))};
  AmbiguityStats a;
  a.scene = "ftle_pair.json";
  a.dt = 4.0;
  a.pixels = 100;
  a.doublePixels = 10;
  a.differPixels = 8;
  a.differInDouble = 6;  // share 0.75; lift 0.6 / (2/90) = 27
  ClaimResult h9 = claimOf(evaluateClaims(rows, withAmbiguity({a})), "H9", "median frame time");
  EXPECT_EQ(h9.verdict, Verdict::kConfirmed) << h9.measured;  // 1.05, 1.08, concentrated
  EXPECT_NE(h9.measured.find("t_sep / t_peak1d 1.05"), std::string::npos) << h9.measured;
  a.differInDouble = 3;  // share 3/8 < 0.5
  EXPECT_EQ(claimOf(evaluateClaims(rows, withAmbiguity({a})), "H9", "median").verdict, Verdict::kRefuted);
  a.differInDouble = 6;
  rows[3].timeMedian = 0.6;  // 1.2 > 1.1
  EXPECT_EQ(claimOf(evaluateClaims(rows, withAmbiguity({a})), "H9", "median").verdict, Verdict::kRefuted);
  EXPECT_EQ(claimOf(evaluateClaims({}), "H9", "median").verdict, Verdict::kNotMeasurable);
}

}  // namespace
}  // namespace peakcast::eval
