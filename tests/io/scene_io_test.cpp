// Tests of scene loading (src/io/scene_io.cpp) through loadSceneText: the demo scene, the
// resolved JSON with every default, merge-patch overrides, unknown keys at every level,
// channel selection, the scene hash, sampled generators and the C9 dt_ref default.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <variant>
#include <vector>

#include "core/json_reader.h"
#include "io/scene_io.h"
#include "io/volume_io.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"
#include "peakcast/volume.h"
#include "test_util.h"

namespace peakcast::io {
namespace {

using peakcast::test::TempDir;

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

Json demo() { return Json::parse(demoSceneJson()); }

/// A small scene: an 8³ ramp, 1-D piecewise-linear TF, no shading.
Json small() {
  return Json::parse(R"({
    "peakcast": 1,
    "volume": {"generator": "ramp", "dims": [8, 8, 8]},
    "tf_space": [{"channel": "value"}],
    "transfer_function": {"type": "piecewise-linear", "points": [[0, 0, [1, 1, 1]], [1, 1, [1, 0, 0]]]},
    "camera": {"eye": [20, 3, 3], "size": [16, 16]}
  })");
}

Expected<LoadedScene> load(const Json& j, const Json& overrides = Json(), const std::string& baseDir = "") {
  return loadSceneText(j.dump(2), "scene.json", baseDir, overrides);
}

void expectBad(const Expected<LoadedScene>& r, const std::vector<std::string>& needles) {
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::kBadInput) << r.status().message();
  for (const auto& n : needles)
    EXPECT_TRUE(contains(r.status().message(), n)) << "no '" << n << "' in: " << r.status().message();
}

TEST(SceneIo, DemoSceneLoads) {
  Expected<LoadedScene> r = loadSceneText(demoSceneJson(), "<demo>", "");
  ASSERT_TRUE(r) << r.status().message();
  const Scene& s = r->scene;
  ASSERT_TRUE(s.volume);
  EXPECT_EQ(s.volume->dims, glm::ivec3(128, 128, 128));
  ASSERT_EQ(s.volume->channels.size(), 1u);
  EXPECT_EQ(s.volume->channels[0].name, "value");
  EXPECT_EQ(s.volume->channels[0].kind, FieldKind::kMarschnerLobb);
  EXPECT_EQ(s.volume->source, "generator:marschner-lobb");
  EXPECT_EQ(s.tfSpace.dims(), 1);
  EXPECT_EQ(s.tfSpace.axes[0].channelIndex, 0);
  EXPECT_EQ(s.tfSpace.axes[0].lo, 0.0);
  EXPECT_EQ(s.tfSpace.axes[0].hi, 1.0);
  EXPECT_FALSE(s.tfSpace.axes[0].rangeFromData);
  ASSERT_TRUE(std::holds_alternative<TextureTf>(s.tf));
  EXPECT_EQ(std::get<TextureTf>(s.tf).res[0], 1024);
  EXPECT_EQ(std::get<TextureTf>(s.tf).alpha, AlphaMeaning::kOpacity);
  EXPECT_EQ(s.camera.width, 512);
  EXPECT_EQ(s.camera.height, 512);
  EXPECT_EQ(s.camera.fovDeg, 30.0);
  EXPECT_EQ(s.camera.eye.x, 300.0);
  EXPECT_EQ(s.render.mode, Mode::kPostclass);
  EXPECT_EQ(s.render.dt, 1.0);
  EXPECT_TRUE(s.render.shading.enabled);
  EXPECT_EQ(s.render.shading.gradientChannel, "value");
  EXPECT_EQ(s.dtRef(), 1.0);
  EXPECT_EQ(s.sourcePath, "<demo>");
  EXPECT_EQ(r->hash.size(), 16u);
  EXPECT_EQ(r->hash.find_first_not_of("0123456789abcdef"), std::string::npos) << r->hash;
}

