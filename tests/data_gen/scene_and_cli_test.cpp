// data_gen through the scene loader and the CLI: generator volumes in scenes, the "figure"
// block, every shipped scenario scene and its frames, files written by `peakcast gen` and the
// raw/.vti round trip, and bad input (exit 2, nothing written).
#include <filesystem>
#include <functional>

#include <gtest/gtest.h>

#include "data_gen/generator.h"
#include "io/volume_writer.h"
#include "io/scene_io.h"
#include "io/volume_io.h"
#include "test_util.h"

namespace peakcast {
namespace {

std::string scene(const std::string& volume, const std::string& extraTop = "") {
  return R"({"peakcast": 1, )" + extraTop + R"("volume": )" + volume + R"(,
    "tf_space": [{"channel": "vorticity", "range": [0, 1]}, {"channel": "helicity", "range": [-1, 1]}],
    "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.5, 0.5], "sigma": [0.1, 0.1]}]},
    "camera": {"eye": [40, -30, 20], "size": [8, 8]}})";
}

// The scene loader finds every generator in data_gen's one table: nothing registers them first.
TEST(DataGenScenes, EveryGeneratorIsFoundWithoutRegistration) {
  const auto names = datagen::sceneGeneratorNames();
  ASSERT_EQ(names.size(), datagen::generators().size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(names[i], datagen::generators()[i]->name());
    const auto g = datagen::findSceneGenerator(names[i]);
    ASSERT_TRUE(g) << names[i];
    EXPECT_EQ(g->channels.size(), datagen::generators()[i]->channels().size());
  }
  EXPECT_FALSE(datagen::findSceneGenerator("no-such-generator"));
}

TEST(DataGenScenes, AGeneratorVolumeLoadsWithPresetDimsSeedAndParams) {
  auto s = io::loadSceneText(scene(R"({"generator": "vortex-jet", "preset": "small", "seed": 3})"), "t.json", "");
  ASSERT_TRUE(s) << s.status().message();
  EXPECT_EQ(s->scene.volume->dims, glm::ivec3(48, 48, 64));
  EXPECT_EQ(s->scene.volume->source, "generator:vortex-jet");
  EXPECT_EQ(s->resolved["volume"]["dims"], io::Json({48, 48, 64}));
  EXPECT_EQ(s->resolved["volume"]["seed"], 3);
  EXPECT_EQ(s->resolved["volume"]["params"]["tubes"], 18.0);  // defaults recorded
  // Same data as the library call.
  datagen::Request r;
  r.dims = {48, 48, 64};
  r.seed = 3;
  Expected<Volume> v = datagen::generate(*datagen::findGenerator("vortex-jet"), r, "t");
  ASSERT_TRUE(v);
  EXPECT_EQ(s->scene.volume->channels[0].data, v->channels[s->scene.volume->channels[0].name == "vorticity" ? 0 : 1].data);

  auto d = io::loadSceneText(scene(R"({"generator": "vortex-jet", "dims": [6, 7, 8], "params": {"tubes": 2}})"), "t.json", "");
  ASSERT_TRUE(d) << d.status().message();
  EXPECT_EQ(d->scene.volume->dims, glm::ivec3(6, 7, 8));
  EXPECT_EQ(d->resolved["volume"]["params"]["tubes"], 2.0);
  EXPECT_EQ(d->resolved["volume"]["seed"], 1);
}

