// Joint histograms of two TF-space axes (src/io/histogram.h) and `peakcast histogram`: raw
// counts, TF-image coordinates and orientation (bottom row = texel 0 of axis B), a histogram
// image used back as an image TF, axis names, default resolutions and CLI errors.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "io/histogram.h"
#include "io/image_io.h"
#include "core/json_reader.h"
#include "io/scene_io.h"
#include "peakcast/scene.h"
#include "test_util.h"
#include "volume/sampler.h"

namespace peakcast {
namespace {

namespace fs = std::filesystem;
using io::Json;
using test::countFiles;
using test::runCli;
using test::TempDir;
using test::writeText;

std::string quote(const std::string& s) { return "'" + s + "'"; }

/// Value × inverse gradient magnitude on a small Marschner–Lobb grid (§11.3).
Json mlScene(const Json& tf = Json()) {
  Json j = Json::parse(R"({
    "peakcast": 1,
    "volume": {"generator": "marschner-lobb", "dims": [17, 15, 13]},
    "tf_space": [{"channel": "value"}, {"inverse_gradient_magnitude_of": "value"}],
    "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.5, 0.5], "sigma": [0.1, 0.1]}]},
    "camera": {"eye": [50, 40, 30], "size": [8, 8]}
  })");
  if (!tf.is_null()) j["transfer_function"] = tf;
  return j;
}

/// A W0 × W1 texture TF of grey texels with alpha 0.5.
Json textureTf(int w0, int w1) {
  std::vector<double> rgba;
  for (int k = 0; k < w0 * w1; ++k) rgba.insert(rgba.end(), {1.0, 1.0, 1.0, 0.5});
  return Json{{"type", "texture"}, {"resolution", {w0, w1}}, {"rgba", rgba}};
}

io::LoadedScene loadOk(const Json& j, const std::string& baseDir = "") {
  Expected<io::LoadedScene> r = io::loadSceneText(j.dump(2), "scene.json", baseDir);
  EXPECT_TRUE(r) << r.status().message();
  return r.value();
}

/// RGBA pixels of an image as stored (never premultiplied on read), top row first.
std::vector<float> readPixels(const std::string& path, int& w, int& h) {
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  EXPECT_TRUE(in) << path;
  w = in->spec().width;
  h = in->spec().height;
  EXPECT_EQ(in->spec().nchannels, 4);
  std::vector<float> px(std::size_t(w) * h * 4);
  EXPECT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, px.data()));
  return px;
}

/// A volume whose nodes all sit at TF point (0.35, 0.25): two constant grid channels with
/// explicit ranges [0, 1].
Scene constantScene() {
  auto v = std::make_shared<Volume>();
  v->dims = {3, 4, 5};
  for (const auto& [name, value] : {std::pair{"a", 0.35f}, std::pair{"b", 0.25f}}) {
    Channel c;
    c.name = name;
    c.data.assign(v->nodeCount(), value);
    sanitizeChannel(c);
    v->channels.push_back(c);
  }
  Scene s;
  s.volume = v;
  for (int m = 0; m < 2; ++m) {
    TfAxis a;
    a.channel = v->channels[m].name;
    a.channelIndex = m;
    a.lo = 0.0;
    a.hi = 1.0;
    a.rangeFromData = false;
    s.tfSpace.axes.push_back(a);
  }
  return s;
}