TEST(SceneIo, ResolvedJsonHoldsEveryDefault) {
  Expected<LoadedScene> r = load(small());
  ASSERT_TRUE(r) << r.status().message();
  Json j = r->resolved;  // a copy: operator[] on a missing key must not be UB
  // render: absent in the file, every option defaulted.
  ASSERT_TRUE(j.contains("render"));
  Json& rd = j["render"];
  EXPECT_EQ(rd.value("mode", ""), "postclass");
  EXPECT_EQ(rd.value("dt", -1.0), 1.0);
  EXPECT_EQ(rd.value("dt_ref", -1.0), 1.0);  // analytic volume: 1 world unit (C9)
  EXPECT_EQ(rd.value("ds", -1.0), 2.0);
  EXPECT_EQ(rd.value("tag_rule", ""), "back");
  EXPECT_EQ(rd.value("opacity_correction", ""), "exact");
  EXPECT_EQ(rd.value("ert", -1.0), 0.0);
  EXPECT_EQ(rd.value("precision", ""), "double");
  EXPECT_EQ(rd.value("threads", -1), 0);
  EXPECT_EQ(rd.value("tile", -1), 16);
  EXPECT_EQ(rd["background"], Json({0.0, 0.0, 0.0}));
  EXPECT_EQ(rd["shading"]["model"], "none");
  // tf_space: range derived from the (analytic) channel.
  ASSERT_TRUE(j["tf_space"].is_array());
  EXPECT_EQ(j["tf_space"][0]["channel"], "value");
  EXPECT_EQ(j["tf_space"][0]["range"], Json({0.0, 1.0}));
  EXPECT_EQ(j["tf_space"][0]["range_from_data"], true);
  // volume.
  EXPECT_EQ(j["volume"]["generator"], "ramp");
  EXPECT_EQ(j["volume"]["spacing"], Json({1.0, 1.0, 1.0}));
  EXPECT_EQ(j["volume"]["origin"], Json({0.0, 0.0, 0.0}));
  EXPECT_EQ(j["volume"]["gradient"], Json({1.0, 0.0, 0.0}));
  EXPECT_EQ(j["volume"]["channel"], "value");
  EXPECT_EQ(j["volume"]["sampled"], false);
  // transfer function.
  EXPECT_EQ(j["transfer_function"]["resolution"], 1024);
  EXPECT_EQ(j["transfer_function"]["filter"], "linear");
  EXPECT_EQ(j["transfer_function"]["alpha"], "opacity");
  // camera: target defaults to the box centre (7/2 for 8 nodes at spacing 1).
  EXPECT_EQ(j["camera"]["projection"], "perspective");
  EXPECT_EQ(j["camera"]["target"], Json({3.5, 3.5, 3.5}));
  EXPECT_EQ(j["camera"]["up"], Json({0.0, 0.0, 1.0}));
  EXPECT_EQ(j["camera"]["fov_deg"], 30.0);
  EXPECT_EQ(j["peakcast"], 1);
  // The parsed scene agrees.
  EXPECT_EQ(r->scene.render.tagRule, TagRule::kBack);
  EXPECT_EQ(r->scene.render.correction, OpacityCorrection::kExact);
  EXPECT_FALSE(r->scene.render.shading.enabled);
  EXPECT_EQ(r->scene.camera.target.x, 3.5);
}

TEST(SceneIo, ResolvedJsonOfTheDemoHoldsDefaultsToo) {
  Expected<LoadedScene> r = loadSceneText(demoSceneJson(), "<demo>", "");
  ASSERT_TRUE(r) << r.status().message();
  Json& rd = r->resolved["render"];
  EXPECT_EQ(rd["tag_rule"], "back");
  EXPECT_EQ(rd["opacity_correction"], "exact");
  EXPECT_EQ(rd["dt_ref"], 1.0);
  EXPECT_EQ(rd["ds"], 2.0);
  EXPECT_EQ(rd["shading"]["ka"], 0.2);
  EXPECT_EQ(rd["shading"]["kd"], 0.8);
  EXPECT_EQ(rd["shading"]["ks"], 0.2);
  EXPECT_EQ(rd["shading"]["shininess"], 32.0);
  EXPECT_EQ(r->resolved["tf_space"][0]["range"], Json({0.0, 1.0}));
  EXPECT_EQ(r->resolved["tf_space"][0]["range_from_data"], false);
  EXPECT_EQ(r->resolved["volume"]["frequency"], 6.0);
  EXPECT_EQ(r->resolved["volume"]["alpha"], 0.25);
  EXPECT_EQ(r->resolved["volume"]["permute"], "none");
}