TEST(DataGenScenes, BadGeneratorVolumesAreRefusedNamingTheField) {
  auto expectBad = [](const std::string& text, const std::string& fragment) {
    auto s = io::loadSceneText(text, "t.json", "");
    ASSERT_FALSE(s) << text;
    EXPECT_EQ(s.status().code(), ErrorCode::kBadInput);
    EXPECT_NE(s.status().message().find(fragment), std::string::npos) << s.status().message();
  };
  expectBad(scene(R"({"generator": "vortex-jet", "preset": "huge"})"), "t.json: volume.preset: 'huge' is not one of");
  expectBad(scene(R"({"generator": "vortex-jet", "preset": "small", "dims": [4, 4, 4]})"), "not both");
  expectBad(scene(R"({"generator": "vortex-jet", "dims": [1, 4, 4]})"), "≥ 2");
  expectBad(scene(R"({"generator": "vortex-jet", "dims": [4, 4, 4], "seed": -1})"), "volume.seed");
  expectBad(scene(R"({"generator": "vortex-jet", "dims": [4, 4, 4], "seed": 1.5})"), "volume.seed");
  expectBad(scene(R"({"generator": "vortex-jet", "dims": [4, 4, 4], "params": {"tubez": 1}})"),
            "volume.params: 'tubez' is not a parameter of vortex-jet");
  expectBad(scene(R"({"generator": "vortex-jet", "dims": [4, 4, 4], "spacing": [2, 2, 2]})"), "volume.spacing: unknown key");
  expectBad(scene(R"({"generator": "ct-phantom", "dims": [4, 4, 4]})"), "has no channel 'helicity'");
  expectBad(scene(R"({"generator": "vortex-jett", "dims": [4, 4, 4]})"), "ct-phantom");  // the list names it
  expectBad(scene(R"({"dims": [4, 4, 4], "fields": [{"name": "vorticity", "generator": "vortex-jet"}]})"),
            "generates a whole volume");
}

TEST(DataGenScenes, BuiltInAnalyticGeneratorsAreUnchanged) {
  const std::string ml = R"({"peakcast": 1, "volume": {"generator": "marschner-lobb", "dims": [16, 16, 16]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "piecewise-linear", "points": [[0, 0, [1, 1, 1]], [1, 1, [1, 1, 1]]]},
    "camera": {"eye": [40, -30, 20], "size": [8, 8]}})";
  auto s = io::loadSceneText(ml, "t.json", "");
  ASSERT_TRUE(s) << s.status().message();
  EXPECT_EQ(s->scene.volume->channels[0].kind, FieldKind::kMarschnerLobb);  // analytic, not the gridded data_gen one
}

TEST(DataGenScenes, FigureBlockIsValidatedAndRecorded) {
  const std::string fig = R"("figure": {"paper": "Fig. 1", "hypotheses": ["H19"], "notes": "n",
      "frames": [{"label": "a", "mode": "postclass", "dt": 0.5, "paper_fps": 3},
                 {"label": "b", "mode": "peak-chord", "ds": 4, "tf_res": 256, "note": "x", "patch": {"render": {"ert": 0.9}}}]}, )";
  auto s = io::loadSceneText(scene(R"({"generator": "vortex-jet", "dims": [4, 4, 4]})", fig), "t.json", "");
  ASSERT_TRUE(s) << s.status().message();
  EXPECT_EQ(s->resolved["figure"]["frames"][1]["patch"]["render"]["ert"], 0.9);
  EXPECT_EQ(s->resolved["figure"]["paper"], "Fig. 1");
  auto bad = [&](const std::string& f, const std::string& fragment) {
    auto r = io::loadSceneText(scene(R"({"generator": "vortex-jet", "dims": [4, 4, 4]})", f), "t.json", "");
    ASSERT_FALSE(r);
    EXPECT_NE(r.status().message().find(fragment), std::string::npos) << r.status().message();
  };
  bad(R"("figure": {"paper": "x", "frames": [{"label": "a", "mode": "warp"}]}, )", "figure.frames[0].mode: 'warp'");
  bad(R"("figure": {"paper": "x", "frames": [{"label": "a", "mode": "postclass"}, {"label": "a", "mode": "postclass"}]}, )",
      "figure.frames[1].label: 'a' is used twice");
  bad(R"("figure": {"paper": "x", "frames": [{"label": "a", "mode": "postclass", "dt": 0}]}, )", "figure.frames[0].dt: must be > 0");
  bad(R"("figure": {"paper": "x", "frames": [{"label": "a", "mode": "postclass", "fps": 1}]}, )", "figure.frames[0].fps: unknown key");
  bad(R"("figure": {"paper": "x", "frames": []}, )", "figure.frames");
  bad(R"("figure": {"paper": "x", "frames": [{"label": "a", "mode": "postclass", "patch": 3}]}, )", "patch: must be a JSON object");
}

