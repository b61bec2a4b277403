// End-to-end tests of the `peakcast` binary on bad input: every failure exits 2, names the
// file and the field, and writes nothing (no outputs, no temporaries, an existing output is
// left byte-identical). Also: a good render's outputs, --help, and sanitised voxels.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "io/scene_io.h"
#include "io/volume_io.h"
#include "peakcast/volume.h"
#include "test_util.h"

namespace peakcast {
namespace {

namespace fs = std::filesystem;
using io::Json;
using test::CliResult;
using test::countFiles;
using test::readText;
using test::runCli;
using test::TempDir;
using test::writeText;

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

std::string quote(const std::string& s) { return "'" + s + "'"; }

/// The demo scene, shrunk to 16×16 pixels so that a render takes milliseconds.
Json smallDemo() {
  Json j = Json::parse(io::demoSceneJson());
  j["camera"]["size"] = {16, 16};
  return j;
}

struct CliBadInput : ::testing::Test {
  TempDir dir;

  std::string scenePath() const { return dir.file("scene.json"); }
  std::string out() const { return dir.file("out.exr"); }

  /// Writes `scene` to scene.json and runs `render scene.json -o out.exr <extra>`.
  CliResult render(const std::string& sceneText, const std::string& extra = "") {
    writeText(scenePath(), sceneText);
    return runCli("render " + quote(scenePath()) + " -o " + quote(out()) + (extra.empty() ? "" : " " + extra));
  }

  /// Expects exit 2, every needle in the output, and no new file in the directory.
  /// `prefixed`: peakcast's own errors start "peakcast: error: "; CLI11's parse errors do not.
  void expectRejected(const std::function<CliResult()>& run, const std::vector<std::string>& needles,
                      bool prefixed = true) {
    // The scene file may be written by run(); count it as already there.
    if (!fs::exists(scenePath())) writeText(scenePath(), "");
    const int before = countFiles(dir.path());
    const CliResult r = run();
    EXPECT_EQ(r.exitCode, 2) << r.output;
    for (const auto& n : needles) EXPECT_TRUE(contains(r.output, n)) << "no '" << n << "' in:\n" << r.output;
    if (prefixed) {
      EXPECT_TRUE(contains(r.output, "peakcast: error: ")) << r.output;
    }
    EXPECT_EQ(countFiles(dir.path()), before) << "a failed render left files behind";
    EXPECT_FALSE(fs::exists(dir.file("out.exr")));
    EXPECT_FALSE(fs::exists(dir.file("out.png")));
    EXPECT_FALSE(fs::exists(dir.file("out.json")));
  }

  /// A scene edited by `edit`, expected to be rejected with `needles` (the scene path is
  /// always expected too).
  void expectSceneRejected(const std::function<void(Json&)>& edit, std::vector<std::string> needles) {
    Json j = smallDemo();
    edit(j);
    const std::string text = j.dump(2);
    needles.push_back(scenePath());
    expectRejected([&] { return render(text); }, needles);
  }