TEST(SceneIo, OverridesAreAMergePatch) {
  const Json patch = {{"render", {{"dt", 0.25}, {"mode", "postclass"}}}, {"camera", {{"size", {8, 4}}}}};
  Expected<LoadedScene> r = loadSceneText(demoSceneJson(), "<demo>", "", patch);
  ASSERT_TRUE(r) << r.status().message();
  EXPECT_EQ(r->scene.render.dt, 0.25);
  EXPECT_EQ(r->resolved["render"]["dt"], 0.25);
  EXPECT_EQ(r->scene.camera.width, 8);
  EXPECT_EQ(r->scene.camera.height, 4);
  // Keys the patch does not name survive.
  EXPECT_EQ(r->scene.camera.fovDeg, 30.0);
  EXPECT_TRUE(r->scene.render.shading.enabled);
  EXPECT_EQ(r->scene.render.shading.gradientChannel, "value");
  // A null in the patch removes the key, so the default applies.
  Expected<LoadedScene> n = loadSceneText(demoSceneJson(), "<demo>", "", Json{{"render", {{"dt", nullptr}}}});
  ASSERT_TRUE(n) << n.status().message();
  EXPECT_EQ(n->scene.render.dt, 1.0);
  // Overridden values are validated like file values.
  expectBad(loadSceneText(demoSceneJson(), "<demo>", "", Json{{"render", {{"dt", -1.0}}}}),
            {"<demo>", "render.dt", "-1"});
}

TEST(SceneIo, UnknownKeysAtEveryLevel) {
  struct Case {
    std::vector<std::string> where;  // JSON path of the object to add the key to
    std::string key, expected;
  };
  const std::vector<Case> cases = {
      {{}, "extra", "scene.json: extra"},
      {{"volume"}, "dimz", "scene.json: volume.dimz"},
      {{"camera"}, "fovv", "scene.json: camera.fovv"},
      {{"render"}, "dtt", "scene.json: render.dtt"},
      {{"render", "shading"}, "kdd", "scene.json: render.shading.kdd"},
      {{"transfer_function"}, "pointz", "scene.json: transfer_function.pointz"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.expected);
    Json j = demo();
    j["camera"]["size"] = {16, 16};
    Json* o = &j;
    for (const auto& k : c.where) o = &(*o)[k];
    (*o)[c.key] = 1;
    expectBad(load(j), {c.expected, "unknown key"});
  }
  {
    Json j = demo();
    j["tf_space"][0]["chanel"] = "value";
    expectBad(load(j), {"scene.json: tf_space[0].chanel", "unknown key"});
  }
  {
    Json j = small();
    j["volume"] = Json::parse(R"({"dims": [4, 4, 4], "fields": [
        {"name": "value", "generator": "ramp"}, {"name": "b", "generator": "sphere", "radius": 2}]})");
    expectBad(load(j), {"scene.json: volume.fields[1].radius", "unknown key"});
  }
  {
    Json j = small();
    j["transfer_function"] = Json::parse(R"({"type": "gaussian", "lobes": [{"mean": [0.5], "sigma": [0.1], "hieght": 1}]})");
    expectBad(load(j), {"scene.json: transfer_function.lobes[0].hieght", "unknown key"});
  }
  {
    // A key that belongs to another projection is unknown here.
    Json j = small();
    j["camera"]["height"] = 3.0;
    expectBad(load(j), {"scene.json: camera.height", "unknown key"});
  }
}

