// Paper figures (eval/sweep/figure.h): every frame of a scene's "figure" block rendered as the
// scene with the frame's patch, the table, the reference, the panel layout, and the errors.
#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include "eval/sweep/figure.h"
#include "io/image_io.h"
#include "io/scene_io.h"
#include "peakcast/renderer.h"
#include "test_util.h"

namespace peakcast::eval {
namespace {

namespace fs = std::filesystem;
using io::Json;

// A 16³ sphere field, a soft 1-D TF, 32×32 pixels; `figure` is spliced in.
std::string sceneText(const std::string& figure) {
  return std::string(R"({"peakcast": 1,)") + (figure.empty() ? "" : "\"figure\": " + figure + ",") + R"(
  "volume": {"generator": "sphere", "dims": [16, 16, 16], "centre": [7.5, 7.5, 7.5]},
  "tf_space": [{"channel": "value", "range": [0, 1]}],
  "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.4], "sigma": [0.06], "height": 0.5, "color": [1, 0.6, 0.2]}]},
  "camera": {"eye": [40, 30, 25], "target": [7.5, 7.5, 7.5], "up": [0, 0, 1], "fov_deg": 30, "size": [32, 32]},
  "render": {"mode": "postclass"}})";
}

// Frame c's patch changes the background, so its image differs from a plain render of its mode.
const char* kFigure = R"({"paper": "Fig. T", "hypotheses": ["H1"], "notes": "test", "frames": [
  {"label": "a", "mode": "postclass", "dt": 0.5},
  {"label": "b", "mode": "postclass", "dt": 2.0, "paper_fps": 40},
  {"label": "c", "mode": "peak-chord", "dt": 2.0, "ds": 2.0, "patch": {"render": {"background": [0.1, 0.2, 0.3]}}}]})";

std::vector<std::vector<std::string>> readCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(test::readText(path));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    rows.push_back(cells);
  }
  return rows;
}

std::array<int, 2> imageSize(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return {-1, -1};
  const std::array<int, 2> s{in->spec().width, in->spec().height};
  in->close();
  return s;
}

FigureOptions fastOptions() {
  FigureOptions o;
  o.repeats = 2;
  o.warmup = 0;
  return o;
}

// One run, shared by the tests that read its outputs (the renders are the test's cost).
class FigureRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    test::writeText(dir_->file("scene.json"), sceneText(kFigure));
    result_ = new Expected<FigureResult>(renderFigure(dir_->file("scene.json"), dir_->file("out"), fastOptions()));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete dir_;
  }
  static test::TempDir* dir_;
  static Expected<FigureResult>* result_;
};
test::TempDir* FigureRun::dir_ = nullptr;
Expected<FigureResult>* FigureRun::result_ = nullptr;

TEST_F(FigureRun, TableHasOneRowPerFrameWithItsModeAndDt) {
  ASSERT_TRUE(result_->hasValue()) << result_->status().message();
  const auto rows = readCsv(dir_->file("out/frames.csv"));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"label", "mode", "dt", "ds", "tf_res", "width", "height", "time_median_s",
                                               "time_min_s", "repeats", "fps", "paper_fps", "rmse_vs_reference", "image"}));
  const std::vector<std::vector<std::string>> want{{"a", "postclass", "0.5", ""}, {"b", "postclass", "2", ""},
                                                   {"c", "peak-chord", "2", "2"}};
  for (std::size_t i = 0; i < 3; ++i) {
    ASSERT_EQ(rows[i + 1].size(), 14u);
    for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(rows[i + 1][k], want[i][k]) << "row " << i << " column " << k;
    EXPECT_EQ(rows[i + 1][5], "32");
    EXPECT_EQ(rows[i + 1][9], "2");  // repeats
    EXPECT_EQ(rows[i + 1][13], want[i][0] + ".png");
    const FigureFrame& f = (*result_)->frames[i];
    ASSERT_EQ(f.times.size(), 2u);
    EXPECT_EQ(f.timeMin, std::min(f.times[0], f.times[1]));
    EXPECT_DOUBLE_EQ(f.timeMedian, 0.5 * (f.times[0] + f.times[1]));
    EXPECT_DOUBLE_EQ(f.fps, 1.0 / f.timeMedian);
  }
  EXPECT_EQ(rows[2][11], "40");
  EXPECT_EQ(rows[1][11], "");
  const Json record = Json::parse(test::readText(dir_->file("out/figure.json")));
  EXPECT_EQ(record["paper"], "Fig. T");
  EXPECT_EQ(record["frames"].size(), 3u);
  EXPECT_EQ(record["reference"]["label"], "a");
  EXPECT_EQ(record["options"]["repeats"], 2);
}

