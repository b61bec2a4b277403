// End-to-end tests of `peakcast compare`: exit 0 within the thresholds, 1 outside, 2 on bad
// input (naming the file, writing nothing); the heat map and the JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include <OpenImageIO/imageio.h>

#include "io/image_io.h"
#include "core/json_reader.h"
#include "test_util.h"

namespace peakcast {
namespace {

using io::Json;
using test::CliResult;
using test::countFiles;
using test::runCli;
using test::TempDir;

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }
std::string quote(const std::string& s) { return "'" + s + "'"; }

/// 8×6 RGBA in [0.1, 0.9], alpha 0.5, depth finite except in the first row.
Film film(int w = 8, int h = 6) {
  Film f;
  f.resize(w, h);
  for (std::size_t i = 0; i < f.pixelCount(); ++i) {
    for (int c = 0; c < 3; ++c) f.rgba[4 * i + c] = 0.1 + 0.8 * double((7 * i + 3 * c) % 11) / 10.0;
    f.rgba[4 * i + 3] = 0.5;
    if (i >= std::size_t(w)) f.depth[i] = 2.0 + 0.125 * double(i % 5);
  }
  return f;
}

struct CliCompare : ::testing::Test {
  TempDir dir;
  std::string a = dir.file("a.exr"), b = dir.file("b.exr");

  void write(const Film& f, const std::string& path) { ASSERT_TRUE(io::writeExr(f, path, {})); }
  CliResult compare(const std::string& extra = "") {
    return runCli("compare " + quote(a) + " " + quote(b) + (extra.empty() ? "" : " " + extra));
  }
};

TEST_F(CliCompare, IdenticalImagesPass) {
  write(film(), a);
  write(film(), b);
  const CliResult r = compare("--ssim-min 1");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "result: PASS")) << r.output;
  EXPECT_TRUE(contains(r.output, "rmse:      0")) << r.output;
  EXPECT_TRUE(contains(r.output, "ssim:      1 ")) << r.output;
  EXPECT_TRUE(contains(r.output, "depth: 40 pixels hit in both")) << r.output;
}

TEST_F(CliCompare, ThresholdFractionAndSsimDecideTheExitCode) {
  const Film ref = film();
  Film test = ref;
  test.rgba[4 * 10 + 1] += 0.03;  // one pixel of 48 differs by 0.03
  write(test, a);
  write(ref, b);
  CliResult r = compare();
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "result: FAIL")) << r.output;
  EXPECT_TRUE(contains(r.output, "above 0.01: 1 of 48 pixels")) << r.output;
  EXPECT_TRUE(contains(r.output, "at pixel 2,1 channel G")) << r.output;
  EXPECT_EQ(compare("--threshold 0.05").exitCode, 0);
  EXPECT_EQ(compare("--allow-fraction 0.03").exitCode, 0);  // 1/48 = 0.0208
  EXPECT_EQ(compare("--allow-fraction 0.02").exitCode, 1);
  EXPECT_EQ(compare("--threshold 0.05 --ssim-min 0.5").exitCode, 0);
  r = compare("--threshold 0.05 --ssim-min 1");  // SSIM < 1 now
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "(ssim ")) << r.output;
  r = compare("-q");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.output, "");
}

TEST_F(CliCompare, AcceptsAnExrWithOnlyRgb) {
  const Film ref = film();
  std::vector<float> px(ref.pixelCount() * 3);
  for (std::size_t i = 0; i < ref.pixelCount(); ++i)
    for (int c = 0; c < 3; ++c) px[3 * i + c] = float(ref.rgba[4 * i + c]);
  ASSERT_TRUE(io::writeExrChannels(a, ref.width, ref.height, {"R", "G", "B"}, px, {}));
  Film opaque = ref;
  for (std::size_t i = 0; i < opaque.pixelCount(); ++i) opaque.rgba[4 * i + 3] = 1.0;
  write(opaque, b);
  const CliResult r = compare();
  EXPECT_EQ(r.exitCode, 0) << r.output;  // alpha 1 where the EXR has none
  EXPECT_TRUE(contains(r.output, "(8x6, R G B)")) << r.output;
  EXPECT_FALSE(contains(r.output, "depth:")) << r.output;  // only one has Z
}