TEST(SceneIo, BadValuesNameTheField) {
  auto with = [](auto edit) {
    Json j = small();
    edit(j);
    return load(j);
  };
  expectBad(with([](Json& j) { j["render"]["dt"] = 0; }), {"scene.json: render.dt = 0"});
  expectBad(with([](Json& j) { j["render"]["dt"] = "1"; }), {"scene.json: render.dt", "must be a number"});
  expectBad(with([](Json& j) { j["render"]["tf_res"] = 0; }), {"scene.json: render.tf_res = 0"});
  expectBad(with([](Json& j) { j["render"]["mode"] = "nope"; }), {"scene.json: render.mode", "'nope'", "postclass"});
  expectBad(with([](Json& j) { j["render"]["ert"] = 1.0; }), {"scene.json: render.ert = 1"});
  expectBad(with([](Json& j) { j["camera"]["fov_deg"] = 0; }), {"scene.json: camera.fov_deg = 0"});
  expectBad(with([](Json& j) { j["camera"]["fov_deg"] = 180; }), {"scene.json: camera.fov_deg = 180"});
  expectBad(with([](Json& j) { j["camera"]["size"] = {0, 16}; }), {"scene.json: camera.size = [0, 16]"});
  expectBad(with([](Json& j) { j["camera"]["size"] = {16.5, 16}; }), {"scene.json: camera.size", "integers"});
  expectBad(with([](Json& j) { j["camera"]["target"] = {20, 3, 3}; }), {"scene.json: camera.target", "differ"});
  expectBad(with([](Json& j) { j["transfer_function"]["resolution"] = 0; }),
            {"scene.json: transfer_function.resolution", "= 0"});
  expectBad(with([](Json& j) { j["tf_space"][0]["range"] = {0.5, 0.5}; }), {"scene.json: tf_space[0].range", "lo must be < hi"});
  expectBad(with([](Json& j) { j["tf_space"][0]["channel"] = "nope"; }), {"scene.json: tf_space[0].channel", "'nope'"});
  expectBad(with([](Json& j) { j["tf_space"] = Json::array(); }), {"scene.json: tf_space", "1 to 4"});
  expectBad(with([](Json& j) { j["volume"]["dims"] = {1, 4, 4}; }), {"scene.json: volume.dims", "dims[0] = 1"});
  expectBad(with([](Json& j) { j["volume"]["dims"] = {2000000000, 2000000000, 2000000000}; }),
            {"scene.json: volume.dims", "overflow"});
  expectBad(with([](Json& j) { j["volume"]["generator"] = "cube"; }), {"scene.json: volume.generator", "'cube'"});
  expectBad(with([](Json& j) { j["volume"]["file"] = "v.json"; }), {"scene.json: volume", "exactly one"});
  expectBad(with([](Json& j) { j["peakcast"] = 2; }), {"scene.json: peakcast"});
  expectBad(with([](Json& j) { j.erase("peakcast"); }), {"scene.json: peakcast", "missing"});
  expectBad(with([](Json& j) { j.erase("camera"); }), {"scene.json: camera", "missing"});
  expectBad(with([](Json& j) { j["camera"].erase("eye"); }), {"scene.json: camera.eye", "missing"});
  // camera.basis replaces eye/target/up: not both; every vector given; independent vectors.
  const Json basis{{"origin", {20, 3, 3}}, {"right", {0, 1, 0}}, {"up", {0, 0, 1}}, {"forward", {-1, 0, 0}}};
  expectBad(with([&](Json& j) { j["camera"]["basis"] = basis; }), {"scene.json: camera.eye", "not both"});
  expectBad(with([&](Json& j) {
              j["camera"] = {{"basis", basis}, {"size", {16, 16}}};
              j["camera"]["basis"].erase("up");
            }),
            {"scene.json: camera.basis.up", "missing"});
  expectBad(with([&](Json& j) {
              j["camera"] = {{"basis", basis}, {"size", {16, 16}}};
              j["camera"]["basis"]["forward"] = {0, 1, 1};
            }),
            {"scene.json: camera.basis", "independent"});
  Expected<LoadedScene> ok = with([&](Json& j) { j["camera"] = {{"basis", basis}, {"size", {16, 16}}}; });
  ASSERT_TRUE(ok) << ok.status().message();
  ASSERT_TRUE(ok->scene.camera.givenBasis.has_value());
  EXPECT_EQ(ok->scene.camera.eye, glm::dvec3(20, 3, 3));
  EXPECT_EQ(ok->scene.camera.basis().forward, glm::dvec3(-1, 0, 0));
}

