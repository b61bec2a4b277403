// peakcast — one binary, subcommands `render`, `demo`, `probe`, `info`, `histogram` (STYLE.md "Errors").
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "cli/compare_command.h"
#include "cli/conformance_command.h"
#include "cli/convert_command.h"
#include "cli/demo_command.h"
#include "cli/figure_command.h"
#include "cli/gen_command.h"
#include "cli/histogram_command.h"
#include "cli/probe_command.h"
#include "cli/report.h"
#include "cli/sweep_command.h"
#include "cli/tune_command.h"
#include "core/interrupt.h"
#include "dist/comm.h"
#include "core/memory_budget.h"
#include "volume/sampler_packet.h"
#include "peakcast/modes.h"

using namespace peakcast::cli;

namespace {

void addOverrides(CLI::App* cmd, RenderOverrides& o) {
  cmd->add_option("--mode", o.mode, "Integration mode (default: the scene's; implemented: " +
                                        peakcast::renderModeNameList() + ")");
  cmd->add_option("--dt", o.dt, "World-space step Δt in world units (default: the scene's, else 1)");
  cmd->add_option("--ds", o.ds, "TF-space step Δs in texels (default: the scene's, else 2)");
  cmd->add_option("--tf-res", o.tfRes, "TF resolution W (default: the scene's, else 1024)");
  cmd->add_option("--size", o.size, "Image size WxH, e.g. 512x512 (default: the scene's, else 512x512)");
  cmd->add_option("--threads", o.threads, "Worker threads, 0 = all cores (default: the scene's, else 0)");
  cmd->add_option("--tile", o.tile, "Tile edge in pixels (default: the scene's, else 16)");
  cmd->add_option("--precision", o.precision,
                  "Lane type: double (exact reference), float (scalar fast path) or packet (float with SIMD "
                  "breakpoints; see --packet-math) (default: the scene's, else double)");
  cmd->add_option("--packet-math", o.packetMath,
                  "How the packet lane classifies (render.packet_math): simd (vector log1p/expm1, within a "
                  "stated tolerance of float; default) or libm (bit-identical to float)");
  cmd->add_option("--channel-layout", o.channelLayout,
                  "Storage order of the volume's grid channels (render.channel_layout): auto (default: bricked8 "
                  "for channels of 2^21 nodes or more), linear or bricked8 (8^3 bricks); work only, never a pixel");
  std::string targets;
  for (const std::string& t : peakcast::simdTargets()) targets += (targets.empty() ? "" : ", ") + t;
  cmd->add_option("--simd", o.simd,
                  "ISA of the packet lane (--precision packet): auto (the best, default) or one of " + targets +
                      "; the image depends on it only under --packet-math simd, by float rounding");
  cmd->add_option("--volume-box", o.volumeBox,
                  "Volume box (render.volume_box): node (the node hull, default) or opengl-half-texel (OpenGL's "
                  "[-1/2, N-1/2] voxels with clamp-to-edge, a compatibility option for GPU comparisons)");
}

/// --max-memory SIZE on a command that loads scenes, volumes or images.
void addMaxMemory(CLI::App* cmd, std::optional<std::string>& size) {
  cmd->add_option("--max-memory", size,
                  "Memory budget for volumes, TF textures, tables and the film: bytes or K/M/G/T (binary), e.g. 512M, "
                  "8G (default: half the physical memory); anything larger is refused with exit 2");
}

}  // namespace

