// The example scenes under eval/scenes/ load, validate and render (the isosurface-mesh one
// through the oracle).
#include <filesystem>

#include <gtest/gtest.h>

#include "io/scene_io.h"
#include "oracle/isosurface_oracle.h"
#include "peakcast/renderer.h"
#include "test_util.h"

namespace peakcast {
namespace {

TEST(ShippedScenes, EveryExampleRendersSomething) {
  int scenes = 0, oracleScenes = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(PEAKCAST_SOURCE_DIR) + "/eval/scenes")) {
    if (e.path().extension() != ".json") continue;
    // real_*.json need data_gen/real/fetch.sh's output: tests/io/real_datasets_test.cpp
    // renders them from a fresh conversion of the packaged files.
    if (e.path().filename().string().rfind("real_", 0) == 0) continue;
    ++scenes;
    // Scenario scenes (data_gen generators) render at their small preset: full resolution stays out of CI.
    // A full one takes its _small twin's camera, which frames the smaller box the same way.
    io::Json overrides{{"camera", {{"size", {24, 24}}}}};
    if (io::Json::parse(test::readText(e.path().string()))["volume"].value("preset", "") == "full") {
      const auto twin = e.path().parent_path() / (e.path().stem().string() + "_small.json");
      overrides["camera"] = io::Json::parse(test::readText(twin.string()))["camera"];
      overrides["camera"]["size"] = {24, 24};
      overrides["volume"]["preset"] = "small";
    }
    auto loaded = io::loadScene(e.path().string(), overrides);
    ASSERT_TRUE(loaded) << loaded.status().message();
    // The isosurface-mesh oracle is not a DVR mode: it has its own renderer.
    const bool oracleMode = loaded->scene.render.isosurfaceMesh;
    RenderStats stats;
    oracle::OracleStats oracleStats;
    auto film = oracleMode ? oracle::renderIsosurface(loaded->scene, &oracleStats) : render(loaded->scene, &stats);
    ASSERT_TRUE(film) << film.status().message();
    double alpha = 0.0;
    for (std::size_t i = 0; i < film->pixelCount(); ++i) alpha += film->rgba[4 * i + 3];
    EXPECT_GT(alpha, 0.5) << e.path();  // every example shows something
    if (oracleMode) {
      EXPECT_GT(oracleStats.triangles, 0u) << e.path();
      ++oracleScenes;
    } else {
      EXPECT_GT(stats.samples, 0u) << e.path();
    }
  }
  EXPECT_GE(scenes, 4);
  EXPECT_GE(oracleScenes, 1);
}

TEST(ShippedScenes, DemoFileMatchesTheEmbeddedScene) {
  const std::string text = test::readText(std::string(PEAKCAST_SOURCE_DIR) + "/eval/scenes/demo.json");
  EXPECT_EQ(io::Json::parse(text), io::Json::parse(io::demoSceneJson()));
}

}  // namespace
}  // namespace peakcast
