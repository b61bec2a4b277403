// The max_tf_samples cap (§14.2) is never silent: `render` counts capped segments, names the
// first capped pixel, and `probe` on that pixel shows which segments were capped.
#include <string>

#include <gtest/gtest.h>

#include "io/scene_io.h"
#include "test_util.h"

namespace peakcast {
namespace {

using io::Json;

TEST(CapWarning, RenderNamesThePixelAndProbeShowsTheSegments) {
  test::TempDir dir;
  Json scene = Json::parse(io::demoSceneJson());
  scene["camera"]["size"] = {8, 8};
  scene["render"]["mode"] = "peak-chord";
  scene["render"]["dt"] = 4.0;
  scene["render"]["ds"] = 0.01;
  scene["render"]["max_tf_samples"] = 16;
  const std::string path = dir.file("capped.json");
  test::writeText(path, scene.dump());
  const test::CliResult r = test::runCli("render " + path + " -o " + dir.file("out.exr") + " --no-png");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("hit max_tf_samples = 16"), std::string::npos) << r.output;
  const Json stats = Json::parse(test::readText(dir.file("out.json")))["stats"];
  ASSERT_GT(stats["tf_sample_cap_hits"].get<int>(), 0);
  ASSERT_TRUE(stats["first_capped_pixel"].is_array());
  const int x = stats["first_capped_pixel"][0], y = stats["first_capped_pixel"][1];
  const std::string pixel = std::to_string(x) + "," + std::to_string(y);
  EXPECT_NE(r.output.find("--pixel " + pixel), std::string::npos) << r.output;

  const test::CliResult p = test::runCli("probe " + path + " --pixel " + pixel);
  ASSERT_EQ(p.exitCode, 0) << p.output;
  const Json trace = Json::parse(p.output);
  int capped = 0;
  for (const Json& s : trace["segments"])
    if (s.value("capped", false)) {
      ++capped;
      EXPECT_LE(s["tf_samples"].get<int>(), 17);  // n_max samples (+ s = 1 on the last segment)
    }
  EXPECT_GT(capped, 0);
  // Every pixel before it in row-major order had no capped segment.
  for (int q = 0; q <= y; ++q)
    for (int px = 0; px < (q < y ? 8 : x); ++px) {
      const Json t = Json::parse(test::runCli("probe " + path + " --pixel " + std::to_string(px) + "," +
                                              std::to_string(q)).output);
      for (const Json& s : t["segments"]) ASSERT_FALSE(s.value("capped", false)) << px << "," << q;
    }
}

}  // namespace
}  // namespace peakcast