TEST(SceneIo, MalformedJsonHasLineAndColumn) {
  // Line 3 holds the error: a missing comma before "dims" at column 32.
  const std::string text = "{\n  \"peakcast\": 1,\n  \"volume\": {\"generator\": \"ramp\" \"dims\": [4, 4, 4]}\n}\n";
  Expected<LoadedScene> r = loadSceneText(text, "scene.json", "");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
  EXPECT_TRUE(contains(r.status().message(), "scene.json:3:")) << r.status().message();
  EXPECT_TRUE(contains(r.status().message(), "malformed JSON")) << r.status().message();
}

TEST(SceneIo, NonObjectsAreRejectedWithOrWithoutOverrides) {
  const Json patch = {{"render", {{"dt", 0.5}}}};
  expectBad(loadSceneText("[1, 2, 3]", "scene.json", ""), {"scene.json: top level", "must be a JSON object"});
  // A merge patch replaces a non-object target by an object; the loader must not let that
  // hide the error.
  expectBad(loadSceneText("[1, 2, 3]", "scene.json", "", patch), {"scene.json: top level", "must be a JSON object"});
  Json j = small();
  j["render"] = 5;
  expectBad(load(j), {"scene.json: render", "must be a JSON object"});
  expectBad(load(j, patch), {"scene.json: render", "must be a JSON object"});
  expectBad(load(j, Json{{"render", Json::object()}}), {"scene.json: render", "must be a JSON object"});
  j = small();
  j["camera"] = Json::array({16, 16});
  expectBad(load(j, Json{{"camera", {{"size", {8, 8}}}}}), {"scene.json: camera", "must be a JSON object"});
}

TEST(SceneIo, LoadsOnlyTheChannelsTfSpaceAndShadingName) {
  Json j = small();
  j["volume"] = Json::parse(R"({"dims": [6, 5, 4], "fields": [
      {"name": "a", "generator": "ramp", "gradient": [0, 1, 0]},
      {"name": "b", "generator": "sphere"},
      {"name": "c", "generator": "marschner-lobb"}]})");
  j["tf_space"] = Json::parse(R"([{"channel": "b"}])");
  {
    Expected<LoadedScene> r = load(j);
    ASSERT_TRUE(r) << r.status().message();
    ASSERT_EQ(r->scene.volume->channels.size(), 1u);
    EXPECT_EQ(r->scene.volume->channels[0].name, "b");
    EXPECT_EQ(r->scene.volume->channels[0].kind, FieldKind::kSphere);
    EXPECT_EQ(r->scene.tfSpace.axes[0].channelIndex, 0);
    EXPECT_EQ(r->scene.volume->source, "generator:fields");
    // Every field is still recorded in the resolved scene.
    EXPECT_EQ(r->resolved["volume"]["fields"].size(), 3u);
    EXPECT_EQ(r->resolved["volume"]["fields"][0]["gradient"], Json({0.0, 1.0, 0.0}));
  }
  j["render"] = Json::parse(R"({"shading": {"model": "blinn-phong", "gradient": "c"}})");
  {
    Expected<LoadedScene> r = load(j);
    ASSERT_TRUE(r) << r.status().message();
    ASSERT_EQ(r->scene.volume->channels.size(), 2u);
    EXPECT_GE(r->scene.volume->findChannel("b"), 0);
    EXPECT_GE(r->scene.volume->findChannel("c"), 0);
    EXPECT_EQ(r->scene.volume->findChannel("a"), -1);
    EXPECT_EQ(r->scene.volume->channels[r->scene.volume->findChannel("c")].kind, FieldKind::kMarschnerLobb);
    EXPECT_EQ(r->scene.volume->channels[r->scene.tfSpace.axes[0].channelIndex].name, "b");
  }
  // Shading switched off: the gradient channel is not needed.
  j["render"]["shading"]["model"] = "none";
  {
    Expected<LoadedScene> r = load(j);
    ASSERT_TRUE(r) << r.status().message();
    EXPECT_EQ(r->scene.volume->channels.size(), 1u);
  }
  // A generator volume whose channel is not the tf_space one: nothing to load.
  Json k = small();
  k["volume"]["channel"] = "density";
  expectBad(load(k), {"scene.json: tf_space[0].channel", "has no channel 'value'", "it has: density"});
  k["tf_space"][0]["channel"] = "density";
  Expected<LoadedScene> ok = load(k);
  ASSERT_TRUE(ok) << ok.status().message();
  EXPECT_EQ(ok->scene.volume->channels[0].name, "density");
}

