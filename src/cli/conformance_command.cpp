#include "cli/conformance_command.h"

#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli/backend.h"
#include "cli/report.h"
#include "core/paths.h"
#include "eval/conformance/conformance.h"
#include "io/atomic_file.h"
#include "io/image_io.h"

namespace peakcast::cli {

namespace fs = std::filesystem;

namespace {

std::string defaultSuite() { return PEAKCAST_CONFORMANCE_DIR; }

void addSuiteOptions(CLI::App* c, ConformanceArgs& args) {
  c->add_option("--suite", args.suite, "Suite directory holding suite.json (default: " + defaultSuite() + ")");
  c->add_option("--only", args.only, "Only these scenes (comma-separated names)")->delimiter(',');
  c->add_flag("-q,--quiet", args.quiet, "Print nothing but errors");
}

Expected<eval::ConformanceSuite> suiteOf(const ConformanceArgs& args) {
  return eval::loadConformanceSuite(args.suite.empty() ? defaultSuite() : args.suite);
}

/// Writes report.md, report.json, traces/NAME_X_Y.json and NAME_error.png for each failing
/// scene into `dir`, every file atomically and only after all of them were produced.
Status writeReport(const std::string& dir, const eval::ConformanceSuite& suite, const std::string& testDir,
                   const std::vector<eval::ConformanceOutcome>& outcomes) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "traces", ec);
  if (!isDirectory(fs::path(dir) / "traces")) return Status::failure(dir + ": cannot create the report directory");
  io::AtomicOutputs out;
  for (const eval::ConformanceOutcome& o : outcomes) {
    if (!o.pixel || !o.metrics) continue;
    const std::string trace = (fs::path(dir) / "traces" /
                               (o.name + "_" + std::to_string((*o.pixel)[0]) + "_" + std::to_string((*o.pixel)[1]) + ".json"))
                                  .string();
    if (!o.probe.is_null()) {
      const std::string temp = out.add(trace);
      if (Status s = io::writeFileAtomic(temp, o.probe.dump(2) + "\n"); !s) return s;
    }
    Expected<Film> test = io::readExr((fs::path(testDir) / (o.name + ".exr")).string());
    Expected<Film> ref = io::readExr((fs::path(suite.referenceDir) / (o.name + ".exr")).string());
    if (!test || !ref) continue;
    Expected<Film> heat = errorHeatMap(*test, *ref, std::max(o.tolerance.threshold, 1e-12));
    if (heat)
      if (Status s = io::writePng(*heat, out.add((fs::path(dir) / (o.name + "_error.png")).string())); !s) return s;
  }
  if (Status s = io::writeFileAtomic(out.add((fs::path(dir) / "report.json").string()),
                                     eval::conformanceReportJson(suite, testDir, outcomes).dump(2) + "\n");
      !s)
    return s;
  if (Status s = io::writeFileAtomic(out.add((fs::path(dir) / "report.md").string()),
                                     eval::conformanceReportMarkdown(suite, testDir, outcomes));
      !s)
    return s;
  return out.commit();
}

}  // namespace

ConformanceCommands addConformanceCommand(CLI::App& app, ConformanceArgs& args) {
  CLI::App* c = app.add_subcommand("conformance", "The conformance suite: check another renderer's images against "
                                                  "peakcast's double-precision references, or render the suite");
  c->require_subcommand(1);
  c->footer("eval/conformance/README.md describes the suite and how to run another implementation against it.");
  ConformanceCommands cmds;
  cmds.check = c->add_subcommand("check", "Judge DIR/NAME.exr for every scene against the references; for each "
                                          "failing scene, report its first failing pixel with the reference's probe trace");
  cmds.check->add_option("dir", args.dir, "Folder with one EXR per scene, NAME.exr (R, G, B; A optional)")->required();
  cmds.check->add_option("-o,--report", args.report, "Also write report.md, report.json, traces/ and error heat maps here");
  cmds.check->add_flag("--no-probe", args.noProbe, "Do not trace the first failing pixel");
  addSuiteOptions(cmds.check, args);
  cmds.render = c->add_subcommand("render", "Render the suite's scenes into DIR/NAME.exr (double: the references)");
  cmds.render->add_option("dir", args.dir, "Output folder (created if missing)")->required();
  cmds.render->add_option("--precision", args.precision, "double (the references), float or packet")
      ->check(CLI::IsMember({"double", "float", "packet"}));
  cmds.render->add_option("--threads", args.threads, "Threads (0: all cores); the images do not depend on it");
  cmds.render->add_option("--backend", args.backend, "cpu (default) or gpu: the GLSL path, always float (gpu/README.md)")
      ->check(CLI::IsMember({"cpu", "gpu"}));
  cmds.render->add_option("--gl-platform", args.glPlatform, "--backend gpu: auto, osmesa, egl-device or egl-surfaceless");
  cmds.render->add_flag("--gpu-exact-trilinear", args.gpuExactTrilinear,
                        "--backend gpu: trilinear by texelFetch in the CPU's order, not the texture unit");
  addSuiteOptions(cmds.render, args);
  cmds.exportScenes = c->add_subcommand("export", "Write each scene as DIR/NAME.json with its volume as raw+JSON files "
                                                    "(DIR/NAME.volume.json + .raw), for renderers that read files");
  cmds.exportScenes->add_option("dir", args.dir, "Output folder (created if missing)")->required();
  addSuiteOptions(cmds.exportScenes, args);
  cmds.list = c->add_subcommand("list", "List the scenes, what each covers and its tolerance");
  cmds.list->add_option("--suite", args.suite, "Suite directory holding suite.json (default: " + defaultSuite() + ")");
  return cmds;
}

