#include "cli/convert_command.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "cli/report.h"
#include "core/paths.h"
#include "io/atomic_file.h"
#include "io/convert.h"
#include "io/sha256.h"
#include "io/volume_io.h"

namespace peakcast::cli {

namespace fs = std::filesystem;
using io::Json;

namespace {

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

/// "X,Y,Z" of integers ≥ 1.
Expected<glm::ivec3> parseDims(const std::string& flag, const std::string& text) {
  const auto parts = splitList(text);
  glm::ivec3 d;
  bool ok = parts.size() == 3;
  for (std::size_t m = 0; ok && m < 3; ++m) {
    try {
      std::size_t used = 0;
      const long v = std::stol(parts[m], &used);
      ok = used == parts[m].size() && v >= 1 && v <= (1 << 30);
      d[int(m)] = int(v);
    } catch (const std::exception&) {
      ok = false;
    }
  }
  if (!ok) return Status::badInput(flag + " '" + text + "': give three integers X,Y,Z (each ≥ 1)");
  return d;
}

}  // namespace

CLI::App* addConvertCommand(CLI::App& app, ConvertArgs& args) {
  CLI::App* c = app.add_subcommand(
      "convert", "Convert a NIfTI (.nii, .nii.gz), classic NetCDF (.cdf, .nc) or VTK unstructured grid (.vtu) to a volume");
  c->footer(
      "Output: OUT.json = raw float32 channels (OUT.<channel>.raw) + JSON sidecar with a \"provenance\" block; "
      "OUT.vti = VTK XML image data + OUT.provenance.json. Missing values stay NaN in the channels, and a \"mask\" "
      "channel (1 valid, 0 missing) is added wherever a value is missing (always for .vtu). NetCDF grids are in "
      "index space (spacing 1); NIfTI keeps |pixdim| as spacing; a .vtu is resampled with vtkResampleToImage. "
      "Exit 2 on bad input (nothing is written), 1 on other failures.");
  c->add_option("source", args.source, "Input file")->required();
  c->add_option("-o,--output", args.output, "Output: .json (raw + sidecar) or .vti")->required();
  c->add_option("--fields", args.fields,
                "Comma-separated NetCDF variables or .vtu point arrays, in channel order (default: every 3-D variable / "
                "every scalar point array)");
  c->add_option("--vorticity-of", args.vorticityOf, ".vtu: a 3-component velocity array; adds channel \"vorticity\" = |curl u|");
  c->add_option("--resample-dims", args.resampleDims, ".vtu: grid nodes X,Y,Z (default: isotropic, 64 along the longest side)");
  c->add_flag("--flip-z", args.flipZ,
              "Reverse the z order (node k -> N_z-1-k), e.g. for a depth axis with positive = down, so that x east, "
              "y north, z up is right-handed (default: off)");
  c->add_option("--expect-dims", args.expectDims, "Fail (exit 2) unless the converted grid has dims X,Y,Z");
  c->add_option("--package", args.package, "Provenance: the Debian package the source comes from");
  c->add_option("--package-version", args.packageVersion, "Provenance: its version");
  c->add_option("--licence", args.licence, "Provenance: the licence as the package's copyright file states it");
  c->add_option("--source-name", args.sourceName, "Provenance: the source's path as the package ships it (default: SOURCE)");
  c->add_flag("-q,--quiet", args.quiet, "Print only errors");
  return c;
}

int runConvert(const ConvertArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  const std::string& out = args.output;
  const std::string ext = fs::path(out).extension().string();
  if (ext != ".json" && ext != ".vti") return badInput("-o " + out + ": the output must be a .json (raw + sidecar) or .vti path");
  const fs::path outDir = fs::path(out).parent_path();
  if (!outDir.empty() && !isDirectory(outDir)) return badInput("-o " + out + ": directory " + outDir.string() + " does not exist");
  {
    std::error_code ec;
    if (fs::absolute(out) == fs::absolute(args.source) || fs::equivalent(out, args.source, ec))
      return badInput("-o " + out + ": would overwrite the source " + args.source);
  }
  io::ConvertOptions options;
  options.fields = splitList(args.fields);
  options.vorticityOf = args.vorticityOf;
  options.flipZ = args.flipZ;
  if (!args.resampleDims.empty()) {
    Expected<glm::ivec3> d = parseDims("--resample-dims", args.resampleDims);
    if (!d) return fail(d.status());
    options.resampleDims = *d;
  }
  if (!args.expectDims.empty()) {
    Expected<glm::ivec3> d = parseDims("--expect-dims", args.expectDims);
    if (!d) return fail(d.status());
    options.expectDims = *d;
  }

  Expected<io::Converted> converted = io::convertSource(args.source, options);
  if (!converted) return fail(converted.status());
  const Volume& vol = converted->volume;
  Expected<std::string> sourceHash = io::sha256File(args.source);
  if (!sourceHash) return fail(sourceHash.status());

  Json p = converted->provenance;
  Json source{{"file", args.sourceName.empty() ? args.source : args.sourceName},
              {"sha256", *sourceHash},
              {"bytes", fs::file_size(args.source)}};
  if (!args.package.empty()) source["package"] = args.package;
  if (!args.packageVersion.empty()) source["package_version"] = args.packageVersion;
  if (!args.licence.empty()) source["licence"] = args.licence;
  p["source"] = source;
  p["converter"] = "peakcast convert " PEAKCAST_VERSION;
  p["dims"] = {vol.dims.x, vol.dims.y, vol.dims.z};
  p["spacing"] = {vol.spacing.x, vol.spacing.y, vol.spacing.z};
  p["origin"] = {vol.origin.x, vol.origin.y, vol.origin.z};
  Json names = Json::array();
  for (const Channel& c : vol.channels) names.push_back(c.name);
  p["channels"] = names;

  const fs::path target(out);
  std::vector<std::string> written;
  if (ext == ".json") {
    // The raw files' checksums, from the bytes writeRawVolume writes (the float32 data as is).
    Json outputs = Json::array();
    for (const Channel& c : vol.channels) {
      const std::string file = target.stem().string() + "." + c.name + ".raw";
      outputs.push_back({{"file", file}, {"sha256", io::sha256Hex(c.data.data(), c.data.size() * sizeof(float))}});
      written.push_back((target.parent_path() / file).string());
    }
    p["outputs"] = outputs;
    if (Status s = io::writeRawVolume(vol, out, p); !s) return fail(s);
    written.push_back(out);
  } else {
    io::AtomicOutputs outputs;
    const std::string vti = outputs.add(out);
    if (Status s = io::writeVtiVolume(vol, vti); !s) return fail(s);
    Expected<std::string> hash = io::sha256File(vti);
    if (!hash) return fail(hash.status());
    p["outputs"] = Json::array({Json{{"file", target.filename().string()}, {"sha256", *hash}}});
    const std::string side = (target.parent_path() / (target.stem().string() + ".provenance.json")).string();
    {
      const std::string temp = outputs.add(side);
      std::ofstream f(temp, std::ios::binary);
      f << p.dump(2) << "\n";
      f.close();
      if (!f) return fail(Status::failure(temp + ": cannot write"));
    }
    if (Status s = outputs.commit(); !s) return fail(s);
    written.push_back(out);
    written.push_back(side);
  }
  if (!args.quiet) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "convert: " << args.source << " (" << p["reader"].get<std::string>() << ")\n"
              << "dims: " << vol.dims.x << " x " << vol.dims.y << " x " << vol.dims.z << ", spacing: " << vol.spacing.x
              << " " << vol.spacing.y << " " << vol.spacing.z << "\n";
    for (const Channel& c : vol.channels) {
      std::uint64_t nan = 0;
      for (float v : c.data) nan += std::isnan(v);
      std::cout << "channel " << c.name << ": range [" << c.lo << ", " << c.hi << "], NaN " << nan << "\n";
    }
    for (const std::string& w : written) std::cout << "wrote: " << w << "\n";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", seconds);
    std::cout << "time: " << buf << " s\n";
  }
  return 0;
}

}  // namespace peakcast::cli
