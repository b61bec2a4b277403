// Raw volumes with a JSON sidecar, and the by-extension volume dispatch.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/memory_budget.h"
#include "core/paths.h"
#include "io/atomic_file.h"
#include "core/json_reader.h"
#include "io/volume_io.h"

#include "io/scene_io.h"

namespace peakcast::io {

namespace fs = std::filesystem;

namespace {

std::string lowerExtension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

struct DType {
  const char* name;
  int size;
};
constexpr DType kDTypes[] = {{"uint8", 1}, {"uint16", 2}, {"int16", 2}, {"float32", 4}, {"float64", 8}};

template <class T>
T loadValue(const unsigned char* p, bool swap) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

void convert(const std::vector<unsigned char>& bytes, const std::string& dtype, bool swap,
             std::vector<float>& out) {
  const std::size_t n = out.size();
  const unsigned char* p = bytes.data();
  if (dtype == "uint8") for (std::size_t i = 0; i < n; ++i) out[i] = float(p[i]);
  else if (dtype == "uint16") for (std::size_t i = 0; i < n; ++i) out[i] = float(loadValue<std::uint16_t>(p + 2 * i, swap));
  else if (dtype == "int16") for (std::size_t i = 0; i < n; ++i) out[i] = float(loadValue<std::int16_t>(p + 2 * i, swap));
  else if (dtype == "float32") for (std::size_t i = 0; i < n; ++i) out[i] = loadValue<float>(p + 4 * i, swap);
  else for (std::size_t i = 0; i < n; ++i) out[i] = float(loadValue<double>(p + 8 * i, swap));
}

}  // namespace

Expected<Volume> readRawVolume(const std::string& sidecarPath, const std::vector<std::string>& wanted,
                               const std::string& where, const SlabRequest* slabRequest) {
  try {
    const Json doc = parseJsonFile(sidecarPath);
    JsonObject o(doc, sidecarPath, "", nullptr);
    const long long version = o.integer("peakcast_raw", std::nullopt, 1, 1);
    (void)version;
    const auto d = o.numbers("dims", 3, 3);
    Volume v;
    for (int m = 0; m < 3; ++m) {
      if (d[m] != std::floor(d[m]) || d[m] < -1e9 || d[m] > 2e9)
        o.fail("dims", "must be three integers");
      v.dims[m] = int(d[m]);
    }
    v.spacing = o.vec3("spacing", glm::dvec3(1.0));
    v.origin = o.vec3("origin", glm::dvec3(0.0));
    if (Status s = validateGeometry(v.dims, v.spacing, v.origin, sidecarPath + ": dims/spacing/origin"); !s)
      return s;
    std::vector<std::string> names;
    for (const auto& t : kDTypes) names.push_back(t.name);
    const std::string dtype = o.choice("dtype", names);
    const int size = std::find_if(std::begin(kDTypes), std::end(kDTypes),
                                  [&](const DType& t) { return dtype == t.name; })->size;
    const std::string order = o.choice("byte_order", {"little", "big"}, std::string("little"));
    const bool swap = size > 1 && ((order == "big") != (std::endian::native == std::endian::big));
    const bool allowTrailing = o.boolean("allow_trailing", false);
    const Json& channels = o.raw("channels");
    if (!channels.is_array() || channels.empty())
      o.fail("channels", "must be a non-empty array of {\"name\", \"file\", \"offset\"}");
    // Where the data came from (`peakcast convert`): recorded for people, not used to render.
    if (o.has("provenance") && !o.raw("provenance").is_object()) o.fail("provenance", "must be a JSON object");
    o.finish();

    const std::uint64_t count = v.nodeCount();
    // A distributed rank (#22) reads only its slab's z planes: `stored` values from byte
    // offset + z0·N_x·N_y·size.
    const NodeSlab slab = slabRequest != nullptr ? slabRequest->slabOf(v.dims, v.spacing, slabRequest->dt) : NodeSlab{};
    const std::uint64_t plane = std::uint64_t(v.dims.x) * std::uint64_t(v.dims.y);
    const std::uint64_t stored = slab.whole() ? count : plane * std::uint64_t(slab.storedEnd - slab.storedBegin);
    const std::uint64_t skip = slab.whole() ? 0 : plane * std::uint64_t(slab.storedBegin) * std::uint64_t(size);
    std::vector<std::string> present;
    for (std::size_t c = 0; c < channels.size(); ++c) {
      JsonObject ch(channels[c], sidecarPath, "channels[" + std::to_string(c) + "]", nullptr);
      const std::string name = ch.string("name");
      const std::string file = ch.string("file");
      const long long offset = ch.integer("offset", 0, 0);
      ch.finish();
      if (std::find(present.begin(), present.end(), name) != present.end())
        ch.fail("name", "channel '" + name + "' is listed twice");
      present.push_back(name);
      if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), name) == wanted.end()) continue;
      fs::path dataPath = fs::path(file).is_absolute() ? fs::path(file) : fs::path(sidecarPath).parent_path() / file;
      std::error_code ec;
      const auto actual = fs::file_size(dataPath, ec);
      if (ec) return Status::badInput(ch.where("file") + ": " + dataPath.string() + ": cannot open (no such file?)");
      const std::uint64_t need = std::uint64_t(offset) + count * std::uint64_t(size);
      if (actual < need || (!allowTrailing && actual != need)) {
        std::ostringstream s;
        s << ch.where("file") << ": " << dataPath.string() << " holds " << actual << " bytes, but dims "
          << v.dims.x << "×" << v.dims.y << "×" << v.dims.z << " of " << dtype << " at offset " << offset
          << " need " << need;
        if (actual < need) {
          s << " (truncated?)";
        } else {
          // More bytes than the data (#24): most often a header before it, which
          // allow_trailing would read as data, shifted; say which offset fits.
          const std::uint64_t data = count * std::uint64_t(size);
          s << ": " << (actual - need) << " bytes more. A header before the data: set \"offset\": " << (actual - data)
            << " (the data then ends with the file); extra bytes after the data: set \"allow_trailing\": true";
        }
        return Status::badInput(s.str());
      }
      // This channel (the file's bytes while converting, then float32) and the channels
      // already loaded, against the memory budget.
      std::uint64_t loaded = 0;
      for (const Channel& l : v.channels) loaded += l.data.size() * sizeof(float);
      if (Status s = memory::check(memory::checkedAdd(loaded, memory::checkedMul(stored, std::uint64_t(size) + sizeof(float))
                                                                  .value_or(~std::uint64_t(0))),
                                   ch.where("file") + ": channel '" + name + "' (dims " + std::to_string(v.dims.x) +
                                       "×" + std::to_string(v.dims.y) + "×" + std::to_string(v.dims.z) + " of " +
                                       dtype +
                                       (slab.whole() ? std::string(")")
                                                     : ", z slab [" + std::to_string(slab.storedBegin) + ", " +
                                                           std::to_string(slab.storedEnd) + ") of it)"));
          !s)
        return s;
      std::vector<unsigned char> bytes(stored * size);
      std::ifstream in(dataPath, std::ios::binary);
      in.seekg(std::streamoff(std::uint64_t(offset) + skip));
      in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size()));
      if (!in) return Status::failure(dataPath.string() + ": read failed");
      Channel channel;
      channel.name = name;
      channel.kind = FieldKind::kGrid;
      channel.data.resize(stored);
      convert(bytes, dtype, swap, channel.data);
      if (slab.whole()) {
        sanitizeChannel(channel);
      } else {  // §1.2 with the whole volume's finite range, so every rank replaces alike
        double lo = 0.0, hi = 0.0;
        finiteRange(channel.data, lo, hi);
        slabRequest->minMax("channel " + name, lo, hi);
        sanitizeChannel(channel, lo, hi);
      }
      v.channels.push_back(std::move(channel));
    }
    for (const std::string& w : wanted) {
      if (v.findChannel(w) < 0) {
        std::string list;
        for (const auto& p : present) list += (list.empty() ? "" : ", ") + p;
        return Status::badInput(where + ": " + sidecarPath + " has no channel '" + w + "'; it has: " + list);
      }
    }
    v.source = sidecarPath;
    v.slab = slab;
    return v;
  } catch (const InputError& e) {
    return Status::badInput(e.message);
  }
}