  /// Writes a raw uint16 volume (vol.json + vol.raw holding `bytes` bytes for 4×4×4 nodes
  /// unless `edit` changes that) and a scene that uses it.
  std::string rawScene(std::size_t bytes, const std::function<void(Json&)>& edit = {}) {
    std::vector<char> data(bytes, 0);
    for (std::size_t i = 0; i + 1 < bytes; i += 2) data[i] = char(i % 200);
    std::ofstream(dir.file("vol.raw"), std::ios::binary).write(data.data(), std::streamsize(data.size()));
    Json side = {{"peakcast_raw", 1}, {"dims", {4, 4, 4}}, {"dtype", "uint16"},
                 {"channels", Json::array({Json{{"name", "value"}, {"file", "vol.raw"}}})}};
    if (edit) edit(side);
    writeText(dir.file("vol.json"), side.dump(2));
    Json j = smallDemo();
    j["volume"] = Json{{"file", "vol.json"}};
    j["camera"]["eye"] = {20, 15, 12};
    j["camera"]["target"] = {1.5, 1.5, 1.5};
    return j.dump(2);
  }
};

// ---------------------------------------------------------------------------------------
// Scene-file errors.

TEST_F(CliBadInput, MalformedJsonHasLineAndColumn) {
  // Line 4, a missing comma before "camera" (columns 38–45 of line 4, 1-based).
  const std::string text =
      "{\n"
      "  \"peakcast\": 1,\n"
      "  \"volume\": {\"generator\": \"ramp\", \"dims\": [4, 4, 4]},\n"
      "  \"tf_space\": [{\"channel\": \"value\"}] \"camera\": {}\n"
      "}\n";
  expectRejected([&] { return render(text); }, {scenePath() + ":4:", "malformed JSON"});
  const CliResult r = render(text);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex(":(\\d+):(\\d+): malformed JSON"))) << r.output;
  EXPECT_EQ(m[1].str(), "4");
  // The column is that of the last character read, the closing quote of "camera" — the
  // same column nlohmann's own text gives ("line 4, column 45").
  EXPECT_EQ(m[2].str(), "45") << r.output;
}

TEST_F(CliBadInput, MalformedJsonOnTheFirstLine) {
  // The second comma is the 16th character.
  expectRejected([&] { return render("{\"peakcast\": 1,,}"); }, {scenePath() + ":1:16:", "malformed JSON"});
}

TEST_F(CliBadInput, EmptySceneFile) {
  expectRejected([&] { return render(""); }, {scenePath() + ":1:", "malformed JSON"});
}

TEST_F(CliBadInput, SceneIsNotAnObject) {
  expectRejected([&] { return render("[1, 2, 3]"); }, {scenePath(), "top level", "object"});
}

// The CLI merges its overrides into the scene (RFC 7386); that must not turn a section that
// is not an object into {} and so accept it, or hide the real error.
TEST_F(CliBadInput, RenderSectionIsNotAnObject) {
  expectSceneRejected([](Json& j) { j["render"] = 5; }, {"render", "must be a JSON object"});
}

TEST_F(CliBadInput, CameraSectionIsNotAnObject) {
  expectSceneRejected([](Json& j) { j["camera"] = "wide"; }, {"camera", "must be a JSON object"});
}

TEST_F(CliBadInput, CameraSectionIsNotAnObjectWithSizeFlag) {
  Json j = smallDemo();
  j["camera"] = "wide";
  const std::string text = j.dump();
  expectRejected([&] { return render(text, "--size 8x8"); }, {scenePath(), "camera", "must be a JSON object"});
}

TEST_F(CliBadInput, UnknownTopLevelKey) {
  expectSceneRejected([](Json& j) { j["lights"] = Json::array(); }, {"lights", "unknown key"});
}

TEST_F(CliBadInput, UnknownNestedKey) {
  expectSceneRejected([](Json& j) { j["camera"]["fovv"] = 40; }, {"camera.fovv", "unknown key"});
  expectSceneRejected([](Json& j) { j["render"]["shading"]["kss"] = 0.1; }, {"render.shading.kss", "unknown key"});
  expectSceneRejected([](Json& j) { j["volume"]["dim"] = {4, 4, 4}; }, {"volume.dim", "unknown key"});
  expectSceneRejected([](Json& j) { j["tf_space"][0]["rnage"] = {0, 1}; }, {"tf_space[0].rnage", "unknown key"});
  expectSceneRejected([](Json& j) { j["transfer_function"]["filtr"] = "linear"; },
                      {"transfer_function.filtr", "unknown key"});
}

// A misspelt key is named as typed, with the key it is a near miss of (#24): a required key's
// typo is reported as the unknown key rather than as the required one missing.
TEST_F(CliBadInput, TyposSuggestTheKeyMeant) {
  expectSceneRejected(
      [](Json& j) {
        j["transfer_fucntion"] = j["transfer_function"];
        j.erase("transfer_function");
      },
      {"transfer_fucntion", "unknown key", "did you mean 'transfer_function'?"});
  expectSceneRejected([](Json& j) { j["render"]["tag_rul"] = "mid"; },
                      {"render.tag_rul", "unknown key", "did you mean 'tag_rule'?"});
  expectSceneRejected([](Json& j) { j["tf_space"][0]["rnage"] = {0, 1}; }, {"did you mean 'range'?"});
  expectSceneRejected([](Json& j) { j["lights"] = Json::array(); }, {"lights", "docs/scene-format.md lists every key"});
}

