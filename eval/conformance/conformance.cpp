#include "eval/conformance/conformance.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "core/paths.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/probe_json.h"
#include "io/scene_io.h"
#include "io/sha256.h"
#include "io/volume_io.h"
#include "peakcast/probe.h"
#include "peakcast/renderer.h"

namespace peakcast::eval {

namespace fs = std::filesystem;
using io::Json;
using io::JsonObject;

namespace {

bool safeName(const std::string& n) {
  if (n.empty() || n == "." || n == "..") return false;
  return std::all_of(n.begin(), n.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
  });
}

ConformanceTolerance readTolerance(JsonObject o, const ConformanceTolerance& base) {
  ConformanceTolerance t = base;
  t.threshold = o.number("threshold", base.threshold);
  t.maxFractionAbove = o.number("max_fraction_above", base.maxFractionAbove);
  t.maxRmse = o.number("max_rmse", base.maxRmse);
  if (!(std::isfinite(t.threshold) && t.threshold >= 0.0)) o.fail("threshold", "must be finite and >= 0");
  if (!(t.maxFractionAbove >= 0.0 && t.maxFractionAbove <= 1.0)) o.fail("max_fraction_above", "must lie in [0, 1]");
  if (!(std::isfinite(t.maxRmse) && t.maxRmse >= 0.0)) o.fail("max_rmse", "must be finite and >= 0");
  o.finish();
  return t;
}

Json toleranceJson(const ConformanceTolerance& t) {
  return {{"threshold", t.threshold}, {"max_fraction_above", t.maxFractionAbove}, {"max_rmse", t.maxRmse}};
}

std::string num(double v, int precision = 3) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

/// A suite scene as the suite renders it: the file with render.precision set. The thread
/// count is set after loading, so the scene hash does not depend on it (nor does the image, I8).
Expected<io::LoadedScene> loadSuiteScene(const ConformanceScene& c, Precision precision, int threads) {
  Json patch{{"render", {{"precision", precision == Precision::kDouble ? "double" : "float"}}}};
  Expected<io::LoadedScene> loaded = io::loadScene(c.sceneFile, patch);
  if (loaded) loaded->scene.render.threads = threads;
  return loaded;
}

/// Judges one pair of films of equal size.
void judge(const Film& test, const Film& reference, ConformanceOutcome& out) {
  MetricOptions mo;
  mo.threshold = out.tolerance.threshold;
  Expected<ImageMetrics> m = computeMetrics(test, reference, mo);
  if (!m) {
    out.verdict = ConformanceVerdict::kUnreadable;
    out.reason = m.status().message();
    return;
  }
  out.metrics = *m;
  std::vector<std::string> reasons;
  if (m->nonFinite > 0) reasons.push_back(std::to_string(m->nonFinite) + " RGBA values are NaN or infinite where the reference's differ");
  if (!(m->rmse <= out.tolerance.maxRmse))
    reasons.push_back("RMSE " + num(m->rmse) + " > max_rmse " + num(out.tolerance.maxRmse));
  if (!(m->fracAbove <= out.tolerance.maxFractionAbove))
    reasons.push_back(std::to_string(m->pixelsAbove) + " pixels (" + num(100.0 * m->fracAbove) + " %) differ by more than " +
                      num(out.tolerance.threshold) + " (allowed " + num(100.0 * out.tolerance.maxFractionAbove) + " %)");
  if (reasons.empty()) return;
  out.verdict = ConformanceVerdict::kFail;
  for (const std::string& r : reasons) out.reason += (out.reason.empty() ? "" : "; ") + r;
  // The first pixel above the threshold in row-major order; else (RMSE or non-finite alone)
  // the worst one.
  const std::vector<double> err = perPixelMaxAbsError(test, reference);
  std::size_t index = m->worstPixel;
  for (std::size_t i = 0; i < err.size(); ++i)
    if (!(err[i] <= out.tolerance.threshold)) {
      index = i;
      break;
    }
  out.pixel = std::array<int, 2>{int(index % std::size_t(test.width)), int(index / std::size_t(test.width))};
  for (int c = 0; c < 4; ++c) {
    out.testRgba[c] = test.rgba[4 * index + c];
    out.referenceRgba[c] = reference.rgba[4 * index + c];
  }
}

}  // namespace

