// Fuzz target: sweep specs (eval/sweep/sweep.cpp loadSweepSpec + expandSweep). The input is
// written as "fuzz_sweep.json" in the scratch folder (whose scene.json and vol.json it may
// name); for an accepted spec the first configuration's scene is loaded with the same
// render/camera patch a sweep applies and rendered at 4×4. Ground truths are not run.
//
// Fuzz-only guards (fuzz_common.h): sizeGuard on the spec, only scenes of the scratch folder,
// and at most 4096 configurations expanded.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "data_gen/generator.h"
#include "eval/sweep/sweep.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  peakcast::fuzz::scratchDir();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace peakcast;
  const std::string text = fuzz::asText(data, size);
  io::Json doc;
  if (!fuzz::tryParse(text, doc) || !fuzz::sizeGuard(doc)) return -1;
  const std::string path = fuzz::writeScratch("fuzz_sweep.json", text);
  Expected<eval::SweepSpec> spec = eval::loadSweepSpec(path);
  if (!spec) return 0;
  double product = double(spec->scenes.size()) * double(spec->modes.size()) * double(spec->precision.size()) *
                   double(spec->tfRes.size()) * double(spec->ds.size()) * double(spec->peakOpacity.size()) *
                   double(spec->backend.size());
  std::size_t longestDt = spec->dt.size();
  for (const auto& [mode, list] : spec->dtByMode) longestDt = std::max(longestDt, list.size());
  product *= double(std::max<std::size_t>(1, longestDt));
  if (product > 4096) return -1;
  const std::vector<eval::SweepConfig> configs = eval::expandSweep(*spec);
  for (const eval::SweepConfig& c : configs) (void)c.key();
  if (configs.empty() || configs.front().backend != "cpu") return 0;
  const eval::SweepConfig& c = configs.front();
  if (std::filesystem::path(c.scene).parent_path() != std::filesystem::path(fuzz::scratchDir())) return 0;
  if (!std::filesystem::is_regular_file(c.scene)) return 0;
  // The patch runSweep applies to a configuration (sweep.cpp configPatch).
  io::Json patch = io::Json::object();
  io::Json& r = patch["render"];
  r["mode"] = c.mode;
  r["precision"] = c.precision;
  r["dt"] = c.dt;
  r["threads"] = spec->threads;
  if (c.ds) r["ds"] = *c.ds;
  if (c.tfRes) r["tf_res"] = *c.tfRes;
  if (c.peakOpacity) r["peak_opacity"] = *c.peakOpacity;
  if (spec->size) patch["camera"]["size"] = {(*spec->size)[0], (*spec->size)[1]};
  Expected<io::LoadedScene> s = io::loadScene(c.scene, patch);
  if (s) fuzz::renderTiny(s.value());
  return 0;
}
