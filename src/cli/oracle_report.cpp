#include "cli/oracle_report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>

#include "peakcast/modes.h"

namespace peakcast::cli {

using io::Json;

Status addOracleOverrides(const RenderArgs& args, Json& patch) {
  if (args.oracleValue && !std::isfinite(*args.oracleValue))
    return Status::badInput("--oracle-value: must be a finite number (channel units)");
  if (args.compareOracle && !patch["render"].contains("isosurface")) patch["render"]["isosurface"] = Json::object();
  if (args.oracleValue) patch["render"]["isosurface"]["value"] = *args.oracleValue;
  return Status::ok();
}

Status checkOracleArgs(const RenderArgs& args, const Scene& scene) {
  const bool oracleMode = scene.render.isosurfaceMesh;
  if (args.compareOracle && oracleMode)
    return Status::badInput(scene.sourcePath + ": render.mode: --compare-oracle compares a DVR mode against the "
                            "isosurface-mesh oracle, but the mode is isosurface-mesh itself (choose one with --mode, e.g. "
                            "--mode peak1d)");
  if (args.oracleValue && !args.compareOracle && !oracleMode)
    return Status::badInput("--oracle-value: only with --compare-oracle or a scene whose mode is isosurface-mesh");
  return Status::ok();
}

std::string oracleImagePath(const std::string& out) {
  std::filesystem::path p(out);
  return (p.parent_path() / (p.stem().string() + "_oracle.exr")).string();
}

Json oracleJson(const Scene& scene, const oracle::OracleStats& s) {
  const IsoTarget& t = s.target;
  const ShadingOptions& sh = scene.render.shading;
  return Json{{"channel", t.channel},
              {"value", t.value},
              {"value_source", isoValueSourceName(t.source)},
              {"extractor", isoExtractorName(scene.render.isosurface.extractor)},
              {"normals", isoNormalsName(scene.render.isosurface.normals)},
              {"color", {t.color.x, t.color.y, t.color.z}},
              {"color_source", t.colorSource},
              {"shading", {{"model", "blinn-phong"}, {"ka", sh.ka}, {"kd", sh.kd}, {"ks", sh.ks}, {"shininess", sh.shininess},
                           {"light", "headlight"}}},
              {"mesh", "trilinear reconstruction of the channel's node values (analytic channels sampled at the nodes); "
                       "float32 vertices from VTK; t re-intersected in double on the triangle Embree finds"},
              {"rays", s.rays},
              {"rays_hit", s.raysHit},
              {"triangles", s.triangles},
              {"vertices", s.vertices},
              {"extraction_seconds", s.extractionSeconds},
              {"bvh_seconds", s.bvhSeconds},
              {"trace_seconds", s.traceSeconds},
              {"threads", s.threads}};
}

namespace {

double voxel(const Scene& scene) {
  const glm::dvec3 h = scene.volume->spacing;
  return std::min(h.x, std::min(h.y, h.z));
}

Json errorStats(const DepthDiff& d, double scale) {
  return Json{{"mean_signed", d.meanSigned / scale},
              {"mean_abs", d.meanAbs / scale},
              {"rms", d.rms / scale},
              {"max_abs", d.maxAbs / scale}};
}

}  // namespace

Json depthComparisonJson(const Scene& scene, const DepthDiff& d, int width) {
  const double h = voxel(scene);
  Json worst = Json();
  if (d.hitBoth) worst = {int(d.worstPixel % std::size_t(width)), int(d.worstPixel / std::size_t(width))};
  return Json{{"mode", std::string(modeName(scene.render.mode))},
              {"reference", "isosurface-mesh"},
              {"error", "mode depth - oracle depth, over the pixels both hit"},
              {"pixels", d.pixels},
              {"hit_both", d.hitBoth},
              {"hit_mode_only", d.testOnly},
              {"hit_oracle_only", d.referenceOnly},
              {"hit_neither", d.neither},
              {"world", errorStats(d, 1.0)},
              {"voxels", errorStats(d, h)},
              {"voxel_size", h},
              {"worst_pixel", worst}};
}

void printDepthComparison(std::ostream& os, const Scene& scene, const DepthDiff& d, int width) {
  const double h = voxel(scene);
  os << "depth vs isosurface-mesh oracle (" << modeName(scene.render.mode) << " - oracle): " << d.hitBoth
     << " pixels hit by both, " << d.testOnly << " by the mode only, " << d.referenceOnly << " by the oracle only\n";
  if (!d.hitBoth) return;
  os << std::setprecision(6) << "  world units: mean " << d.meanSigned << ", mean |e| " << d.meanAbs << ", rms " << d.rms
     << ", max |e| " << d.maxAbs << "\n"
     << "  voxels:      mean " << d.meanSigned / h << ", mean |e| " << d.meanAbs / h << ", rms " << d.rms / h
     << ", max |e| " << d.maxAbs / h << " at pixel " << d.worstPixel % std::size_t(width) << ","
     << d.worstPixel / std::size_t(width) << "\n";
}

}  // namespace peakcast::cli