// Every output path is checked before any work (#24): a directory where the image goes, a
// preview into a missing folder, a sweep into an existing file — exit 2, nothing written.
TEST_F(CliBadInput, OutputPathsCheckedBeforeTheWork) {
  const std::string text = smallDemo().dump();
  fs::create_directories(dir.file("isdir.exr"));
  expectRejected([&] {
    writeText(scenePath(), text);
    return runCli("render " + quote(scenePath()) + " -o " + quote(dir.file("isdir.exr")));
  }, {"isdir.exr", "is a directory"});
  expectRejected([&] { return render(text, "--png " + quote(dir.file("missing/x.png"))); },
                 {"--png", "missing", "does not exist"});
  writeText(dir.file("afile"), "x");
  expectRejected([&] {
    return runCli("sweep " + quote(std::string(PEAKCAST_SOURCE_DIR) + "/eval/sweeps/smoke.json") + " -o " +
                  quote(dir.file("afile")));
  }, {"afile", "is a file, not a directory"});
  EXPECT_EQ(readText(dir.file("afile")), "x");
}

// Files that are not what the user thinks (#24): the conformance suite given as a scene, a
// NIfTI file where a volume goes (convert it first), a volume whose used channel has no finite
// value, and a scanline mode on an analytic TF (what to do instead). Exit 2, nothing written.
TEST_F(CliBadInput, WrongKindsOfFilesSayWhatTheyAre) {
  expectRejected([&] {
    return runCli("render " + quote(std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/suite.json") + " -o " +
                  quote(out()));
  }, {"suite.json", "not a scene file", "no 'peakcast' or 'volume' key"});
  writeText(dir.file("head.nii.gz"), "not really gzip");
  expectRejected([&] { return runCli("info " + quote(dir.file("head.nii.gz"))); },
                 {"head.nii.gz", "peakcast convert"});
  // An all-NaN grid: 2×2×2 float32 NaN through a raw sidecar.
  {
    std::ofstream raw(dir.file("nan.raw"), std::ios::binary);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int i = 0; i < 8; ++i) raw.write(reinterpret_cast<const char*>(&nan), sizeof nan);
  }
  writeText(dir.file("nan.json"), R"({"peakcast_raw": 1, "dims": [2, 2, 2], "dtype": "float32", "byte_order": "little",
    "channels": [{"name": "value", "file": "nan.raw", "offset": 0}]})");
  Json j = smallDemo();
  j["volume"] = {{"file", dir.file("nan.json")}};
  j["tf_space"] = Json::array({{{"channel", "value"}}});
  expectRejected([&] { return render(j.dump()); }, {"tf_space[0].channel", "'value'", "no finite values"});
  const CliResult info = runCli("info " + quote(dir.file("nan.json")));
  EXPECT_NE(info.output.find("no finite values"), std::string::npos) << info.output;
  expectSceneRejected([](Json& s) {
    s["render"]["mode"] = "peak-dda";
    s["transfer_function"] = {{"type", "gaussian"}, {"lobes", {{{"mean", {0.5}}, {"sigma", {0.1}}}}}};
  }, {"render.mode = peak-dda", "analytic", "rasterize"});
}

TEST_F(CliBadInput, MissingSceneFile) {
  const std::string missing = dir.file("no_such_scene.json");
  expectRejected([&] { return runCli("render " + quote(missing) + " -o " + quote(out())); },
                 {missing, "cannot open"});
}

TEST_F(CliBadInput, MissingVolumeFile) {
  expectSceneRejected([](Json& j) { j["volume"] = Json{{"file", "missing_volume.json"}}; },
                      {"volume.file", "missing_volume.json", "no such file"});
}

