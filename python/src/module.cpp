// peakcast — the Python extension _peakcast (python/peakcast/__init__.py is the API over it;
// docs/python.md). Each function loads a scene (a file, or JSON text with a directory for its
// relative paths), runs the library with the GIL released, and returns plain values: numpy
// arrays for images and volumes, JSON text for records (the package parses it). A failing
// Status becomes StatusError(message, exit code), which the package raises as peakcast.Error.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <exception>
#include <filesystem>
#include <functional>
#include <future>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/interrupt.h"
#include "core/json_reader.h"
#include "core/memory_budget.h"
#include "data_gen/generator.h"
#include "eval/conformance/conformance.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/probe_json.h"
#include "io/render_overrides.h"
#include "io/render_stats_json.h"
#include "io/scene_io.h"
#include "peakcast/metrics.h"
#include "peakcast/probe.h"
#include "peakcast/renderer.h"

namespace py = pybind11;

namespace peakcast::python {

using io::Json;

namespace {

/// A failing Status carried to the translator, which raises StatusError(message, exit code).
struct StatusException : std::exception {
  Status status;
  explicit StatusException(Status s) : status(std::move(s)) {}
  const char* what() const noexcept override { return status.message().c_str(); }
};

[[noreturn]] void raise(const Status& s) { throw StatusException(s); }
[[noreturn]] void badInput(const std::string& message) { raise(Status::badInput(message)); }

PyObject* gStatusError = nullptr;

/// Runs `work` on another thread with the GIL released, while this thread polls Python's
/// signal handlers every 50 ms: a KeyboardInterrupt sets peakcast's interrupt flag
/// (src/core/interrupt.h), which the renderer and the loaders poll, and the call then fails as
/// interrupted (exit code 130). Should `work` finish before it notices, the KeyboardInterrupt
/// itself is raised.
Status runReleased(const std::function<Status()>& work) {
  Status status;
  std::exception_ptr error;
  bool signalled = false;
  PyObject *type = nullptr, *value = nullptr, *traceback = nullptr;
  {
    py::gil_scoped_release release;
    std::promise<void> done;
    std::future<void> finished = done.get_future();
    std::thread worker([&] {
      try {
        status = work();
      } catch (...) {
        error = std::current_exception();
      }
      done.set_value();
    });
    while (finished.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      if (signalled) continue;
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        signalled = true;
        PyErr_Fetch(&type, &value, &traceback);
        requestInterrupt(SIGINT);
      }
    }
    worker.join();
  }
  if (signalled) {
    clearInterrupt();
    if (!error && status.code() != ErrorCode::kInterrupted) {
      PyErr_Restore(type, value, traceback);
      throw py::error_already_set();
    }
    Py_XDECREF(type);
    Py_XDECREF(value);
    Py_XDECREF(traceback);
  }
  if (error) std::rethrow_exception(error);
  return status;
}

/// A numpy array that owns `v` (no copy): its memory is freed when the array is.
template <class T>
py::array ownedArray(std::vector<T>&& v, const std::vector<py::ssize_t>& shape) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, heap->data(), owner);
}

Json parseJson(const std::string& text, const std::string& what) {
  if (text.empty()) return Json();
  try {
    return io::parseJsonText(text, what);
  } catch (const InputError& e) {
    badInput(e.message);
  }
}

// ----------------------------------------------------------------------------------------------
// Scenes

/// One grid channel given as a numpy array indexed [z, y, x] (any strides), float32, uint8 or
/// uint16 (the package checked the dtype, the shape and native byte order).
struct ArrayChannel {
  std::string name;
  py::array array;
  char kind = 'f';  ///< 'f' float32, 'b' uint8, 'h' uint16
  const char* data = nullptr;
  py::ssize_t strides[3] = {0, 0, 0};
};