std::string rgbaSha256(const Film& film) {
  std::vector<float> v(film.rgba.begin(), film.rgba.end());
  return io::sha256Hex(v.data(), v.size() * sizeof(float));
}

std::string_view verdictName(ConformanceVerdict v) {
  switch (v) {
    case ConformanceVerdict::kPass: return "pass";
    case ConformanceVerdict::kFail: return "fail";
    case ConformanceVerdict::kMissing: return "missing";
    case ConformanceVerdict::kUnreadable: return "unreadable";
  }
  return "?";
}

Expected<ConformanceSuite> loadConformanceSuite(const std::string& dir) {
  ConformanceSuite suite;
  suite.dir = dir;
  suite.file = (fs::path(dir) / "suite.json").string();
  try {
    if (!isDirectory(dir)) return Status::badInput(dir + ": not a directory (a conformance suite holds suite.json)");
    const Json doc = io::parseJsonFile(suite.file);
    JsonObject o(doc, suite.file, "", nullptr);
    o.integer("peakcast_conformance", std::nullopt, 1, 1);
    suite.description = o.string("description", std::string());
    o.string("tolerance_note", std::string());  // documentation only
    suite.referenceDir = (fs::path(dir) / o.string("reference_dir", std::string("reference"))).lexically_normal().string();
    if (o.has("tolerance")) suite.defaults = readTolerance(o.object("tolerance"), ConformanceTolerance{});
    else suite.defaults = readTolerance(JsonObject(Json::object(), suite.file, "tolerance", nullptr), ConformanceTolerance{});
    const Json& scenes = o.raw("scenes");
    if (!scenes.is_array() || scenes.empty()) o.fail("scenes", "must be a non-empty array of {\"name\", \"scene\", ...}");
    std::set<std::string> names;
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      JsonObject s(scenes[i], suite.file, "scenes[" + std::to_string(i) + "]", nullptr);
      ConformanceScene c;
      c.name = s.string("name");
      if (!safeName(c.name)) s.fail("name", "'" + c.name + "' must be letters, digits, '_', '-' or '.' (it names NAME.exr)");
      if (!names.insert(c.name).second) s.fail("name", "'" + c.name + "' is listed twice");
      const std::string rel = s.string("scene");
      c.sceneFile = (fs::path(dir) / rel).lexically_normal().string();
      if (!isRegularFile(c.sceneFile)) s.fail("scene", "'" + rel + "' does not exist (relative to " + dir + ")");
      c.covers = s.string("covers", std::string());
      c.tolerance = s.has("tolerance") ? readTolerance(s.object("tolerance"), suite.defaults) : suite.defaults;
      s.finish();
      suite.scenes.push_back(std::move(c));
    }
    o.finish();
  } catch (const InputError& e) {
    return Status::badInput(e.message);
  }
  return suite;
}

Expected<std::vector<const ConformanceScene*>> selectScenes(const ConformanceSuite& suite,
                                                            const std::vector<std::string>& only) {
  std::vector<const ConformanceScene*> out;
  for (const std::string& n : only)
    if (std::none_of(suite.scenes.begin(), suite.scenes.end(), [&](const ConformanceScene& c) { return c.name == n; })) {
      std::string list;
      for (const ConformanceScene& c : suite.scenes) list += (list.empty() ? "" : ", ") + c.name;
      return Status::badInput("--only: '" + n + "' is not a scene of " + suite.file + " (scenes: " + list + ")");
    }
  for (const ConformanceScene& c : suite.scenes)
    if (only.empty() || std::find(only.begin(), only.end(), c.name) != only.end()) out.push_back(&c);
  return out;
}