TEST_F(CliBadInput, UnknownVolumeFormat) {
  writeText(dir.file("vol.xyz"), "data");
  expectSceneRejected([](Json& j) { j["volume"] = Json{{"file", "vol.xyz"}}; },
                      {"volume.file", "vol.xyz", "unknown volume format"});
}

TEST_F(CliBadInput, RawDataFileTooShort) {
  const std::string text = rawScene(4 * 4 * 4 * 2 - 2);
  expectRejected([&] { return render(text); },
                 {dir.file("vol.json"), "channels[0].file", "vol.raw", "holds 126 bytes", "need 128", "truncated"});
}

TEST_F(CliBadInput, RawDataFileTooLong) {
  const std::string text = rawScene(4 * 4 * 4 * 2 + 2);
  expectRejected([&] { return render(text); },
                 {dir.file("vol.json"), "channels[0].file", "holds 130 bytes", "need 128", "\"offset\": 2", "allow_trailing"});
}

TEST_F(CliBadInput, RawGoodFileRenders) {
  // The same helper with the right size renders: the failures above are the size alone.
  const CliResult r = render(rawScene(128));
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(fs::exists(out()));
}

TEST_F(CliBadInput, RawUnsupportedDtype) {
  const std::string text = rawScene(4 * 4 * 4 * 8, [](Json& s) { s["dtype"] = "int64"; });
  expectRejected([&] { return render(text); }, {dir.file("vol.json"), "dtype", "'int64'"});
}

TEST_F(CliBadInput, RawUnknownKey) {
  const std::string text = rawScene(128, [](Json& s) { s["endian"] = "little"; });
  expectRejected([&] { return render(text); }, {dir.file("vol.json"), "endian", "unknown key"});
}

TEST_F(CliBadInput, RawDimsWithOne) {
  const std::string text = rawScene(16 * 2, [](Json& s) { s["dims"] = {1, 4, 4}; });
  expectRejected([&] { return render(text); }, {dir.file("vol.json"), "dims[0] = 1"});
}

TEST_F(CliBadInput, RawDimsOverflow) {
  const std::string text = rawScene(128, [](Json& s) { s["dims"] = {2000000000, 2000000000, 2000000000}; });
  expectRejected([&] { return render(text); }, {dir.file("vol.json"), "dims", "overflow"});
}

TEST_F(CliBadInput, RawMissingChannel) {
  const std::string text = rawScene(128, [](Json& s) { s["channels"][0]["name"] = "density"; });
  // The typo is the field's that names the channel (#24), not the volume file's.
  expectRejected([&] { return render(text); }, {scenePath(), "tf_space[0].channel", "has no channel 'value'", "it has: density"});
}

TEST_F(CliBadInput, GeneratorDimsWithOne) {
  expectSceneRejected([](Json& j) { j["volume"]["dims"] = {1, 4, 4}; }, {"volume.dims", "dims[0] = 1", "at least 2"});
}

TEST_F(CliBadInput, GeneratorDimsOverflow) {
  expectSceneRejected([](Json& j) { j["volume"]["dims"] = {2000000000, 2000000000, 2000000000}; },
                      {"volume.dims", "overflow"});
  // Beyond int: rejected before any conversion.
  expectSceneRejected([](Json& j) { j["volume"]["dims"] = {4, 4, 1e12}; }, {"volume.dims", "integers"});
}

TEST_F(CliBadInput, DtZero) {
  expectSceneRejected([](Json& j) { j["render"]["dt"] = 0; }, {"render.dt = 0", "> 0"});
}

TEST_F(CliBadInput, DtNegative) {
  expectSceneRejected([](Json& j) { j["render"]["dt"] = -1; }, {"render.dt = -1", "> 0"});
}

TEST_F(CliBadInput, DtString) {
  expectSceneRejected([](Json& j) { j["render"]["dt"] = "0.5"; }, {"render.dt", "must be a number", "\"0.5\""});
}