/// The scene source and what to merge over it.
struct SceneSpec {
  std::string path;  ///< a scene file, or empty: `text`
  std::string text, name, baseDir;
  Json patch;        ///< merged over the scene (RFC 7386), then the overrides
  io::RenderOverrides overrides;
  bool hasVolume = false;
  std::vector<ArrayChannel> channels;
  glm::ivec3 dims{0};
  glm::dvec3 spacing{1.0}, origin{0.0};
};

template <class T>
std::optional<T> optionalItem(const py::dict& d, const char* key) {
  if (!d.contains(key) || d[key].is_none()) return std::nullopt;
  return d[key].cast<T>();
}

io::RenderOverrides overridesOf(const py::dict& d) {
  io::RenderOverrides o;
  o.mode = optionalItem<std::string>(d, "mode");
  o.precision = optionalItem<std::string>(d, "precision");
  o.size = optionalItem<std::string>(d, "size");
  o.volumeBox = optionalItem<std::string>(d, "volume_box");
  o.simd = optionalItem<std::string>(d, "simd");
  o.packetMath = optionalItem<std::string>(d, "packet_math");
  o.channelLayout = optionalItem<std::string>(d, "channel_layout");
  o.dt = optionalItem<double>(d, "dt");
  o.ds = optionalItem<double>(d, "ds");
  o.tfRes = optionalItem<int>(d, "tf_res");
  o.threads = optionalItem<int>(d, "threads");
  o.tile = optionalItem<int>(d, "tile");
  return o;
}

SceneSpec sceneSpec(const std::string& path, const std::string& text, const std::string& name, const std::string& baseDir,
                    const std::string& patch, const py::dict& overrides, const py::object& volume,
                    const std::array<double, 3>& spacing, const std::array<double, 3>& origin) {
  SceneSpec s;
  s.path = path;
  s.text = text;
  s.name = name;
  s.baseDir = baseDir;
  s.patch = parseJson(patch, "patch");
  s.overrides = overridesOf(overrides);
  s.spacing = {spacing[0], spacing[1], spacing[2]};
  s.origin = {origin[0], origin[1], origin[2]};
  if (volume.is_none()) return s;
  s.hasVolume = true;
  for (const py::handle item : volume.cast<py::list>()) {
    const py::tuple t = item.cast<py::tuple>();
    ArrayChannel c;
    c.name = t[0].cast<std::string>();
    c.array = t[1].cast<py::array>();
    const py::dtype dt = c.array.dtype();
    const char kind = dt.kind();
    const py::ssize_t size = dt.itemsize();
    c.kind = kind == 'f' && size == 4 ? 'f' : kind == 'u' && size == 1 ? 'b' : kind == 'u' && size == 2 ? 'h' : 0;
    if (c.kind == 0 || c.array.ndim() != 3)
      badInput("volume['" + c.name + "']: a 3-D float32, uint8 or uint16 array is needed");
    const glm::ivec3 dims(int(c.array.shape(2)), int(c.array.shape(1)), int(c.array.shape(0)));
    if (s.channels.empty()) s.dims = dims;
    if (dims != s.dims) badInput("volume['" + c.name + "']: its shape differs from the first channel's");
    c.data = static_cast<const char*>(c.array.data());
    for (int m = 0; m < 3; ++m) c.strides[m] = c.array.strides(m);
    s.channels.push_back(std::move(c));
  }
  return s;
}

template <class T>
void copyChannel(const ArrayChannel& a, const glm::ivec3& dims, float* out) {
  // A C-contiguous float32 array is the linear order already (x fastest).
  if constexpr (std::is_same_v<T, float>)
    if (a.strides[2] == py::ssize_t(sizeof(float)) && a.strides[1] == py::ssize_t(sizeof(float)) * dims.x &&
        a.strides[0] == py::ssize_t(sizeof(float)) * dims.x * dims.y) {
      std::memcpy(out, a.data, sizeof(float) * std::size_t(dims.x) * std::size_t(dims.y) * std::size_t(dims.z));
      return;
    }
  std::size_t i = 0;
  for (int z = 0; z < dims.z; ++z)
    for (int y = 0; y < dims.y; ++y) {
      const char* row = a.data + z * a.strides[0] + y * a.strides[1];
      for (int x = 0; x < dims.x; ++x) {
        T v;
        std::memcpy(&v, row + x * a.strides[2], sizeof(T));
        out[i++] = float(v);
      }
    }
}