TEST(HistogramCounts, SumToTheNodeCount) {
  const io::LoadedScene s = loadOk(mlScene());
  Expected<io::JointHistogram> h = io::computeJointHistogram(s.scene, 0, 1, {32, 16});
  ASSERT_TRUE(h) << h.status().message();
  EXPECT_EQ(h->counts.size(), 32u * 16u);
  const std::uint64_t sum = std::accumulate(h->counts.begin(), h->counts.end(), std::uint64_t(0));
  EXPECT_EQ(sum, s.scene.volume->nodeCount());
  EXPECT_EQ(h->total, s.scene.volume->nodeCount());
  EXPECT_EQ(h->maxCount, *std::max_element(h->counts.begin(), h->counts.end()));
  EXPECT_GT(std::count_if(h->counts.begin(), h->counts.end(), [](std::uint64_t c) { return c > 0; }), 20);

  // Log scaling: 0 ↔ 0, the fullest bin ↔ 1, monotone in between.
  const std::vector<float> v = h->logScaled();
  for (std::size_t k = 0; k < v.size(); ++k) {
    EXPECT_GE(v[k], 0.0f);
    EXPECT_LE(v[k], 1.0f);
    EXPECT_EQ(v[k] == 0.0f, h->counts[k] == 0);
    EXPECT_FLOAT_EQ(v[k], float(std::log1p(double(h->counts[k])) / std::log1p(double(h->maxCount))));
    if (h->counts[k] == h->maxCount) {
      EXPECT_EQ(v[k], 1.0f);
    }
  }

  // Every node is counted in the bin of its own TF-space point.
  const Volume& vol = *s.scene.volume;
  const TfSpaceSampler sampler(vol, s.scene.tfSpace);
  std::vector<std::uint64_t> byHand(h->counts.size(), 0);
  for (int k = 0; k < vol.dims.z; ++k)
    for (int j = 0; j < vol.dims.y; ++j)
      for (int i = 0; i < vol.dims.x; ++i) {
        double u[kMaxTfDims];
        sampler.eval(Vec3<double>::from(vol.origin + glm::dvec3(i, j, k) * vol.spacing), u);
        ++byHand[io::histogramBin(u[1], 16) * 32 + io::histogramBin(u[0], 32)];
      }
  EXPECT_EQ(byHand, h->counts);

  // Swapping the axes transposes the counts.
  Expected<io::JointHistogram> t = io::computeJointHistogram(s.scene, 1, 0, {16, 32});
  ASSERT_TRUE(t);
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 32; ++i) EXPECT_EQ(t->count(j, i), h->count(i, j));
}

TEST(HistogramCounts, BinsFollowTheTextureTexels) {
  EXPECT_EQ(io::histogramBin(0.0, 10), 0);
  EXPECT_EQ(io::histogramBin(0.0999, 10), 0);
  EXPECT_EQ(io::histogramBin(0.1, 10), 1);
  EXPECT_EQ(io::histogramBin(0.35, 10), 3);
  EXPECT_EQ(io::histogramBin(1.0, 10), 9);  // u = 1 in the last texel
  EXPECT_EQ(io::histogramBin(0.5, 1), 0);
}

TEST(HistogramImage, AllNodesAtOneTfPointLandInOnePixelWithTheRowFlipped) {
  const Scene s = constantScene();
  Expected<io::JointHistogram> h = io::computeJointHistogram(s, 0, 1, {10, 5});
  ASSERT_TRUE(h) << h.status().message();
  // u = (0.35, 0.25): texel 3 of 10 on axis A, texel 1 of 5 on axis B.
  EXPECT_EQ(h->count(3, 1), s.volume->nodeCount());
  EXPECT_EQ(h->maxCount, s.volume->nodeCount());

  TempDir dir;
  for (const std::string ext : {".exr", ".png"}) {
    const std::string path = dir.file("h" + ext);
    ASSERT_TRUE(io::writeHistogramImage(*h, path));
    int w = 0, hgt = 0;
    const std::vector<float> px = readPixels(path, w, hgt);
    ASSERT_EQ(w, 10);
    ASSERT_EQ(hgt, 5);
    // Bin j of axis B is image row H − 1 − j counted from the top: row 3.
    for (int row = 0; row < hgt; ++row)
      for (int col = 0; col < w; ++col)
        for (int c = 0; c < 4; ++c)
          EXPECT_EQ(px[4 * (row * w + col) + c], (row == 3 && col == 3) ? 1.0f : 0.0f)
              << ext << " row " << row << " col " << col << " channel " << c;
    // And the TF-image reader maps it back to texel (3, 1).
    Expected<io::TfImage> tf = io::readTfImage(path, "test");
    ASSERT_TRUE(tf) << tf.status().message();
    EXPECT_EQ(tf->dims, 2);
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 10; ++i)
        EXPECT_EQ(tf->rgba[4 * (j * 10 + i) + 3], (i == 3 && j == 1) ? 1.0f : 0.0f) << ext << " " << i << " " << j;
  }
  EXPECT_FALSE(io::writeHistogramImage(*h, dir.file("h.tif")));
}

