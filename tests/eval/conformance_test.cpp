// The conformance suite (eval/conformance): it covers every DVR mode and TF dimension, its
// references are what peakcast renders today, peakcast's own float path conforms, and the
// check finds a perturbed pixel, traces it, and reports missing or malformed images.
#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <variant>

#include <gtest/gtest.h>

#include "eval/conformance/conformance.h"
#include "io/image_io.h"
#include "io/scene_io.h"
#include "peakcast/renderer.h"
#include "test_util.h"

namespace peakcast {
namespace {

namespace fs = std::filesystem;
using io::Json;

const std::string kSuiteDir = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance";

eval::ConformanceSuite suite() {
  Expected<eval::ConformanceSuite> s = eval::loadConformanceSuite(kSuiteDir);
  EXPECT_TRUE(s) << s.status().message();
  return s ? *s : eval::ConformanceSuite{};
}

const eval::ConformanceScene& sceneNamed(const eval::ConformanceSuite& s, const std::string& name) {
  for (const auto& c : s.scenes)
    if (c.name == name) return c;
  ADD_FAILURE() << "no scene " << name;
  return s.scenes.front();
}

std::string refPath(const eval::ConformanceSuite& s, const std::string& name) {
  return (fs::path(s.referenceDir) / (name + ".exr")).string();
}

// The TF's dimension M and its kind, for the coverage check.
std::string tfKind(const TransferFunction& tf) {
  return std::visit([](const auto& t) -> std::string {
    using T = std::decay_t<decltype(t)>;
    if constexpr (std::is_same_v<T, TextureTf>) return "texture";
    else if constexpr (std::is_same_v<T, ProductTf>) return "product";
    else if constexpr (std::is_same_v<T, SupGaussianTf>) return "sup-gaussian";
    else return "analytic";
  }, tf);
}

TEST(Conformance, SuiteCoversEveryDvrModeAndTfDimension) {
  const eval::ConformanceSuite s = suite();
  ASSERT_GE(s.scenes.size(), 12u);
  std::set<std::string> modes, kinds;
  std::set<int> dims;
  for (const auto& c : s.scenes) {
    Expected<io::LoadedScene> l = io::loadScene(c.sceneFile);
    ASSERT_TRUE(l) << l.status().message();
    modes.insert(std::string(modeName(l->scene.render.mode)));
    dims.insert(l->scene.tfSpace.dims());
    kinds.insert(tfKind(l->scene.tf));
    EXPECT_FALSE(c.covers.empty()) << c.name;
    EXPECT_LE(l->scene.camera.width * l->scene.camera.height, 128 * 128) << c.name << ": conformance images stay small";
  }
  for (const ModeInfo& m : kModes) EXPECT_TRUE(modes.count(std::string(m.name))) << "no conformance scene for mode " << m.name;
  for (int m : {1, 2, 3}) EXPECT_TRUE(dims.count(m)) << "no conformance scene with an " << m << "-D TF";
  for (const char* k : {"texture", "analytic", "product", "sup-gaussian"}) EXPECT_TRUE(kinds.count(k)) << "no " << k << " TF";
}

// The committed references are this build's double renders: same scene hash (scene file and
// volume unchanged), the manifest's pixel checksum, and the same pixels when rendered again.
TEST(Conformance, ReferencesAreTodaysDoubleRenders) {
  const eval::ConformanceSuite s = suite();
  const Json manifest = io::parseJsonFile(s.referenceDir + "/MANIFEST.json");
  ASSERT_EQ(manifest.at("precision"), "double");
  ASSERT_EQ(manifest.at("scenes").size(), s.scenes.size());
  for (const Json& m : manifest.at("scenes")) {
    const eval::ConformanceScene& c = sceneNamed(s, m.at("name").get<std::string>());
    Expected<io::LoadedScene> l = io::loadScene(c.sceneFile, Json{{"render", {{"precision", "double"}}}});
    ASSERT_TRUE(l) << l.status().message();
    EXPECT_EQ(l->hash, m.at("scene_hash").get<std::string>())
        << c.name << ": the scene changed since its reference was rendered; run eval/conformance/regenerate.sh";
    Expected<Film> ref = io::readExr(refPath(s, c.name));
    ASSERT_TRUE(ref) << ref.status().message();
    EXPECT_EQ(eval::rgbaSha256(*ref), m.at("rgba_sha256").get<std::string>()) << c.name;
    Expected<Film> film = render(l->scene);
    ASSERT_TRUE(film) << film.status().message();
    Film rounded = *film;  // as the EXR stores it
    for (double& v : rounded.rgba) v = double(float(v));
    Expected<ImageMetrics> d = computeMetrics(rounded, *ref);
    ASSERT_TRUE(d) << d.status().message();
    // Same build, same Debian libm: bit-identical; 1e-6 leaves room for a libm that rounds exp
    // or pow one ulp differently, far below any tolerance of the suite.
    EXPECT_LE(d->maxAbs, 1e-6) << c.name << ": a double render departs from its reference";
  }
}

// peakcast's float path is a conforming implementation (what a GPU or float port should reach).
TEST(Conformance, FloatPathConforms) {
  const eval::ConformanceSuite s = suite();
  test::TempDir tmp;
  eval::ConformanceRenderOptions ro;
  ro.precision = Precision::kFloat;
  ASSERT_TRUE(eval::renderConformance(s, tmp.path().string(), ro));
  Expected<std::vector<eval::ConformanceOutcome>> out = eval::checkConformance(s, tmp.path().string());
  ASSERT_TRUE(out) << out.status().message();
  ASSERT_EQ(out->size(), s.scenes.size());
  for (const auto& o : *out) {
    EXPECT_EQ(o.verdict, eval::ConformanceVerdict::kPass) << o.name << ": " << o.reason;
    ASSERT_TRUE(o.metrics);
    // Far inside the tolerance where the classification is continuous.
    if (o.tolerance.maxFractionAbove == 0.0) {
      EXPECT_LE(o.metrics->maxAbs, 1e-4) << o.name;
    }
  }
}

// A perturbed copy fails at the first perturbed pixel in row-major order, with the reference's
// trace of that pixel; missing and wrong-size images are their own verdicts.
TEST(Conformance, CheckFindsTracesAndReports) {
  const eval::ConformanceSuite s = suite();
  test::TempDir tmp;
  const std::string a = "postclass_1d_pwl_shaded", b = "postclass_2d_lobes", c = "preint_1d_table", d = "peak_chord_1d_pwl";
  Expected<Film> ref = io::readExr(refPath(s, a));
  ASSERT_TRUE(ref);
  Film bad = *ref;
  const int w = bad.width;
  bad.rgba[4 * (40 * w + 30) + 1] += 0.05;  // (30, 40)
  bad.rgba[4 * (20 * w + 50) + 0] -= 0.03;  // (50, 20): first in row-major order
  ASSERT_TRUE(io::writeExr(bad, tmp.file(a + ".exr"), {}));
  fs::copy_file(refPath(s, b), tmp.file(b + ".exr"));
  Film small = *ref;
  small.resize(8, 8);
  ASSERT_TRUE(io::writeExr(small, tmp.file(d + ".exr"), {}));
  eval::ConformanceCheckOptions opt;
  opt.only = {a, b, c, d};
  Expected<std::vector<eval::ConformanceOutcome>> out = eval::checkConformance(s, tmp.path().string(), opt);
  ASSERT_TRUE(out) << out.status().message();
  ASSERT_EQ(out->size(), 4u);
  std::map<std::string, eval::ConformanceOutcome> by;
  for (const auto& o : *out) by[o.name] = o;
  EXPECT_EQ(by[b].verdict, eval::ConformanceVerdict::kPass);
  EXPECT_EQ(by[b].metrics->maxAbs, 0.0);
  EXPECT_EQ(by[c].verdict, eval::ConformanceVerdict::kMissing);
  EXPECT_EQ(by[d].verdict, eval::ConformanceVerdict::kUnreadable);
  EXPECT_NE(by[d].reason.find("8x8"), std::string::npos) << by[d].reason;
  const eval::ConformanceOutcome& f = by[a];
  ASSERT_EQ(f.verdict, eval::ConformanceVerdict::kFail);
  // The scene's tolerance allows no pixel above 4e-3.
  EXPECT_EQ(f.tolerance.maxFractionAbove, 0.0);
  EXPECT_EQ(f.metrics->pixelsAbove, 2u);
  ASSERT_TRUE(f.pixel);
  EXPECT_EQ((*f.pixel)[0], 50);
  EXPECT_EQ((*f.pixel)[1], 20);
  EXPECT_NEAR(f.referenceRgba[0] - f.testRgba[0], 0.03, 1e-6);
  ASSERT_FALSE(f.probe.is_null());
  EXPECT_EQ(f.probe.at("pixel"), Json::array({50, 20}));
  EXPECT_EQ(f.probe.at("precision"), "double");
  // The trace's result is the reference pixel (float-rounded in the EXR).
  for (int k = 0; k < 4; ++k)
    EXPECT_NEAR(f.probe.at("result").at("rgba")[k].get<double>(), f.referenceRgba[k], 1e-6) << k;
  EXPECT_FALSE(f.probe.at("segments").empty());
  const std::string md = eval::conformanceReportMarkdown(s, tmp.path().string(), *out);
  EXPECT_NE(md.find("1 of 4 scenes pass"), std::string::npos) << md;
  EXPECT_NE(md.find("First failing pixel (50, 20)"), std::string::npos) << md;
  const Json j = eval::conformanceReportJson(s, tmp.path().string(), *out);
  EXPECT_EQ(j.at("passed"), 1);
}

// The exported scenes (volume as raw+JSON files) render exactly the references.
TEST(Conformance, ExportedScenesRenderTheReferences) {
  const eval::ConformanceSuite s = suite();
  test::TempDir tmp;
  ASSERT_TRUE(eval::exportConformance(s, tmp.path().string()));
  for (const auto& c : s.scenes) {
    Expected<io::LoadedScene> l = io::loadScene(tmp.file(c.name + ".json"), Json{{"render", {{"precision", "double"}}}});
    ASSERT_TRUE(l) << l.status().message();
    const Json expected{{"file", c.name + ".volume.json"}};
    EXPECT_EQ(io::parseJsonFile(tmp.file(c.name + ".json")).at("volume"), expected);
    Expected<Film> film = render(l->scene);
    ASSERT_TRUE(film) << film.status().message();
    Expected<Film> ref = io::readExr(refPath(s, c.name));
    ASSERT_TRUE(ref);
    Film rounded = *film;
    for (double& v : rounded.rgba) v = double(float(v));
    EXPECT_EQ(rounded.rgba, ref->rgba) << c.name;
    // NAME.basis.json: the same camera as its basis, bit for bit the same image (doubles).
    Expected<io::LoadedScene> b = io::loadScene(tmp.file(c.name + ".basis.json"), Json{{"render", {{"precision", "double"}}}});
    ASSERT_TRUE(b) << b.status().message();
    ASSERT_TRUE(b->scene.camera.givenBasis.has_value());
    Expected<Film> viaBasis = render(b->scene);
    ASSERT_TRUE(viaBasis) << viaBasis.status().message();
    EXPECT_EQ(viaBasis->rgba, film->rgba) << c.name;
    EXPECT_EQ(viaBasis->depth, film->depth) << c.name;
  }
}

std::string writeSuite(const test::TempDir& tmp, const std::string& scenes, const std::string& extra = "") {
  fs::create_directories(tmp.path() / "scenes");
  fs::copy_file(kSuiteDir + "/scenes/peak1d_pwl.json", tmp.path() / "scenes/a.json", fs::copy_options::overwrite_existing);
  test::writeText(tmp.file("suite.json"), "{\"peakcast_conformance\": 1, " + extra + "\"scenes\": " + scenes + "}");
  return tmp.path().string();
}

TEST(Conformance, BadSuitesAreRefusedNamingTheField) {
  struct Case {
    std::string scenes, extra, expect;
  };
  const Case cases[] = {
      {"[{\"name\": \"a\", \"scene\": \"scenes/a.json\"}, {\"name\": \"a\", \"scene\": \"scenes/a.json\"}]", "",
       "scenes[1].name: 'a' is listed twice"},
      {"[{\"name\": \"../x\", \"scene\": \"scenes/a.json\"}]", "", "scenes[0].name"},
      {"[{\"name\": \"a\", \"scene\": \"scenes/nope.json\"}]", "", "scenes[0].scene"},
      {"[{\"name\": \"a\", \"scene\": \"scenes/a.json\", \"tolerance\": {\"max_rmse\": -1}}]", "", "max_rmse"},
      {"[{\"name\": \"a\", \"scene\": \"scenes/a.json\", \"colour\": 1}]", "", "colour"},
      {"[]", "", "scenes"},
      {"[{\"name\": \"a\", \"scene\": \"scenes/a.json\"}]", "\"tolerance\": {\"max_fraction_above\": 2}, ",
       "max_fraction_above"},
  };
  for (const Case& c : cases) {
    test::TempDir tmp;
    Expected<eval::ConformanceSuite> s = eval::loadConformanceSuite(writeSuite(tmp, c.scenes, c.extra));
    ASSERT_FALSE(s) << c.scenes;
    EXPECT_EQ(s.status().exitCode(), 2);
    EXPECT_NE(s.status().message().find(c.expect), std::string::npos) << s.status().message();
    EXPECT_NE(s.status().message().find("suite.json"), std::string::npos) << s.status().message();
  }
}

// The command line: exit 0 / 1 / 2, the report directory, the trace file.
TEST(Conformance, CommandLine) {
  test::TempDir tmp;
  const std::string dir = tmp.file("impl"), rep = tmp.file("report");
  fs::create_directories(dir);
  const eval::ConformanceSuite s = suite();
  fs::copy_file(refPath(s, "postclass_2d_lobes"), dir + "/postclass_2d_lobes.exr");
  test::CliResult r = test::runCli("conformance check " + dir + " --only postclass_2d_lobes -q");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  Expected<Film> ref = io::readExr(refPath(s, "preclass_1d_pwl"));
  ASSERT_TRUE(ref);
  Film bad = *ref;
  bad.rgba[4 * 5 + 2] = 0.9;  // pixel (5, 0); the reference there is background (0)
  ASSERT_TRUE(io::writeExr(bad, dir + "/preclass_1d_pwl.exr", {}));
  r = test::runCli("conformance check " + dir + " --only postclass_2d_lobes,preclass_1d_pwl -o " + rep);
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("First failing pixel (5, 0)"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(rep + "/report.md"));
  EXPECT_TRUE(fs::exists(rep + "/report.json"));
  EXPECT_TRUE(fs::exists(rep + "/traces/preclass_1d_pwl_5_0.json"));
  EXPECT_TRUE(fs::exists(rep + "/preclass_1d_pwl_error.png"));
  r = test::runCli("conformance check " + dir + " --only no_such_scene");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("no_such_scene"), std::string::npos) << r.output;
  r = test::runCli("conformance check " + tmp.file("absent"));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  r = test::runCli("conformance render " + tmp.file("out") + " --only peak_wu_1d_nearest --precision float -q");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(fs::exists(tmp.file("out/peak_wu_1d_nearest.exr")));
  EXPECT_EQ(io::parseJsonFile(tmp.file("out/MANIFEST.json")).at("precision"), "float");
}

}  // namespace
}  // namespace peakcast