TEST(SceneIo, DuplicateFieldNamesAreRejected) {
  Json j = small();
  j["volume"] = Json::parse(R"({"dims": [4, 4, 4], "fields": [
      {"name": "value", "generator": "ramp"}, {"name": "value", "generator": "sphere"}]})");
  expectBad(load(j), {"scene.json: volume.fields[1].name", "twice"});
}

TEST(SceneIo, FileVolumeLoadsOnlyNeededChannels) {
  TempDir dir;
  Volume v;
  v.dims = {3, 3, 3};
  for (const char* name : {"value", "other"}) {
    Channel c;
    c.name = name;
    c.data.assign(v.nodeCount(), name[0] == 'v' ? 0.25f : 2.0f);
    c.data[4] = 1.0f;
    sanitizeChannel(c);
    v.channels.push_back(c);
  }
  ASSERT_TRUE(writeRawVolume(v, dir.file("vol.json")));
  Json j = small();
  j["volume"] = Json{{"file", "vol.json"}};
  j["camera"]["eye"] = {10, 1, 1};
  Expected<LoadedScene> r = load(j, Json(), dir.path().string());
  ASSERT_TRUE(r) << r.status().message();
  ASSERT_EQ(r->scene.volume->channels.size(), 1u);
  EXPECT_EQ(r->scene.volume->channels[0].name, "value");
  EXPECT_EQ(r->scene.tfSpace.axes[0].lo, 0.25);
  EXPECT_EQ(r->scene.tfSpace.axes[0].hi, 1.0);
  EXPECT_EQ(r->resolved["tf_space"][0]["range"], Json({0.25, 1.0}));
  // A "channels" list that omits a needed channel is an error naming it.
  j["volume"]["channels"] = {"other"};
  expectBad(load(j, Json(), dir.path().string()), {"scene.json: volume.channels", "'value'"});
  // A missing file names the scene field.
  j["volume"] = Json{{"file", "absent.json"}};
  expectBad(load(j, Json(), dir.path().string()), {"scene.json: volume.file", "absent.json"});
}

TEST(SceneIo, HashIsStableAndChangesWithTheScene) {
  Expected<LoadedScene> a = load(small());
  Expected<LoadedScene> b = load(small());
  ASSERT_TRUE(a) << a.status().message();
  ASSERT_TRUE(b) << b.status().message();
  EXPECT_EQ(a->hash, b->hash);
  EXPECT_EQ(a->hash.size(), 16u);
  Expected<LoadedScene> c = load(small(), Json{{"render", {{"dt", 0.5}}}});
  ASSERT_TRUE(c) << c.status().message();
  EXPECT_NE(a->hash, c->hash);
  // Writing a default explicitly does not change the resolved scene, so not the hash either.
  Json d = small();
  d["render"]["dt"] = 1.0;
  d["render"]["tag_rule"] = "back";
  Expected<LoadedScene> e = load(d);
  ASSERT_TRUE(e) << e.status().message();
  EXPECT_EQ(a->hash, e->hash);
  // Whitespace in the file does not matter either.
  Expected<LoadedScene> f = loadSceneText(small().dump(), "scene.json", "");
  ASSERT_TRUE(f) << f.status().message();
  EXPECT_EQ(a->hash, f->hash);
}

TEST(SceneIo, HashCoversTheVoxelData) {
  TempDir dir;
  Volume v;
  v.dims = {2, 2, 2};
  Channel c;
  c.name = "value";
  c.data = {0, 1, 2, 3, 4, 5, 6, 7};
  sanitizeChannel(c);
  v.channels.push_back(c);
  ASSERT_TRUE(writeRawVolume(v, dir.file("vol.json")));
  Json j = small();
  j["volume"] = Json{{"file", "vol.json"}};
  j["tf_space"][0]["range"] = {0, 7};
  j["camera"]["eye"] = {10, 0.5, 0.5};
  Expected<LoadedScene> a = load(j, Json(), dir.path().string());
  ASSERT_TRUE(a) << a.status().message();
  v.channels[0].data[3] = 3.5f;  // same range, same resolved JSON, different data
  ASSERT_TRUE(writeRawVolume(v, dir.file("vol.json")));
  Expected<LoadedScene> b = load(j, Json(), dir.path().string());
  ASSERT_TRUE(b) << b.status().message();
  EXPECT_EQ(a->resolved.dump(), b->resolved.dump());
  EXPECT_NE(a->hash, b->hash);
}