/// The arrays as a SuppliedVolume: only the channels the scene uses are copied (into float32,
/// within the memory budget).
io::SuppliedVolume suppliedVolume(const SceneSpec& s) {
  io::SuppliedVolume v;
  Json channels = Json::object();
  for (const ArrayChannel& c : s.channels)
    channels[c.name] = {{"dtype", c.kind == 'f' ? "float32" : c.kind == 'b' ? "uint8" : "uint16"}};
  v.resolved = {{"supplied", "numpy"},
                {"dims", {s.dims.x, s.dims.y, s.dims.z}},
                {"spacing", {s.spacing.x, s.spacing.y, s.spacing.z}},
                {"origin", {s.origin.x, s.origin.y, s.origin.z}},
                {"channels", channels}};
  v.build = [&s](const std::set<std::string>& needed) -> Expected<Volume> {
    Volume vol;
    vol.dims = s.dims;
    vol.spacing = s.spacing;
    vol.origin = s.origin;
    vol.source = "numpy arrays";
    std::string list;
    for (const ArrayChannel& c : s.channels) list += (list.empty() ? "" : ", ") + c.name;
    for (const std::string& n : needed) {
      const ArrayChannel* a = nullptr;
      for (const ArrayChannel& c : s.channels)
        if (c.name == n) a = &c;
      if (a == nullptr) return Status::badInput("volume has no channel '" + n + "'; it has: " + list);
      if (Status m = memory::check(memory::checkedMul(vol.nodeCount(), sizeof(float)),
                                   "volume['" + n + "']: the channel as float32");
          !m)
        return m;
      Channel ch;
      ch.name = n;
      ch.data.resize(vol.nodeCount());
      if (a->kind == 'f') copyChannel<float>(*a, vol.dims, ch.data.data());
      else if (a->kind == 'b') copyChannel<std::uint8_t>(*a, vol.dims, ch.data.data());
      else copyChannel<std::uint16_t>(*a, vol.dims, ch.data.data());
      vol.channels.push_back(std::move(ch));
    }
    return vol;
  };
  return v;
}

/// Loads the scene of `s` (its patch, then its overrides, merged over it).
Expected<io::LoadedScene> loadSpec(const SceneSpec& s) {
  Expected<Json> op = io::overridesToPatch(s.overrides, io::OverrideSpelling::kKeyword);
  if (!op) return op.status();
  Json patch = s.patch.is_null() ? Json::object() : s.patch;
  if (!patch.is_object()) return Status::badInput("patch: must be a JSON object (a merge patch over the scene)");
  patch.merge_patch(*op);
  Expected<io::LoadedScene> r = Status::failure("not loaded");
  if (s.hasVolume) {
    const io::SuppliedVolume v = suppliedVolume(s);
    r = s.path.empty() ? io::loadSceneTextWithVolume(s.text, s.name, s.baseDir, v, patch)
                       : io::loadSceneWithVolume(s.path, v, patch);
  } else {
    r = s.path.empty() ? io::loadSceneText(s.text, s.name, s.baseDir, patch) : io::loadScene(s.path, patch);
  }
  if (!r) return io::blameOverrides(r.status(), s.overrides, io::OverrideSpelling::kKeyword);
  if (r->scene.render.isosurfaceMesh)
    return Status::badInput(s.name + ": render.mode: the isosurface-mesh oracle is not available from Python "
                            "(peakcast render runs it)");
  return r;
}

