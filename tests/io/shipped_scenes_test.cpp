// The example scenes under eval/scenes/ load, validate and render.
#include <filesystem>

#include <gtest/gtest.h>

#include "io/scene_io.h"
#include "peakcast/renderer.h"
#include "test_util.h"

namespace peakcast {
namespace {

TEST(ShippedScenes, EveryExampleRendersSomething) {
  int scenes = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(PEAKCAST_SOURCE_DIR) + "/eval/scenes")) {
    if (e.path().extension() != ".json") continue;
    ++scenes;
    auto loaded = io::loadScene(e.path().string(), io::Json{{"camera", {{"size", {24, 24}}}}});
    ASSERT_TRUE(loaded) << loaded.status().message();
    RenderStats stats;
    auto film = render(loaded->scene, &stats);
    ASSERT_TRUE(film) << film.status().message();
    double alpha = 0.0;
    for (std::size_t i = 0; i < film->pixelCount(); ++i) alpha += film->rgba[4 * i + 3];
    EXPECT_GT(alpha, 0.5) << e.path();  // every example shows something
    EXPECT_GT(stats.samples, 0u) << e.path();
  }
  EXPECT_GE(scenes, 4);
}

TEST(ShippedScenes, DemoFileMatchesTheEmbeddedScene) {
  const std::string text = test::readText(std::string(PEAKCAST_SOURCE_DIR) + "/eval/scenes/demo.json");
  EXPECT_EQ(io::Json::parse(text), io::Json::parse(io::demoSceneJson()));
}

}  // namespace
}  // namespace peakcast
