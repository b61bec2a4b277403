#include "cli/commands.h"

#include <sys/resource.h>

#include "cli/backend.h"

#include "cli/oracle_report.h"
#include "cli/progress.h"
#include "cli/report.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "core/format.h"
#include "core/memory_budget.h"
#include "core/paths.h"
#include "dist/comm.h"
#include "dist/distributed.h"
#include "io/atomic_file.h"
#include "volume/sampler_packet.h"
#include "io/image_io.h"
#include "io/render_stats_json.h"
#include "io/scene_io.h"
#include "io/volume_io.h"
#include "peakcast/renderer.h"
#include "render/work_estimate.h"

namespace peakcast::cli {

namespace fs = std::filesystem;
using io::Json;

namespace {

std::string withExtension(const std::string& path, const std::string& ext) {
  fs::path p(path);
  p.replace_extension(ext);
  return p.string();
}

Json sanitizeJson(const Volume& v) {
  Json j = Json::object();
  for (const Channel& c : v.channels)
    j[c.name] = {{"nan", c.sanitized.nan}, {"neg_inf", c.sanitized.negInf}, {"pos_inf", c.sanitized.posInf}};
  return j;
}

/// The EXR metadata of a render: the resolved scene and the record's stats and timings.
std::map<std::string, std::string> exrMetadata(const io::LoadedScene& loaded, const Scene& scene, const Json& record) {
  return {{"scene", loaded.resolved.dump()},
          {"scene_hash", loaded.hash},
          {"version", PEAKCAST_VERSION},
          {"mode", std::string(renderModeName(scene.render))},
          {"stats", record["stats"].dump()},
          {"timings", record["timings"].dump()},
          {"backend", record["backend"].get<std::string>()}};
}

void warnSanitized(const Volume& v) {
  for (const Channel& c : v.channels) {
    if (c.sanitized.total() == 0) continue;
    std::cerr << "peakcast: warning: " << v.source << ": channel '" << c.name << "': replaced "
              << c.sanitized.nan << " NaN, " << c.sanitized.negInf << " −Inf and " << c.sanitized.posInf
              << " +Inf voxels (NaN/−Inf → " << c.lo << ", +Inf → " << c.hi << ", docs/algorithms.md §1.2)\n";
  }
}

/// `render --distributed` (#22): every rank loads its z slab of the volume (src/dist), renders
/// the segments it owns, and the partials are composited sort-last by direct send — rank b
/// joins row band b of every rank's partial — then gathered on rank 0, which alone writes the
/// outputs. Collectives run in the same order on every rank; a failure on any rank ends all
/// with the largest exit code, the message printed once by the lowest failing rank.
int runDistributedRender(const RenderArgs& args, const Json& patch, const std::function<Status(const Status&)>& blame) {
  using Clock = std::chrono::steady_clock;
  if (!dist::built())
    return badInput("--distributed: this peakcast was built without MPI; install it (apt-get install openmpi-bin "
                    "libopenmpi-dev), configure and build again, then run it under mpirun -n K");
  if (args.backend != "cpu") return badInput("--distributed: renders on the CPU reference only (--backend cpu)");
  if (args.compareOracle) return badInput("--distributed: --compare-oracle is not available with --distributed");
  const int rank = dist::rank(), ranks = dist::size();
  // Every rank agrees on failure: the lowest failing rank prints, every rank returns the worst code.
  const auto agree = [&](const Status& s) -> int {
    const int mine = s ? 0 : (s.code() == ErrorCode::kInterrupted ? interruptExitCode() : s.exitCode());
    const int worst = int(dist::allMax((long long)mine));
    if (worst == 0) return 0;
    const int reporter = int(-dist::allMax(mine ? -(long long)rank : -(long long)ranks));
    if (mine != 0 && rank == reporter) {
      if (ranks > 1) std::cerr << "peakcast: rank " << rank << " of " << ranks << ":\n";
      fail(s);
    }
    return worst;
  };
  const bool isDemo = args.scene.empty();
  int ghost = 0;
  io::SlabRequest q;
  q.slabOf = [&](const glm::ivec3& dims, const glm::dvec3& spacing, double dt) {
    ghost = dist::ghostLayers(dt, 1.0, spacing.z);
    return dist::slabOf(dist::slabBounds(dims.z, ranks), dims.z, rank, ghost);
  };
  q.minMax = [](const std::string&, double& lo, double& hi) {
    lo = -dist::allMax(-lo);
    hi = dist::allMax(hi);
  };
  q.max = [](const std::string&, double v) { return dist::allMax(v); };
  const auto loadStart = Clock::now();
  Expected<io::LoadedScene> loaded =
      isDemo ? io::loadSceneText(io::demoSceneJson(), "<embedded demo scene>", "", patch, nullptr, &q)
             : io::loadScene(args.scene, patch, nullptr, &q);
  Status status = loaded ? Status::ok() : blame(loaded.status());
  if (loaded) {
    const Scene& sc = loaded->scene;
    const double dirLength = dist::maxDirectionLength(sc.camera);
    if (sc.render.isosurfaceMesh)
      status = Status::badInput("--distributed: mode isosurface-mesh is the oracle, not a DVR mode");
    else if (!sc.volume->allAnalytic() && dist::ghostLayers(sc.render.dt, dirLength, sc.volume->spacing.z) > ghost)
      status = Status::badInput("--distributed: camera.basis.forward has length " + threeDigits(dirLength) +
                                "; give a unit forward vector (the ghost layers assume rays of unit speed)");
  }
  if (int code = agree(status)) return code;
  const double loadSeconds = std::chrono::duration<double>(Clock::now() - loadStart).count();
  const Scene& scene = loaded->scene;
  const Volume& vol = *scene.volume;
  if (rank == 0 && !args.quiet) {
    for (const std::string& w : loaded->warnings) std::cerr << "peakcast: warning: " << w << "\n";
    if (scene.render.ert > 0.0)
      std::cerr << "peakcast: warning: render.ert = " << scene.render.ert
                << ": with --distributed each rank terminates on its own transmittance, so the image may differ "
                   "from one process by up to ε_ert per value (exact at ert 0)\n";
  }
  warnSanitized(vol);

  // Render this rank's segments.
  const std::vector<int> bounds = dist::slabBounds(vol.dims.z, ranks);
  const SegmentOwner owner = dist::ownerOf(bounds, vol.origin.z, vol.spacing.z, rank);
  RenderStats stats;
  Expected<Film> partial = renderPartial(scene, owner, &stats);
  if (int code = agree(partial ? Status::ok() : blame(partial.status()))) return code;

  // Direct send: row band b of every partial to rank b, joined there in slab (rank) order.
  const auto compStart = Clock::now();
  const int W = scene.camera.width, H = scene.camera.height;
  const std::size_t rankCount = std::size_t(ranks);
  std::vector<std::vector<std::uint8_t>> send(rankCount);
  for (int b = 0; b < ranks; ++b) {
    int y0, y1;
    dist::rowBand(H, ranks, b, y0, y1);
    send[std::size_t(b)] = dist::packRows(*partial, y0, y1);
  }
  double bytesSent = 0.0;
  for (int b = 0; b < ranks; ++b)
    if (b != rank) bytesSent += double(send[std::size_t(b)].size());
  std::vector<std::vector<std::uint8_t>> got = dist::allToAll(send);
  send.clear();
  int my0, my1;
  dist::rowBand(H, ranks, rank, my0, my1);
  std::vector<Film> parts(rankCount);
  std::vector<const Film*> views;
  for (int r = 0; r < ranks; ++r) {
    parts[std::size_t(r)].resize(W, H);
    dist::unpackRows(got[std::size_t(r)], parts[std::size_t(r)], my0, my1);
    views.push_back(&parts[std::size_t(r)]);
  }
  got.clear();
  const Film band = dist::compositeSlabs(scene, views, my0, my1);
  parts.clear();
  std::vector<std::vector<std::uint8_t>> bands = dist::gather(dist::packRows(band, my0, my1), 0);
  const double compositeSeconds = std::chrono::duration<double>(Clock::now() - compStart).count();
  if (rank != 0) bytesSent += double(std::size_t(my1 - my0) * std::size_t(W) * 44);

  // Each rank's share, for the record: its slab, memory and times.
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  std::uint64_t volumeBytes = 0;
  for (const Channel& c : vol.channels) volumeBytes += c.data.size() * sizeof(float);
  const Json mine{{"rank", rank},
                  {"stored_z", {vol.zBegin(), vol.zEnd()}},
                  {"own_z", {vol.ownZBegin(), vol.ownZEnd()}},
                  {"owned_z_world", {std::isfinite(owner.zLo) ? Json(owner.zLo) : Json("-inf"),
                                     std::isfinite(owner.zHi) ? Json(owner.zHi) : Json("inf")}},
                  {"volume_bytes", volumeBytes},
                  {"max_rss_bytes", std::uint64_t(usage.ru_maxrss) * 1024},
                  {"load_seconds", loadSeconds},
                  {"render_seconds", stats.wallSeconds},
                  {"composite_seconds", compositeSeconds},
                  {"bytes_sent", bytesSent},
                  {"segments", stats.segments},
                  {"samples", stats.samples}};
  const std::string mineText = mine.dump();
  std::vector<std::vector<std::uint8_t>> records =
      dist::gather(std::vector<std::uint8_t>(mineText.begin(), mineText.end()), 0);
  RenderStats total = stats;  // counts summed over ranks, times the slowest rank's
  total.rays = std::uint64_t(dist::allMax(double(stats.rays)));
  total.raysHit = std::uint64_t(dist::allMax(double(stats.raysHit)));
  total.segments = std::uint64_t(dist::allSum(double(stats.segments)));
  total.samples = std::uint64_t(dist::allSum(double(stats.samples)));
  total.segmentsSkippedEmpty = std::uint64_t(dist::allSum(double(stats.segmentsSkippedEmpty)));
  total.segmentsSkippedMonotonic = std::uint64_t(dist::allSum(double(stats.segmentsSkippedMonotonic)));
  total.terminatedEarly = std::uint64_t(dist::allSum(double(stats.terminatedEarly)));
  total.tfSampleCapHits = std::uint64_t(dist::allSum(double(stats.tfSampleCapHits)));
  total.wallSeconds = dist::allMax(stats.wallSeconds);
  total.tableSeconds = dist::allMax(stats.tableSeconds);
  total.samplesPerSecond = total.wallSeconds > 0.0 ? double(total.samples) / total.wallSeconds : 0.0;
  if (rank != 0) return 0;

  Film film;
  film.resize(W, H);
  for (int b = 0; b < ranks; ++b) {
    int y0, y1;
    dist::rowBand(H, ranks, b, y0, y1);
    dist::unpackRows(bands[std::size_t(b)], film, y0, y1);
  }
  // The record: as a one-process render's, plus "distributed".
  const std::string out = args.output;
  const std::string png = args.noPng ? std::string() : (args.png ? *args.png : withExtension(out, ".png"));
  const std::string side = withExtension(out, ".json");
  Json perRank = Json::array();
  double bytesTotal = 0.0, rssMax = 0.0;
  for (const auto& r : records) {
    Json j = Json::parse(std::string(r.begin(), r.end()));
    bytesTotal += j.value("bytes_sent", 0.0);
    rssMax = std::max(rssMax, j.value("max_rss_bytes", 0.0));
    perRank.push_back(std::move(j));
  }
  Json record;
  record["peakcast_version"] = PEAKCAST_VERSION;
  record["scene_file"] = scene.sourcePath;
  record["scene_hash"] = loaded->hash;
  record["scene"] = loaded->resolved;
  record["backend"] = "cpu";
  record["stats"] = io::renderStatsJson(total);
  record["timings"] = {{"load_seconds", loadSeconds}, {"table_seconds", total.tableSeconds},
                       {"render_seconds", total.wallSeconds}, {"composite_seconds", compositeSeconds}};
  record["distributed"] = {{"ranks", ranks},
                           {"mpi", dist::libraryVersion()},
                           {"decomposition", "z slabs at node planes (src/dist/distributed.h)"},
                           {"slab_bounds_z_nodes", bounds},
                           {"ghost_layers", ghost},
                           {"compositing", "direct send of row bands, then gathered on rank 0"},
                           {"ert", scene.render.ert > 0.0 ? "per rank, on its own transmittance (within ert of one process)"
                                                          : "off"},
                           {"bytes_moved", bytesTotal},
                           {"max_rss_bytes_per_rank", rssMax},
                           {"scene_hash_note", "rank 0's (its slab's node values)"},
                           {"per_rank", perRank}};
  record["sanitized_voxels"] = sanitizeJson(vol);
  record["outputs"] = {{"exr", out}, {"png", png.empty() ? Json() : Json(png)}, {"stats", side}};
  record["aovs"] = {{"Z", "ray parameter t (world units from the ray origin) of the first contribution; +inf where none"},
                    {"samples", "TF classifications per pixel (summed over ranks)"}};
  std::map<std::string, std::string> meta = exrMetadata(*loaded, scene, record);
  meta["distributed"] = std::to_string(ranks) + " ranks";
  io::AtomicOutputs outputs;
  if (Status s = io::writeExr(film, outputs.add(out), meta); !s) return fail(s);
  if (!png.empty())
    if (Status s = io::writePng(film, outputs.add(png)); !s) return fail(s);
  if (Status s = outputs.addText(side, record.dump(2) + "\n"); !s) return fail(s);
  if (int code = 0; interruptedBeforeCommit(code)) return code;
  if (Status s = outputs.commit(); !s) return fail(s);
  if (!args.quiet) {
    std::cout << "image: " << fs::absolute(out).string() << "\nstats: " << side << "\n"
              << "time: " << threeDigits(total.wallSeconds) << " s render (slowest of " << ranks << " ranks), "
              << threeDigits(compositeSeconds) << " s compositing, " << threeDigits(bytesTotal) << " bytes moved\n"
              << "memory: at most " << memory::formatBytes(std::uint64_t(rssMax)) << " resident per rank\n";
  }
  return 0;
}

}  // namespace

namespace {

/// The work estimate as `--dry-run` prints it, one "key: value" per line.
void printEstimate(const Scene& scene, const WorkEstimate& e) {
  std::cout << "scene: " << scene.sourcePath << "\n"
            << "mode: " << modeName(scene.render.mode) << ", precision " << precisionName(scene.render.precision)
            << ", dt " << scene.render.dt << ", image " << scene.camera.width << "x" << scene.camera.height << "\n"
            << "rays: " << e.rays << " (" << threeDigits(e.raysHit) << " cross the box)\n"
            << "segments: " << threeDigits(e.segments) << (e.exact ? " (every ray traced)" : "") << "\n"
            << "tf_samples: " << threeDigits(e.tfSamples) << " (estimate)\n"
            << "sampled_rays: " << e.sampledRays << "\n"
            << "threads: " << e.threads << "\n"
            << "seconds: " << threeDigits(e.seconds()) << " (about " << clockTime(e.seconds()) << " at the reference rate of "
            << threeDigits(WorkEstimate::kReferenceSamplesPerSecond) << " TF samples/s per thread; modes run 0.3-3x it)\n";
}

/// What the estimate says, in words: "an estimated 3.1e+11 segments and 3.1e+11 TF samples
/// on 4096 rays, about 2:10:00 on 2 threads".
std::string estimateWords(const WorkEstimate& e) {
  return "an estimated " + threeDigits(e.segments) + " segments and " + threeDigits(e.tfSamples) + " TF samples on " +
         std::to_string(e.rays) + " rays, about " + clockTime(e.seconds()) + " on " + std::to_string(e.threads) +
         " threads at the reference rate of " + threeDigits(WorkEstimate::kReferenceSamplesPerSecond) + " TF samples/s per thread";
}

}  // namespace

int runRender(const RenderArgs& args) {
  const bool isDemo = args.scene.empty();
  const std::string out = args.output;
  if (out.empty() && !args.dryRun) return badInput("render: -o OUT.exr is required (or --dry-run)");
  if (!args.dryRun && fs::path(out).extension() != ".exr") return badInput("-o " + out + ": the output must be an .exr path");
  const fs::path outDir = fs::path(out).parent_path();
  if (!outDir.empty() && !isDirectory(outDir))
    return badInput("-o " + out + ": directory " + outDir.string() + " does not exist");
  // Never let an output replace the scene it came from, or another output.
  if (!args.dryRun) {
    const std::string png = args.noPng ? std::string() : (args.png ? *args.png : withExtension(out, ".png"));
    std::vector<std::pair<std::string, std::string>> outputs{
        {"-o", out}, {"--png", png}, {"stats file", withExtension(out, ".json")}};
    if (args.compareOracle) outputs.push_back({"oracle image", oracleImagePath(out)});
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      const std::string& p = outputs[i].second;
      if (p.empty()) continue;
      std::error_code ec;
      // Every output checked before any work (#24): not a directory, its folder there.
      if (fs::is_directory(p, ec))
        return badInput(outputs[i].first + " " + p + ": is a directory; give a file path");
      const fs::path parent = fs::path(p).parent_path();
      if (!parent.empty() && !fs::is_directory(parent, ec))
        return badInput(outputs[i].first + " " + p + ": directory " + parent.string() + " does not exist");
      if (!isDemo && (fs::absolute(p) == fs::absolute(args.scene) || fs::equivalent(p, args.scene, ec)))
        return badInput(outputs[i].first + " " + p + ": would overwrite the scene file " + args.scene);
      for (std::size_t j = 0; j < i; ++j)
        if (!outputs[j].second.empty() && fs::absolute(p) == fs::absolute(outputs[j].second))
          return badInput(outputs[i].first + " " + p + ": is also the " + outputs[j].first + " output");
    }
  }
  Expected<Json> patch = overridesToPatch(args.overrides);
  if (!patch) return fail(patch.status());
  if (Status s = addOracleOverrides(args, *patch); !s) return fail(s);
  if (args.distributed) {
    if (args.dryRun) return badInput("--distributed: --dry-run estimates one process; run it without --distributed");
    return runDistributedRender(args, *patch, [&](const Status& s) { return blameOverrides(s, args.overrides); });
  }