Expected<std::vector<ConformanceOutcome>> checkConformance(const ConformanceSuite& suite, const std::string& testDir,
                                                           const ConformanceCheckOptions& options) {
  if (!isDirectory(testDir))
    return Status::badInput(testDir + ": not a directory (it should hold one NAME.exr per scene of " + suite.file + ")");
  Expected<std::vector<const ConformanceScene*>> selected = selectScenes(suite, options.only);
  if (!selected) return selected.status();
  std::vector<ConformanceOutcome> outcomes;
  for (const ConformanceScene* c : *selected) {
    const std::string refPath = (fs::path(suite.referenceDir) / (c->name + ".exr")).string();
    Expected<Film> reference = io::readExr(refPath);
    if (!reference)
      return Status::badInput(refPath + ": the reference image of scene '" + c->name + "' cannot be read (" +
                              reference.status().message() + "); regenerate the references (eval/conformance/regenerate.sh)");
    ConformanceOutcome out;
    out.name = c->name;
    out.tolerance = c->tolerance;
    const std::string testPath = (fs::path(testDir) / (c->name + ".exr")).string();
    if (!pathExists(testPath)) {
      out.verdict = ConformanceVerdict::kMissing;
      out.reason = testPath + " does not exist";
      outcomes.push_back(std::move(out));
      continue;
    }
    Expected<Film> test = io::readExr(testPath);
    if (!test) {
      out.verdict = ConformanceVerdict::kUnreadable;
      out.reason = test.status().message();
    } else if (test->width != reference->width || test->height != reference->height) {
      out.verdict = ConformanceVerdict::kUnreadable;
      out.reason = testPath + " is " + std::to_string(test->width) + "x" + std::to_string(test->height) +
                   ", the reference " + std::to_string(reference->width) + "x" + std::to_string(reference->height);
    } else {
      judge(*test, *reference, out);
    }
    if (out.pixel && options.probe) {
      Expected<io::LoadedScene> loaded = loadSuiteScene(*c, Precision::kDouble, 1);
      if (!loaded) return loaded.status();
      Expected<ProbeResult> p = probePixel(loaded->scene, (*out.pixel)[0], (*out.pixel)[1]);
      if (!p) return p.status();
      out.probe = io::probeJson(*p, *loaded, false);
    }
    outcomes.push_back(std::move(out));
  }
  return outcomes;
}

Json conformanceReportJson(const ConformanceSuite& suite, const std::string& testDir,
                           const std::vector<ConformanceOutcome>& outcomes) {
  Json scenes = Json::array();
  std::size_t passed = 0;
  for (const ConformanceOutcome& o : outcomes) {
    passed += o.verdict == ConformanceVerdict::kPass;
    Json j{{"name", o.name}, {"verdict", std::string(verdictName(o.verdict))}, {"tolerance", toleranceJson(o.tolerance)}};
    if (!o.reason.empty()) j["reason"] = o.reason;
    if (o.metrics) {
      const ImageMetrics& m = *o.metrics;
      j["metrics"] = {{"max_abs", io::finiteOrNull(m.maxAbs)}, {"mean_abs", io::finiteOrNull(m.meanAbs)},
                      {"rmse", io::finiteOrNull(m.rmse)},       {"psnr", io::finiteOrNull(m.psnr)},
                      {"ssim", m.ssim},                     {"pixels_above", m.pixelsAbove},
                      {"fraction_above", m.fracAbove},      {"non_finite", m.nonFinite},
                      {"worst_pixel", {int(m.worstPixel % std::size_t(m.width)), int(m.worstPixel / std::size_t(m.width))}}};
    }
    if (o.pixel) {
      j["first_failing_pixel"] = {{"pixel", {(*o.pixel)[0], (*o.pixel)[1]}},
                                  {"test_rgba", o.testRgba},
                                  {"reference_rgba", o.referenceRgba}};
      if (!o.probe.is_null()) j["first_failing_pixel"]["reference_trace"] = o.probe;
    }
    scenes.push_back(j);
  }
  return {{"peakcast_version", PEAKCAST_VERSION},
          {"suite", suite.file},
          {"reference_dir", suite.referenceDir},
          {"test_dir", testDir},
          {"passed", passed},
          {"scenes_checked", outcomes.size()},
          {"criteria", "pass iff no non-finite mismatch, RMSE <= max_rmse and the fraction of pixels with some RGBA "
                       "|test - reference| > threshold is <= max_fraction_above"},
          {"scenes", scenes}};
}