TEST_F(CliBadInput, FovZero) {
  expectSceneRejected([](Json& j) { j["camera"]["fov_deg"] = 0; }, {"camera.fov_deg = 0", "(0, 180)"});
}

TEST_F(CliBadInput, Fov180) {
  expectSceneRejected([](Json& j) { j["camera"]["fov_deg"] = 180; }, {"camera.fov_deg = 180", "(0, 180)"});
}

TEST_F(CliBadInput, ZeroSizedImage) {
  expectSceneRejected([](Json& j) { j["camera"]["size"] = {0, 16}; }, {"camera.size = [0, 16]"});
  expectSceneRejected([](Json& j) { j["camera"]["size"] = {16, -3}; }, {"camera.size = [16, -3]"});
}

TEST_F(CliBadInput, TfResZero) {
  expectSceneRejected([](Json& j) { j["render"]["tf_res"] = 0; }, {"render.tf_res = 0"});
}

TEST_F(CliBadInput, TfResolutionZero) {
  expectSceneRejected([](Json& j) { j["transfer_function"]["resolution"] = 0; },
                      {"transfer_function.resolution", "= 0"});
}

TEST_F(CliBadInput, TfSpaceRangeLoEqualsHi) {
  expectSceneRejected([](Json& j) { j["tf_space"][0]["range"] = {0.5, 0.5}; }, {"tf_space[0].range", "lo must be < hi"});
}

TEST_F(CliBadInput, UnknownMode) {
  expectSceneRejected([](Json& j) { j["render"]["mode"] = "preintegrated"; },
                      {"render.mode", "'preintegrated'", "postclass"});
}

TEST_F(CliBadInput, OtherBadValues) {
  expectSceneRejected([](Json& j) { j["render"]["tag_rule"] = "front"; }, {"render.tag_rule", "'front'"});
  expectSceneRejected([](Json& j) { j["render"]["ert"] = 1.5; }, {"render.ert = 1.5"});
  expectSceneRejected([](Json& j) { j["render"]["background"] = {0, 2, 0}; }, {"render.background[1] = 2"});
  expectSceneRejected([](Json& j) { j["camera"]["up"] = {1, 1, 1}; j["camera"]["eye"] = {100, 100, 100}; j["camera"]["target"] = {0, 0, 0}; },
                      {"camera.up", "parallel"});
  expectSceneRejected([](Json& j) { j.erase("transfer_function"); }, {"transfer_function", "missing"});
}

// ---------------------------------------------------------------------------------------
// Command-line errors.

TEST_F(CliBadInput, FlagDtZero) {
  const std::string text = smallDemo().dump();
  expectRejected([&] { return render(text, "--dt 0"); }, {"--dt", "> 0"});
  expectRejected([&] { return render(text, "--dt -2"); }, {"--dt", "> 0"});
}

TEST_F(CliBadInput, FlagSizeZero) {
  const std::string text = smallDemo().dump();
  expectRejected([&] { return render(text, "--size 0x4"); }, {"--size", "'0x4'"});
}

TEST_F(CliBadInput, FlagSizeNotWxH) {
  const std::string text = smallDemo().dump();
  expectRejected([&] { return render(text, "--size abc"); }, {"--size", "'abc'"});
  expectRejected([&] { return render(text, "--size 16x16x2"); }, {"--size", "'16x16x2'"});
  expectRejected([&] { return render(text, "--size 16"); }, {"--size", "'16'"});
}

TEST_F(CliBadInput, FlagModeUnknown) {
  const std::string text = smallDemo().dump();
  expectRejected([&] { return render(text, "--mode nope"); }, {"--mode", "'nope'", "postclass"});
}

TEST_F(CliBadInput, FlagNotANumber) {
  const std::string text = smallDemo().dump();
  expectRejected([&] { return render(text, "--dt fast"); }, {"--dt", "fast"}, false);
  expectRejected([&] { return render(text, "--bogus-flag 1"); }, {"--bogus-flag"}, false);
}