Status writeRawVolume(const Volume& volume, const std::string& sidecarPath, const Json& provenance,
                      const std::string& dtype) {
  if (volume.layout != ChannelLayout::kLinear) {  // files are x fastest
    Volume linear = volume;
    setChannelLayout(linear, ChannelLayout::kLinear);
    return writeRawVolume(linear, sidecarPath, provenance, dtype);
  }
  if (dtype != "float32" && dtype != "uint8" && dtype != "uint16")
    return Status::badInput(sidecarPath + ": dtype '" + dtype + "': the raw writer stores float32, uint8 or uint16");
  const double maxValue = dtype == "uint8" ? 255.0 : 65535.0;
  if (dtype != "float32")
    for (const Channel& c : volume.channels)
      for (float x : c.data)
        if (!(x >= 0.0f && double(x) <= maxValue && x == std::floor(x)))
          return Status::badInput(sidecarPath + ": channel '" + c.name + "' holds " + std::to_string(x) + ", which " +
                                  dtype + " cannot store");
  const fs::path side(sidecarPath);
  Json doc;
  if (!provenance.is_null()) doc["provenance"] = provenance;
  doc["peakcast_raw"] = 1;
  doc["dims"] = {volume.dims.x, volume.dims.y, volume.dims.z};
  doc["spacing"] = {volume.spacing.x, volume.spacing.y, volume.spacing.z};
  doc["origin"] = {volume.origin.x, volume.origin.y, volume.origin.z};
  doc["dtype"] = dtype;
  doc["byte_order"] = std::endian::native == std::endian::little ? "little" : "big";
  doc["channels"] = Json::array();
  AtomicOutputs outputs;
  for (const Channel& c : volume.channels) {
    if (c.kind != FieldKind::kGrid) continue;
    const std::string file = side.stem().string() + "." + c.name + ".raw";
    const std::string temp = outputs.add((side.parent_path() / file).string());
    std::ofstream out(temp, std::ios::binary);
    if (dtype == "float32") {
      out.write(reinterpret_cast<const char*>(c.data.data()), std::streamsize(c.data.size() * sizeof(float)));
    } else if (dtype == "uint8") {
      std::vector<std::uint8_t> v(c.data.begin(), c.data.end());  // exact: checked integral above
      out.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size()));
    } else {
      std::vector<std::uint16_t> v(c.data.begin(), c.data.end());
      out.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(std::uint16_t)));
    }
    out.close();
    if (!out) return Status::failure(temp + ": cannot write");
    doc["channels"].push_back({{"name", c.name}, {"file", file}, {"offset", 0}});
  }
  const std::string temp = outputs.add(sidecarPath);
  {
    std::ofstream out(temp, std::ios::binary);
    out << doc.dump(2) << "\n";
    out.close();
    if (!out) return Status::failure(temp + ": cannot write");
  }
  return outputs.commit();
}

