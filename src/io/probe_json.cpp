#include "io/probe_json.h"

#include <cmath>
#include <string>
#include <vector>

namespace peakcast::io {

namespace {

Json vec(const std::vector<double>& v) { return Json(v); }

Json segmentJson(const ProbeSegment& s, const std::vector<std::string>& nullFields) {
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
  if (!s.skipped.empty()) j["skipped"] = s.skipped;
  Json peaks = Json::array();
  for (const ProbePeak& pk : s.peaks) {
    Json pj{{"s", pk.s}, {"t", pk.t}, {"rho", pk.rho}, {"u", vec(pk.u)}};
    if (pk.dirac) pj["dirac"] = true;
    peaks.push_back(pj);
  }
  if (!peaks.empty()) j["peaks"] = peaks;
  j["alpha"] = s.alpha;
  j["color"] = s.color;
  if (s.alpha != 0.0) j["t_shade"] = s.tShade;
  j["acc_color"] = s.accColor;
  j["transmittance"] = s.transmittance;
  for (const std::string& k : nullFields) j[k] = nullptr;  // not recorded by this backend
  return j;
}

}  // namespace

Json probeJson(const ProbeResult& p, const LoadedScene& loaded, bool onlyContributing) {
  const Scene& scene = loaded.scene;
  Json j;
  j["peakcast_version"] = PEAKCAST_VERSION;
  j["scene_file"] = scene.sourcePath;
  j["scene_hash"] = loaded.hash;
  j["mode"] = std::string(modeName(scene.render.mode));
  j["backend"] = p.backend;
  // The GLSL path is float whatever render.precision says.
  j["precision"] = p.backend == "gpu" ? std::string("float") : std::string(precisionName(scene.render.precision));
  j["render"] = loaded.resolved.value("render", Json::object());
  j["pixel"] = {p.x, p.y};
  Json ray{{"origin", p.origin}, {"direction", p.direction}, {"hit", p.hit}, {"dt", scene.render.dt}};
  if (p.hit) {
    ray["t_in"] = p.tIn;
    ray["t_out"] = p.tOut;
    ray["k_first"] = p.kFirst;
    ray["k_last"] = p.kLast;
    ray["segment_count"] = p.segmentCount >= 0 ? std::uint64_t(p.segmentCount) : p.segments.size();
    if (p.segmentsTruncated) {
      ray["segments_truncated"] = true;
      ray["segments_recorded"] = p.segments.size();
    }
  }
  j["ray"] = ray;
  Json segs = Json::array();
  for (const ProbeSegment& s : p.segments)
    if (!onlyContributing || s.alpha != 0.0) segs.push_back(segmentJson(s, p.nullFields));
  j["segments"] = segs;
  if (!p.nullFields.empty()) j["segments_null_fields"] = p.nullFields;
  if (onlyContributing) j["segments_omitted"] = "segments with alpha = 0 (--only-contributing)";
  j["result"] = {{"rgba", p.rgba},
                 {"depth", finiteOrNull(p.depth)},
                 {"depth_hit", finiteOrNull(p.depthHit)},
                 {"samples", p.samples},
                 {"solver_iterations", p.solverIterations},
                 {"terminated_early", p.terminatedEarly},
                 {"note", "rgba is the rendered pixel bit for bit: rgb = Σ T·C_seg + T·background, a = 1 − T; "
                          "depth null = nothing contributed"}};
  return j;
}

}  // namespace peakcast::io