int runConformanceCheck(const ConformanceArgs& args) {
  Expected<eval::ConformanceSuite> suite = suiteOf(args);
  if (!suite) return fail(suite.status());
  if (!args.report.empty() && pathExists(args.report) && !isDirectory(args.report))
    return badInput("-o " + args.report + ": exists and is not a directory");
  eval::ConformanceCheckOptions options;
  options.only = args.only;
  options.probe = !args.noProbe;
  Expected<std::vector<eval::ConformanceOutcome>> outcomes = eval::checkConformance(*suite, args.dir, options);
  if (!outcomes) return fail(outcomes.status());
  if (!args.quiet) std::cout << eval::conformanceReportMarkdown(*suite, args.dir, *outcomes);
  if (!args.report.empty()) {
    if (Status s = writeReport(args.report, *suite, args.dir, *outcomes); !s) return fail(s);
    if (!args.quiet) std::cout << "\nreport: " << args.report << "/report.md\n";
  }
  for (const eval::ConformanceOutcome& o : *outcomes)
    if (o.verdict != eval::ConformanceVerdict::kPass) return 1;
  return 0;
}

int runConformanceRender(const ConformanceArgs& args) {
  Expected<eval::ConformanceSuite> suite = suiteOf(args);
  if (!suite) return fail(suite.status());
  if (args.threads < 0) return badInput("--threads: must be >= 0");
  eval::ConformanceRenderOptions options;
  options.only = args.only;
  options.precision = args.precision == "float"    ? Precision::kFloat
                      : args.precision == "packet" ? Precision::kPacket
                                                   : Precision::kDouble;
  options.threads = args.threads;
  options.command = args.commandLine;
  options.backend = args.backend;
  // One backend (one GL context) for every scene.
  Expected<std::unique_ptr<Backend>> backend = Backend::create({args.backend, args.glPlatform, args.gpuExactTrilinear});
  if (!backend) return fail(backend.status());
  if ((*backend)->gpu())
    options.render = [&backend](const Scene& scene, RenderStats* stats) { return (*backend)->render(scene, stats); };
  if (!args.quiet) options.progress = [](const std::string& name) { std::cerr << "peakcast conformance: " << name << "\n"; };
  if (Status s = eval::renderConformance(*suite, args.dir, options); !s) return fail(s);
  if (!args.quiet) std::cout << "wrote " << args.dir << "/NAME.exr for " << (args.only.empty() ? suite->scenes.size() : args.only.size())
                             << " scenes (" << (args.backend == "gpu" ? std::string("gpu, float") : args.precision) << ")\n";
  return 0;
}

int runConformanceExport(const ConformanceArgs& args) {
  Expected<eval::ConformanceSuite> suite = suiteOf(args);
  if (!suite) return fail(suite.status());
  if (Status s = eval::exportConformance(*suite, args.dir, args.only); !s) return fail(s);
  if (!args.quiet) std::cout << "wrote " << args.dir << "/NAME.json (look-at camera), NAME.basis.json (the same camera as its basis), "
                                "NAME.volume.json and NAME.volume.raw per scene\n";
  return 0;
}

int runConformanceList(const ConformanceArgs& args) {
  Expected<eval::ConformanceSuite> suite = suiteOf(args);
  if (!suite) return fail(suite.status());
  for (const eval::ConformanceScene& c : suite->scenes)
    std::cout << c.name << "  (threshold " << c.tolerance.threshold << ", fraction " << c.tolerance.maxFractionAbove
              << ", RMSE " << c.tolerance.maxRmse << ")\n    " << c.covers << "\n    " << c.sceneFile << "\n";
  return 0;
}

}  // namespace peakcast::cli