TEST_F(CliCompare, BadInputExitsTwoAndWritesNothing) {
  write(film(), a);
  write(film(4, 6), b);
  const std::string heat = dir.file("heat.exr"), json = dir.file("m.json");
  const std::string outputs = " -o " + quote(heat) + " --json " + quote(json);
  auto rejected = [&](const std::string& args, const std::vector<std::string>& needles) {
    const int before = countFiles(dir.path());
    const CliResult r = runCli("compare " + args);
    EXPECT_EQ(r.exitCode, 2) << r.output;
    for (const std::string& n : needles) EXPECT_TRUE(contains(r.output, n)) << n << "\n" << r.output;
    EXPECT_EQ(countFiles(dir.path()), before) << r.output;
  };
  const std::string ab = quote(a) + " " + quote(b);
  rejected(ab + outputs, {"image sizes differ", a + " is 8x6", b + " is 4x6"});
  rejected(quote(a) + " " + quote(dir.file("missing.exr")) + outputs, {dir.file("missing.exr")});
  test::writeText(dir.file("text.exr"), "not an image");
  rejected(quote(dir.file("text.exr")) + " " + quote(a) + outputs, {dir.file("text.exr")});
  ASSERT_TRUE(io::writePng(film(), dir.file("p.png")));
  rejected(quote(dir.file("p.png")) + " " + quote(a) + outputs, {dir.file("p.png"), "not an OpenEXR file"});
  std::vector<float> rg(8 * 6 * 2, 0.5f);
  ASSERT_TRUE(io::writeExrChannels(dir.file("rg.exr"), 8, 6, {"R", "G"}, rg, {}));
  rejected(quote(dir.file("rg.exr")) + " " + quote(a) + outputs, {dir.file("rg.exr"), "has no channel B"});
  write(film(), b);
  rejected(ab + " -o " + quote(dir.file("heat.tif")), {"heat.tif"});
  rejected(ab + " -o " + quote(a), {"would overwrite the input"});
  rejected(ab + " --json " + quote(dir.file("nodir/m.json")), {"does not exist"});
  rejected(ab + " --threshold -1", {"--threshold"});
  rejected(ab + " --allow-fraction 2", {"--allow-fraction"});
  rejected(ab + " --heat-scale 0", {"--heat-scale"});
}

TEST_F(CliCompare, WritesHeatMapAndJson) {
  const Film ref = film();
  Film test = ref;
  test.rgba[4 * 10 + 1] += 0.005;   // half the default scale (the threshold, 0.01)
  test.rgba[4 * 20 + 3] -= 0.25;    // saturates
  test.depth[30] += 0.5;
  write(test, a);
  write(ref, b);
  const std::string heat = dir.file("heat.exr"), json = dir.file("m.json"), png = dir.file("heat.png");
  CliResult r = compare("-o " + quote(heat) + " --json " + quote(json));
  EXPECT_EQ(r.exitCode, 1) << r.output;  // the outputs are written when the images differ, too
  EXPECT_TRUE(contains(r.output, "heat map: " + heat)) << r.output;

  auto in = OIIO::ImageInput::open(heat);
  ASSERT_TRUE(in);
  const OIIO::ImageSpec& spec = in->spec();
  EXPECT_EQ(spec.width, 8);
  EXPECT_EQ(spec.height, 6);
  ASSERT_EQ(spec.nchannels, 5);
  EXPECT_EQ(spec.channelnames[4], "error");
  EXPECT_EQ(spec.get_string_attribute("peakcast:heat_scale"), "0.01");
  std::vector<float> px(8 * 6 * 5);
  ASSERT_TRUE(in->read_image(0, 0, 0, 5, OIIO::TypeDesc::FLOAT, px.data()));
  EXPECT_EQ(px[5 * 0 + 4], 0.0f);
  EXPECT_NEAR(px[5 * 10 + 4], 0.005f, 2e-7);
  EXPECT_NEAR(px[5 * 20 + 4], 0.25f, 1e-7);
  EXPECT_EQ(px[5 * 0 + 3], 1.0f);
  EXPECT_GT(px[5 * 20 + 1], px[5 * 10 + 1]);  // viridis: green rises with the error
  EXPECT_GT(px[5 * 10 + 1], px[5 * 0 + 1]);

  const Json j = Json::parse(test::readText(json));
  EXPECT_EQ(j["pass"], false);
  EXPECT_EQ(j["metrics"]["pixels_above"], 1);
  EXPECT_NEAR(j["metrics"]["max_abs"].get<double>(), 0.25, 1e-7);
  EXPECT_EQ(j["metrics"]["max_abs_channel"], "A");
  EXPECT_EQ(j["metrics"]["max_abs_pixel"], Json::array({4, 2}));
  EXPECT_EQ(j["metrics"]["feature_recall"], 1.0);
  EXPECT_LT(j["metrics"]["ssim"].get<double>(), 1.0);
  EXPECT_EQ(j["heat_map"]["scale"], 0.01);
  EXPECT_EQ(j["depth"]["hit_both"], 40);
  EXPECT_NEAR(j["depth"]["max_abs"].get<double>(), 0.5, 1e-6);
  EXPECT_EQ(j["stats"]["reference"]["A"]["max"], 0.5);

  r = compare("-o " + quote(png) + " --heat-scale 0.5 -q");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  auto p = OIIO::ImageInput::open(png);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->spec().nchannels, 3);

  // Identical images: psnr is +inf, written as null.
  write(ref, a);
  r = compare("--json " + quote(json));
  EXPECT_EQ(r.exitCode, 0) << r.output;
  const Json same = Json::parse(test::readText(json));
  EXPECT_TRUE(same["metrics"]["psnr"].is_null());
  EXPECT_EQ(same["metrics"]["rmse"], 0.0);
  EXPECT_EQ(same["metrics"]["ssim"], 1.0);
  EXPECT_EQ(same["pass"], true);
}

}  // namespace
}  // namespace peakcast