// Every scenario scene (those with a "figure" block) loads at its small preset with each of
// its frames applied, so no frame names an impossible mode/TF combination. Textures are
// rasterised coarsely here to keep the test fast.
void shrinkRasterize(io::Json& tf) {
  if (!tf.is_object()) return;
  if (tf.contains("rasterize")) tf["rasterize"] = 32;
  if (tf.contains("factors"))
    for (io::Json& f : tf["factors"]) shrinkRasterize(f);
}

TEST(DataGenScenes, EveryScenarioSceneAndFrameLoads) {
  int scenes = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(PEAKCAST_SOURCE_DIR) + "/eval/scenes")) {
    if (e.path().extension() != ".json") continue;
    const io::Json doc = io::Json::parse(test::readText(e.path().string()));
    if (!doc.contains("figure")) continue;
    ++scenes;
    const std::string stem = e.path().stem().string();
    const bool small = stem.size() > 6 && stem.substr(stem.size() - 6) == "_small";
    EXPECT_EQ(doc["volume"]["preset"], small ? "small" : "full") << stem;
    if (!small) {  // the full scene and its small twin agree on everything but dims and camera
      io::Json twin = io::Json::parse(test::readText((e.path().parent_path() / (stem + "_small.json")).string()));
      io::Json a = doc, b = twin;
      for (io::Json* j : {&a, &b}) {
        (*j)["volume"].erase("preset");
        j->erase("camera");
      }
      EXPECT_EQ(a, b) << stem << " and " << stem << "_small differ beyond preset and camera";
      EXPECT_EQ(doc["camera"]["fov_deg"], twin["camera"]["fov_deg"]) << stem;
    }
    for (const io::Json& frame : doc["figure"]["frames"]) {
      io::Json d = doc;
      if (frame.contains("patch")) d.merge_patch(frame["patch"]);
      d["volume"].erase("preset");  // tiny dims: only the frame's mode/TF combination is checked here
      d["volume"]["dims"] = {6, 5, 4};
      d["camera"]["size"] = {8, 8};
      d["render"]["mode"] = frame["mode"];
      for (const char* key : {"dt", "ds", "tf_res"})
        if (frame.contains(key)) d["render"][key] = frame[key];
      shrinkRasterize(d["transfer_function"]);
      auto s = io::loadSceneText(d.dump(), e.path().string(), e.path().parent_path().string());
      EXPECT_TRUE(s) << stem << " frame " << frame["label"] << ": " << s.status().message();
    }
  }
  EXPECT_GE(scenes, 14);
}

TEST(DataGenFiles, Ct8And16BitRoundTripThroughTheReaders) {
  test::TempDir dir;
  const datagen::Generator& g = *datagen::findGenerator("ct-phantom");
  for (int bits : {8, 16}) {
    datagen::Request r;
    r.dims = {12, 10, 9};
    r.params = {{"bits", bits}};
    Expected<Volume> v = datagen::generate(g, r, "t");
    ASSERT_TRUE(v);
    r.params = *datagen::resolveParams(g, r.params, "t");
    const auto type = bits == 8 ? io::StoredType::kUint8 : io::StoredType::kUint16;
    for (const char* ext : {".json", ".vti"}) {
      const std::string path = dir.file("ct" + std::to_string(bits) + ext);
      ASSERT_TRUE(io::writeVolumeFile(*v, path, type, datagen::provenance(g, r)));
      Expected<Volume> back = io::readVolume(path, {}, "t");
      ASSERT_TRUE(back) << back.status().message();
      ASSERT_EQ(back->channels.size(), 1u);
      EXPECT_EQ(back->dims, v->dims);
      EXPECT_EQ(back->channels[0].data, v->channels[0].data) << bits << ext;
    }
    const io::Json side = io::Json::parse(test::readText(dir.file("ct" + std::to_string(bits) + ".json")));
    EXPECT_EQ(side["dtype"], bits == 8 ? "uint8" : "uint16");
    EXPECT_EQ(side["provenance"]["generator"], "ct-phantom");
    EXPECT_EQ(side["provenance"]["params"]["bits"], double(bits));
    EXPECT_EQ(std::filesystem::file_size(dir.file("ct" + std::to_string(bits) + ".value.raw")),
              std::uintmax_t(12 * 10 * 9 * (bits / 8)));
  }
  // An integer type refuses values it cannot store, and writes nothing.
  Volume f;
  f.dims = {2, 2, 2};
  Channel c;
  c.name = "value";
  c.data.assign(8, 0.5f);
  f.channels.push_back(c);
  EXPECT_FALSE(io::writeVolumeFile(f, dir.file("bad.json"), io::StoredType::kUint8, io::Json()));
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.json")));
}

