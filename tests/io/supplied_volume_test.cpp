// Tests of a scene loaded with a volume the caller holds in memory (io::SuppliedVolume,
// src/io/scene_io.h; the Python package's numpy arrays): it renders exactly as the same grid
// read from a file, replaces the scene's "volume" block, receives only the channels the scene
// uses, is sanitised, and its mistakes name the scene field or the volume.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "io/scene_io.h"
#include "io/volume_writer.h"
#include "peakcast/renderer.h"
#include "test_util.h"

namespace peakcast::io {
namespace {

using peakcast::test::TempDir;

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

/// A 6×5×4 grid with channels "a" (a smooth bump) and "b" (a ramp), x fastest.
Volume grid() {
  Volume v;
  v.dims = {6, 5, 4};
  v.spacing = {1.0, 1.5, 2.0};
  v.origin = {-1.0, 0.5, 0.0};
  v.source = "test grid";
  for (const char* name : {"a", "b"}) {
    Channel c;
    c.name = name;
    for (int z = 0; z < v.dims.z; ++z)
      for (int y = 0; y < v.dims.y; ++y)
        for (int x = 0; x < v.dims.x; ++x)
          c.data.push_back(name[0] == 'a' ? float(std::exp(-0.1 * ((x - 2.5) * (x - 2.5) + (y - 2) * (y - 2) + (z - 1.5) * (z - 1.5))))
                                          : float(x + 10 * y + 100 * z));
    v.channels.push_back(c);
  }
  return v;
}

/// A scene over channel `a` of grid(); its volume block is `volume`.
Json scene(const Json& volume) {
  Json j = Json::parse(R"({
    "peakcast": 1,
    "tf_space": [{"channel": "a"}],
    "transfer_function": {"type": "piecewise-linear", "points": [[0, 0, [1, 1, 1]], [1, 0.6, [1, 0.5, 0.2]]]},
    "camera": {"eye": [12, -9, 7], "target": [1.5, 3.5, 3], "up": [0, 0, 1], "size": [12, 10]},
    "render": {"dt": 0.7}
  })");
  if (!volume.is_null()) j["volume"] = volume;
  return j;
}

/// Supplies grid() and records which channels were asked for.
SuppliedVolume supplied(std::set<std::string>* asked = nullptr) {
  SuppliedVolume s;
  s.build = [asked](const std::set<std::string>& needed) -> Expected<Volume> {
    if (asked) *asked = needed;
    Volume v = grid();
    std::string list;
    for (const Channel& c : v.channels) list += (list.empty() ? "" : ", ") + c.name;
    for (const std::string& n : needed)
      if (v.findChannel(n) < 0) return Status::badInput("test grid has no channel '" + n + "'; it has: " + list);
    return v;
  };
  s.resolved = {{"supplied", "test"}};
  return s;
}

TEST(SuppliedVolume, RendersAsTheSameGridReadFromAFile) {
  TempDir dir;
  ASSERT_TRUE(writeVolumeFile(grid(), dir.file("grid.json"), StoredType::kFloat32, Json()));
  Expected<LoadedScene> fromFile = loadSceneText(scene({{"file", "grid.json"}}).dump(), "scene.json", dir.path().string());
  ASSERT_TRUE(fromFile) << fromFile.status().message();
  Expected<LoadedScene> fromMemory = loadSceneTextWithVolume(scene(Json()).dump(), "scene.json", "", supplied());
  ASSERT_TRUE(fromMemory) << fromMemory.status().message();
  EXPECT_EQ(fromMemory->resolved["volume"], Json({{"supplied", "test"}}));
  EXPECT_EQ(fromMemory->resolved["tf_space"], fromFile->resolved["tf_space"]);
  Expected<Film> a = render(fromFile->scene), b = render(fromMemory->scene);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(peakcast::test::filmBitDifferences(*a, *b), 0);
  double alpha = 0.0;
  for (std::size_t p = 0; p < b->pixelCount(); ++p) alpha += b->rgba[4 * p + 3];
  EXPECT_GT(alpha, 1.0);  // the rays do cross the volume
}

TEST(SuppliedVolume, ReplacesTheScenesVolumeBlockAndGetsOnlyTheChannelsUsed) {
  std::set<std::string> asked;
  // A block with a key no reader knows: replaced, so not read.
  Expected<LoadedScene> r =
      loadSceneTextWithVolume(scene({{"file", "missing.json"}, {"bogus", 1}}).dump(), "scene.json", "", supplied(&asked));
  ASSERT_TRUE(r) << r.status().message();
  EXPECT_EQ(asked, std::set<std::string>{"a"});
  EXPECT_EQ(r->scene.volume->source, "test grid");
  // A different hash from the same scene over other values (the node values are hashed).
  SuppliedVolume other = supplied();
  other.build = [](const std::set<std::string>&) -> Expected<Volume> {
    Volume v = grid();
    v.channels[0].data[7] += 0.25f;
    return v;
  };
  Expected<LoadedScene> r2 = loadSceneTextWithVolume(scene(Json()).dump(), "scene.json", "", other);
  ASSERT_TRUE(r2) << r2.status().message();
  EXPECT_NE(r->hash, r2->hash);
}

TEST(SuppliedVolume, AMissingChannelNamesTheSceneField) {
  Json j = scene(Json());
  j["tf_space"][0]["channel"] = "c";
  Expected<LoadedScene> r = loadSceneTextWithVolume(j.dump(), "scene.json", "", supplied());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
  EXPECT_TRUE(contains(r.status().message(), "scene.json: tf_space[0].channel: the volume has no channel 'c'; it has: a, b"))
      << r.status().message();
}

TEST(SuppliedVolume, NonFiniteValuesAreSanitisedAndBadGeometryIsRefused) {
  SuppliedVolume s = supplied();
  s.build = [](const std::set<std::string>&) -> Expected<Volume> {
    Volume v = grid();
    v.channels[0].data[3] = std::numeric_limits<float>::quiet_NaN();
    v.channels[0].data[4] = std::numeric_limits<float>::infinity();
    return v;
  };
  Expected<LoadedScene> r = loadSceneTextWithVolume(scene(Json()).dump(), "scene.json", "", s);
  ASSERT_TRUE(r) << r.status().message();
  const Channel& c = r->scene.volume->channels[std::size_t(r->scene.volume->findChannel("a"))];
  EXPECT_EQ(c.sanitized.nan, 1u);
  EXPECT_EQ(c.sanitized.posInf, 1u);
  EXPECT_EQ(double(c.data[4]), c.hi);

  s.build = [](const std::set<std::string>&) -> Expected<Volume> {
    Volume v = grid();
    v.channels[0].data.pop_back();
    return v;
  };
  r = loadSceneTextWithVolume(scene(Json()).dump(), "scene.json", "", s);
  ASSERT_FALSE(r);
  EXPECT_TRUE(contains(r.status().message(), "scene.json: volume: channel 'a' holds 119 values, not 120")) << r.status().message();

  s.build = [](const std::set<std::string>&) -> Expected<Volume> {
    Volume v = grid();
    v.spacing.y = 0.0;
    return v;
  };
  r = loadSceneTextWithVolume(scene(Json()).dump(), "scene.json", "", s);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
  EXPECT_TRUE(contains(r.status().message(), "scene.json: volume")) << r.status().message();
}

TEST(SuppliedVolume, ASceneFileResolvesAgainstItsFolder) {
  TempDir dir;
  peakcast::test::writeText(dir.file("s.json"), scene(Json()).dump());
  Expected<LoadedScene> r = loadSceneWithVolume(dir.file("s.json"), supplied(), Json::parse(R"({"render": {"dt": 0.25}})"));
  ASSERT_TRUE(r) << r.status().message();
  EXPECT_EQ(r->scene.render.dt, 0.25);
  Expected<LoadedScene> missing = loadSceneWithVolume(dir.file("nope.json"), supplied());
  ASSERT_FALSE(missing);
  EXPECT_TRUE(contains(missing.status().message(), "nope.json: cannot open the scene file")) << missing.status().message();
}

}  // namespace
}  // namespace peakcast::io
