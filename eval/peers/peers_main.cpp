// peakcast_peers — peakcast's postclass beside VTK 9's vtkFixedPointVolumeRayCastMapper and
// vtkGPUVolumeRayCastMapper, in one run, under the matched `vtk` opacity law (eval/peers/README.md).
// Exit codes: 0 success, 2 bad input, 1 failure, 3 --check found a FixedPoint image outside the
// stated tolerance.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "data_gen/generator.h"
#include "eval/peers/peer_cases.h"
#include "eval/peers/vtk_model.h"
#include "eval/peers/vtk_peer.h"
#include "io/image_io.h"
#include "io/scene_io.h"
#include "peakcast/metrics.h"
#include "peakcast/renderer.h"

namespace fs = std::filesystem;
using namespace peakcast;
using peakcast::io::Json;

namespace {

/// The stated tolerances (`--check`; README.md "Tolerance" justifies them from the measured
/// numbers). peakcast (`vtk` law) against vtkFixedPointVolumeRayCastMapper's own 15-bit image,
/// over RGBA: the bound is set by where VTK samples (its lattice starts a full step inside the
/// inset ray start and has no exit sample), which the model reproduces to within
/// kTolModelRmse; at Δt = 1 on the band TF that moves pixels grazing a box face by up to 0.64.
constexpr double kTolRmse = 0.04;
constexpr double kTolMax = 0.8;
/// VTK FixedPoint against the double-precision model of its sampling (vtk_model.h): what is
/// left is 15-bit arithmetic (opacities of low-alpha samples, colours, T, positions).
constexpr double kTolModelRmse = 0.006;
constexpr double kTolModelMax = 0.3;
/// Heat-map scale: errors of this size (per RGBA value) saturate (viridis' top colour).
constexpr double kHeatScale = 0.05;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string fmt(double v, int prec = 4) {
  std::ostringstream s;
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  s << std::setprecision(prec) << v;
  return s.str();
}

std::string slug(std::string s) {
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-')) c = '_';
  return s;
}

struct Row {
  std::string caseId, label, peer;  // peer: vtk-fixedpoint, vtk-fixedpoint-fb, vtk-gpu, vtk-model
  std::string reference = "peakcast";  // or vtk-model
  int width = 0, height = 0, threads = 0;
  std::string dims;
  double dt = 0.0;
  double peakcastSeconds = 0.0, peakcastRaySeconds = 0.0, peerSeconds = 0.0, mapperSeconds = 0.0;
  std::uint64_t samples = 0, terminated = 0;
  ImageMetrics m;
  bool alphaCompared = true;
  bool checked = false, pass = true;
  peers::PeerSetup setup;
};

Json rowJson(const Row& r) {
  return Json{{"case", r.caseId},
              {"label", r.label},
              {"peer", r.peer},
              {"reference", r.reference},
              {"dims", r.dims},
              {"size", {r.width, r.height}},
              {"dt", r.dt},
              {"threads", r.threads},
              {"peakcast_s", r.peakcastSeconds},
              {"peakcast_rays_s", r.peakcastRaySeconds},
              {"peer_s", r.peerSeconds},
              {"peer_mapper_s", r.mapperSeconds},
              {"time_ratio_peer_over_peakcast", r.peakcastSeconds > 0 ? r.peerSeconds / r.peakcastSeconds : 0.0},
              {"peakcast_samples", r.samples},
              {"peakcast_rays_terminated", r.terminated},
              {"rmse", r.m.rmse},
              {"max_abs", r.m.maxAbs},
              {"mean_abs", r.m.meanAbs},
              {"psnr", std::isinf(r.m.psnr) ? Json("inf") : Json(r.m.psnr)},
              {"ssim", r.m.ssim},
              {"threshold", r.m.threshold},
              {"frac_above", r.m.fracAbove},
              {"worst_x", r.width ? int(r.m.worstPixel % std::size_t(r.width)) : 0},
              {"worst_y", r.width ? int(r.m.worstPixel / std::size_t(r.width)) : 0},
              {"worst_channel", std::string(1, "RGBA"[r.m.worstChannel])},
              {"alpha_compared", r.alphaCompared},
              {"checked", r.checked},
              {"pass", r.pass},
              {"near", r.setup.nearPlane},
              {"far", r.setup.farPlane},
              {"tf_nodes", r.setup.tfNodes},
              {"unit_distance", r.setup.unitDistance}};
}

const char* kCsvHeader =
    "case,label,peer,reference,dims,width,height,dt,threads,peakcast_s,peakcast_rays_s,peer_s,peer_mapper_s,ratio_peer_over_peakcast,"
    "peakcast_samples,rmse,max_abs,mean_abs,psnr,ssim,threshold,frac_above,worst_x,worst_y,worst_channel,alpha_compared,"
    "checked,pass";

std::string csvRow(const Row& r) {
  std::ostringstream s;
  s << std::setprecision(6) << r.caseId << ',' << '"' << r.label << '"' << ',' << r.peer << ',' << r.reference << ',' << r.dims << ','
    << r.width << ',' << r.height << ',' << r.dt << ',' << r.threads << ',' << r.peakcastSeconds << ','
    << r.peakcastRaySeconds << ',' << r.peerSeconds << ',' << r.mapperSeconds << ','
    << (r.peakcastSeconds > 0 ? r.peerSeconds / r.peakcastSeconds : 0.0) << ',' << r.samples << ',' << r.m.rmse
    << ',' << r.m.maxAbs << ',' << r.m.meanAbs << ',' << fmt(r.m.psnr, 6) << ',' << r.m.ssim << ',' << r.m.threshold
    << ',' << r.m.fracAbove << ',' << (r.width ? r.m.worstPixel % std::size_t(r.width) : 0) << ','
    << (r.width ? r.m.worstPixel / std::size_t(r.width) : 0) << ',' << "RGBA"[r.m.worstChannel] << ','
    << (r.alphaCompared ? 1 : 0) << ',' << (r.checked ? 1 : 0) << ',' << (r.pass ? 1 : 0);
  return s.str();
}

std::string markdown(const std::string& command, const std::string& precision, const std::vector<Row>& rows, bool checked) {
  std::ostringstream s;
  s << "# peakcast vs VTK 9 peers\n\n"
    << "Command: `" << command << "`\n\n"
    << "peakcast lane: `" << precision << "`\n\n"
    << "peakcast `postclass` under opacity law `vtk` (unit distance 1, ε_ert = 255/32767 as VTK FixedPoint's fixed early "
       "termination) against `vtkFixedPointVolumeRayCastMapper` (its own 15-bit ray-cast image: `vtk-fixedpoint`; the "
       "same image as it reaches the 8-bit framebuffer: `vtk-fixedpoint-fb`) and `vtkGPUVolumeRayCastMapper` (8-bit "
       "framebuffer, llvmpipe under Xvfb here: `vtk-gpu`). Same camera, step, TF nodes, background and thread count; "
       "auto sample-distance adjustment off. Times are medians of the timed repeats after one warm-up render, all in "
       "this run; ratio = peer / peakcast (below 1: the peer is faster). Errors are over RGBA (RGB only where alpha "
       "compared = no), peer − peakcast.\n\n"
    << "Stated tolerance (`--check`): vtk-fixedpoint vs peakcast RMSE ≤ " << kTolRmse << " and max |Δ| ≤ " << kTolMax
    << "; vtk-fixedpoint vs vtk-model (the double-precision model of VTK's sampling, eval/peers/vtk_model.h) RMSE ≤ "
    << kTolModelRmse << " and max |Δ| ≤ " << kTolModelMax
    << ", per RGBA value. vtk-model vs peakcast is the part of the difference due to where VTK samples, "
       "vtk-fixedpoint vs vtk-model the part due to its 15-bit arithmetic. Every difference is explained in "
       "eval/peers/README.md.\n\n"
    << "| label | peer | reference | dims | size | Δt | threads | peakcast s | peer s | ratio | RMSE | max | PSNR | SSIM | >"
    << (rows.empty() ? 0.01 : rows.front().m.threshold) << " | worst (x,y,ch) |" << (checked ? " check |" : "") << "\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|" << (checked ? "---|" : "") << "\n";
  for (const Row& r : rows) {
    s << "| " << r.label << " | " << r.peer << (r.alphaCompared ? "" : " (RGB)") << " | " << r.reference << " | " << r.dims << " | " << r.width
      << "² | " << r.dt << " | " << r.threads << " | " << fmt(r.peakcastSeconds, 3) << " | " << fmt(r.peerSeconds, 3)
      << " | " << fmt(r.peakcastSeconds > 0 ? r.peerSeconds / r.peakcastSeconds : 0.0, 3) << " | " << fmt(r.m.rmse, 3)
      << " | " << fmt(r.m.maxAbs, 3) << " | " << fmt(r.m.psnr, 4) << " | " << fmt(r.m.ssim, 5) << " | "
      << fmt(100.0 * r.m.fracAbove, 3) << "% | (" << r.m.worstPixel % std::size_t(std::max(1, r.width)) << ","
      << r.m.worstPixel / std::size_t(std::max(1, r.width)) << "," << "RGBA"[r.m.worstChannel] << ") |";
    if (checked) s << " " << (r.checked ? (r.pass ? "pass" : "**FAIL**") : "–") << " |";
    s << "\n";
  }
  s << "\nImages: `images/<case>_<renderer>.exr` (linear RGBA), heat maps `images/<case>_<peer>_heat.png` of the "
       "per-pixel max |Δ| (viridis, saturating at "
    << kHeatScale << ").\n";
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"peakcast_peers: peakcast postclass (opacity law vtk) beside VTK 9's FixedPoint and GPU ray-cast mappers,\n"
               "same run, same camera, step, TF and threads. Run under an X server: xvfb-run -a -s \"-screen 0 2048x2048x24\".\n"
               "Exit codes: 0 success, 2 bad input, 1 failure, 3 --check failed."};
  std::string preset = "scenes";
  std::vector<std::string> sceneFiles;
  std::string outDir = "peers_out";
  int repeats = 3, threads = 0;
  bool gpuOn = false, gpuOff = false, check = false, noModel = false;
  double threshold = 1e-2;
  std::string scenesDir = std::string(PEAKCAST_SOURCE_DIR) + "/eval/peers/scenes";
  app.add_option("--preset", preset,
                 "scenes (eval/peers/scenes/*.json at their own dt, 2 threads), quick (64^3 ML at 128^2, dt 1 and 0.25, "
                 "transparent and band TF, 1 thread), perf (256^3 ML at 512^2, dt 1 and 0.25, transparent and band TF, "
                 "1 and 2 threads; GPU off unless --gpu) (default: scenes)");
  app.add_option("--scene", sceneFiles, "Scene files to compare instead of a preset (postclass, 1-D texture TF, grid channel)");
  app.add_option("--scenes-dir", scenesDir, "Where the `scenes` preset looks (default: the source tree's eval/peers/scenes)");
  app.add_option("-o,--output", outDir, "Output folder: peers.csv, peers.json, peers.md, images/ (default: peers_out)");
  app.add_option("--repeats", repeats, "Timed renders per renderer after one warm-up (default: 3)")->check(CLI::Range(1, 100));
  app.add_option("--threads", threads, "Threads for peakcast and both VTK mappers (default: the preset's)")->check(CLI::Range(0, 4096));
  app.add_flag("--gpu", gpuOn, "Also render vtkGPUVolumeRayCastMapper (default: on except for perf)");
  app.add_flag("--no-gpu", gpuOff, "Do not render vtkGPUVolumeRayCastMapper");
  app.add_flag("--no-model", noModel,
               "Skip the double-precision model of VTK FixedPoint's sampling (default: rendered, except for perf)");
  app.add_option("--threshold", threshold, "A pixel is above when some RGBA value differs by more (default: 0.01)");
  app.add_flag("--check", check, "Exit 3 unless every vtk-fixedpoint image is within the stated tolerance");
  std::string precision = "double";
  app.add_option("--precision", precision,
                 "peakcast's lane: double (default, the reference), float or packet (float with SIMD breakpoints); "
                 "peers.md and peers.json record it")
      ->check(CLI::IsMember({"double", "float", "packet"}));
  CLI11_PARSE(app, argc, argv);
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);

  const int gpu = gpuOff ? 0 : gpuOn ? 1 : -1;
  const bool model = !noModel && !(sceneFiles.empty() && preset == "perf");
  Expected<std::vector<peers::PeerCase>> cases =
      sceneFiles.empty() ? peers::makePreset(preset, scenesDir, threads, gpu)
                         : Expected<std::vector<peers::PeerCase>>(peers::casesFromFiles(sceneFiles, threads, gpu));
  if (!cases) {
    std::cerr << "peakcast_peers: " << cases.status().message() << "\n";
    return 2;
  }
  std::error_code ec;
  fs::create_directories(fs::path(outDir) / "images", ec);
  if (ec) {
    std::cerr << "peakcast_peers: " << outDir << ": cannot create: " << ec.message() << "\n";
    return 1;
  }

  for (peers::PeerCase& pc : *cases) pc.overrides.merge_patch(Json{{"render", {{"precision", precision}}}});

  MetricOptions mopt;
  mopt.threshold = threshold;
  std::vector<Row> rows;
  bool allPass = true;
  for (const peers::PeerCase& pc : *cases) {
    Expected<io::LoadedScene> loaded = pc.scenePath.empty()
                                           ? io::loadSceneText(pc.sceneText, pc.label, ".", pc.overrides)
                                           : io::loadScene(pc.scenePath, pc.overrides);
    if (!loaded) {
      std::cerr << "peakcast_peers: " << loaded.status().message() << "\n";
      return 2;
    }
    const Scene& scene = loaded->scene;
    const Volume& vol = *scene.volume;
    std::ostringstream id;
    id << slug(pc.label) << "_dt" << scene.render.dt << "_t" << pc.threads;
    const std::string caseId = id.str();
    std::cout << caseId << ": " << vol.dims.x << "x" << vol.dims.y << "x" << vol.dims.z << " -> " << scene.camera.width
              << "x" << scene.camera.height << ", dt " << scene.render.dt << ", " << pc.threads << " thread(s)\n"
              << std::flush;

    // peakcast: one warm-up, then the timed repeats.
    Film ref;
    std::vector<double> secs, raySecs;
    RenderStats stats;
    for (int r = 0; r <= repeats; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      Expected<Film> f = render(scene, &stats);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!f) {
        std::cerr << "peakcast_peers: " << f.status().message() << "\n";
        return 2;
      }
      if (r > 0) {
        secs.push_back(s);
        raySecs.push_back(stats.wallSeconds);
      }
      ref = std::move(*f);
    }
    const fs::path img = fs::path(outDir) / "images";
    const std::map<std::string, std::string> meta = {{"case", caseId}, {"scene_hash", loaded->hash}};
    io::writeExr(ref, (img / (caseId + "_peakcast.exr")).string(), meta);

    Expected<std::unique_ptr<peers::VtkPeer>> peer = peers::VtkPeer::create(scene);
    if (!peer) {
      std::cerr << "peakcast_peers: " << peer.status().message() << "\n";
      return 2;
    }
    auto addRow = [&](const std::string& name, const Film& film, const std::vector<double>& peerSecs, double mapperSecs,
                      bool alphaCompared, bool checkable, const Film& reference = Film(),
                      const std::string& referenceName = "peakcast") {
      const Film& against = referenceName == "peakcast" ? ref : reference;
      Row row;
      row.caseId = caseId;
      row.label = pc.label;
      row.peer = name;
      row.width = scene.camera.width;
      row.height = scene.camera.height;
      row.dims = std::to_string(vol.dims.x) + "x" + std::to_string(vol.dims.y) + "x" + std::to_string(vol.dims.z);
      row.dt = scene.render.dt;
      row.threads = pc.threads;
      row.peakcastSeconds = median(secs);
      row.peakcastRaySeconds = median(raySecs);
      row.peerSeconds = median(peerSecs);
      row.mapperSeconds = mapperSecs;
      row.samples = stats.samples;
      row.terminated = stats.terminatedEarly;
      row.setup = (*peer)->setup();
      row.alphaCompared = alphaCompared;
      row.reference = referenceName;
      // A framebuffer's alpha is not the mapper's 1 − T (VTK blends it with its own function):
      // those rows compare the displayed RGB, A taken from the reference.
      Film compared = film;
      if (!alphaCompared && compared.pixelCount() == against.pixelCount())
        for (std::size_t i = 0; i < compared.pixelCount(); ++i) compared.rgba[4 * i + 3] = against.rgba[4 * i + 3];
      Expected<ImageMetrics> m = computeMetrics(compared, against, mopt);
      if (!m) {
        std::cerr << "peakcast_peers: " << m.status().message() << "\n";
        return false;
      }
      row.m = *m;
      if (check && checkable) {
        row.checked = true;
        row.pass = referenceName == "peakcast" ? row.m.rmse <= kTolRmse && row.m.maxAbs <= kTolMax
                                               : row.m.rmse <= kTolModelRmse && row.m.maxAbs <= kTolModelMax;
        allPass &= row.pass;
      }
      const std::string stem = caseId + "_" + name + (referenceName == "peakcast" ? "" : "_vs_" + referenceName);
      if (referenceName == "peakcast") io::writeExr(film, (img / (caseId + "_" + name + ".exr")).string(), meta);
      if (Expected<Film> heat = errorHeatMap(compared, against, kHeatScale))
        io::writePng(*heat, (img / (stem + "_heat.png")).string());
      std::cout << "  " << std::left << std::setw(18) << name << " vs " << std::setw(9) << referenceName << " RMSE " << fmt(row.m.rmse, 3) << "  max "
                << fmt(row.m.maxAbs, 3) << "  PSNR " << fmt(row.m.psnr, 4) << "  SSIM " << fmt(row.m.ssim, 5)
                << "  time " << fmt(row.peerSeconds, 3) << " s vs peakcast " << fmt(row.peakcastSeconds, 3) << " s"
                << (row.checked ? (row.pass ? "  [pass]" : "  [FAIL]") : "") << "\n"
                << std::flush;
      rows.push_back(std::move(row));
      return true;
    };

    Expected<peers::PeerImage> fp = (*peer)->render(peers::PeerKind::kFixedPoint, pc.threads, repeats, ref);
    if (!fp) {
      std::cerr << "peakcast_peers: " << fp.status().message() << "\n";
      return 1;
    }
    if (!addRow("vtk-fixedpoint", fp->film, fp->seconds, fp->mapperSeconds, true, true)) return 1;
    if (!addRow("vtk-fixedpoint-fb", fp->framebuffer, fp->seconds, fp->mapperSeconds, false, false)) return 1;
    // The display path alone: VTK's 8-bit framebuffer against its own 15-bit image.
    if (!addRow("vtk-fixedpoint-fb", fp->framebuffer, fp->seconds, fp->mapperSeconds, false, false, fp->film,
                "vtk-fixedpoint"))
      return 1;
    if (model) {
      // The model of VTK's sampling (vtk_model.h): model vs peakcast is where VTK samples,
      // FixedPoint vs model is how it computes.
      const Film vm = peers::renderVtkModel(scene, (*peer)->setup(), pc.threads);
      if (!addRow("vtk-model", vm, {}, 0.0, true, false)) return 1;
      if (!addRow("vtk-fixedpoint", fp->film, fp->seconds, fp->mapperSeconds, true, true, vm, "vtk-model")) return 1;
    }
    if (pc.gpu) {
      Expected<peers::PeerImage> g = (*peer)->render(peers::PeerKind::kGpu, pc.threads, repeats, ref);
      if (!g) {
        std::cerr << "peakcast_peers: " << g.status().message() << "\n";
        return 1;
      }
      if (!addRow("vtk-gpu", g->film, g->seconds, 0.0, false, false)) return 1;
    }
  }

  const fs::path out(outDir);
  {
    std::ofstream csv(out / "peers.csv");
    csv << kCsvHeader << "\n";
    for (const Row& r : rows) csv << csvRow(r) << "\n";
  }
  {
    Json j = Json::array();
    for (const Row& r : rows) j.push_back(rowJson(r));
    std::ofstream(out / "peers.json") << Json{{"command", command},
                                              {"precision", precision},
                                              {"tolerance", {{"rmse", kTolRmse}, {"max_abs", kTolMax},
                                                             {"model_rmse", kTolModelRmse}, {"model_max_abs", kTolModelMax}}},
                                              {"rows", j}}
                                             .dump(2)
                                      << "\n";
  }
  std::ofstream(out / "peers.md") << markdown(command, precision, rows, check);
  std::cout << "wrote " << (out / "peers.md").string() << ", peers.csv, peers.json, images/\n";
  if (check && !allPass) {
    std::cerr << "peakcast_peers: --check: a vtk-fixedpoint image lies outside the stated tolerance (vs peakcast: RMSE <= "
              << kTolRmse << ", max <= " << kTolMax << "; vs vtk-model: RMSE <= " << kTolModelRmse << ", max <= "
              << kTolModelMax << ")\n";
    return 3;
  }
  return 0;
}