  Expected<io::LoadedScene> loaded = isDemo ? io::loadSceneText(io::demoSceneJson(), "<embedded demo scene>", "", *patch)
                                            : io::loadScene(args.scene, *patch);
  if (!loaded) return fail(blameOverrides(loaded.status(), args.overrides));
  const Scene& scene = loaded->scene;
  warnSanitized(*scene.volume);
  if (!args.quiet)
    for (const std::string& w : loaded->warnings) std::cerr << "peakcast: warning: " << w << "\n";
  if (Status s = checkOracleArgs(args, scene); !s) return fail(s);

  // The work estimate (#24), before any table or film: --dry-run prints it; a render above
  // --max-work is refused, one above kWarnSeconds announced.
  std::optional<WorkEstimate> estimate;
  if (!scene.render.isosurfaceMesh) {
    estimate = estimateWork(scene);
    if (args.dryRun) {
      printEstimate(scene, *estimate);
      return 0;
    }
    if (args.backend == "cpu" && args.maxWork > 0.0 && estimate->work() > args.maxWork)
      return fail(blameOverrides(
          Status::badInput((isDemo ? std::string("<embedded demo scene>") : args.scene) + ": render.dt = " +
                           threeDigits(scene.render.dt) + ", camera.size = " + std::to_string(scene.camera.width) + "x" +
                           std::to_string(scene.camera.height) + ": " + estimateWords(*estimate) + "; above --max-work " +
                           threeDigits(args.maxWork) + " (raise it, 0 for no limit, or render a larger dt or a smaller size; "
                           "--dry-run prints the estimate)"),
          args.overrides));
    if (args.backend == "cpu" && !args.quiet && estimate->seconds() > RenderArgs::kWarnSeconds)
      std::cerr << "peakcast: warning: " << estimateWords(*estimate)
                << "; Ctrl-C stops it within about a second and writes nothing\n";
  } else if (args.dryRun) {
    std::cout << "scene: " << scene.sourcePath << "\nmode: " << kIsosurfaceMeshName << " (the oracle)\nrays: "
              << std::uint64_t(scene.camera.width) * std::uint64_t(scene.camera.height) << "\n";
    return 0;
  }

