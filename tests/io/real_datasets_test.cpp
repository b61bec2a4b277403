// The real data sets of data_gen/real/ as the Debian 12 packages ship them: dims, value
// ranges and missing-value masks (numbers measured on the packages; VTK 9.1 for the
// resampled one), the conversion round trip bit for bit, the shipped scenes rendered from a
// fresh conversion, and truncated or mismatching real inputs refused.
//
// The sources are looked up where the packages install them (mricron-data, ferret-datasets)
// and in data_gen/real/cache/ (mayavi2's data file, which scripts/install-deps.sh fetches
// through `data_gen/real/fetch.sh --sources`; PEAKCAST_REAL_CACHE overrides the cache).
// A missing source fails the test with what to run; PEAKCAST_SKIP_REAL_DATA=1 skips instead.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/convert.h"
#include "core/json_reader.h"
#include "io/netcdf_reader.h"
#include "io/scene_io.h"
#include "io/sha256.h"
#include "io/volume_io.h"
#include "peakcast/renderer.h"
#include "test_util.h"

namespace peakcast::io {
namespace {

namespace fs = std::filesystem;
using peakcast::test::runCli;
using peakcast::test::TempDir;

constexpr const char* kCh2 = "usr/share/mricron/templates/ch2.nii.gz";
constexpr const char* kLevitus = "usr/share/ferret-vis/data/levitus_climatology.cdf";
constexpr const char* kFire = "usr/share/doc/mayavi2/examples/mayavi/data/fire_ug.vtu";

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

std::string cacheDir() {
  const char* env = std::getenv("PEAKCAST_REAL_CACHE");
  return env && *env ? std::string(env) : std::string(PEAKCAST_SOURCE_DIR) + "/data_gen/real/cache";
}

/// The installed file, else the cache's copy, else "".
std::string findSource(const std::string& package, const std::string& rel) {
  if (fs::is_regular_file("/" + rel)) return "/" + rel;
  const std::string cached = cacheDir() + "/" + package + "/" + rel;
  return fs::is_regular_file(cached) ? cached : std::string();
}

bool skipAllowed() {
  const char* env = std::getenv("PEAKCAST_SKIP_REAL_DATA");
  return env && std::string(env) == "1";
}

#define REQUIRE_SOURCE(var, package, rel)                                                                \
  const std::string var = findSource(package, rel);                                                      \
  if (var.empty()) {                                                                                     \
    const std::string why = std::string("/") + rel + " (Debian package " + package + ") is neither installed nor in " + \
                            cacheDir() + ": run `bash scripts/install-deps.sh` (or `bash data_gen/real/fetch.sh --sources`)"; \
    if (skipAllowed()) GTEST_SKIP() << why;                                                              \
    FAIL() << why;                                                                                       \
  }

std::uint32_t bits(float f) { return std::bit_cast<std::uint32_t>(f); }

std::vector<float> readFloats(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<float> out(fs::file_size(path) / 4);
  in.read(reinterpret_cast<char*>(out.data()), std::streamsize(out.size() * 4));
  return out;
}

std::uint64_t nanCount(const Channel& c) {
  std::uint64_t n = 0;
  for (float v : c.data) n += std::isnan(v);
  return n;
}

/// `peakcast convert` into `out` (a .json path), then: the sidecar's checksums are the files',
/// every raw file holds the in-process conversion's values bit for bit (NaN included), and
/// the renderer's loader reads them back (NaN → lo, §1.2, counted).
void expectRoundTrip(const std::string& cliArgs, const std::string& out, const Converted& c) {
  auto r = runCli("convert " + cliArgs + " -o " + out + " -q");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Json side = parseJsonFile(out);
  const Json& outputs = side["provenance"]["outputs"];
  ASSERT_EQ(outputs.size(), c.volume.channels.size());
  for (const Json& o : outputs)
    EXPECT_EQ(o["sha256"], *sha256File((fs::path(out).parent_path() / o["file"].get<std::string>()).string())) << o;
  Expected<Volume> back = readVolume(out, {}, "round trip");
  ASSERT_TRUE(back) << back.status().message();
  EXPECT_EQ(back->dims, c.volume.dims);
  EXPECT_EQ(back->spacing, c.volume.spacing);
  EXPECT_EQ(back->origin, c.volume.origin);
  for (const Channel& want : c.volume.channels) {
    const std::string raw = (fs::path(out).parent_path() / (fs::path(out).stem().string() + "." + want.name + ".raw")).string();
    const std::vector<float> f = readFloats(raw);
    ASSERT_EQ(f.size(), want.data.size()) << want.name;
    std::uint64_t differ = 0;
    for (std::size_t n = 0; n < f.size(); ++n) differ += bits(f[n]) != bits(want.data[n]);
    EXPECT_EQ(differ, 0u) << want.name;
    const Channel& got = back->channels[std::size_t(back->findChannel(want.name))];
    EXPECT_EQ(got.sanitized.nan, nanCount(want)) << want.name;
    EXPECT_EQ(got.lo, want.lo) << want.name;
    EXPECT_EQ(got.hi, want.hi) << want.name;
  }
}

// ---- mricron-data: ch2.nii.gz ------------------------------------------------------------

TEST(RealDatasets, Ch2AsShippedAndRoundTrip) {
  REQUIRE_SOURCE(src, "mricron-data", kCh2);
  ConvertOptions o;
  o.expectDims = glm::ivec3(181, 217, 181);
  Expected<Converted> c = convertSource(src, o);
  ASSERT_TRUE(c) << c.status().message();
  const Volume& v = c->volume;
  EXPECT_EQ(v.spacing, glm::dvec3(1.0));
  ASSERT_EQ(v.channels.size(), 1u);  // no NaN in a uint8 volume, so no mask
  EXPECT_EQ(v.channels[0].lo, 0.0);
  EXPECT_EQ(v.channels[0].hi, 254.0);
  EXPECT_EQ(c->provenance["fields"][0]["nifti_datatype"], "uint8");
  EXPECT_EQ(c->provenance["sform_code"], 4);
  // The voxels are the file's bytes after its 352-byte header, in order (gzip as the oracle).
  FILE* pipe = ::popen(("gzip -dc '" + src + "'").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::vector<unsigned char> bytes;
  unsigned char buf[1 << 16];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) bytes.insert(bytes.end(), buf, buf + n);
  ::pclose(pipe);
  ASSERT_EQ(bytes.size(), 352u + 181u * 217u * 181u);
  std::uint64_t differ = 0, zero = 0;
  for (std::size_t n = 0; n < v.channels[0].data.size(); ++n) {
    differ += v.channels[0].data[n] != float(bytes[352 + n]);
    zero += bytes[352 + n] == 0;
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(zero, 2957530u);  // background (air) voxels, measured on the package
  TempDir dir;
  expectRoundTrip(src, dir.file("ch2.json"), *c);
}

// ---- ferret-datasets: levitus_climatology.cdf ------------------------------------------

TEST(RealDatasets, LevitusAsShippedAndRoundTrip) {
  REQUIRE_SOURCE(src, "ferret-datasets", kLevitus);
  Expected<netcdf::File> f = netcdf::readHeader(src);
  ASSERT_TRUE(f) << f.status().message();
  ASSERT_NE(f->find("TEMP"), nullptr);
  ASSERT_NE(f->find("SALT"), nullptr);
  EXPECT_EQ(f->shape(*f->find("TEMP")), (std::vector<std::uint64_t>{20, 180, 360}));
  EXPECT_EQ(f->find("TEMP")->attribute("missing_value")->values, std::vector<double>{double(-1e10f)});
  ConvertOptions o;
  o.fields = {"TEMP", "SALT"};
  o.expectDims = glm::ivec3(360, 180, 20);
  o.flipZ = true;  // as data_gen/real/fetch.sh converts it
  Expected<Converted> c = convertSource(src, o);
  ASSERT_TRUE(c) << c.status().message();
  const Volume& v = c->volume;
  ASSERT_EQ(v.channels.size(), 3u);
  const Channel &t = v.channels[0], &s = v.channels[1], &mask = v.channels[2];
  EXPECT_EQ(mask.name, "mask");
  EXPECT_NEAR(t.lo, -2.02, 1e-5);  // °C
  EXPECT_NEAR(t.hi, 29.74, 1e-5);
  EXPECT_NEAR(s.lo, 4.641, 1e-5);  // ppt
  EXPECT_NEAR(s.hi, 40.823, 1e-5);
  // Land (and sea floor) is missing in both fields at the same 577275 of 1296000 nodes
  // (44.5 %); the mask is 0 exactly there, and 1 elsewhere.
  std::uint64_t land = 0, disagree = 0, surfaceLand = 0;
  for (std::size_t n = 0; n < t.data.size(); ++n) {
    const bool a = std::isnan(t.data[n]), b = std::isnan(s.data[n]);
    disagree += a != b || mask.data[n] != (a ? 0.0f : 1.0f);
    land += a;
    surfaceLand += a && n >= 19u * 360u * 180u;  // after flip_z, the surface is z = 19
  }
  EXPECT_EQ(land, 577275u);
  EXPECT_EQ(disagree, 0u);
  EXPECT_EQ(surfaceLand, 22636u);  // 34.9 % of the surface level
  EXPECT_EQ(c->provenance["mask"]["masked_nodes"], 577275);
  EXPECT_EQ(c->provenance["axes"][2]["values"],
            Json({0, 10, 20, 30, 50, 75, 100, 150, 200, 300, 400, 600, 800, 1000, 1200, 1500, 2000, 3000, 4000, 5000}));
  EXPECT_EQ(c->provenance["axes"][0]["first"], 20.5);
  EXPECT_EQ(c->provenance["axes"][0]["step"], 1.0);
  TempDir dir;
  expectRoundTrip(src + " --fields TEMP,SALT --flip-z", dir.file("levitus.json"), *c);
}

// ---- mayavi2: fire_ug.vtu ---------------------------------------------------------------

TEST(RealDatasets, FireAsShippedAndRoundTrip) {
  REQUIRE_SOURCE(src, "mayavi2", kFire);
  ConvertOptions o;
  o.fields = {"t", "mfrac"};
  o.vorticityOf = "uvw";
  o.resampleDims = glm::ivec3(121, 51, 49);
  Expected<Converted> c = convertSource(src, o);
  ASSERT_TRUE(c) << c.status().message();
  const Json& p = c->provenance;
  EXPECT_EQ(p["source_points"], 12323);
  EXPECT_EQ(p["source_cells"], 10462);
  const std::vector<double> bounds{0.0, 6.0, 0.0, 2.5, 0.0, 2.4};
  for (int m = 0; m < 6; ++m) EXPECT_NEAR(p["source_bounds"][m].get<double>(), bounds[std::size_t(m)], 1e-6);
  const Volume& v = c->volume;
  ASSERT_EQ(v.channels.size(), 4u);
  EXPECT_NEAR(v.spacing.x, 0.05, 1e-6);
  EXPECT_NEAR(v.spacing.z, 0.05, 1e-6);
  // vtkResampleToImage (VTK 9.1) finds a cell for 296835 of the 302379 nodes (98.2 %): the
  // rest lie on the domain's faces or in the unmeshed wall between the two rooms (x = 3).
  const Channel& mask = v.channels[3];
  std::uint64_t invalid = 0;
  for (float m : mask.data) invalid += m == 0.0f;
  EXPECT_EQ(invalid, 5544u);
  for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(nanCount(v.channels[std::size_t(ch)]), 5544u) << v.channels[std::size_t(ch)].name;
  EXPECT_NEAR(v.channels[0].lo, 298.453, 1e-3);  // t, K (the source's range is [298.381, 692.24])
  EXPECT_NEAR(v.channels[0].hi, 691.978, 1e-3);
  EXPECT_NEAR(v.channels[1].lo, 0.0, 1e-6);  // mixture fraction
  EXPECT_NEAR(v.channels[1].hi, 0.51558, 1e-4);
  EXPECT_NEAR(v.channels[2].hi, 21.5708, 1e-3);  // vorticity, 1/s
  TempDir dir;
  expectRoundTrip(src + " --fields t,mfrac --vorticity-of uvw --resample-dims 121,51,49", dir.file("fire.json"), *c);
}

// ---- the shipped scenes, on a fresh conversion -------------------------------------------

TEST(RealDatasets, ShippedScenesRender) {
  REQUIRE_SOURCE(ch2, "mricron-data", kCh2);
  REQUIRE_SOURCE(levitus, "ferret-datasets", kLevitus);
  REQUIRE_SOURCE(fire, "mayavi2", kFire);
  TempDir dir;
  // The arguments of data_gen/real/fetch.sh.
  const std::vector<std::pair<std::string, std::string>> conversions{
      {"ch2", ch2}, {"levitus", levitus + " --fields TEMP,SALT --flip-z"},
      {"fire", fire + " --fields t,mfrac --vorticity-of uvw --resample-dims 121,51,49"}};
  for (const auto& [stem, args] : conversions) {
    auto r = runCli("convert " + args + " -q -o " + dir.file(stem + ".json"));
    ASSERT_EQ(r.exitCode, 0) << r.output;
  }
  int scenes = 0;
  for (const auto& e : fs::directory_iterator(std::string(PEAKCAST_SOURCE_DIR) + "/eval/scenes")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("real_", 0) != 0 || e.path().extension() != ".json") continue;
    ++scenes;
    const Json doc = parseJsonFile(e.path().string());
    const std::string file = doc["volume"]["file"];
    ASSERT_EQ(fs::path(file).parent_path(), fs::path("../../data_gen/real/out")) << name;  // fetch.sh's output
    const std::string stem = fs::path(file).stem().string();
    auto loaded = loadScene(e.path().string(), Json{{"volume", {{"file", dir.file(stem + ".json")}}},
                                                    {"camera", {{"size", {24, 24}}}}});
    ASSERT_TRUE(loaded) << name << ": " << loaded.status().message();
    RenderStats stats;
    auto film = render(loaded->scene, &stats);
    ASSERT_TRUE(film) << name << ": " << film.status().message();
    double alpha = 0.0, cx = 0.0, cy = 0.0;
    for (std::size_t i = 0; i < film->pixelCount(); ++i) {
      const double a = film->rgba[4 * i + 3];
      alpha += a;
      cx += a * (double(i % std::size_t(film->width)) + 0.5) / film->width;
      cy += a * (double(i / std::size_t(film->width)) + 0.5) / film->height;
    }
    EXPECT_GT(alpha, 0.5) << name;
    // The camera looks at the data where the file places it: the image's alpha centroid lies
    // in the middle of the frame (a volume moved by its scanner origin would leave it).
    EXPECT_NEAR(cx / alpha, 0.5, 0.1) << name;
    EXPECT_NEAR(cy / alpha, 0.5, 0.1) << name;  // ch2 before its sform was applied: 0.66
  }
  EXPECT_EQ(scenes, 4);
}

// ---- malformed real inputs ---------------------------------------------------------------

TEST(RealDatasets, TruncatedAndMismatchingInputsAreRefused) {
  REQUIRE_SOURCE(ch2, "mricron-data", kCh2);
  REQUIRE_SOURCE(levitus, "ferret-datasets", kLevitus);
  REQUIRE_SOURCE(fire, "mayavi2", kFire);
  TempDir dir;
  const fs::path out = dir.path() / "out";
  fs::create_directory(out);
  auto truncated = [&](const std::string& src, const std::string& name, std::size_t keep) {
    std::ifstream in(src, std::ios::binary);
    std::vector<char> b(keep);
    in.read(b.data(), std::streamsize(keep));
    std::ofstream o(dir.file(name), std::ios::binary);
    o.write(b.data(), std::streamsize(keep));
    return dir.file(name);
  };
  // Through the command: exit 2, the file named, nothing written.
  auto expectFail = [&](const std::string& args, const std::vector<std::string>& needles) {
    auto r = runCli("convert " + args + " -o " + (out / "x.json").string());
    EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.output;
    for (const auto& n : needles) EXPECT_TRUE(contains(r.output, n)) << args << "\n" << r.output;
    EXPECT_EQ(peakcast::test::countFiles(out), 0) << args;
  };
  const std::string cutCh2 = truncated(ch2, "ch2.nii.gz", 1000000);
  expectFail(cutCh2, {cutCh2, "truncated"});
  const std::string cutLevitus = truncated(levitus, "levitus.cdf", 3000000);
  expectFail(cutLevitus + " --fields TEMP,SALT", {cutLevitus, "variable 'TEMP' needs bytes up to", "truncated?"});
  const std::string cutFire = truncated(fire, "fire_ug.vtu", 300000);
  expectFail(cutFire + " --fields t", {cutFire});
  expectFail(levitus + " --fields TEMP,SALINITY", {levitus, "variable 'SALINITY' not found", "TEMP, SALT"});
  // In the library: a missing field or mismatching dims, named.
  auto refused = [&](const std::string& src, ConvertOptions o, const std::vector<std::string>& needles) {
    Expected<Converted> c = convertSource(src, o);
    ASSERT_FALSE(c);
    EXPECT_EQ(c.status().code(), ErrorCode::kBadInput);
    for (const auto& n : needles) EXPECT_TRUE(contains(c.status().message(), n)) << c.status().message();
  };
  ConvertOptions o;
  o.fields = {"TEMP", "ZAXLEVITR"};
  refused(levitus, o, {levitus, "variable 'ZAXLEVITR' has dims (ZAXLEVITR 20)"});
  o.fields = {"TEMP"};
  o.expectDims = glm::ivec3(360, 180, 19);
  refused(levitus, o, {levitus, "dims 360×180×20 do not match the expected 360×180×19"});
  o.fields.clear();
  o.expectDims = glm::ivec3(181, 217, 180);
  refused(ch2, o, {ch2, "dims 181×217×181 do not match"});
  o.fields = {"temperature"};
  o.expectDims.reset();
  refused(fire, o, {fire, "point array 'temperature' not found", "t (1)", "mfrac (1)"});
}

}  // namespace
}  // namespace peakcast::io