TEST_F(FigureRun, EveryImageHasTheFrameSize) {
  ASSERT_TRUE(result_->hasValue()) << result_->status().message();
  for (const char* label : {"a", "b", "c"}) {
    EXPECT_EQ(imageSize(dir_->file(std::string("out/") + label + ".png")), (std::array<int, 2>{32, 32})) << label;
    EXPECT_EQ(imageSize(dir_->file(std::string("out/") + label + ".exr")), (std::array<int, 2>{32, 32})) << label;
    // 32 / zoom 4 = 8 pixels, enlarged 4×.
    EXPECT_EQ(imageSize(dir_->file(std::string("out/") + label + "_crop.png")), (std::array<int, 2>{32, 32})) << label;
  }
  EXPECT_EQ(imageSize(dir_->file("out/tf.png")), (std::array<int, 2>{32, 32}));
  EXPECT_EQ((*result_)->cropRect[2], 8);
  EXPECT_EQ((*result_)->cropRect[3], 8);
  // The reference first, then the peak-mode frame, then the rest.
  EXPECT_EQ((*result_)->cropOrder, (std::vector<int>{0, 2, 1}));
}

// Each EXR is the render of the scene with the frame's patch and mode, bit for bit.
TEST_F(FigureRun, FrameExrEqualsADirectRender) {
  ASSERT_TRUE(result_->hasValue()) << result_->status().message();
  const std::vector<std::pair<std::string, Json>> frames{
      {"a", Json{{"render", {{"mode", "postclass"}, {"dt", 0.5}}}}},
      {"b", Json{{"render", {{"mode", "postclass"}, {"dt", 2.0}}}}},
      {"c", Json{{"render", {{"mode", "peak-chord"}, {"dt", 2.0}, {"ds", 2.0}, {"background", {0.1, 0.2, 0.3}}}}}}};
  for (const auto& [label, patch] : frames) {
    Expected<io::LoadedScene> loaded = io::loadScene(dir_->file("scene.json"), patch);
    ASSERT_TRUE(loaded.hasValue()) << loaded.status().message();
    Expected<Film> film = render(loaded->scene);
    ASSERT_TRUE(film.hasValue()) << film.status().message();
    const std::string direct = dir_->file("direct_" + label + ".exr");
    ASSERT_TRUE(io::writeExr(*film, direct, {}).isOk());
    Expected<Film> a = io::readExr(direct), b = io::readExr(dir_->file("out/" + label + ".exr"));
    ASSERT_TRUE(a.hasValue() && b.hasValue());
    EXPECT_EQ(test::filmBitDifferences(*a, *b), 0) << label;
  }
  // Frame c's patch took effect: its background differs from b's.
  Expected<Film> b = io::readExr(dir_->file("out/b.exr")), c = io::readExr(dir_->file("out/c.exr"));
  ASSERT_TRUE(b.hasValue() && c.hasValue());
  EXPECT_EQ(b->rgba[0], 0.0);
  EXPECT_FLOAT_EQ(float(c->rgba[2]), 0.3f);
}

TEST_F(FigureRun, ReferenceIsTheFinestPostclassFrame) {
  ASSERT_TRUE(result_->hasValue()) << result_->status().message();
  const FigureResult& r = **result_;
  EXPECT_EQ(r.reference, 0);
  EXPECT_EQ(r.frames[0].rmseVsReference, 0.0);
  EXPECT_GT(r.frames[1].rmseVsReference, 0.0);
  EXPECT_GT(r.frames[2].rmseVsReference, 0.0);
  const auto rows = readCsv(dir_->file("out/frames.csv"));
  EXPECT_EQ(rows[1][12], "0");
  EXPECT_GT(std::stod(rows[2][12]), 0.0);
  EXPECT_GE(r.heatScale, r.frames[2].maxAbsVsReference);
  for (const char* label : {"a", "b", "c"}) EXPECT_TRUE(fs::exists(dir_->file(std::string("out/") + label + "_diff.png")));
}

