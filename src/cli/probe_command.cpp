#include "cli/probe_command.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include "cli/report.h"
#include "io/atomic_file.h"
#include "io/scene_io.h"
#include "peakcast/probe.h"

namespace peakcast::cli {

namespace fs = std::filesystem;
using io::Json;

namespace {

/// JSON has no infinity: a depth of +∞ (nothing contributed) is written as null.
Json finiteOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(); }

Json vec(const std::vector<double>& v) { return Json(v); }

Json segmentJson(const ProbeSegment& s) {
  Json j{{"i", s.index},
         {"t0", s.t0},
         {"t1", s.t1},
         {"ell", s.ell},
         {"last", s.last},
         {"f0", vec(s.f0)},
         {"f1", vec(s.f1)}};
  if (s.hasStencil) j["stencil"] = {{"t_m1", s.tm1}, {"t2", s.t2}, {"f_m1", vec(s.fm1)}, {"f2", vec(s.f2)}};
  j["tf_samples"] = s.tfSamples;
  if (s.solverIterations) j["solver_iterations"] = s.solverIterations;
  if (s.capped) j["capped"] = true;
  Json peaks = Json::array();
  for (const ProbePeak& p : s.peaks) {
    Json pj{{"s", p.s}, {"t", p.t}, {"rho", p.rho}, {"u", vec(p.u)}};
    if (p.dirac) pj["dirac"] = true;
    peaks.push_back(pj);
  }
  if (!peaks.empty()) j["peaks"] = peaks;
  j["alpha"] = s.alpha;
  j["color"] = s.color;
  if (s.alpha != 0.0) j["t_shade"] = s.tShade;
  j["acc_color"] = s.accColor;
  j["transmittance"] = s.transmittance;
  return j;
}

bool parsePixel(const std::string& text, int& x, int& y) {
  std::istringstream s(text);
  char comma = 0, extra = 0;
  return (s >> x >> comma >> y) && comma == ',' && !(s >> extra);
}

}  // namespace

int runProbe(const ProbeArgs& args) {
  int x = 0, y = 0;
  if (!parsePixel(args.pixel, x, y)) return badInput("--pixel: '" + args.pixel + "' is not X,Y (e.g. 256,128)");
  const bool isDemo = args.scene.empty();
  if (args.output) {
    const fs::path outDir = fs::path(*args.output).parent_path();
    if (!outDir.empty() && !fs::is_directory(outDir))
      return badInput("-o " + *args.output + ": directory " + outDir.string() + " does not exist");
    std::error_code ec;
    if (!isDemo && (fs::absolute(*args.output) == fs::absolute(args.scene) || fs::equivalent(*args.output, args.scene, ec)))
      return badInput("-o " + *args.output + ": would overwrite the scene file " + args.scene);
  }
  Expected<Json> patch = overridesToPatch(args.overrides);
  if (!patch) return fail(patch.status());
  Expected<io::LoadedScene> loaded = isDemo ? io::loadSceneText(io::demoSceneJson(), "<embedded demo scene>", "", *patch)
                                            : io::loadScene(args.scene, *patch);
  if (!loaded) return fail(loaded.status());
  const Scene& scene = loaded->scene;
  Expected<ProbeResult> probe = probePixel(scene, x, y);
  if (!probe) return fail(probe.status());
  const ProbeResult& p = *probe;

  Json j;
  j["peakcast_version"] = PEAKCAST_VERSION;
  j["scene_file"] = scene.sourcePath;
  j["scene_hash"] = loaded->hash;
  j["mode"] = std::string(modeName(scene.render.mode));
  j["precision"] = std::string(precisionName(scene.render.precision));
  j["render"] = loaded->resolved.value("render", Json::object());
  j["pixel"] = {x, y};
  Json ray{{"origin", p.origin}, {"direction", p.direction}, {"hit", p.hit}, {"dt", scene.render.dt}};
  if (p.hit) {
    ray["t_in"] = p.tIn;
    ray["t_out"] = p.tOut;
    ray["k_first"] = p.kFirst;
    ray["k_last"] = p.kLast;
    ray["segment_count"] = p.segments.size();
  }
  j["ray"] = ray;
  Json segs = Json::array();
  for (const ProbeSegment& s : p.segments)
    if (!args.onlyContributing || s.alpha != 0.0) segs.push_back(segmentJson(s));
  j["segments"] = segs;
  if (args.onlyContributing) j["segments_omitted"] = "segments with alpha = 0 (--only-contributing)";
  j["result"] = {{"rgba", p.rgba},
                 {"depth", finiteOrNull(p.depth)},
                 {"samples", p.samples},
                 {"solver_iterations", p.solverIterations},
                 {"terminated_early", p.terminatedEarly},
                 {"note", "rgba is the rendered pixel bit for bit: rgb = Σ T·C_seg + T·background, a = 1 − T; "
                          "depth null = nothing contributed"}};
  // Doubles are written in shortest round-trip form, so reading them back gives the same bits.
  const std::string text = j.dump(2) + "\n";
  if (!args.output) {
    std::cout << text;
    return 0;
  }
  io::AtomicOutputs outputs;
  {
    const std::string temp = outputs.add(*args.output);
    std::ofstream f(temp, std::ios::binary);
    f << text;
    f.close();
    if (!f) return fail(Status::failure(*args.output + ": cannot write"));
  }
  if (Status s = outputs.commit(); !s) return fail(s);
  return 0;
}

}  // namespace peakcast::cli