TEST(HistogramImage, AffineRampFillsOneRowOfInverseGradient) {
  // §11.3: for an affine field u1 = 1 − ĝ is constant; here g = g_norm, so u1 = 0 everywhere:
  // every count lies in texel 0 of axis B, the bottom image row.
  Json j = Json::parse(R"({
    "peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [1, 0.5, 0], "dims": [12, 10, 6]},
    "tf_space": [{"channel": "value"}, {"inverse_gradient_magnitude_of": "value"}],
    "camera": {"eye": [40, 30, 20], "size": [4, 4]}
  })");
  j["transfer_function"] = textureTf(8, 6);
  const io::LoadedScene s = loadOk(j);
  const std::array<int, 2> res = io::defaultHistogramResolution(s.scene, 0, 1);
  ASSERT_EQ(res, (std::array<int, 2>{8, 6}));
  Expected<io::JointHistogram> h = io::computeJointHistogram(s.scene, 0, 1, res);
  ASSERT_TRUE(h);
  std::uint64_t bottom = 0;
  for (int i = 0; i < 8; ++i) {
    bottom += h->count(i, 0);
    EXPECT_GT(h->count(i, 0), 0u) << i;  // the value axis spreads over every column
  }
  EXPECT_EQ(bottom, s.scene.volume->nodeCount());
  TempDir dir;
  ASSERT_TRUE(io::writeHistogramImage(*h, dir.file("r.exr")));
  int w = 0, hgt = 0;
  const std::vector<float> px = readPixels(dir.file("r.exr"), w, hgt);
  for (int row = 0; row < hgt; ++row)
    for (int col = 0; col < w; ++col) EXPECT_EQ(px[4 * (row * w + col) + 3] > 0.0f, row == hgt - 1) << row << " " << col;
}

TEST(HistogramAxes, IndicesAndChannelNames) {
  const io::LoadedScene s = loadOk(mlScene());
  const TfSpace& ts = s.scene.tfSpace;
  EXPECT_EQ(*io::resolveHistogramAxis(ts, "0", "--axes"), 0);
  EXPECT_EQ(*io::resolveHistogramAxis(ts, "1", "--axes"), 1);
  EXPECT_EQ(*io::resolveHistogramAxis(ts, "value", "--axes"), 0);  // the plain channel axis wins
  EXPECT_FALSE(io::resolveHistogramAxis(ts, "2", "--axes"));
  EXPECT_FALSE(io::resolveHistogramAxis(ts, "density", "--axes"));
  EXPECT_FALSE(io::resolveHistogramAxis(ts, "", "--axes"));
  Json two = mlScene();
  two["tf_space"] = Json::parse(R"([{"gradient_magnitude_of": "value"}, {"inverse_gradient_magnitude_of": "value"}])");
  const io::LoadedScene d = loadOk(two);
  Expected<int> amb = io::resolveHistogramAxis(d.scene.tfSpace, "value", "--axes");
  ASSERT_FALSE(amb);
  EXPECT_NE(amb.status().message().find("several axes"), std::string::npos) << amb.status().message();

  EXPECT_EQ(io::defaultHistogramResolution(s.scene, 0, 1), (std::array<int, 2>{256, 256}));
  const io::LoadedScene t = loadOk(mlScene(textureTf(3, 2)));
  EXPECT_EQ(io::defaultHistogramResolution(t.scene, 0, 1), (std::array<int, 2>{3, 2}));
  EXPECT_EQ(io::defaultHistogramResolution(t.scene, 1, 0), (std::array<int, 2>{2, 3}));

  EXPECT_FALSE(io::computeJointHistogram(s.scene, 0, 0, {4, 4}));
  EXPECT_FALSE(io::computeJointHistogram(s.scene, 0, 2, {4, 4}));
  EXPECT_FALSE(io::computeJointHistogram(s.scene, 0, 1, {0, 4}));
  EXPECT_FALSE(io::computeJointHistogram(s.scene, 0, 1, {1 << 14, 1 << 14}));
}