  // Mode isosurface-mesh is the oracle, not a DVR mode: it has its own renderer.
  const bool oracleMode = scene.render.isosurfaceMesh;
  RenderStats stats;
  oracle::OracleStats oracleStats;
  std::optional<Film> oracleFilm;  // --compare-oracle: first, so that a bad target costs no render
  if (args.compareOracle) {
    Expected<Film> f = oracle::renderIsosurface(scene, &oracleStats);
    if (!f) return fail(f.status());
    oracleFilm = std::move(f.value());
  }
  if (args.backend == "gpu" && (oracleMode || args.compareOracle))
    return badInput("--backend gpu: the isosurface-mesh oracle runs on the CPU only (use --backend cpu)");
  Expected<std::unique_ptr<Backend>> backend = Backend::create({args.backend, args.glPlatform, args.gpuExactTrilinear});
  if (!backend) return fail(backend.status());
  const bool gpu = (*backend)->gpu();
  auto renderScene = [&]() -> Expected<Film> {
    if (oracleMode) return oracle::renderIsosurface(scene, &oracleStats);
    if (gpu) return (*backend)->render(scene, &stats);
    ProgressLine line("render", args.progress, args.quiet);
    const RenderProgress progress =
        estimate ? line.renderProgress(estimate->tileWork, estimate->seconds()) : line.renderProgress();
    return (*backend)->render(scene, &stats, &progress);
  };
  Expected<Film> film = renderScene();
  if (!film) return fail(blameOverrides(film.status(), args.overrides));
  if (stats.tfSampleCapHits > 0)
    std::cerr << "peakcast: warning: " << stats.tfSampleCapHits << " segments on " << stats.raysCapped
              << " rays hit max_tf_samples = " << scene.render.maxTfSamples
              << " TF samples; those segments are under-sampled in TF space (raise render.max_tf_samples or Δs). "
              << "The first is at pixel " << stats.firstCappedX << "," << stats.firstCappedY << ": `peakcast probe "
              << (isDemo ? std::string() : args.scene + " ") << "--pixel " << stats.firstCappedX << ","
              << stats.firstCappedY << "` with the same overrides lists its capped segments\n";

