// Tests of the render overrides (src/io/render_overrides.h): the merge patch the CLI's flags
// and the Python package's keywords stand for, and messages that name the option in either
// spelling.

#include <gtest/gtest.h>

#include <string>

#include "io/render_overrides.h"

namespace peakcast::io {
namespace {

TEST(RenderOverrides, EveryOverrideBecomesItsSceneField) {
  RenderOverrides o;
  o.mode = "peak-chord";
  o.precision = "float";
  o.size = "64x32";
  o.volumeBox = "opengl-half-texel";
  o.packetMath = "libm";
  o.channelLayout = "auto";
  o.dt = 0.5;
  o.ds = 3.0;
  o.tfRes = 256;
  o.threads = 2;
  o.tile = 8;
  Expected<Json> p = overridesToPatch(o);
  ASSERT_TRUE(p) << p.status().message();
  EXPECT_EQ(*p, Json::parse(R"({"camera": {"size": [64, 32]},
    "render": {"mode": "peak-chord", "precision": "float", "volume_box": "opengl-half-texel", "packet_math": "libm",
               "channel_layout": "auto", "dt": 0.5, "ds": 3.0, "tf_res": 256, "threads": 2, "tile": 8}})"));
  EXPECT_EQ(*overridesToPatch(RenderOverrides{}), Json::object());
  // The keyword spelling builds the same patch.
  EXPECT_EQ(*overridesToPatch(o, OverrideSpelling::kKeyword), *p);
}

TEST(RenderOverrides, BadValuesNameTheOptionInItsSpelling) {
  RenderOverrides o;
  o.tfRes = 0;
  EXPECT_EQ(overridesToPatch(o).status().message(), "--tf-res: must be ≥ 1");
  EXPECT_EQ(overridesToPatch(o, OverrideSpelling::kKeyword).status().message(), "tf_res: must be ≥ 1");
  o = {};
  o.channelLayout = "diagonal";
  EXPECT_EQ(overridesToPatch(o, OverrideSpelling::kKeyword).status().message(),
            "channel_layout: 'diagonal' must be one of auto, linear, bricked8");
  o = {};
  o.size = "0x4";
  EXPECT_EQ(overridesToPatch(o).status().code(), ErrorCode::kBadInput);
  EXPECT_EQ(overridesToPatch(o).status().message(), "--size: '0x4' is not WxH with W, H ≥ 1 (e.g. 512x512)");
  EXPECT_EQ(overrideName("volume_box", OverrideSpelling::kFlag), "--volume-box");
  EXPECT_EQ(overrideName("volume_box", OverrideSpelling::kKeyword), "volume_box");
}

TEST(RenderOverrides, BlameNamesTheOverrideThatSetTheField) {
  RenderOverrides o;
  o.threads = 100000;
  const Status s = Status::badInput("scene.json: render.threads = 100000: at most 4096");
  EXPECT_EQ(blameOverrides(s, o).message(), "scene.json: --threads (render.threads) = 100000: at most 4096");
  EXPECT_EQ(blameOverrides(s, o, OverrideSpelling::kKeyword).message(),
            "scene.json: threads (render.threads) = 100000: at most 4096");
  // Not set: unchanged; not bad input: unchanged.
  EXPECT_EQ(blameOverrides(s, RenderOverrides{}).message(), s.message());
  const Status f = Status::failure("scene.json: render.threads: disk");
  EXPECT_EQ(blameOverrides(f, o).message(), f.message());
  EXPECT_EQ(blameOverrides(f, o).code(), ErrorCode::kFailure);
}

}  // namespace
}  // namespace peakcast::io