// --- the command -------------------------------------------------------------------------------

struct HistogramCli : ::testing::Test {
  TempDir dir;
  std::string scenePath() const { return dir.file("scene.json"); }
  void writeScene(const Json& j) const { writeText(scenePath(), j.dump(2)); }
};

TEST_F(HistogramCli, ImageTfRoundTrip) {
  // A histogram image used as the image TF of the same axes classifies every sample with the
  // alpha of its bin: the coordinates and the orientation agree with TF images.
  writeScene(mlScene());
  const io::LoadedScene s = loadOk(mlScene());
  Expected<io::JointHistogram> h = io::computeJointHistogram(s.scene, 0, 1, {16, 12});
  ASSERT_TRUE(h);
  const std::vector<float> v = h->logScaled();
  for (const std::string ext : {".exr", ".png"}) {
    const std::string hist = dir.file("hist" + ext);
    // PNG stores round(255 v).
    auto stored = [&](float x) { return ext == ".png" ? std::round(double(x) * 255.0) / 255.0 : double(x); };
    const double tol = 1e-6;
    const test::CliResult r = runCli("histogram " + quote(scenePath()) + " --axes value,1 -o " + quote(hist) +
                                     " --res-x 16 --res-y 12");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("histogram: "), std::string::npos) << r.output;
    {
      // Stored as grey RGB = alpha = v (PNG: round(255 v), linear), bottom row = bin 0 of B.
      int w = 0, hh = 0;
      const std::vector<float> px = readPixels(hist, w, hh);
      ASSERT_EQ(w, 16);
      ASSERT_EQ(hh, 12);
      for (int row = 0; row < hh; ++row)
        for (int col = 0; col < w; ++col)
          for (int c = 0; c < 4; ++c)
            EXPECT_NEAR(px[4 * (row * w + col) + c], stored(v[(hh - 1 - row) * 16 + col]), 1e-6) << ext;
    }

    Json tfScene = mlScene(Json{{"type", "image"}, {"file", "hist" + ext}, {"filter", "nearest"}, {"alpha", "opacity"}});
    const io::LoadedScene t = loadOk(tfScene, dir.path().string());
    const auto& tex = std::get<TextureTf>(t.scene.tf);
    ASSERT_EQ(tex.res[0], 16);
    ASSERT_EQ(tex.res[1], 12);

    // At every node's TF-space point, and at the centre of the brightest bin.
    const Volume& vol = *t.scene.volume;
    const TfSpaceSampler sampler(vol, t.scene.tfSpace);
    int checked = 0;
    for (int k = 0; k < vol.dims.z; k += 2)
      for (int j = 0; j < vol.dims.y; j += 2)
        for (int i = 0; i < vol.dims.x; i += 2) {
          double u[kMaxTfDims];
          sampler.eval(Vec3<double>::from(vol.origin + glm::dvec3(i, j, k) * vol.spacing), u);
          const int bi = io::histogramBin(u[0], 16), bj = io::histogramBin(u[1], 12);
          const TfValue c = evalTf(t.scene.tf, u);
          const double a = -std::expm1(-c.kappa);
          EXPECT_NEAR(a, stored(v[bj * 16 + bi]), tol) << ext << " bin " << bi << "," << bj;
          EXPECT_GT(a, 0.0);  // this node was counted there
          // Grey RGB = alpha (readTfImage keeps a PNG's colours unassociated).
          EXPECT_NEAR(c.color.x, stored(v[bj * 16 + bi]), tol) << ext << " colour";
          ++checked;
        }
    EXPECT_GT(checked, 100);
    const auto top = std::max_element(h->counts.begin(), h->counts.end()) - h->counts.begin();
    const double centre[2] = {(double(top % 16) + 0.5) / 16, (double(top / 16) + 0.5) / 12};
    EXPECT_EQ(-std::expm1(-evalTf(t.scene.tf, centre).kappa), 1.0) << ext;
    // The scene renders through the CLI too.
    writeText(dir.file("tf_scene.json"), tfScene.dump(2));
    const test::CliResult rr = runCli("render " + quote(dir.file("tf_scene.json")) + " -o " +
                                      quote(dir.file("r" + ext + ".exr")) + " --no-png -q");
    EXPECT_EQ(rr.exitCode, 0) << rr.output;
  }
}

