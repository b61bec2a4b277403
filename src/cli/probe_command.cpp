#include "cli/probe_command.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include "cli/backend.h"
#include "cli/report.h"
#include "core/paths.h"
#include "io/atomic_file.h"
#include "io/probe_json.h"
#include "io/scene_io.h"
#include "peakcast/probe.h"

namespace peakcast::cli {

namespace fs = std::filesystem;
using io::Json;

namespace {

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
    if (!outDir.empty() && !isDirectory(outDir))
      return badInput("-o " + *args.output + ": directory " + outDir.string() + " does not exist");
    std::error_code ec;
    if (!isDemo && (fs::absolute(*args.output) == fs::absolute(args.scene) || fs::equivalent(*args.output, args.scene, ec)))
      return badInput("-o " + *args.output + ": would overwrite the scene file " + args.scene);
  }
  Expected<Json> patch = overridesToPatch(args.overrides);
  if (!patch) return fail(patch.status());
  Expected<io::LoadedScene> loaded = isDemo ? io::loadSceneText(io::demoSceneJson(), "<embedded demo scene>", "", *patch)
                                            : io::loadScene(args.scene, *patch);
  if (!loaded) return fail(blameOverrides(loaded.status(), args.overrides));
  const Scene& scene = loaded->scene;
  Expected<std::unique_ptr<Backend>> backend = Backend::create({args.backend, args.glPlatform, args.gpuExactTrilinear});
  if (!backend) return fail(backend.status());
  Expected<ProbeResult> probe = (*backend)->probe(scene, x, y);
  if (!probe) return fail(blameOverrides(probe.status(), args.overrides));

  const Json j = io::probeJson(*probe, *loaded, args.onlyContributing);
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