std::string conformanceReportMarkdown(const ConformanceSuite& suite, const std::string& testDir,
                                      const std::vector<ConformanceOutcome>& outcomes) {
  std::ostringstream s;
  std::size_t passed = 0;
  for (const ConformanceOutcome& o : outcomes) passed += o.verdict == ConformanceVerdict::kPass;
  s << "# Conformance: " << testDir << "\n\n"
    << "Suite `" << suite.file << "`, references `" << suite.referenceDir << "`, peakcast " << PEAKCAST_VERSION << ".\n"
    << "**" << passed << " of " << outcomes.size() << " scenes pass.** A scene passes when no RGBA value is non-finite "
    << "where the reference's differs, RMSE ≤ max_rmse, and at most max_fraction_above of the pixels differ by more "
    << "than the threshold in some RGBA value (linear, composited).\n\n"
    << "| scene | verdict | RMSE | max abs | pixels above | SSIM | tolerance (threshold / fraction / RMSE) |\n"
    << "| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const ConformanceOutcome& o : outcomes) {
    s << "| " << o.name << " | " << verdictName(o.verdict) << " | ";
    if (o.metrics)
      s << num(o.metrics->rmse) << " | " << num(o.metrics->maxAbs) << " | " << o.metrics->pixelsAbove << " (" << num(100.0 * o.metrics->fracAbove)
        << " %) | " << num(o.metrics->ssim, 5) << " | ";
    else
      s << "- | - | - | - | ";
    s << num(o.tolerance.threshold) << " / " << num(o.tolerance.maxFractionAbove) << " / " << num(o.tolerance.maxRmse) << " |\n";
  }
  for (const ConformanceOutcome& o : outcomes) {
    if (o.verdict == ConformanceVerdict::kPass) continue;
    s << "\n## " << o.name << ": " << verdictName(o.verdict) << "\n\n" << o.reason << "\n";
    if (!o.pixel) continue;
    s << "\nFirst failing pixel (" << (*o.pixel)[0] << ", " << (*o.pixel)[1] << "), row 0 at the top: test RGBA ("
      << num(o.testRgba[0], 6) << ", " << num(o.testRgba[1], 6) << ", " << num(o.testRgba[2], 6) << ", " << num(o.testRgba[3], 6)
      << "), reference (" << num(o.referenceRgba[0], 6) << ", " << num(o.referenceRgba[1], 6) << ", "
      << num(o.referenceRgba[2], 6) << ", " << num(o.referenceRgba[3], 6) << ").\n";
    if (o.probe.is_null()) continue;
    const Json& ray = o.probe["ray"];
    s << "\nReference trace (double; full JSON in the report's `reference_trace`, or `peakcast probe "
      << o.probe.value("scene_file", std::string()) << " --pixel " << (*o.pixel)[0] << "," << (*o.pixel)[1]
      << " --precision double`): ";
    if (!ray.value("hit", false)) {
      s << "the ray misses the volume box.\n";
      continue;
    }
    const Json& segs = o.probe["segments"];
    s << segs.size() << " segments, t in [" << num(ray["t_in"].get<double>(), 6) << ", " << num(ray["t_out"].get<double>(), 6)
      << "], Δt " << num(ray["dt"].get<double>(), 6) << ". Contributing segments (α > 0), up to 8:\n\n"
      << "| i | t0 | t1 | f0 | f1 | α | T after | peaks |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n";
    int shown = 0;
    for (const Json& g : segs) {
      if (g["alpha"].get<double>() == 0.0) continue;
      if (++shown > 8) break;
      auto vecText = [](const Json& v) {
        std::string t = "(";
        for (std::size_t k = 0; k < v.size(); ++k) t += (k ? ", " : "") + num(v[k].get<double>(), 5);
        return t + ")";
      };
      s << "| " << g["i"].get<long long>() << " | " << num(g["t0"].get<double>(), 6) << " | " << num(g["t1"].get<double>(), 6)
        << " | " << vecText(g["f0"]) << " | " << vecText(g["f1"]) << " | " << num(g["alpha"].get<double>(), 6) << " | "
        << num(g["transmittance"].get<double>(), 6) << " | " << (g.contains("peaks") ? g["peaks"].size() : 0) << " |\n";
    }
    if (shown == 0) s << "| - | | | | | | | none: the reference composites nothing on this ray |\n";
  }
  return s.str();
}