py::dict renderScene(const SceneSpec& spec) {
  std::optional<io::LoadedScene> loaded;
  std::optional<Film> film;
  RenderStats stats;
  Status s = runReleased([&]() -> Status {
    Expected<io::LoadedScene> l = loadSpec(spec);
    if (!l) return l.status();
    loaded = std::move(l.value());
    Expected<Film> f = render(loaded->scene, &stats);
    if (!f) return io::blameOverrides(f.status(), spec.overrides, io::OverrideSpelling::kKeyword);
    film = std::move(f.value());
    return Status::ok();
  });
  if (!s) raise(s);
  const py::ssize_t h = film->height, w = film->width;
  py::dict out;
  out["rgba"] = ownedArray(std::move(film->rgba), {h, w, 4});
  out["z"] = ownedArray(std::move(film->depth), {h, w});
  if (!film->depthHit.empty()) out["z_hit"] = ownedArray(std::move(film->depthHit), {h, w});
  out["samples"] = ownedArray(std::move(film->samples), {h, w});
  out["stats"] = io::renderStatsJson(stats).dump();
  out["scene"] = loaded->resolved.dump();
  out["scene_hash"] = loaded->hash;
  out["timings"] = Json{{"load_seconds", loaded->loadSeconds},
                        {"table_seconds", stats.tableSeconds},
                        {"render_seconds", stats.wallSeconds}}
                       .dump();
  Json sanitized = Json::object();
  for (const Channel& c : loaded->scene.volume->channels)
    sanitized[c.name] = {{"nan", c.sanitized.nan}, {"neg_inf", c.sanitized.negInf}, {"pos_inf", c.sanitized.posInf}};
  out["sanitized_voxels"] = sanitized.dump();
  out["warnings"] = loaded->warnings;
  return out;
}

std::string probeScene(const SceneSpec& spec, int x, int y, bool onlyContributing) {
  std::string text;
  Status s = runReleased([&]() -> Status {
    Expected<io::LoadedScene> l = loadSpec(spec);
    if (!l) return l.status();
    Expected<ProbeResult> p = probePixel(l->scene, x, y);
    if (!p) return io::blameOverrides(p.status(), spec.overrides, io::OverrideSpelling::kKeyword);
    text = io::probeJson(*p, *l, onlyContributing).dump();
    return Status::ok();
  });
  if (!s) raise(s);
  return text;
}

// ----------------------------------------------------------------------------------------------
// compare

constexpr const char* kChannelNames[4] = {"R", "G", "B", "A"};

/// An image to compare: an EXR path, or (rgba float64 (H, W, 4) C-contiguous, z (H, W) or None).
Film filmOf(const py::object& image, bool& hasDepth, const std::string& what) {
  if (py::isinstance<py::str>(image)) {
    io::ExrChannels channels;
    Expected<Film> f = io::readExr(image.cast<std::string>(), nullptr, &channels);
    if (!f) raise(f.status());
    hasDepth = channels.depth;
    return std::move(f.value());
  }
  const py::tuple t = image.cast<py::tuple>();
  const auto rgba = t[0].cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
  if (rgba.ndim() != 3 || rgba.shape(2) != 4) badInput(what + ": rgba must have the shape (height, width, 4)");
  Film f;
  f.resize(int(rgba.shape(1)), int(rgba.shape(0)));
  std::memcpy(f.rgba.data(), rgba.data(), f.rgba.size() * sizeof(double));
  hasDepth = !t[1].is_none();
  if (hasDepth) {
    const auto z = t[1].cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
    if (z.ndim() != 2 || z.shape(0) != rgba.shape(0) || z.shape(1) != rgba.shape(1))
      badInput(what + ": z must have the shape (height, width) of its rgba");
    std::memcpy(f.depth.data(), z.data(), f.depth.size() * sizeof(double));
  }
  return f;
}