// figure.png is writeMosaic's grid of the three frames and the TF tile: one row of four
// 128-px cells (32 px enlarged 4×), each as wide as its widest label, and two label lines.
TEST_F(FigureRun, PanelSizeIsTheLayouts) {
  ASSERT_TRUE(result_->hasValue()) << result_->status().message();
  const FigureResult& r = **result_;
  ASSERT_EQ(r.panelLabels.size(), 4u);
  EXPECT_EQ(r.panelColumns, 4);
  EXPECT_EQ(r.panelLabels[0].substr(0, r.panelLabels[0].find('\n')), "(a) postclass dt 0.5");
  EXPECT_NE(r.panelLabels[1].find("(paper: 40 fps)"), std::string::npos);
  EXPECT_EQ(r.panelLabels[2].substr(0, r.panelLabels[2].find('\n')), "(c) peak-chord dt 2 ds 2");
  int labelW = 0;
  for (const std::string& l : r.panelLabels)
    labelW = std::max(labelW, OIIO::ImageBufAlgo::text_size(l, 13, "DejaVuSans").width());
  const int pad = 4, tile = 128, labelH = 2 * (13 + 3) + pad;
  const int cellW = std::max(tile, labelW) + 2 * pad, cellH = tile + labelH;
  EXPECT_EQ(imageSize(r.panel), (std::array<int, 2>{4 * cellW + pad, cellH + pad}));
  EXPECT_TRUE(fs::exists(r.crops));
  EXPECT_TRUE(fs::exists(r.diffs));
}

TEST(Figure, SceneWithoutFigureFailsWithExit2AndWritesNothing) {
  test::TempDir dir;
  test::writeText(dir.file("plain.json"), sceneText(""));
  fs::create_directories(dir.path() / "out");
  const test::CliResult r = test::runCli("figure " + dir.file("plain.json") + " -o " + dir.file("out"));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("plain.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"figure\""), std::string::npos) << r.output;
  EXPECT_EQ(test::countFiles(dir.path() / "out"), 0);
}

// A frame whose patch breaks the scene: bad input naming the frame and the field; nothing is
// written, not even the frames before it.
TEST(Figure, BrokenFrameNamesItsLabelAndField) {
  test::TempDir dir;
  test::writeText(dir.file("scene.json"), sceneText(R"({"paper": "Fig. T", "frames": [
    {"label": "ok", "mode": "postclass", "dt": 2.0},
    {"label": "broken", "mode": "postclass", "dt": 2.0, "patch": {"camera": {"fov_deg": 500}}}]})"));
  fs::create_directories(dir.path() / "out");
  Expected<FigureResult> r = renderFigure(dir.file("scene.json"), dir.file("out"), fastOptions());
  ASSERT_FALSE(r.hasValue());
  EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(r.status().message().find("'broken'"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("fov_deg"), std::string::npos) << r.status().message();
  EXPECT_EQ(test::countFiles(dir.path() / "out"), 0);
}

// Labels name files: two frames whose outputs would collide are refused before any render.
TEST(Figure, CollidingLabelsAreRefused) {
  test::TempDir dir;
  test::writeText(dir.file("scene.json"), sceneText(R"({"paper": "Fig. T", "frames": [
    {"label": "a", "mode": "postclass"}, {"label": "a_diff", "mode": "postclass"}]})"));
  Expected<FigureResult> r = renderFigure(dir.file("scene.json"), dir.file("out"), fastOptions());
  ASSERT_FALSE(r.hasValue());
  EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(r.status().message().find("a_diff.png"), std::string::npos) << r.status().message();
  EXPECT_FALSE(fs::exists(dir.file("out")));
}

}  // namespace
}  // namespace peakcast::eval