Status renderConformance(const ConformanceSuite& suite, const std::string& outDir, const ConformanceRenderOptions& options) {
  Expected<std::vector<const ConformanceScene*>> selected = selectScenes(suite, options.only);
  if (!selected) return selected.status();
  std::error_code ec;
  fs::create_directories(outDir, ec);
  if (!isDirectory(outDir)) return Status::badInput(outDir + ": cannot create the output directory");
  Json manifestScenes = Json::array();
  for (const ConformanceScene* c : *selected) {
    if (options.progress) options.progress(c->name);
    Expected<io::LoadedScene> loaded = loadSuiteScene(*c, options.precision, options.threads);
    if (!loaded) return loaded.status();
    RenderStats stats;
    Expected<Film> film = options.render ? options.render(loaded->scene, &stats) : render(loaded->scene, &stats);
    if (!film) return film.status();
    const std::map<std::string, std::string> meta{{"scene", loaded->resolved.dump()},
                                                  {"scene_hash", loaded->hash},
                                                  {"version", PEAKCAST_VERSION},
                                                  {"mode", std::string(modeName(loaded->scene.render.mode))},
                                                  {"conformance_scene", c->name},
                                                  {"backend", options.backend}};
    const std::string path = (fs::path(outDir) / (c->name + ".exr")).string();
    io::AtomicOutputs outputs;
    if (Status s = io::writeExr(*film, outputs.add(path), meta); !s) return s;
    if (Status s = outputs.commit(); !s) return s;
    manifestScenes.push_back({{"name", c->name},
                              {"scene", fs::relative(c->sceneFile, suite.dir).generic_string()},
                              {"mode", std::string(modeName(loaded->scene.render.mode))},
                              {"scene_hash", loaded->hash},
                              {"rgba_sha256", rgbaSha256(*film)},
                              {"samples", stats.samples}});
  }
  const Json manifest{{"peakcast_conformance_references", 1},
                      {"command", options.command},
                      {"peakcast_version", PEAKCAST_VERSION},
                      {"precision", options.backend == "cpu" ? std::string(precisionName(options.precision)) : "float"},
                      {"backend", options.backend},
                      {"note", "NAME.exr: R G B A (linear, composited over the scene background), Z, samples; "
                               "metadata peakcast:scene is the resolved scene"},
                      {"scenes", manifestScenes}};
  return io::writeFileAtomic((fs::path(outDir) / "MANIFEST.json").string(), manifest.dump(2) + "\n");
}

Status exportConformance(const ConformanceSuite& suite, const std::string& outDir, const std::vector<std::string>& only) {
  Expected<std::vector<const ConformanceScene*>> selected = selectScenes(suite, only);
  if (!selected) return selected.status();
  std::error_code ec;
  fs::create_directories(outDir, ec);
  if (!isDirectory(outDir)) return Status::badInput(outDir + ": cannot create the output directory");
  for (const ConformanceScene* c : *selected) {
    Expected<io::LoadedScene> loaded = loadSuiteScene(*c, Precision::kDouble, 0);
    if (!loaded) return loaded.status();
    for (const Channel& ch : loaded->scene.volume->channels)
      if (ch.kind != FieldKind::kGrid)
        return Status::badInput(c->sceneFile + ": volume: channel '" + ch.name +
                                "' is analytic; conformance volumes must be grids (\"sampled\": true)");
    const std::string volumeName = c->name + ".volume.json";
    if (Status s = io::writeRawVolume(*loaded->scene.volume, (fs::path(outDir) / volumeName).string(),
                                      Json{{"conformance_scene", c->name}, {"scene_hash", loaded->hash}});
        !s)
      return s;
    Json doc;
    try {
      doc = io::parseJsonFile(c->sceneFile);
    } catch (const InputError& e) {
      return Status::badInput(e.message);
    }
    doc["volume"] = {{"file", volumeName}};
    if (Status s = io::writeFileAtomic((fs::path(outDir) / (c->name + ".json")).string(), doc.dump(2) + "\n"); !s) return s;
    // The same scene with the camera as the basis peakcast computes from eye/target/up (C1),
    // in shortest round-trip doubles: a renderer that takes a basis uses these exact vectors,
    // and peakcast renders this file bit for bit as the look-at one.
    const Camera& cam = loaded->scene.camera;
    const Camera::Basis b = cam.basis();
    auto vec = [](const glm::dvec3& v) { return Json::array({v.x, v.y, v.z}); };
    Json basisDoc = doc;
    for (const char* key : {"eye", "target", "up"}) basisDoc["camera"].erase(key);
    basisDoc["camera"]["basis"] = {{"origin", vec(cam.eye)}, {"right", vec(b.right)}, {"up", vec(b.up)},
                                   {"forward", vec(b.forward)}};
    if (Status s = io::writeFileAtomic((fs::path(outDir) / (c->name + ".basis.json")).string(), basisDoc.dump(2) + "\n");
        !s)
      return s;
  }
  return Status::ok();
}

}  // namespace peakcast::eval