TEST(SceneIo, SampledGeneratorMatchesTheAnalyticFieldAtTheNodes) {
  for (const std::string gen : {"marschner-lobb", "ramp", "sphere"}) {
    SCOPED_TRACE(gen);
    Json j = small();
    j["volume"] = Json{{"generator", gen}, {"dims", {9, 7, 5}}, {"spacing", {0.5, 1.0, 2.0}}, {"origin", {1.0, -2.0, 3.0}}};
    if (gen == "ramp") j["volume"]["gradient"] = {1.0, 2.0, -0.5};
    j["camera"]["eye"] = {30, 1, 7};
    Expected<LoadedScene> analytic = load(j);
    j["volume"]["sampled"] = true;
    Expected<LoadedScene> sampled = load(j);
    ASSERT_TRUE(analytic) << analytic.status().message();
    ASSERT_TRUE(sampled) << sampled.status().message();
    const Volume& va = *analytic->scene.volume;
    const Volume& vs = *sampled->scene.volume;
    ASSERT_EQ(va.channels.size(), 1u);
    ASSERT_EQ(vs.channels.size(), 1u);
    EXPECT_NE(va.channels[0].kind, FieldKind::kGrid);
    const Channel& g = vs.channels[0];
    EXPECT_EQ(g.kind, FieldKind::kGrid);
    EXPECT_EQ(g.name, "value");
    ASSERT_EQ(g.data.size(), std::size_t(9 * 7 * 5));
    EXPECT_EQ(vs.dims, va.dims);
    const int nodes[][3] = {{0, 0, 0}, {8, 6, 4}, {3, 2, 1}, {8, 0, 4}, {1, 5, 3}, {4, 3, 2}};
    for (const auto& n : nodes) {
      const glm::dvec3 w = va.origin + glm::dvec3(n[0], n[1], n[2]) * va.spacing;
      const double want = evalChannel(va, va.channels[0], w);
      const float got = g.data[std::size_t(n[0] + 9 * (n[1] + 7 * n[2]))];
      EXPECT_NEAR(got, want, 1e-6) << "node " << n[0] << "," << n[1] << "," << n[2];
      // Trilinear reconstruction at a node returns the node value.
      EXPECT_NEAR(evalChannel(vs, g, w), want, 1e-6);
    }
    // The grid range is the range over the nodes, inside the analytic [0, 1].
    EXPECT_GE(g.lo, 0.0);
    EXPECT_LE(g.hi, 1.0 + 1e-7);
    EXPECT_LT(g.lo, g.hi);
    // dt_ref of the sampled volume is its minimum spacing (C9); of the analytic one, 1.
    EXPECT_EQ(sampled->resolved["render"]["dt_ref"], 0.5);
    EXPECT_EQ(analytic->resolved["render"]["dt_ref"], 1.0);
  }
}

TEST(SceneIo, SampledRampHasTheClosedFormValues) {
  // Ramp along x over x ∈ [1, 5]: value (x − 1)/4 = i/8 at node i, independent of j, k.
  Json j = small();
  j["volume"] = Json{{"generator", "ramp"}, {"dims", {9, 3, 2}}, {"spacing", {0.5, 1.0, 1.0}},
                     {"origin", {1.0, 0.0, 0.0}}, {"sampled", true}};
  j["camera"]["eye"] = {30, 1, 0.5};
  Expected<LoadedScene> r = load(j);
  ASSERT_TRUE(r) << r.status().message();
  const Channel& g = r->scene.volume->channels[0];
  ASSERT_EQ(g.data.size(), 9u * 3u * 2u);
  for (int k = 0; k < 2; ++k)
    for (int jj = 0; jj < 3; ++jj)
      for (int i = 0; i < 9; ++i) EXPECT_NEAR(g.data[i + 9 * (jj + 3 * k)], i / 8.0, 1e-7) << i << "," << jj << "," << k;
  EXPECT_EQ(g.lo, 0.0);
  EXPECT_EQ(g.hi, 1.0);
  EXPECT_EQ(r->resolved["tf_space"][0]["range"], Json({0.0, 1.0}));
}