/// The metrics of `peakcast compare --json` (src/cli/compare_command.cpp), less FLIP, the
/// feature scores and the per-image statistics.
std::string compareImages(const py::object& test, const py::object& reference, double threshold,
                          std::optional<double> allowFraction, std::optional<double> ssimMin) {
  if (!std::isfinite(threshold) || threshold < 0.0) badInput("threshold: must be finite and >= 0");
  if (allowFraction && !(*allowFraction >= 0.0 && *allowFraction <= 1.0)) badInput("allow_fraction: must lie in [0, 1]");
  if (ssimMin && !(*ssimMin >= -1.0 && *ssimMin <= 1.0)) badInput("ssim_min: must lie in [-1, 1]");
  bool depthA = false, depthB = false;
  const Film a = filmOf(test, depthA, "a"), b = filmOf(reference, depthB, "b");
  if (a.width != b.width || a.height != b.height)
    badInput("image sizes differ: a is " + std::to_string(a.width) + "x" + std::to_string(a.height) + ", b is " +
             std::to_string(b.width) + "x" + std::to_string(b.height));
  MetricOptions options;
  options.threshold = threshold;
  Expected<ImageMetrics> metrics = computeMetrics(a, b, options);
  if (!metrics) raise(metrics.status());
  const ImageMetrics& m = *metrics;
  const std::size_t w = std::size_t(m.width);
  Json j;
  j["size"] = {m.width, m.height};
  j["metrics"] = {{"max_abs", io::finiteOrNull(m.maxAbs)},
                  {"max_abs_pixel", {w ? m.worstPixel % w : 0, w ? m.worstPixel / w : 0}},
                  {"max_abs_channel", kChannelNames[m.worstChannel]},
                  {"mean_abs", io::finiteOrNull(m.meanAbs)},
                  {"rmse", io::finiteOrNull(m.rmse)},
                  {"psnr", io::finiteOrNull(m.psnr)},
                  {"ssim", io::finiteOrNull(m.ssim)},
                  {"pixels", w * std::size_t(m.height)},
                  {"pixels_above", m.pixelsAbove},
                  {"frac_above", m.fracAbove},
                  {"feature_recall", m.featureRecall},
                  {"recall_pixels", m.recallPixels},
                  {"recalled_pixels", m.recalledPixels},
                  {"non_finite_pairs", m.nonFinite}};
  const bool fractionOk = allowFraction ? m.fracAbove <= *allowFraction : m.pixelsAbove == 0;
  const bool ssimOk = !ssimMin || m.ssim >= *ssimMin;
  j["criteria"] = {{"threshold", threshold},
                   {"allow_fraction", allowFraction ? Json(*allowFraction) : Json()},
                   {"ssim_min", ssimMin ? Json(*ssimMin) : Json()},
                   {"fraction_ok", fractionOk},
                   {"ssim_ok", ssimOk}};
  j["pass"] = fractionOk && ssimOk;
  if (depthA && depthB) {
    const DepthDiff dd = compareDepth(a, b);
    j["depth"] = {{"pixels", dd.pixels},
                  {"hit_both", dd.hitBoth},
                  {"test_only", dd.testOnly},
                  {"reference_only", dd.referenceOnly},
                  {"neither", dd.neither},
                  {"mean_signed", dd.meanSigned},
                  {"mean_abs", dd.meanAbs},
                  {"rms", dd.rms},
                  {"max_abs", dd.maxAbs},
                  {"max_abs_pixel", {w ? dd.worstPixel % w : 0, w ? dd.worstPixel / w : 0}},
                  {"note", "Z of test - reference over pixels with finite Z in both, world units"}};
  } else {
    j["depth"] = Json();
  }
  return j.dump();
}

// ----------------------------------------------------------------------------------------------
// gen, conformance, the budget

