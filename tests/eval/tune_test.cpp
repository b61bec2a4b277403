// `peakcast tune` (#23 item 2): the search's answer against the one a dense scan gives.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "eval/sweep/ground_truth.h"
#include "eval/sweep/tune.h"
#include "io/scene_io.h"
#include "peakcast/metrics.h"
#include "peakcast/renderer.h"
#include "test_util.h"

namespace peakcast {
namespace {

std::string smallScene() { return std::string(test::sourceDir()) + "/eval/scenes/ftle_pair_small.json"; }

double rmseAt(const std::string& scene, double dt, const Film& truth) {
  io::Json patch{{"camera", {{"size", {40, 40}}}}, {"render", {{"mode", "postclass"}, {"dt", dt}}}};
  Expected<io::LoadedScene> l = io::loadScene(scene, patch);
  EXPECT_TRUE(l) << l.status().message();
  Expected<Film> f = render(l->scene);
  EXPECT_TRUE(f);
  Expected<ImageMetrics> m = computeMetrics(*f, truth);
  EXPECT_TRUE(m);
  return m->rmse;
}

eval::TuneOptions baseOptions(const test::TempDir& dir) {
  eval::TuneOptions o;
  o.scene = smallScene();
  o.modes = {"postclass"};
  o.dtFactors = {4.0, 2.0, 1.0, 0.5, 0.25};
  o.bisections = 5;
  o.repeats = 1;
  o.warmup = 0;
  o.size = std::array<int, 2>{40, 40};
  o.groundTruth.bound = 1e-4;
  o.outDir = dir.file("tune");
  return o;
}

TEST(Tune, FindsTheLargestDtMeetingAnRmseBudgetToTheBisectionsResolution) {
  test::TempDir dir;
  eval::TuneOptions o = baseOptions(dir);
  // The known answer: the truth tune uses, and a budget between two coarse grid points.
  eval::GroundTruthOptions g = o.groundTruth;
  g.cacheDir = dir.file("tune/gt_cache");
  Expected<io::LoadedScene> base = io::loadScene(o.scene, io::Json{{"camera", {{"size", {40, 40}}}}});
  ASSERT_TRUE(base);
  const double dt0 = base->scene.render.dt;
  Expected<eval::GroundTruth> gt =
      eval::groundTruth(o.scene, io::Json{{"camera", {{"size", {40, 40}}}}}, dt0 * 0.25, g, 0, nullptr);
  ASSERT_TRUE(gt) << gt.status().message();
  const double hi = rmseAt(o.scene, dt0, gt->image), lo = rmseAt(o.scene, dt0 * 0.5, gt->image);
  ASSERT_LT(lo, hi) << "the error must fall with dt on this scene";
  o.budget = *eval::parseTuneBudget("rmse<=" + std::to_string(0.5 * (lo + hi)));
  Expected<eval::TuneResult> r = eval::runTune(o, nullptr);
  ASSERT_TRUE(r) << r.status().message();
  ASSERT_EQ(r->families.size(), 1u);
  const eval::TuneFamily& fam = r->families[0];
  EXPECT_TRUE(fam.monotone);
  EXPECT_TRUE(fam.bisected);
  ASSERT_TRUE(fam.best);
  const double dtBest = r->rows[*fam.best].dt;
  EXPECT_GT(dtBest, dt0 * 0.5);
  EXPECT_LT(dtBest, dt0);
  // The answer meets the budget, and one bisection step (2^(1/32)) larger does not.
  EXPECT_TRUE(o.budget.met(rmseAt(o.scene, dtBest, gt->image)));
  EXPECT_FALSE(o.budget.met(rmseAt(o.scene, dtBest * std::pow(2.0, 1.0 / 32.0) * 1.001, gt->image)));
  ASSERT_TRUE(r->winner);
  EXPECT_TRUE(r->rows[*r->winner].meets);
  EXPECT_TRUE(std::filesystem::exists(dir.file("tune/best_scene.json")));
  // best_scene.json renders as the winner's options (its paths made absolute).
  Expected<io::LoadedScene> best = io::loadScene(dir.file("tune/best_scene.json"), io::Json{{"camera", {{"size", {40, 40}}}}});
  ASSERT_TRUE(best) << best.status().message();
  EXPECT_EQ(best->scene.render.dt, r->rows[*r->winner].dt);

  // Resumed: every row comes from tune.csv, the same answer.
  const std::size_t rows = r->rows.size();
  const std::string csvBefore = test::readText(dir.file("tune/tune.csv"));
  Expected<eval::TuneResult> again = eval::runTune(o, nullptr);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->rows.size(), rows);
  ASSERT_TRUE(again->families[0].best);
  EXPECT_EQ(again->rows[*again->families[0].best].dt, dtBest);
  EXPECT_EQ(test::readText(dir.file("tune/tune.csv")), csvBefore) << "nothing rendered again";
  // A damaged row (numbers that are not) is rendered again, never a crash.
  { std::ofstream(dir.file("tune/tune.csv"), std::ios::app) << "rmse postclass dt=9,postclass,postclass,x,,,,y,z,grid\n"; }
  Expected<eval::TuneResult> damaged = eval::runTune(o, nullptr);
  ASSERT_TRUE(damaged) << damaged.status().message();
  EXPECT_EQ(damaged->rows[*damaged->families[0].best].dt, dtBest);
}

TEST(Tune, AFeatureBudgetIsJudgedAgainstTheFeatureTruthAndImpossibleBudgetsSaySo) {
  test::TempDir dir;
  eval::TuneOptions o = baseOptions(dir);
  o.modes = {"postclass", "peak-chord"};
  o.ds = {2.0};
  o.peakOpacity = {"constant"};
  o.bisections = 2;
  o.budget = *eval::parseTuneBudget("f1>=0.5");
  Expected<eval::TuneResult> r = eval::runTune(o, nullptr);
  ASSERT_TRUE(r) << r.status().message();
  ASSERT_TRUE(r->winner);
  EXPECT_GE(r->rows[*r->winner].value, 0.5);
  for (const eval::TuneRow& row : r->rows) {
    EXPECT_GE(row.value, 0.0);
    EXPECT_LE(row.value, 1.0);
  }
  // Nothing reaches rmse 0: no winner, said so.
  eval::TuneOptions none = baseOptions(dir);
  none.outDir = dir.file("none");
  none.bisections = 0;
  none.budget = *eval::parseTuneBudget("rmse<=0");
  Expected<eval::TuneResult> n = eval::runTune(none, nullptr);
  ASSERT_TRUE(n);
  EXPECT_FALSE(n->winner);
  EXPECT_NE(n->report.find("No configuration met the budget"), std::string::npos);
}

TEST(Tune, BadBudgetsNameTheFlag) {
  for (const char* b : {"rmse", "rmse<0.1", "nope<=1", "rmse<=x", "f1>=", "rmse<=nan"}) {
    Expected<eval::TuneBudget> r = eval::parseTuneBudget(b);
    ASSERT_FALSE(r) << b;
    EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
    EXPECT_NE(r.status().message().find("--budget"), std::string::npos) << r.status().message();
  }
  const test::CliResult c = test::runCli("tune " + smallScene() + " --budget 'ssim>=x'");
  EXPECT_EQ(c.exitCode, 2) << c.output;
}

}  // namespace
}  // namespace peakcast