TEST_F(CliBadInput, FlagOtherValues) {
  const std::string text = smallDemo().dump();
  expectRejected([&] { return render(text, "--tf-res 0"); }, {"--tf-res"});
  expectRejected([&] { return render(text, "--ds 0"); }, {"--ds"});
  expectRejected([&] { return render(text, "--tile 0"); }, {"--tile"});
  expectRejected([&] { return render(text, "--threads -1"); }, {"--threads"});
  expectRejected([&] { return render(text, "--precision half"); }, {"--precision"});
}

TEST_F(CliBadInput, OutputNotExr) {
  writeText(scenePath(), smallDemo().dump());
  for (const std::string name : {"out.png", "out", "out.exr.tmp", "out.EXRX"}) {
    SCOPED_TRACE(name);
    const std::string o = dir.file(name);
    expectRejected([&] { return runCli("render " + quote(scenePath()) + " -o " + quote(o)); }, {o, ".exr"});
    EXPECT_FALSE(fs::exists(o));
  }
}

TEST_F(CliBadInput, OutputsNeverOverwriteTheSceneFile) {
  // -o scene.exr makes the stats sidecar scene.json: the scene itself.
  const std::string text = smallDemo().dump(2);
  writeText(scenePath(), text);
  const CliResult r = runCli("render " + quote(scenePath()) + " -o " + quote(dir.file("scene.exr")) + " -q");
  EXPECT_EQ(readText(scenePath()), text) << "the scene file was overwritten; exit " << r.exitCode << "\n" << r.output;
  if (r.exitCode != 0) {
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_FALSE(fs::exists(dir.file("scene.exr")));
  }
  // The same through --png.
  const CliResult p = runCli("render " + quote(scenePath()) + " -o " + quote(out()) + " --png " + quote(scenePath()) + " -q");
  EXPECT_EQ(readText(scenePath()), text) << "the scene file was overwritten; exit " << p.exitCode << "\n" << p.output;
}

TEST_F(CliBadInput, OutputDirectoryMissing) {
  writeText(scenePath(), smallDemo().dump());
  const std::string o = dir.file("nodir/out.exr");
  expectRejected([&] { return runCli("render " + quote(scenePath()) + " -o " + quote(o)); }, {o, "does not exist"});
}

TEST_F(CliBadInput, MissingArguments) {
  expectRejected([&] { return runCli("render -o " + quote(out())); }, {"scene is required"}, false);
  expectRejected([&] { return runCli("render " + quote(scenePath())); }, {"-o OUT.exr is required"});
}

// ---------------------------------------------------------------------------------------
// Success, atomicity, help.

TEST_F(CliBadInput, GoodRenderWritesAllThreeOutputs) {
  const CliResult r = render(smallDemo().dump(2));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir.file("out.exr")));
  EXPECT_TRUE(fs::exists(dir.file("out.png")));
  ASSERT_TRUE(fs::exists(dir.file("out.json")));
  EXPECT_GT(fs::file_size(dir.file("out.exr")), 0u);
  EXPECT_GT(fs::file_size(dir.file("out.png")), 0u);
  EXPECT_EQ(countFiles(dir.path()), 4);  // scene + 3 outputs, no temporaries
  const Json j = Json::parse(readText(dir.file("out.json")));
  ASSERT_TRUE(j.contains("scene_hash"));
  ASSERT_TRUE(j["scene_hash"].is_string());
  EXPECT_EQ(j["scene_hash"].get<std::string>().size(), 16u);
  ASSERT_TRUE(j.contains("stats"));
  EXPECT_EQ(j["stats"]["rays"], 256);  // 16 × 16
  EXPECT_GT(j["stats"]["samples"].get<double>(), 0.0);
  EXPECT_EQ(j["scene"]["camera"]["size"], Json({16, 16}));
  EXPECT_EQ(j["scene"]["render"]["tag_rule"], "back");
  EXPECT_EQ(j["sanitized_voxels"]["value"]["nan"], 0);
  // The hash is the one the library computes for the same scene.
  Expected<io::LoadedScene> loaded = io::loadScene(scenePath());
  ASSERT_TRUE(loaded) << loaded.status().message();
  EXPECT_EQ(j["scene_hash"].get<std::string>(), loaded->hash);
  EXPECT_TRUE(contains(r.output, "image: ")) << r.output;
}