/// The channels of generator `name` as float32 arrays indexed [z, y, x] (no copy), in the
/// generator's channel order.
py::list generateVolume(const std::string& name, const std::optional<std::array<long long, 3>>& dims, bool small,
                        long long seed, const std::string& paramsJson, const std::vector<std::string>& channels) {
  const datagen::Generator* g = datagen::findGenerator(name);
  if (!g) badInput("gen: unknown generator '" + name + "' (generators: " + datagen::generatorNames() + ")");
  if (seed < 0) badInput("gen: seed: must be an integer in [0, 9223372036854775807]");
  datagen::Request r;
  r.dims = small ? g->smallDims() : g->fullDims();
  if (dims) {
    for (int m = 0; m < 3; ++m) {
      if ((*dims)[m] < 2 || (*dims)[m] > 2000000000)
        badInput("gen " + name + ": dims: expected three integers (x, y, z), each ≥ 2");
      r.dims[m] = int((*dims)[m]);
    }
  }
  r.seed = std::uint64_t(seed);
  r.channels = channels;
  Expected<datagen::Params> given = paramsJson.empty() ? Expected<datagen::Params>(datagen::Params{})
                                                       : datagen::paramsFromJson(parseJson(paramsJson, "params"), "params");
  if (!given) raise(given.status());
  Expected<datagen::Params> resolved = datagen::resolveParams(*g, *given, "params");
  if (!resolved) raise(resolved.status());
  r.params = *resolved;
  if (Status s = g->check(r.params, "params"); !s) raise(s);
  std::optional<Volume> volume;
  const std::string where = "gen " + g->name() + ": dims (" + std::to_string(r.dims.x) + ", " + std::to_string(r.dims.y) +
                            ", " + std::to_string(r.dims.z) + ")";
  Status s = runReleased([&]() -> Status {
    if (Status m = memory::check(memory::checkedProduct({std::uint64_t(r.dims.x), std::uint64_t(r.dims.y),
                                                         std::uint64_t(r.dims.z),
                                                         std::uint64_t(std::max<std::size_t>(1, r.channels.empty()
                                                                                                    ? g->channels().size()
                                                                                                    : r.channels.size())),
                                                         sizeof(float)}),
                                 where);
        !m)
      return m;
    Expected<Volume> v = datagen::generate(*g, r, where);
    if (!v) return v.status();
    volume = std::move(v.value());
    return Status::ok();
  });
  if (!s) raise(s);
  py::list out;
  const std::vector<py::ssize_t> shape{volume->dims.z, volume->dims.y, volume->dims.x};
  for (Channel& c : volume->channels) {
    std::vector<float> data = c.kind == FieldKind::kGrid ? std::move(c.data) : sampleToGrid(*volume, c).data;
    out.append(py::make_tuple(c.name, ownedArray(std::move(data), shape)));
  }
  return out;
}

std::string conformanceCheck(const std::string& dir, const std::string& suiteDir, const std::vector<std::string>& only,
                             bool probe, const std::string& reportDir) {
  Expected<eval::ConformanceSuite> suite = eval::loadConformanceSuite(suiteDir.empty() ? PEAKCAST_CONFORMANCE_DIR : suiteDir);
  if (!suite) raise(suite.status());
  std::error_code ec;
  if (!reportDir.empty() && std::filesystem::exists(reportDir, ec) && !std::filesystem::is_directory(reportDir, ec))
    badInput("report: " + reportDir + ": exists and is not a directory");
  std::optional<std::vector<eval::ConformanceOutcome>> outcomes;
  Status s = runReleased([&]() -> Status {
    eval::ConformanceCheckOptions options;
    options.only = only;
    options.probe = probe;
    Expected<std::vector<eval::ConformanceOutcome>> o = eval::checkConformance(*suite, dir, options);
    if (!o) return o.status();
    outcomes = std::move(o.value());
    return Status::ok();
  });
  if (!s) raise(s);
  const Json report = eval::conformanceReportJson(*suite, dir, *outcomes);
  if (!reportDir.empty()) {  // report.json and report.md, both or neither
    std::filesystem::create_directories(reportDir, ec);
    if (!std::filesystem::is_directory(reportDir, ec)) raise(Status::failure(reportDir + ": cannot create the report directory"));
    io::AtomicOutputs out;
    const std::filesystem::path d(reportDir);
    if (Status w = io::writeFileAtomic(out.add((d / "report.json").string()), report.dump(2) + "\n"); !w) raise(w);
    if (Status w = io::writeFileAtomic(out.add((d / "report.md").string()),
                                       eval::conformanceReportMarkdown(*suite, dir, *outcomes));
        !w)
      raise(w);
    if (Status w = out.commit(); !w) raise(w);
  }
  return report.dump();
}