Expected<Volume> readVolume(const std::string& path, const std::vector<std::string>& channels,
                            const std::string& where, const SlabRequest* slab) {
  const std::string ext = lowerExtension(path);
  if (!pathExists(path)) return Status::badInput(where + ": " + path + ": no such file");
  Expected<Volume> v = Status::badInput("");
  if (ext == ".json") {
    v = readRawVolume(path, channels, where, slab);
  } else if (ext == ".vti" || ext == ".vtk" || ext == ".nrrd" || ext == ".nhdr" || ext == ".mha" || ext == ".mhd") {
    v = readVtkVolume(path, channels, where, slab);
  } else {
    // NIfTI, NetCDF and .vtu are read by `peakcast convert` (#24): say so.
    const std::string name = fs::path(path).filename().string();
    auto endsWith = [&](const std::string& suffix) {
      return name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    const bool convertible = endsWith(".nii") || endsWith(".nii.gz") || endsWith(".nc") || endsWith(".cdf") ||
                             endsWith(".vtu");
    return Status::badInput(where + ": " + path + ": unknown volume format '" + ext +
                            "' (supported: .json raw sidecar, .vti, .vtk, .nrrd, .nhdr, .mha, .mhd)" +
                            (convertible ? "; convert it first: peakcast convert " + path + " -o VOLUME.json" : ""));
  }
  // Every message names the scene field that pointed at the file, then the file's own field.
  if (!v && v.status().message().rfind(where, 0) != 0)
    return Status(v.status().code() == ErrorCode::kBadInput ? Status::badInput(where + ": " + v.status().message())
                                                            : Status::failure(where + ": " + v.status().message()));
  return v;
}

}  // namespace peakcast::io