TEST(DataGenCli, GenWritesLoadableFilesWithProvenance) {
  test::TempDir dir;
  auto r = test::runCli("gen vortex-jet --dims 9,8,7 --seed 4 --param tubes=3 -o " + dir.file("vj.json"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("checksum"), std::string::npos);
  Expected<Volume> v = io::readVolume(dir.file("vj.json"), {}, "t");
  ASSERT_TRUE(v) << v.status().message();
  EXPECT_EQ(v->dims, glm::ivec3(9, 8, 7));
  ASSERT_EQ(v->channels.size(), 2u);
  const io::Json side = io::Json::parse(test::readText(dir.file("vj.json")));
  EXPECT_EQ(side["provenance"]["seed"], 4);
  EXPECT_EQ(side["provenance"]["params"]["tubes"], 3.0);
  EXPECT_EQ(side["provenance"]["dims"], io::Json({9, 8, 7}));
  // The file holds exactly what the library generates.
  datagen::Request req;
  req.dims = {9, 8, 7};
  req.seed = 4;
  req.params = {{"tubes", 3}};
  Expected<Volume> lib = datagen::generate(*datagen::findGenerator("vortex-jet"), req, "t");
  ASSERT_TRUE(lib);
  EXPECT_EQ(side["provenance"]["checksum_fnv1a64"], datagen::checksumHex(datagen::volumeChecksum(*lib)));

  auto t = test::runCli("gen ct-phantom --small --param bits=8 -q -o " + dir.file("ct.vti"));
  ASSERT_EQ(t.exitCode, 0) << t.output;
  Expected<Volume> c = io::readVolume(dir.file("ct.vti"), {}, "t");
  ASSERT_TRUE(c) << c.status().message();
  EXPECT_EQ(c->dims, glm::ivec3(48, 48, 48));
  EXPECT_LE(c->channels[0].hi, 255.0);

  auto l = test::runCli("gen --list");
  ASSERT_EQ(l.exitCode, 0);
  for (const datagen::Generator* g : datagen::generators()) EXPECT_NE(l.output.find(g->name() + ":"), std::string::npos);
}

TEST(DataGenCli, BadInputExitsTwoAndWritesNothing) {
  test::TempDir dir;
  const std::string out = " -o " + dir.file("x.json");
  const std::pair<std::string, std::string> cases[] = {
      {"gen no-such" + out, "unknown generator 'no-such'"},
      {"gen vortex-jet --dims 8,8" + out, "--dims '8,8'"},
      {"gen vortex-jet --dims 8,x,8" + out, "--dims '8,x,8'"},
      {"gen vortex-jet --dims 1,8,8" + out, "≥ 2"},
      {"gen vortex-jet --dims 4096,4096,4096" + out, "nodes"},
      {"gen vortex-jet --dims 8,8,8 --seed -3" + out, "--seed '-3'"},
      {"gen vortex-jet --dims 8,8,8 --seed abc" + out, "--seed 'abc'"},
      {"gen vortex-jet --dims 8,8,8 --param tubez=1" + out, "'tubez' is not a parameter"},
      {"gen ct-phantom --dims 8,8,8 --param bits=12" + out, "bits must be 8 or 16"},
      {"gen vortex-jet --dims 8,8,8 -o " + dir.file("x.raw"), ".json"},
      {"gen vortex-jet --dims 8,8,8 -o " + dir.file("nodir/x.json"), "does not exist"},
      {"gen vortex-jet --dims 8,8,8", "-o OUT.json"},
  };
  for (const auto& [args, fragment] : cases) {
    auto r = test::runCli(args);
    EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(fragment), std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(test::countFiles(dir.path()), 0) << args;
  }
}

}  // namespace
}  // namespace peakcast