std::uint64_t setMaxMemory(const py::object& size) {
  if (size.is_none()) {
    memory::setBudget(0);
  } else if (py::isinstance<py::str>(size)) {
    Expected<std::uint64_t> b = memory::parseSize(size.cast<std::string>(), "max_memory");
    if (!b) raise(b.status());
    memory::setBudget(*b);
  } else {
    const long long b = size.cast<long long>();
    if (b < 1) badInput("max_memory: must be ≥ 1 byte (None restores the default)");
    memory::setBudget(std::uint64_t(b));
  }
  return memory::budget();
}

}  // namespace

}  // namespace peakcast::python

PYBIND11_MODULE(_peakcast, m) {
  using namespace peakcast::python;
  m.doc() = "peakcast's extension module; use the package peakcast (docs/python.md)";
  gStatusError = PyErr_NewException("peakcast._peakcast.StatusError", PyExc_Exception, nullptr);
  m.add_object("StatusError", py::handle(gStatusError));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const StatusException& e) {
      py::tuple args = py::make_tuple(e.status.message(), e.status.exitCode());
      PyErr_SetObject(gStatusError, args.ptr());
    }
  });
  m.attr("version") = PEAKCAST_VERSION;
  m.def(
      "render",
      [](const std::string& path, const std::string& text, const std::string& name, const std::string& baseDir,
         const std::string& patch, const py::dict& overrides, const py::object& volume, std::array<double, 3> spacing,
         std::array<double, 3> origin) {
        return renderScene(sceneSpec(path, text, name, baseDir, patch, overrides, volume, spacing, origin));
      },
      py::arg("path"), py::arg("text"), py::arg("name"), py::arg("base_dir"), py::arg("patch"), py::arg("overrides"),
      py::arg("volume"), py::arg("spacing"), py::arg("origin"));
  m.def(
      "probe",
      [](const std::string& path, const std::string& text, const std::string& name, const std::string& baseDir,
         const std::string& patch, const py::dict& overrides, const py::object& volume, std::array<double, 3> spacing,
         std::array<double, 3> origin, int x, int y, bool onlyContributing) {
        return probeScene(sceneSpec(path, text, name, baseDir, patch, overrides, volume, spacing, origin), x, y,
                          onlyContributing);
      },
      py::arg("path"), py::arg("text"), py::arg("name"), py::arg("base_dir"), py::arg("patch"), py::arg("overrides"),
      py::arg("volume"), py::arg("spacing"), py::arg("origin"), py::arg("x"), py::arg("y"), py::arg("only_contributing"));
  m.def("compare", &compareImages, py::arg("a"), py::arg("b"), py::arg("threshold"), py::arg("allow_fraction"),
        py::arg("ssim_min"));
  m.def("gen", &generateVolume, py::arg("name"), py::arg("dims"), py::arg("small"), py::arg("seed"), py::arg("params"),
        py::arg("channels"));
  m.def("generator_names", [] {
    std::vector<std::string> names;
    for (const peakcast::datagen::Generator* g : peakcast::datagen::generators()) names.push_back(g->name());
    return names;
  });
  m.def("conformance_check", &conformanceCheck, py::arg("dir"), py::arg("suite"), py::arg("only"), py::arg("probe"),
        py::arg("report"));
  m.def("demo_scene", [] { return peakcast::io::demoSceneJson(); });
  m.def("set_max_memory", &setMaxMemory, py::arg("size"));
  m.def("max_memory", [] { return peakcast::memory::budget(); });
}