TEST(SceneIo, GridDtRefDefaultsToTheMinimumSpacing) {
  Json j = small();
  j["volume"]["spacing"] = {2.0, 0.5, 1.0};
  j["volume"]["sampled"] = true;
  j["camera"]["eye"] = {40, 2, 3};
  Expected<LoadedScene> r = load(j);
  ASSERT_TRUE(r) << r.status().message();
  EXPECT_EQ(r->scene.dtRef(), 0.5);
  EXPECT_EQ(r->resolved["render"]["dt_ref"], 0.5);
  EXPECT_FALSE(r->scene.render.dtRef.has_value());
  // The same geometry from a raw file.
  TempDir dir;
  Volume v;
  v.dims = {3, 4, 5};
  v.spacing = {2.0, 0.5, 1.0};
  Channel c;
  c.name = "value";
  c.data.assign(v.nodeCount(), 0.0f);
  c.data[7] = 1.0f;
  sanitizeChannel(c);
  v.channels.push_back(c);
  ASSERT_TRUE(writeRawVolume(v, dir.file("vol.json")));
  Json f = small();
  f["volume"] = Json{{"file", "vol.json"}};
  f["camera"]["eye"] = {20, 1, 2};
  Expected<LoadedScene> rf = load(f, Json(), dir.path().string());
  ASSERT_TRUE(rf) << rf.status().message();
  EXPECT_EQ(rf->scene.dtRef(), 0.5);
  EXPECT_EQ(rf->resolved["render"]["dt_ref"], 0.5);
  // An explicit dt_ref wins.
  Expected<LoadedScene> e = load(j, Json{{"render", {{"dt_ref", 0.75}}}});
  ASSERT_TRUE(e) << e.status().message();
  EXPECT_EQ(e->scene.dtRef(), 0.75);
  EXPECT_EQ(e->resolved["render"]["dt_ref"], 0.75);
  // Analytic, unsampled: 1 world unit whatever the spacing.
  j["volume"]["sampled"] = false;
  Expected<LoadedScene> a = load(j);
  ASSERT_TRUE(a) << a.status().message();
  EXPECT_EQ(a->scene.dtRef(), 1.0);
}

TEST(SceneIo, LoadSceneResolvesPathsAgainstTheSceneDirectory) {
  TempDir dir;
  std::filesystem::create_directory(dir.path() / "sub");
  Volume v;
  v.dims = {2, 2, 2};
  Channel c;
  c.name = "value";
  c.data = {0, 1, 0, 1, 0, 1, 0, 1};
  sanitizeChannel(c);
  v.channels.push_back(c);
  ASSERT_TRUE(writeRawVolume(v, (dir.path() / "sub" / "vol.json").string()));
  Json j = small();
  j["volume"] = Json{{"file", "vol.json"}};
  j["camera"]["eye"] = {10, 0.5, 0.5};
  const std::string scene = (dir.path() / "sub" / "scene.json").string();
  peakcast::test::writeText(scene, j.dump());
  Expected<LoadedScene> r = loadScene(scene);
  ASSERT_TRUE(r) << r.status().message();
  EXPECT_EQ(r->scene.sourcePath, scene);
  EXPECT_EQ(r->scene.volume->channels[0].data[1], 1.0f);
  // A missing scene file.
  Expected<LoadedScene> m = loadScene(dir.file("nope.json"));
  ASSERT_FALSE(m);
  EXPECT_EQ(m.status().code(), ErrorCode::kBadInput);
  EXPECT_TRUE(contains(m.status().message(), dir.file("nope.json"))) << m.status().message();
}

}  // namespace
}  // namespace peakcast::io