TEST_F(CliBadInput, GoodRenderWithFlagOverrides) {
  const CliResult r = render(smallDemo().dump(2), "--size 8x4 --dt 0.5 --no-png -q");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(r.output, "");  // -q: nothing on success
  EXPECT_FALSE(fs::exists(dir.file("out.png")));
  const Json j = Json::parse(readText(dir.file("out.json")));
  EXPECT_EQ(j["stats"]["rays"], 32);
  EXPECT_EQ(j["scene"]["render"]["dt"], 0.5);
  EXPECT_EQ(j["scene"]["camera"]["size"], Json({8, 4}));
}

TEST_F(CliBadInput, FailedRenderLeavesExistingOutputsByteIdentical) {
  const std::string good = smallDemo().dump(2);
  ASSERT_EQ(render(good).exitCode, 0);
  const std::string exr = readText(dir.file("out.exr"));
  const std::string png = readText(dir.file("out.png"));
  const std::string json = readText(dir.file("out.json"));
  ASSERT_FALSE(exr.empty());
  const int before = countFiles(dir.path());

  Json bad = smallDemo();
  bad["render"]["dt"] = 0;
  const CliResult r1 = render(bad.dump(2));
  EXPECT_EQ(r1.exitCode, 2) << r1.output;
  const CliResult r2 = render(good, "--size 0x4");
  EXPECT_EQ(r2.exitCode, 2) << r2.output;
  bad = smallDemo();
  bad["camera"]["fovv"] = 1;
  const CliResult r3 = render(bad.dump(2));
  EXPECT_EQ(r3.exitCode, 2) << r3.output;

  EXPECT_EQ(countFiles(dir.path()), before);
  EXPECT_TRUE(readText(dir.file("out.exr")) == exr) << "out.exr changed";
  EXPECT_TRUE(readText(dir.file("out.png")) == png) << "out.png changed";
  EXPECT_TRUE(readText(dir.file("out.json")) == json) << "out.json changed";
}

TEST(CliHelp, TopLevelHelp) {
  const CliResult r = runCli("--help");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  for (const char* s : {"render", "demo", "info", "Exit codes"}) EXPECT_TRUE(contains(r.output, s)) << s << "\n" << r.output;
}

TEST(CliHelp, RenderHelpMentionsEveryDefault) {
  const CliResult r = runCli("render --help");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  // Every option that takes a value and is not required states its default.
  int checked = 0;
  for (const char* opt : {"--png", "--mode", "--dt", "--ds", "--tf-res", "--size", "--threads", "--tile", "--precision"}) {
    SCOPED_TRACE(opt);
    std::string line;
    std::istringstream in(r.output);
    bool found = false;
    while (std::getline(in, line)) {
      const auto p = line.find(std::string(opt) + " ");
      if (p == std::string::npos || line.find_first_not_of(' ') != p) continue;
      found = true;
      EXPECT_TRUE(contains(line, "default")) << line;
      ++checked;
    }
    EXPECT_TRUE(found) << r.output;
  }
  EXPECT_EQ(checked, 9);
  EXPECT_TRUE(contains(r.output, "default: the scene's, else 1)")) << r.output;           // --dt
  EXPECT_TRUE(contains(r.output, "default: the scene's, else 512x512")) << r.output;       // --size
  EXPECT_TRUE(contains(r.output, "default: the scene's, else 1024")) << r.output;          // --tf-res
}

TEST(CliHelp, DemoHelpMentionsDefaults) {
  const CliResult r = runCli("demo --help");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "default: peakcast_demo.exr")) << r.output;
  EXPECT_TRUE(contains(r.output, "--dt")) << r.output;
}

TEST(CliHelp, NoSubcommandFails) {
  const CliResult r = runCli("");
  EXPECT_NE(r.exitCode, 0) << r.output;
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "subcommand")) << r.output;
}