TEST_F(HistogramCli, DefaultResolutionAndMetadata) {
  writeScene(mlScene(textureTf(6, 5)));
  const std::string hist = dir.file("h.exr");
  const test::CliResult r = runCli("histogram " + quote(scenePath()) + " --axes 0,1 -o " + quote(hist) + " -q");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(r.output.empty()) << r.output;
  auto in = OIIO::ImageInput::open(hist);
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().width, 6);
  EXPECT_EQ(in->spec().height, 5);
  const Json meta = Json::parse(in->spec().get_string_attribute("peakcast:histogram"));
  EXPECT_EQ(meta["resolution"], Json({6, 5}));
  EXPECT_EQ(meta["nodes"], 17 * 15 * 13);
  EXPECT_EQ(meta["tf_space"][1]["kind"], "inverse-gradient-magnitude");
  EXPECT_TRUE(meta["tf_space"][1].contains("g_norm"));
  in.reset();

  // --res applies to both axes; --res-x / --res-y override it; a non-texture TF defaults to 256.
  ASSERT_EQ(runCli("histogram " + quote(scenePath()) + " --axes 1,0 -o " + quote(hist) + " --res 7 --res-y 3 -q").exitCode, 0);
  int w = 0, h = 0;
  readPixels(hist, w, h);
  EXPECT_EQ(w, 7);
  EXPECT_EQ(h, 3);
  writeScene(mlScene());
  ASSERT_EQ(runCli("histogram " + quote(scenePath()) + " --axes 0,1 -o " + quote(dir.file("d.png")) + " -q").exitCode, 0);
  readPixels(dir.file("d.png"), w, h);
  EXPECT_EQ(w, 256);
  EXPECT_EQ(h, 256);
}

TEST_F(HistogramCli, BadInputExitsTwoAndWritesNothing) {
  writeScene(mlScene());
  const std::string out = quote(dir.file("h.png"));
  const std::string sc = quote(scenePath());
  const std::vector<std::pair<std::string, std::string>> cases{
      {"histogram " + sc + " --axes 0,density -o " + out, "'density'"},
      {"histogram " + sc + " --axes 0,2 -o " + out, "out of range"},
      {"histogram " + sc + " --axes 0,0 -o " + out, "same axis"},
      {"histogram " + sc + " --axes value,0 -o " + out, "same axis"},
      {"histogram " + sc + " --axes 0 -o " + out, "exactly two axes"},
      {"histogram " + sc + " --axes 0,1,1 -o " + out, "exactly two axes"},
      {"histogram " + sc + " --axes 0,1 -o " + out + " --res 0", "--res"},
      {"histogram " + sc + " --axes 0,1 -o " + out + " --res-x 0", "--res-x"},
      {"histogram " + sc + " --axes 0,1 -o " + out + " --res-y -3", "--res-y"},
      {"histogram " + sc + " --axes 0,1 -o " + quote(dir.file("h.jpg")), ".exr or .png"},
      {"histogram " + sc + " --axes 0,1 -o " + quote(dir.file("nodir/h.exr")), "does not exist"},
      {"histogram " + quote(dir.file("missing.json")) + " --axes 0,1 -o " + out, "cannot open"},
      {"histogram " + sc + " -o " + out, "--axes"},
  };
  for (const auto& [args, needle] : cases) {
    const test::CliResult r = runCli(args);
    EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(countFiles(dir.path()), 1) << args;  // only the scene
  }
  // A bad scene is bad input too.
  Json bad = mlScene();
  bad["tf_space"][1] = Json{{"inverse_gradient_magnitude_of", "nope"}};
  writeScene(bad);
  const test::CliResult r = runCli("histogram " + sc + " --axes 0,1 -o " + out);
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_EQ(countFiles(dir.path()), 1);
}

}  // namespace
}  // namespace peakcast