  const auto writeStart = std::chrono::steady_clock::now();
  const std::string png = args.noPng ? std::string() : (args.png ? *args.png : withExtension(out, ".png"));
  const std::string side = withExtension(out, ".json");
  Json record;
  record["peakcast_version"] = PEAKCAST_VERSION;
  record["scene_file"] = scene.sourcePath;
  record["scene_hash"] = loaded->hash;
  record["scene"] = loaded->resolved;
  record["backend"] = gpu ? "gpu" : "cpu";
  if (gpu) record["gpu"] = (*backend)->info();
  record["stats"] = oracleMode ? Json{{"rays", oracleStats.rays}, {"rays_hit", oracleStats.raysHit},
                                      {"triangles", oracleStats.triangles}, {"threads", oracleStats.threads}}
                              : io::renderStatsJson(stats);
  record["timings"] = {{"load_seconds", loaded->loadSeconds},
                       {"table_seconds", stats.tableSeconds},
                       {"render_seconds", oracleMode ? oracleStats.traceSeconds : stats.wallSeconds}};
  if (oracleMode || oracleFilm) record["oracle"] = oracleJson(scene, oracleStats);
  if (oracleFilm) {
    record["depth_comparison"] = depthComparisonJson(scene, compareDepth(*film, *oracleFilm), film->width);
    record["oracle"]["image"] = oracleImagePath(out);
  }
  record["sanitized_voxels"] = sanitizeJson(*scene.volume);
  record["outputs"] = {{"exr", out}, {"png", png.empty() ? Json() : Json(png)}, {"stats", side}};
  record["aovs"] = {{"Z", "ray parameter t (world units from the ray origin) of the first contribution; +inf where none"},
                    {"samples", "TF classifications per pixel"}};
  if (oracleMode)
    record["aovs"] = {{"Z", "ray parameter t (world units from the ray origin) of the closest mesh hit; +inf where none"},
                      {"N", "unit mesh normal facing the camera (N.X, N.Y, N.Z); 0 where no hit"},
                      {"samples", "0 (the oracle classifies nothing)"}};

