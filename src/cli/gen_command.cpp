#include "cli/gen_command.h"

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "cli/report.h"
#include "core/paths.h"
#include "data_gen/generator.h"
#include "io/volume_writer.h"

namespace peakcast::cli {

namespace fs = std::filesystem;

namespace {

std::string dimsText(const glm::ivec3& d) {
  return std::to_string(d.x) + "," + std::to_string(d.y) + "," + std::to_string(d.z);
}

Expected<glm::ivec3> parseDims(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ',');) parts.push_back(part);
  if (!text.empty() && text.back() == ',') parts.push_back("");
  const Status bad = Status::badInput("--dims '" + text + "': expected three integers X,Y,Z, each ≥ 2");
  if (parts.size() != 3) return bad;
  glm::ivec3 d(0);
  for (int m = 0; m < 3; ++m) {
    const std::string& p = parts[std::size_t(m)];
    if (p.empty() || p.size() > 9 || p.find_first_not_of("0123456789") != std::string::npos) return bad;
    d[m] = std::stoi(p);
  }
  return d;
}

Expected<std::uint64_t> parseSeed(const std::string& text) {
  const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
  errno = 0;
  const unsigned long long v = digits ? std::strtoull(text.c_str(), nullptr, 10) : 0;
  if (!digits || errno == ERANGE || v > 9223372036854775807ull)
    return Status::badInput("--seed '" + text + "': expected an integer in [0, 9223372036854775807]");
  return std::uint64_t(v);
}

int listGenerators() {
  for (const datagen::Generator* g : datagen::generators()) {
    std::cout << g->name() << ": " << g->summary() << "\n"
              << "  dims: full " << dimsText(g->fullDims()) << ", small " << dimsText(g->smallDims()) << "\n"
              << "  channels:";
    for (const datagen::ChannelInfo& c : g->channels()) std::cout << " " << c.name << " [" << c.lo << ", " << c.hi << "]";
    std::cout << "\n  params:";
    if (g->params().empty()) std::cout << " none";
    for (const datagen::ParamSpec& p : g->params()) std::cout << " " << p.name << "=" << p.value;
    std::cout << "\n  analytic value/gradient: " << (g->field(1, *datagen::resolveParams(*g, {}, "")) ? "yes" : "no (grid only)")
              << "\n";
  }
  return 0;
}

}  // namespace

CLI::App* addGenCommand(CLI::App& app, GenArgs& args) {
  CLI::App* g = app.add_subcommand("gen", "Write a synthetic scenario dataset (data_gen/) as raw + JSON or .vti");
  g->footer(
      "Deterministic for a given generator, seed, dims and params, whatever the thread count. OUT.json writes the "
      "sidecar plus OUT.<channel>.raw per channel (float32; ct-phantom uint8/uint16 by its bits param); OUT.vti one "
      "VTK XML image file. The file records the generator, seed, dims and params (\"provenance\"). Written "
      "atomically. Exit 2 on bad input (nothing is written), 1 on other failures.");
  g->add_option("name", args.name, "Generator (see --list)");
  g->add_flag("--list", args.list, "List the generators, their channels, dims and params, and exit");
  g->add_option("--dims", args.dims, "Grid nodes X,Y,Z, each ≥ 2 (default: the generator's full resolution)");
  g->add_flag("--small", args.small, "Use the generator's small preset dims (CI size)");
  g->add_option("--seed", args.seed, "Seed, an integer in [0, 2^63) (default: 1)");
  g->add_option("--param", args.params, "Generator parameter NAME=VALUE (repeatable; defaults in --list)");
  g->add_option("-o,--output", args.output, "Output: OUT.json (raw + sidecar) or OUT.vti");
  g->add_flag("-q,--quiet", args.quiet, "Print only errors");
  return g;
}

int runGen(const GenArgs& args) {
  if (args.list) return listGenerators();
  if (args.name.empty()) return badInput("gen: name a generator (" + datagen::generatorNames() + ") or pass --list");
  const datagen::Generator* g = datagen::findGenerator(args.name);
  if (!g) return badInput("gen: unknown generator '" + args.name + "' (generators: " + datagen::generatorNames() + ")");
  if (args.output.empty()) return badInput("gen: -o OUT.json or -o OUT.vti is required");
  const std::string ext = fs::path(args.output).extension().string();
  if (ext != ".json" && ext != ".vti")
    return badInput("-o " + args.output + ": the output must be a .json (raw + sidecar) or .vti path");
  const fs::path outDir = fs::path(args.output).parent_path();
  if (!outDir.empty() && !isDirectory(outDir))
    return badInput("-o " + args.output + ": directory " + outDir.string() + " does not exist");
  if (args.small && !args.dims.empty()) return badInput("gen: give --dims or --small, not both");

  datagen::Request r;
  r.dims = args.small ? g->smallDims() : g->fullDims();
  if (!args.dims.empty()) {
    Expected<glm::ivec3> d = parseDims(args.dims);
    if (!d) return fail(d.status());
    r.dims = *d;
  }
  Expected<std::uint64_t> seed = parseSeed(args.seed);
  if (!seed) return fail(seed.status());
  r.seed = *seed;
  Expected<datagen::Params> given = datagen::parseParamAssignments(args.params, "--param");
  if (!given) return fail(given.status());
  Expected<datagen::Params> resolved = datagen::resolveParams(*g, *given, "--param");
  if (!resolved) return fail(resolved.status());
  r.params = *resolved;
  if (Status s = g->check(r.params, "--param"); !s) return fail(s);

  const auto start = std::chrono::steady_clock::now();
  Expected<Volume> v = datagen::generate(*g, r, "gen " + g->name() + ": --dims " + dimsText(r.dims));
  if (!v) return fail(v.status());
  const double genSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const Channel& c : v->channels) r.channels.push_back(c.name);
  const std::string type = g->storedType(r.params);
  const io::StoredType stored = type == "uint8"    ? io::StoredType::kUint8
                                     : type == "uint16" ? io::StoredType::kUint16
                                                        : io::StoredType::kFloat32;
  io::Json prov = datagen::provenance(*g, r);
  const std::string checksum = datagen::checksumHex(datagen::volumeChecksum(*v));
  prov["checksum_fnv1a64"] = checksum;
  prov["stored_type"] = type;
  if (Status s = io::writeVolumeFile(*v, args.output, stored, prov); !s) return fail(s);
  if (!args.quiet) {
    std::cout << "gen: " << fs::absolute(args.output).string() << "\n"
              << "generator: " << g->name() << ", seed " << r.seed << ", dims " << dimsText(r.dims) << ", "
              << type << "\n";
    for (const Channel& c : v->channels)
      std::cout << "channel " << c.name << ": [" << c.lo << ", " << c.hi << "]\n";
    std::cout << "checksum (FNV-1a 64 of the float32 channels): " << checksum << "\n"
              << "generated in " << std::fixed << std::setprecision(2) << genSeconds << " s\n";
  }
  return 0;
}

}  // namespace peakcast::cli