int main(int argc, char** argv) {
  // Under mpirun / srun (#22): MPI starts here, before anything reads argv; otherwise nothing.
  if (peakcast::Status s = peakcast::dist::initialize(&argc, &argv); !s) {
    std::cerr << "peakcast: " << s.message() << "\n";
    return 1;
  }
  CLI::App app{"peakcast: a reference volume renderer for multidimensional peak finding.\n"
               "Exit codes: 0 success, 2 bad input (scene, volume, options, memory budget), 1 any other failure, "
               "130 / 143 interrupted by SIGINT / SIGTERM (nothing written)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "peakcast " PEAKCAST_VERSION);

  RenderArgs render;
  CLI::App* r = app.add_subcommand("render", "Render a scene file to OUT.exr (+ OUT.png preview, OUT.json stats)");
  r->add_option("scene", render.scene, "Scene file (JSON, \"peakcast\": 1)")->required();
  r->add_option("-o,--output", render.output, "Output EXR path (must end in .exr; required unless --dry-run)");
  r->add_option("--png", render.png, "PNG preview path (default: OUT with .png)");
  r->add_flag("--no-png", render.noPng, "Do not write the PNG preview");
  r->add_flag("-q,--quiet", render.quiet, "Print only errors");
  r->add_flag("--progress", render.progress,
              "Progress with an ETA on stderr (default: only when stderr is a terminal and the render runs over 2 s)");
  addOverrides(r, render.overrides);
  r->add_flag("--distributed", render.distributed,
              "Under mpirun -n K: each rank reads and renders one z slab of the volume (plus ghost layers); rank 0 "
              "writes the sort-last composite, equal to the one-process image up to the over operator's rounding "
              "(docs/distributed.md). Exit 2 when peakcast was built without MPI");
  r->add_flag("--dry-run", render.dryRun,
              "Print the work estimate (rays, segments, TF samples, time at the reference rate) and exit; renders nothing");
  r->add_option("--max-work", render.maxWork,
                "Refuse (exit 2) a render estimated above this many TF samples (default 1e12, about 7 h on 2 threads; "
                "0: no limit)")
      ->check(CLI::NonNegativeNumber);
  r->add_flag("--compare-oracle", render.compareOracle,
              "Also render the isosurface-mesh oracle with the same camera; report the depth error of the scene's mode "
              "against it (stdout, OUT.json depth_comparison) and write its image to OUT_oracle.exr");
  r->add_option("--backend", render.backend,
                "cpu (the reference renderer, default) or gpu (the GLSL compute-shader path, always float; modes that "
                "are not on the GPU yet are refused with exit 2)")
      ->check(CLI::IsMember({"cpu", "gpu"}));
  r->add_option("--gl-platform", render.glPlatform,
                "GL context of --backend gpu: auto (an EGL GPU device, else OSMesa, else EGL surfaceless; default), "
                "osmesa, egl-device or egl-surfaceless")
      ->check(CLI::IsMember({"auto", "osmesa", "egl-device", "egl-surfaceless"}));
  r->add_flag("--gpu-exact-trilinear", render.gpuExactTrilinear,
              "With --backend gpu: reconstruct the volume with texelFetch and the CPU's lerp order instead of the "
              "texture unit's GL_LINEAR (whose weights are 8-bit fractions on NVIDIA); default off");
  r->add_option("--oracle-value", render.oracleValue,
                "Iso value of the oracle, channel units (default: render.isosurface.value, else the Dirac-like TF's)");

  DemoArgs demoArgs;
  RenderArgs& demo = demoArgs.render;
  demo.output = "peakcast_demo.exr";
  CLI::App* d = app.add_subcommand(
      "demo", "The trade peakcast measures, on the embedded scene (Marschner–Lobb, sharp 1-D TF; no files needed): a "
              "converged reference, postclass and peak-chord at the same dt, side by side with their times and errors");
  d->add_option("-o,--output", demo.output,
                "Output EXR path (default: peakcast_demo.exr): the three panels side by side (with --single: the one image)");
  d->add_option("--png", demo.png, "Labelled PNG preview path (default: OUT with .png)");
  d->add_flag("--no-png", demo.noPng, "Do not write the PNG preview");
  d->add_flag("-q,--quiet", demo.quiet, "Print only errors");
  d->add_flag("--progress", demo.progress,
              "Progress with an ETA on stderr (default: only when stderr is a terminal and the render runs over 2 s)");
  addOverrides(d, demo.overrides);
  d->add_flag("--dry-run", demo.dryRun, "Print the work estimate and exit; renders nothing");
  d->add_option("--max-work", demo.maxWork,
                "Refuse (exit 2) when the panels are estimated above this many TF samples (default 1e12; 0: no limit)")
      ->check(CLI::NonNegativeNumber);
  d->add_flag("--single", demoArgs.single, "One image of the embedded scene as it is (postclass), as `render` writes it");
  d->add_option("--reference-bound", demoArgs.bound,
                "Per-pixel error bound of the reference (adaptive postclass, docs/sweeps.md; default 1e-2)");

  InfoArgs info;
  CLI::App* i = app.add_subcommand("info", "Describe a scene's volume or a volume file: dims, channels, ranges, histogram");
  i->add_option("path", info.path, "Scene (.json with \"peakcast\") or volume (.json sidecar, .vti, .vtk, .nrrd, .mha)")->required();
  i->add_option("--bins", info.bins, "Histogram bins (default: 16)")->check(CLI::Range(1, 1000));

  ProbeArgs probe;
  CLI::App* pr = app.add_subcommand(
      "probe", "Trace one pixel's ray and print every segment as JSON (t, f, TF samples, peak, alpha, colour, T)");
  pr->footer("The final accumulation equals that pixel of `peakcast render` with the same scene and overrides, "
             "bit for bit. Exit 2 on bad input.");
  pr->add_option("scene", probe.scene, "Scene file (JSON, \"peakcast\": 1); omit for the embedded demo scene");
  pr->add_option("--pixel", probe.pixel, "Pixel X,Y (row 0 at the top), e.g. 256,128")->required();
  pr->add_option("-o,--output", probe.output, "Write the JSON here instead of stdout");
  pr->add_flag("--only-contributing", probe.onlyContributing, "List only segments with alpha > 0");
  addOverrides(pr, probe.overrides);
  pr->add_option("--backend", probe.backend,
                 "cpu (the reference renderer, default) or gpu (the GLSL path, always float: the trace comes from a debug "
                 "buffer the probed invocation fills; composited peaks are not recorded there and are null)")
      ->check(CLI::IsMember({"cpu", "gpu"}));
  pr->add_option("--gl-platform", probe.glPlatform, "GL context of --backend gpu (as for render; default auto)")
      ->check(CLI::IsMember({"auto", "osmesa", "egl-device", "egl-surfaceless"}));
  pr->add_flag("--gpu-exact-trilinear", probe.gpuExactTrilinear,
               "With --backend gpu: texelFetch and the CPU's lerp order instead of GL_LINEAR (as for render)");

  SweepArgs sweep;
  const SweepCommands swc = addSweepCommand(app, sweep);
  CLI::App* sw = swc.sweep;
  FigureArgs figure;
  CLI::App* fg = addFigureCommand(app, figure);
  TuneArgs tune;
  CLI::App* tn = addTuneCommand(app, tune);

  HistogramArgs histogram;
  CLI::App* h = addHistogramCommand(app, histogram);
  ConvertArgs convert; CLI::App* cv = addConvertCommand(app, convert);
  GenArgs gen; CLI::App* gn = addGenCommand(app, gen);  // also registers data_gen's scene generators

  CompareArgs compare; CLI::App* cmp = addCompareCommand(app, compare);
  ConformanceArgs conformance; const ConformanceCommands conf = addConformanceCommand(app, conformance);
  for (int k = 0; k < argc; ++k) conformance.commandLine += (k ? " " : "") + std::string(argv[k]);
  std::optional<std::string> maxMemory;
  for (CLI::App* cmd : {r, d, i, pr, sw, swc.merge, fg, h, cv, gn, cmp, conf.check, conf.render})
    addMaxMemory(cmd, maxMemory);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;  // a bad command line is bad input
  }
  if (maxMemory) {
    const peakcast::Expected<std::uint64_t> bytes = peakcast::memory::parseSize(*maxMemory);
    if (!bytes) return fail(bytes.status());
    peakcast::memory::setBudget(*bytes);
  }
  // SIGINT/SIGTERM: the commands that poll the flag stop cleanly and write nothing (exit 130 /
  // 143); the others die at once, after their temporary files are unlinked.
  const bool polls = r->parsed() || d->parsed() || pr->parsed() || sw->parsed() || fg->parsed() || h->parsed() ||
                     tn->parsed() || conf.render->parsed();
  peakcast::installInterruptHandlers(polls);
  try {
    if (r->parsed()) return runRender(render);
    if (d->parsed()) return runDemo(demoArgs);
    if (i->parsed()) return runInfo(info);
    if (h->parsed()) return runHistogram(histogram);
    if (cv->parsed()) return runConvert(convert);
    if (gn->parsed()) return runGen(gen);
    if (pr->parsed()) return runProbe(probe);
    if (cmp->parsed()) return runCompare(compare);
    if (swc.merge->parsed()) return runSweepMerge(sweep);
    if (sw->parsed()) return runSweep(sweep);
    if (fg->parsed()) return runFigure(figure);
    if (tn->parsed()) return runTune(tune);
    if (conf.check->parsed()) return runConformanceCheck(conformance);
    if (conf.render->parsed()) return runConformanceRender(conformance);
    if (conf.list->parsed()) return runConformanceList(conformance);
    if (conf.exportScenes->parsed()) return runConformanceExport(conformance);
  } catch (const std::bad_alloc&) {
    std::cerr << "peakcast: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "peakcast: internal error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
