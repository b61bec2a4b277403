// peakcast_gpu_bundle — the GLSL path on a bare GPU node (gpu/device/README.md): prints the
// context, renders the conformance suite and judges it against PFM references with the
// suite's tolerances, and times scenes (their figure frames) at given image sizes. CSV out.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "core/paths.h"
#include "gpu/device/pfm.h"
#include "gpu/host/gpu_renderer.h"
#include "io/scene_io.h"
#include "peakcast/metrics.h"
#include "peakcast/modes.h"

namespace peakcast::bundle {

namespace {

namespace fs = std::filesystem;
using io::Json;
using io::JsonObject;
using Clock = std::chrono::steady_clock;

const char* const kUsage =
    "peakcast_gpu_bundle: the GLSL path without the full build's libraries (gpu/device/README.md)\n"
    "\n"
    "  peakcast_gpu_bundle info [GL]\n"
    "      the context: platform, GL_RENDERER, GL_VERSION, GL_VENDOR, GLSL version\n"
    "  peakcast_gpu_bundle conformance --suite DIR --scenes DIR --references DIR -o OUT [--csv FILE]\n"
    "                      [--only A,B,...] [GL]\n"
    "      renders every scene of DIR/suite.json from --scenes DIR/NAME.json (as `peakcast conformance\n"
    "      export` writes them) into OUT/NAME.pfm + OUT/NAME.alpha.pfm and judges it against\n"
    "      --references DIR/NAME.pfm + NAME.alpha.pfm with the scene's tolerance (as `peakcast\n"
    "      conformance check`); --csv: one row per scene (default OUT/conformance.csv)\n"
    "  peakcast_gpu_bundle time SCENE.json... --csv FILE [--size WxH]... [--repeats N] [--frames all|main] [GL]\n"
    "      renders each scene's figure frames (all, default) or the scene as written (main) at every\n"
    "      --size (default: the scene's own), once to warm up and N more times (default 5); the CSV\n"
    "      has the median and minimum of the dispatch + read-back time per frame and size\n"
    "\n"
    "  GL: --gl-platform auto|osmesa|egl-device|egl-surfaceless (default auto: an EGL hardware device,\n"
    "      else OSMesa, else EGL surfaceless) and --exact-trilinear (texelFetch in the CPU's lerp order)\n"
    "\n"
    "Exit codes: 0 done (conformance: every scene passes), 1 a scene fails or does not render, or no\n"
    "GL context, 2 bad input.\n";

struct Args {
  std::string command;
  std::vector<std::string> positional;
  std::string suite, scenes, references, out, csv;
  std::vector<std::string> only;
  std::vector<std::pair<int, int>> sizes;
  int repeats = 5;
  std::string frames = "all";
  gpu::GpuOptions gpu;
};

[[noreturn]] void badUsage(const std::string& message) {
  std::cerr << "peakcast_gpu_bundle: " << message << "\n\n" << kUsage;
  std::exit(2);
}

std::vector<std::string> splitComma(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

std::pair<int, int> parseSize(const std::string& s) {
  const std::size_t x = s.find('x');
  char* end = nullptr;
  const long w = x == std::string::npos ? 0 : std::strtol(s.c_str(), &end, 10);
  const bool wOk = x != std::string::npos && end == s.c_str() + x;
  const long h = wOk ? std::strtol(s.c_str() + x + 1, &end, 10) : 0;
  if (!wOk || *end != '\0' || w < 1 || h < 1 || w > 16384 || h > 16384)
    badUsage("--size " + s + ": must be WxH with 1 <= W, H <= 16384, e.g. 1024x768");
  return {int(w), int(h)};
}

Args parseArgs(int argc, char** argv) {
  Args a;
  if (argc < 2) badUsage("a command is missing (info, conformance or time)");
  a.command = argv[1];
  if (a.command == "-h" || a.command == "--help") {
    std::cout << kUsage;
    std::exit(0);
  }
  if (a.command != "info" && a.command != "conformance" && a.command != "time")
    badUsage("unknown command '" + a.command + "' (info, conformance or time)");
  for (int i = 2; i < argc; ++i) {
    const std::string k = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) badUsage(k + " needs a value");
      return argv[++i];
    };
    if (k == "-h" || k == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else if (k == "--gl-platform") {
      const std::string p = value();
      if (!gpu::parseGlPlatform(p, a.gpu.context.platform))
        badUsage("--gl-platform " + p + ": must be auto, osmesa, egl-device or egl-surfaceless");
    } else if (k == "--exact-trilinear") {
      a.gpu.exactTrilinear = true;
    } else if (k == "--suite" && a.command == "conformance") {
      a.suite = value();
    } else if (k == "--scenes" && a.command == "conformance") {
      a.scenes = value();
    } else if (k == "--references" && a.command == "conformance") {
      a.references = value();
    } else if (k == "-o" && a.command == "conformance") {
      a.out = value();
    } else if (k == "--only" && a.command == "conformance") {
      a.only = splitComma(value());
    } else if (k == "--csv" && a.command != "info") {
      a.csv = value();
    } else if (k == "--size" && a.command == "time") {
      a.sizes.push_back(parseSize(value()));
    } else if (k == "--repeats" && a.command == "time") {
      const std::string v = value();
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (*end != '\0' || n < 1 || n > 1000) badUsage("--repeats " + v + ": must be an integer in [1, 1000]");
      a.repeats = int(n);
    } else if (k == "--frames" && a.command == "time") {
      a.frames = value();
      if (a.frames != "all" && a.frames != "main") badUsage("--frames " + a.frames + ": must be all or main");
    } else if (!k.empty() && k[0] == '-') {
      badUsage("unknown option " + k + " for " + a.command);
    } else {
      a.positional.push_back(k);
    }
  }
  if (a.command == "conformance") {
    if (a.suite.empty() || a.scenes.empty() || a.references.empty() || a.out.empty())
      badUsage("conformance needs --suite, --scenes, --references and -o");
    if (!a.positional.empty()) badUsage("conformance takes no positional argument ('" + a.positional[0] + "')");
    if (a.csv.empty()) a.csv = (fs::path(a.out) / "conformance.csv").string();
  } else if (a.command == "time") {
    if (a.positional.empty()) badUsage("time needs at least one SCENE.json");
    if (a.csv.empty()) badUsage("time needs --csv FILE");
  } else if (!a.positional.empty()) {
    badUsage("info takes no positional argument ('" + a.positional[0] + "')");
  }
  return a;
}

/// A CSV field: quoted when it holds a comma, a quote or a line break.
std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string num(double v, int precision = 6) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

int fail(const Status& s) {
  std::cerr << "peakcast_gpu_bundle: " << s.message() << "\n";
  return s.exitCode();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// ---- conformance ------------------------------------------------------------------------

/// As eval/conformance's ConformanceTolerance: pass when no value pair is non-finite, RMSE ≤
/// maxRmse and at most maxFractionAbove of the pixels differ by more than threshold somewhere.
struct Tolerance {
  double threshold = 4e-3, maxFractionAbove = 0.0, maxRmse = 1e-3;
};

struct SuiteScene {
  std::string name;
  Tolerance tolerance;
};

Tolerance readTolerance(JsonObject o, const Tolerance& base) {
  Tolerance t = base;
  t.threshold = o.number("threshold", base.threshold);
  t.maxFractionAbove = o.number("max_fraction_above", base.maxFractionAbove);
  t.maxRmse = o.number("max_rmse", base.maxRmse);
  o.finish();
  return t;
}

/// The names and tolerances of suite.json (its full reader is eval/conformance's
/// loadConformanceSuite; the scene files here are the exported ones).
Expected<std::vector<SuiteScene>> readSuite(const std::string& dir) {
  const std::string file = (fs::path(dir) / "suite.json").string();
  std::vector<SuiteScene> scenes;
  try {
    const Json doc = io::parseJsonFile(file);
    JsonObject o(doc, file, "", nullptr);
    o.integer("peakcast_conformance", std::nullopt, 1, 1);
    o.string("description", std::string());
    o.string("tolerance_note", std::string());
    o.string("reference_dir", std::string());
    const Tolerance defaults = o.has("tolerance") ? readTolerance(o.object("tolerance"), Tolerance{}) : Tolerance{};
    const Json& list = o.raw("scenes");
    if (!list.is_array() || list.empty()) o.fail("scenes", "must be a non-empty array");
    for (std::size_t i = 0; i < list.size(); ++i) {
      JsonObject s(list[i], file, "scenes[" + std::to_string(i) + "]", nullptr);
      SuiteScene c;
      c.name = s.string("name");
      s.string("scene");
      s.string("covers", std::string());
      c.tolerance = s.has("tolerance") ? readTolerance(s.object("tolerance"), defaults) : defaults;
      s.finish();
      scenes.push_back(c);
    }
    o.finish();
  } catch (const InputError& e) {
    return Status::badInput(e.message);
  }
  return scenes;
}

struct Outcome {
  std::string verdict = "pass", reason;
  std::optional<ImageMetrics> metrics;
  int x = -1, y = -1;  ///< first failing pixel (row 0 at the top), -1 when none
};

/// eval/conformance/conformance.cpp's judge(): the same metrics, rules and first failing pixel.
Outcome judge(const Film& test, const Film& reference, const Tolerance& tol) {
  Outcome out;
  MetricOptions mo;
  mo.threshold = tol.threshold;
  Expected<ImageMetrics> m = computeMetrics(test, reference, mo);
  if (!m) return {"unreadable", m.status().message(), std::nullopt, -1, -1};
  out.metrics = *m;
  std::vector<std::string> reasons;
  if (m->nonFinite > 0) reasons.push_back(std::to_string(m->nonFinite) + " RGBA values are NaN or infinite");
  if (!(m->rmse <= tol.maxRmse)) reasons.push_back("RMSE " + num(m->rmse, 3) + " > max_rmse " + num(tol.maxRmse, 3));
  if (!(m->fracAbove <= tol.maxFractionAbove))
    reasons.push_back(std::to_string(m->pixelsAbove) + " pixels (" + num(100.0 * m->fracAbove, 3) +
                      " %) differ by more than " + num(tol.threshold, 3) + " (allowed " +
                      num(100.0 * tol.maxFractionAbove, 3) + " %)");
  if (reasons.empty()) return out;
  out.verdict = "fail";
  for (const std::string& r : reasons) out.reason += (out.reason.empty() ? "" : "; ") + r;
  const std::vector<double> err = perPixelMaxAbsError(test, reference);
  std::size_t index = m->worstPixel;
  for (std::size_t i = 0; i < err.size(); ++i)
    if (!(err[i] <= tol.threshold)) {
      index = i;
      break;
    }
  out.x = int(index % std::size_t(test.width));
  out.y = int(index / std::size_t(test.width));
  return out;
}

int runConformance(const Args& a, gpu::GpuRenderer& renderer) {
  Expected<std::vector<SuiteScene>> suite = readSuite(a.suite);
  if (!suite) return fail(suite.status());
  for (const std::string& n : a.only)
    if (std::none_of(suite->begin(), suite->end(), [&](const SuiteScene& s) { return s.name == n; }))
      return fail(Status::badInput("--only: '" + n + "' is not a scene of " + a.suite + "/suite.json"));
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (!isDirectory(a.out)) return fail(Status::failure(a.out + ": cannot create the output directory"));
  std::ofstream csv(a.csv);
  if (!csv) return fail(Status::failure(a.csv + ": cannot be written"));
  const gpu::GlContext& ctx = renderer.context();
  csv << "scene,mode,verdict,rmse,max_abs,pixels_above,frac_above,ssim,threshold,max_fraction_above,max_rmse,"
         "first_pixel_x,first_pixel_y,render_s,compile_s,platform,gl_renderer,gl_version,exact_trilinear,reason\n";
  int passed = 0, failed = 0;
  std::printf("%-34s %-16s %-8s %10s %10s %7s\n", "scene", "mode", "verdict", "rmse", "max_abs", "above");
  for (const SuiteScene& c : *suite) {
    if (!a.only.empty() && std::find(a.only.begin(), a.only.end(), c.name) == a.only.end()) continue;
    Outcome out;
    std::string mode = "?";
    gpu::GpuInfo info;
    Expected<io::LoadedScene> loaded = io::loadScene((fs::path(a.scenes) / (c.name + ".json")).string());
    Expected<Film> reference = readFilmPfm((fs::path(a.references) / c.name).string());
    if (!reference) return fail(reference.status());
    if (!loaded) {
      out = {"error", loaded.status().message(), std::nullopt, -1, -1};
    } else {
      mode = std::string(modeName(loaded->scene.render.mode));
      Expected<Film> film = renderer.render(loaded->scene, nullptr, &info);
      if (!film) {
        out = {"error", film.status().message(), std::nullopt, -1, -1};
      } else if (Status s = writeFilmPfm(*film, (fs::path(a.out) / c.name).string()); !s) {
        return fail(s);
      } else if (film->width != reference->width || film->height != reference->height) {
        out = {"unreadable", "size differs from the reference", std::nullopt, -1, -1};
      } else {
        // As `peakcast conformance check` sees it: the EXR stores float32.
        for (double& v : film->rgba) v = double(float(v));
        out = judge(*film, *reference, c.tolerance);
      }
    }
    (out.verdict == "pass" ? passed : failed)++;
    const ImageMetrics m = out.metrics.value_or(ImageMetrics{});
    std::printf("%-34s %-16s %-8s %10.3g %10.3g %7zu%s%s\n", c.name.c_str(), mode.c_str(), out.verdict.c_str(), m.rmse,
                m.maxAbs, m.pixelsAbove, out.reason.empty() ? "" : "  ", out.reason.c_str());
    csv << c.name << "," << mode << "," << out.verdict << "," << num(m.rmse) << "," << num(m.maxAbs) << ","
        << m.pixelsAbove << "," << num(m.fracAbove) << "," << num(m.ssim) << "," << num(c.tolerance.threshold) << ","
        << num(c.tolerance.maxFractionAbove) << "," << num(c.tolerance.maxRmse) << "," << out.x << "," << out.y << ","
        << num(info.renderSeconds, 4) << "," << num(info.compileSeconds, 4) << "," << csvField(ctx.platform()) << ","
        << csvField(ctx.renderer()) << "," << csvField(ctx.version()) << "," << (a.gpu.exactTrilinear ? 1 : 0) << ","
        << csvField(out.reason) << "\n";
  }
  csv.close();
  if (!csv) return fail(Status::failure(a.csv + ": writing failed"));
  std::printf("conformance: %d passed, %d failed (%s; %s)\n", passed, failed, ctx.renderer().c_str(),
              ctx.platform().c_str());
  return failed == 0 ? 0 : 1;
}

// ---- timings ----------------------------------------------------------------------------

struct Frame {
  std::string label;
  Json patch;  ///< merged over the scene file (as `peakcast figure` builds it)
  std::optional<double> paperFps;
};

/// The frames of a scene's figure block, each patch as eval/sweep/figure.cpp builds it
/// (render.mode, dt, ds, tf_res over the frame's own patch); or the scene as written.
Expected<std::vector<Frame>> framesOf(const std::string& path, const std::string& which) {
  std::vector<Frame> frames;
  Json doc;
  try {
    doc = io::parseJsonFile(path);
  } catch (const InputError& e) {
    return Status::badInput(e.message);
  }
  if (which == "main" || !doc.contains("figure") || !doc["figure"].contains("frames")) {
    frames.push_back({"scene", Json::object(), std::nullopt});
    return frames;
  }
  for (const Json& j : doc["figure"]["frames"]) {
    Frame f;
    f.label = j.value("label", std::string("?"));
    f.patch = j.contains("patch") ? j["patch"] : Json::object();
    Json ours = Json::object();
    ours["render"]["mode"] = j.value("mode", std::string());
    for (const char* k : {"dt", "ds", "tf_res"})
      if (j.contains(k)) ours["render"][k] = j[k];
    f.patch.merge_patch(ours);
    if (j.contains("paper_fps") && j["paper_fps"].is_number()) f.paperFps = j["paper_fps"].get<double>();
    frames.push_back(std::move(f));
  }
  return frames;
}

int runTimings(const Args& a, gpu::GpuRenderer& renderer) {
  std::ofstream csv(a.csv);
  if (!csv) return fail(Status::failure(a.csv + ": cannot be written"));
  const gpu::GlContext& ctx = renderer.context();
  csv << "scene,frame,mode,dt,ds,width,height,repeats,render_median_s,render_min_s,fps,call_median_s,upload_s,"
         "tables_s,compile_s,samples,paper_fps,platform,gl_renderer,gl_version,exact_trilinear,status\n";
  int errors = 0;
  std::printf("%-24s %-9s %-16s %11s %10s %9s %9s\n", "scene", "frame", "mode", "size", "median_s", "min_s", "fps");
  for (const std::string& path : a.positional) {
    Expected<std::vector<Frame>> frames = framesOf(path, a.frames);
    if (!frames) return fail(frames.status());
    const std::string sceneName = fs::path(path).stem().string();
    io::VolumeCache cache;  // one volume per scene file, whatever the frame or size
    std::vector<std::optional<std::pair<int, int>>> sizes;
    for (const auto& s : a.sizes) sizes.emplace_back(s);
    if (sizes.empty()) sizes.emplace_back(std::nullopt);
    for (const auto& size : sizes)
      for (const Frame& f : *frames) {
        Json patch = f.patch;
        if (size) patch["camera"]["size"] = {size->first, size->second};
        const auto tLoad = Clock::now();
        Expected<io::LoadedScene> loaded = io::loadScene(path, patch, &cache);
        const double loadSeconds = std::chrono::duration<double>(Clock::now() - tLoad).count();
        std::string status = "ok", mode = "?";
        std::vector<double> render, call;
        gpu::GpuInfo info;
        RenderStats stats;
        int w = size ? size->first : 0, h = size ? size->second : 0;
        double dt = 0.0, ds = 0.0;
        if (!loaded) {
          status = loaded.status().message();
        } else {
          const Scene& scene = loaded->scene;
          mode = std::string(modeName(scene.render.mode));
          w = scene.camera.width;
          h = scene.camera.height;
          dt = scene.render.dt;
          ds = scene.render.ds;
          for (int r = 0; r <= a.repeats && status == "ok"; ++r) {  // r = 0: warm-up (compiles)
            const auto t0 = Clock::now();
            Expected<Film> film = renderer.render(scene, &stats, &info);
            const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
            if (!film) status = film.status().message();
            else if (r > 0) {
              render.push_back(info.renderSeconds);
              call.push_back(seconds);
            }
          }
        }
        if (status != "ok") {
          ++errors;
          std::fprintf(stderr, "peakcast_gpu_bundle: %s frame %s: %s\n", path.c_str(), f.label.c_str(), status.c_str());
        }
        const double med = render.empty() ? NAN : median(render);
        const double lo = render.empty() ? NAN : *std::min_element(render.begin(), render.end());
        std::printf("%-24s %-9s %-16s %5dx%-5d %10.4f %9.4f %9.2f  (load %.1f s)\n", sceneName.c_str(),
                    f.label.c_str(), mode.c_str(), w, h, med, lo, 1.0 / med, loadSeconds);
        std::fflush(stdout);
        csv << sceneName << "," << csvField(f.label) << "," << mode << "," << num(dt) << "," << num(ds) << "," << w
            << "," << h << "," << render.size() << "," << num(med, 5) << "," << num(lo, 5) << "," << num(1.0 / med, 5)
            << "," << num(call.empty() ? NAN : median(call), 5) << "," << num(info.uploadSeconds, 4) << ","
            << num(stats.tableSeconds, 4) << "," << num(info.compileSeconds, 4) << "," << stats.samples << ","
            << (f.paperFps ? num(*f.paperFps) : std::string()) << "," << csvField(ctx.platform()) << ","
            << csvField(ctx.renderer()) << "," << csvField(ctx.version()) << "," << (a.gpu.exactTrilinear ? 1 : 0)
            << "," << csvField(status) << "\n";
        csv.flush();
      }
  }
  csv.close();
  if (!csv) return fail(Status::failure(a.csv + ": writing failed"));
  return errors == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parseArgs(argc, argv);
  const auto t0 = Clock::now();
  Expected<std::unique_ptr<gpu::GpuRenderer>> renderer = gpu::GpuRenderer::create(a.gpu);
  if (!renderer) return fail(renderer.status());
  const gpu::GlContext& ctx = (*renderer)->context();
  std::printf("GL: %s | %s | %s | GLSL %s | %s (%.2f s)\n", ctx.platform().c_str(), ctx.renderer().c_str(),
              ctx.version().c_str(), ctx.glslVersion().c_str(), ctx.vendor().c_str(),
              std::chrono::duration<double>(Clock::now() - t0).count());
  std::fflush(stdout);
  if (a.command == "conformance") return runConformance(a, **renderer);
  if (a.command == "time") return runTimings(a, **renderer);
  return 0;
}

}  // namespace peakcast::bundle

int main(int argc, char** argv) { return peakcast::bundle::main(argc, argv); }