  std::map<std::string, std::string> meta = exrMetadata(*loaded, scene, record);
  if (gpu) meta["gpu"] = (*backend)->info().dump();
  io::AtomicOutputs outputs;
  if (Status s = io::writeExr(*film, outputs.add(out), meta); !s) return fail(s);
  if (!png.empty())
    if (Status s = io::writePng(*film, outputs.add(png)); !s) return fail(s);
  if (oracleFilm) {
    std::map<std::string, std::string> oracleMeta = meta;
    oracleMeta["mode"] = std::string(kIsosurfaceMeshName);
    oracleMeta["stats"] = record["oracle"].dump();
    oracleMeta["compared_mode"] = std::string(modeName(scene.render.mode));
    if (Status s = io::writeExr(*oracleFilm, outputs.add(oracleImagePath(out)), oracleMeta); !s) return fail(s);
  }
  record["timings"]["write_seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - writeStart).count();
  if (Status s = outputs.addText(side, record.dump(2) + "\n"); !s) return fail(s);
  if (int code = 0; interruptedBeforeCommit(code)) return code;  // the temporaries go with `outputs`
  if (Status s = outputs.commit(); !s) return fail(s);

  if (!args.quiet) {
    std::cout << "image: " << fs::absolute(out).string() << "\n";
    if (!png.empty()) std::cout << "preview: " << fs::absolute(png).string() << "\n";
    std::cout << "stats: " << fs::absolute(side).string() << "\n";
    if (oracleFilm) std::cout << "oracle image: " << fs::absolute(oracleImagePath(out)).string() << "\n";
    if (oracleMode) {
      std::cout << std::setprecision(4) << "oracle: " << oracleStats.triangles << " triangles ("
                << isoExtractorName(scene.render.isosurface.extractor) << ", channel '" << oracleStats.target.channel
                << "' at " << std::setprecision(9) << oracleStats.target.value << std::setprecision(4) << "), extraction "
                << oracleStats.extractionSeconds << " s, BVH " << oracleStats.bvhSeconds << " s, trace "
                << oracleStats.traceSeconds << " s (" << oracleStats.threads << " threads), " << oracleStats.raysHit
                << " of " << oracleStats.rays << " rays hit\n";
      return 0;
    }
    if (oracleFilm) printDepthComparison(std::cout, scene, compareDepth(*film, *oracleFilm), film->width);
    if (gpu) {
      const Json& gi = (*backend)->info();
      std::cout << "gpu: " << gi.value("renderer", std::string()) << " (" << gi.value("version", std::string()) << ", "
                << gi.value("platform", std::string()) << ")\n";
    }
    std::cout << std::setprecision(4) << "time: " << stats.wallSeconds << " s ("
              << (gpu ? std::string("GLSL") : std::to_string(stats.threads) + " threads") << ", "
              << (gpu ? "float" : precisionName(scene.render.precision)) << ", mode "
              << modeName(scene.render.mode) << ", dt " << scene.render.dt << ")\n";
    std::cout << "samples: " << stats.samples << " (" << std::setprecision(4) << stats.samplesPerSecond / 1e6
              << " M samples/s)\n";
  }
  return 0;
}

int runInfo(const InfoArgs& args) {
  // A scene file has "peakcast"; anything else is a volume file.
  std::shared_ptr<const Volume> volume;
  const std::string ext = fs::path(args.path).extension().string();
  bool isScene = false;
  if (ext == ".json") {
    try {
      const Json j = io::parseJsonFile(args.path);
      isScene = j.is_object() && j.contains("peakcast");
    } catch (const InputError& e) {
      return badInput(e.message);
    }
  }
  if (isScene) {
    Expected<io::LoadedScene> s = io::loadScene(args.path);
    if (!s) return fail(s.status());
    volume = s->scene.volume;
    std::cout << "scene: " << args.path << " (hash " << s->hash << "; only the channels it uses are loaded)\n";
    if (const auto* t = std::get_if<TextureTf>(&s->scene.tf); t && !t->controlPoints.empty())
      std::cout << "transfer function: piecewise-linear, " << t->controlPoints.size() << " points, W = " << t->res[0]
                << "; double lane: " << (t->exactInDouble() ? "exact (C7 at the point)" : "the raster (evaluation: texture)")
                << "; float lanes and GLSL: the " << tfFilterName(t->filter) << " raster, |x - x_C7| <= "
                << std::setprecision(3) << piecewiseLinearRasterError(*t) << std::setprecision(6) << "\n";
  } else {
    Expected<Volume> v = io::readVolume(args.path, {}, args.path);
    if (!v) return fail(v.status());
    volume = std::make_shared<Volume>(std::move(v.value()));
  }
  const Volume& v = *volume;
  std::cout << "volume: " << v.source << "\n"
            << "dims: " << v.dims.x << " x " << v.dims.y << " x " << v.dims.z << "\n"
            << "spacing: " << v.spacing.x << " " << v.spacing.y << " " << v.spacing.z << "\n"
            << "origin: " << v.origin.x << " " << v.origin.y << " " << v.origin.z << "\n"
            << "box: [" << v.boxLo().x << ", " << v.boxHi().x << "] x [" << v.boxLo().y << ", " << v.boxHi().y
            << "] x [" << v.boxLo().z << ", " << v.boxHi().z << "]\n";
  if (!v.orientation.empty()) std::cout << "orientation: " << v.orientation << "\n";
  for (const Channel& c : v.channels) {
    if (c.kind == FieldKind::kGrid && !c.data.empty() && c.sanitized.total() >= std::uint64_t(c.data.size())) {
      std::cout << "channel '" << c.name << "': " << fieldKindName(c.kind) << ", no finite values ("
                << c.sanitized.nan << " NaN / " << c.sanitized.negInf << " -Inf / " << c.sanitized.posInf
                << " +Inf): a scene cannot use it\n";
      continue;
    }
    std::cout << "channel '" << c.name << "': " << fieldKindName(c.kind) << ", range [" << c.lo << ", " << c.hi << "]";
    if (c.sanitized.total())
      std::cout << ", sanitised " << c.sanitized.nan << " NaN / " << c.sanitized.negInf << " -Inf / "
                << c.sanitized.posInf << " +Inf";
    std::cout << "\n";
    // Histogram over the node values (analytic fields are sampled at the nodes for this).
    const std::vector<float> data = c.kind == FieldKind::kGrid ? linearValues(v, c) : sampleToGrid(v, c).data;
    std::vector<std::uint64_t> bins(args.bins, 0);
    const double lo = c.lo, hi = c.hi;
    for (float x : data) {
      int b = hi > lo ? int((x - lo) / (hi - lo) * args.bins) : 0;
      bins[std::clamp(b, 0, args.bins - 1)]++;
    }
    const std::uint64_t peak = *std::max_element(bins.begin(), bins.end());
    for (int b = 0; b < args.bins; ++b) {
      const double a = lo + (hi - lo) * b / args.bins, e = lo + (hi - lo) * (b + 1) / args.bins;
      std::cout << "  [" << std::setw(10) << std::setprecision(4) << a << ", " << std::setw(10) << e << ") "
                << std::setw(12) << bins[b] << " " << std::string(peak ? 40 * bins[b] / peak : 0, '#') << "\n";
    }
  }
  return 0;
}

}  // namespace peakcast::cli