TEST(CliHelp, UnknownSubcommandFails) {
  const CliResult r = runCli("paint");
  EXPECT_EQ(r.exitCode, 2) << r.output;
}

// ---------------------------------------------------------------------------------------
// Non-finite voxels.

TEST(CliSanitize, NanAndInfVoxelsAreReplacedAndCounted) {
  TempDir dir;
  Volume v;
  v.dims = {4, 4, 4};
  Channel c;
  c.name = "value";
  c.kind = FieldKind::kGrid;
  c.data.resize(v.nodeCount());
  for (std::size_t i = 0; i < c.data.size(); ++i) c.data[i] = float(i % 8) / 8.0f;  // [0, 0.875]
  c.data[5] = std::numeric_limits<float>::quiet_NaN();
  c.data[17] = std::numeric_limits<float>::infinity();
  c.data[30] = -std::numeric_limits<float>::infinity();
  c.data[31] = -std::numeric_limits<float>::infinity();
  v.channels.push_back(c);  // not sanitised: the file holds the non-finite values
  ASSERT_TRUE(io::writeRawVolume(v, dir.file("vol.json")));

  Json j = smallDemo();
  j["volume"] = Json{{"file", "vol.json"}};
  j["tf_space"] = Json::parse(R"([{"channel": "value"}])");  // range from the data
  j["camera"]["eye"] = {20, 15, 12};
  j["camera"]["target"] = {1.5, 1.5, 1.5};
  writeText(dir.file("scene.json"), j.dump(2));
  const CliResult r = runCli("render " + quote(dir.file("scene.json")) + " -o " + quote(dir.file("out.exr")));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "warning")) << r.output;
  EXPECT_TRUE(contains(r.output, "channel 'value'")) << r.output;
  EXPECT_TRUE(contains(r.output, "replaced 1 NaN")) << r.output;
  EXPECT_TRUE(contains(r.output, "2 −Inf")) << r.output;
  EXPECT_TRUE(contains(r.output, "1 +Inf")) << r.output;
  EXPECT_TRUE(contains(r.output, dir.file("vol.json"))) << r.output;

  const Json out = Json::parse(readText(dir.file("out.json")));
  ASSERT_TRUE(out.contains("sanitized_voxels"));
  EXPECT_EQ(out["sanitized_voxels"]["value"]["nan"], 1);
  EXPECT_EQ(out["sanitized_voxels"]["value"]["pos_inf"], 1);
  EXPECT_EQ(out["sanitized_voxels"]["value"]["neg_inf"], 2);
  // The range is over the finite values.
  EXPECT_EQ(out["scene"]["tf_space"][0]["range"], Json({0.0, 0.875}));
  EXPECT_TRUE(fs::exists(dir.file("out.exr")));
}

TEST(CliSanitize, CleanVolumeHasNoWarning) {
  TempDir dir;
  Volume v;
  v.dims = {3, 3, 3};
  Channel c;
  c.name = "value";
  c.data.assign(v.nodeCount(), 0.5f);
  c.data[0] = 0.0f;
  v.channels.push_back(c);
  ASSERT_TRUE(io::writeRawVolume(v, dir.file("vol.json")));
  Json j = smallDemo();
  j["volume"] = Json{{"file", "vol.json"}};
  j["camera"]["eye"] = {20, 15, 12};
  j["camera"]["target"] = {1, 1, 1};
  writeText(dir.file("scene.json"), j.dump(2));
  const CliResult r = runCli("render " + quote(dir.file("scene.json")) + " -o " + quote(dir.file("out.exr")));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_FALSE(contains(r.output, "warning")) << r.output;
  const Json out = Json::parse(readText(dir.file("out.json")));
  EXPECT_EQ(out["sanitized_voxels"]["value"]["nan"], 0);
  EXPECT_EQ(out["sanitized_voxels"]["value"]["neg_inf"], 0);
  EXPECT_EQ(out["sanitized_voxels"]["value"]["pos_inf"], 0);
}

}  // namespace
}  // namespace peakcast
