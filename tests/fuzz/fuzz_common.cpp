#include "fuzz_common.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "peakcast/renderer.h"

namespace peakcast::fuzz {

namespace fs = std::filesystem;

namespace {

constexpr const char* kScene = R"({"peakcast": 1,
  "volume": {"generator": "marschner-lobb", "dims": [8, 8, 8]},
  "tf_space": [{"channel": "value", "range": [0, 1]}],
  "transfer_function": {"type": "piecewise-linear", "resolution": 64,
                        "points": [[0, 0, [0, 0, 1]], [0.5, 0.8, [1, 1, 0]], [1, 0, [1, 0, 0]]]},
  "camera": {"eye": [20, 15, 12], "size": [4, 4]},
  "render": {"mode": "postclass", "dt": 1.0}})";

constexpr const char* kPreset = R"([{"Name": "a", "ColorSpace": "RGB",
  "RGBPoints": [0, 0, 0, 1, 0.5, 1, 1, 1, 1, 1, 0, 0], "Points": [0, 0, 0.5, 0, 1, 1, 0.5, 0]}])";

constexpr const char* kRawSidecar = R"({"peakcast_raw": 1, "dims": [8, 8, 8], "dtype": "uint8",
  "channels": [{"name": "value", "file": "vol.raw"}, {"name": "second", "file": "vol.raw"}]})";

void writePng(const std::string& path, int w, int h) {
  std::vector<unsigned char> px(std::size_t(w) * h * 4);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = (unsigned char)(i * 37 % 256);
  auto out = OIIO::ImageOutput::create(path);
  if (!out) return;
  OIIO::ImageSpec spec(w, h, 4, OIIO::TypeDesc::UINT8);
  if (out->open(path, spec)) out->write_image(OIIO::TypeDesc::UINT8, px.data());
  out->close();
}

struct Scratch {
  std::string dir;
  Scratch() {
    std::string tmpl = (fs::temp_directory_path() / "peakcast-fuzz-XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) std::abort();
    dir = tmpl;
    put("scene.json", kScene);
    put("preset.json", kPreset);
    put("vol.json", kRawSidecar);
    std::string raw(512, '\0');
    for (std::size_t i = 0; i < raw.size(); ++i) raw[i] = char(i * 7 % 256);
    put("vol.raw", raw);
    writePng(dir + "/tf1.png", 16, 1);
    writePng(dir + "/tf2.png", 8, 8);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string put(const std::string& name, std::string_view data) const {
    const std::string path = dir + "/" + name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(data.data(), std::streamsize(data.size()));
    return path;
  }
};

const Scratch& scratch() {
  static const Scratch s;
  return s;
}

bool builtinGenerator(const std::string& g) { return g == "marschner-lobb" || g == "ramp" || g == "sphere"; }

/// Product of the entries > 1 of a numeric array (others are left to peakcast's validation).
double product(const io::Json& a) {
  double p = 1.0;
  for (const io::Json& x : a)
    if (x.is_number() && x.get<double>() > 1.0) p *= x.get<double>();
  return p;
}

bool pathsLocal(const io::Json& v) {
  if (v.is_string()) return v.get<std::string>().find('/') == std::string::npos;
  if (v.is_array())
    for (const io::Json& x : v)
      if (!pathsLocal(x)) return false;
  return true;
}

bool tooLarge(const io::Json& j, double scalarCap) {
  if (j.is_array()) {
    for (const io::Json& x : j)
      if (tooLarge(x, scalarCap)) return true;
    return false;
  }
  if (!j.is_object()) return false;
  if (j.contains("generator") && j["generator"].is_string() && !builtinGenerator(j["generator"].get<std::string>()) &&
      !j.contains("dims"))
    return true;  // a registered generator's preset dims are full-size data sets
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const io::Json& v = it.value();
    // Only sizes that peakcast's own validation would accept are skipped (dims up to 2^40
    // nodes, resolutions up to 2^26): larger ones still exercise the validation.
    if ((k == "dims" || k == "resample_dims") && v.is_array() && product(v) > kMaxVoxels &&
        product(v) <= double(std::uint64_t(1) << 40))
      return true;
    if ((k == "resolution" || k == "effective_resolution" || k == "rasterize" || k == "tf_res" ||
         k == "table_resolution" || k == "substeps" || k == "res") &&
        v.is_number() && v.get<double>() > scalarCap && v.get<double>() <= double(1 << 26))
      return true;
    // Fuzz-only: a path may name only files of the scratch folder (no "/"), so an input
    // cannot point a reader at /dev/zero, a FIFO or a multi-gigabyte file.
    if ((k == "file" || k == "scenes" || k == "cache") && !pathsLocal(v)) return true;
    if (tooLarge(v, scalarCap)) return true;
  }
  return false;
}

}  // namespace

const std::string& scratchDir() { return scratch().dir; }

std::string writeScratch(const std::string& name, std::string_view data) { return scratch().put(name, data); }

bool sizeGuard(const io::Json& doc) {
  // A TF of M axes at resolution W has W^M texels: the per-axis cap shrinks with M.
  std::size_t M = 1;
  if (doc.is_object() && doc.contains("tf_space") && doc["tf_space"].is_array())
    M = std::max<std::size_t>(1, doc["tf_space"].size());
  const double cap = std::min(kMaxRes, std::floor(std::pow(kMaxTexels, 1.0 / double(M))));
  return !tooLarge(doc, cap);
}

void renderTiny(io::LoadedScene& loaded) {
  Scene& s = loaded.scene;
  s.camera.width = 4;
  s.camera.height = 4;
  s.render.threads = 1;
  s.render.tileSize = 4;
  s.render.maxTfSamples = std::min<std::int64_t>(s.render.maxTfSamples, 256);
  if (s.volume) {
    const glm::dvec3 d = s.volume->boxHi() - s.volume->boxLo();
    const double diag = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    if (std::isfinite(diag) && diag > 0.0) s.render.dt = std::max(s.render.dt, diag / 64.0);
  }
  if (!validateScene(s, "fuzz")) return;
  (void)render(s);
}

void renderVolumeFile(const std::string& file, const std::string& channel) {
  io::Json scene = io::Json::parse(R"({"peakcast": 1,
    "transfer_function": {"type": "piecewise-linear", "resolution": 64,
                          "points": [[0, 0, [0, 0, 1]], [0.5, 0.8, [1, 1, 0]], [1, 0, [1, 0, 0]]]},
    "camera": {"eye": [20, 15, 12], "target": [3.5, 3.5, 3.5], "size": [4, 4]}})");
  scene["volume"] = {{"file", file}};
  scene["tf_space"] = io::Json::array({{{"channel", channel}}});
  Expected<io::LoadedScene> s = io::loadSceneText(scene.dump(), "fuzz.json", scratchDir());
  if (s) renderTiny(s.value());
}

bool tryParse(const std::string& text, io::Json& out) {
  try {
    out = io::parseJsonText(text, "fuzz");
    return true;
  } catch (const InputError&) {
    return false;
  }
}

}  // namespace peakcast::fuzz
