#include "io/image_io.h"

#include <algorithm>
#include <cmath>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>

#include <OpenImageIO/imageio.h>

#include "core/memory_budget.h"
#include "peakcast/transfer_function.h"

namespace peakcast::io {

using namespace OIIO;

namespace {

float srgbEncode(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

}  // namespace

Status writeExr(const Film& film, const std::string& path,
                const std::map<std::string, std::string>& metadata) {
  const bool normals = film.normal.size() == 3 * film.pixelCount() && film.pixelCount() > 0;
  const bool hitDepth = film.depthHit.size() == film.pixelCount() && film.pixelCount() > 0;
  const int nc = 6 + (normals ? 3 : 0) + (hitDepth ? 1 : 0);
  ImageSpec spec(film.width, film.height, nc, TypeDesc::FLOAT);
  spec.channelnames = {"R", "G", "B", "A", "Z", "samples"};
  if (normals) spec.channelnames.insert(spec.channelnames.end(), {"N.X", "N.Y", "N.Z"});
  if (hitDepth) spec.channelnames.push_back("Zhit");  // §13.1 Z_hit
  spec.alpha_channel = 3;
  spec.z_channel = 4;
  spec.attribute("compression", "zip");
  spec.attribute("Software", "peakcast " PEAKCAST_VERSION);
  for (const auto& [k, v] : metadata) spec.attribute("peakcast:" + k, v);
  std::vector<float> pixels(film.pixelCount() * nc);
  for (std::size_t i = 0; i < film.pixelCount(); ++i) {
    for (int c = 0; c < 4; ++c) pixels[nc * i + c] = float(film.rgba[4 * i + c]);
    pixels[nc * i + 4] = float(film.depth[i]);
    pixels[nc * i + 5] = float(film.samples[i]);
    if (normals)
      for (int c = 0; c < 3; ++c) pixels[nc * i + 6 + c] = float(film.normal[3 * i + c]);
    if (hitDepth) pixels[nc * i + nc - 1] = float(film.depthHit[i]);
  }
  auto out = ImageOutput::create(path);
  if (!out) return Status::failure(path + ": cannot create an EXR writer: " + OIIO::geterror());
  if (!out->open(path, spec) || !out->write_image(TypeDesc::FLOAT, pixels.data()) || !out->close())
    return Status::failure(path + ": cannot write EXR: " + out->geterror());
  return Status::ok();
}

Status writePng(const Film& film, const std::string& path) {
  ImageSpec spec(film.width, film.height, 3, TypeDesc::UINT8);
  std::vector<unsigned char> pixels(film.pixelCount() * 3);
  for (std::size_t i = 0; i < film.pixelCount(); ++i)
    for (int c = 0; c < 3; ++c)
      pixels[3 * i + c] = (unsigned char)std::lround(srgbEncode(float(film.rgba[4 * i + c])) * 255.0f);
  auto out = ImageOutput::create(path);
  if (!out) return Status::failure(path + ": cannot create a PNG writer: " + OIIO::geterror());
  if (!out->open(path, spec) || !out->write_image(TypeDesc::UINT8, pixels.data()) || !out->close())
    return Status::failure(path + ": cannot write PNG: " + out->geterror());
  return Status::ok();
}

Status writeExrChannels(const std::string& path, int width, int height, const std::vector<std::string>& names,
                        const std::vector<float>& pixels, const std::map<std::string, std::string>& metadata) {
  ImageSpec spec(width, height, int(names.size()), TypeDesc::FLOAT);
  spec.channelnames = names;
  const auto alpha = std::find(names.begin(), names.end(), "A");
  spec.alpha_channel = alpha == names.end() ? -1 : int(alpha - names.begin());
  spec.attribute("compression", "zip");
  spec.attribute("Software", "peakcast " PEAKCAST_VERSION);
  for (const auto& [k, v] : metadata) spec.attribute("peakcast:" + k, v);
  auto out = ImageOutput::create(path);
  if (!out) return Status::failure(path + ": cannot create an EXR writer: " + OIIO::geterror());
  if (!out->open(path, spec) || !out->write_image(TypeDesc::FLOAT, pixels.data()) || !out->close())
    return Status::failure(path + ": cannot write EXR: " + out->geterror());
  return Status::ok();
}

Expected<Film> readExr(const std::string& path, std::map<std::string, std::string>* metadata,
                       ExrChannels* channels) {
  // The OpenEXR magic number first: OIIO would otherwise open any image format it knows, and
  // its PNG reader leaks on a truncated file (checkPngComplete) before we could refuse it.
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) return Status::badInput(path + ": cannot open image: no such file or not readable");
    unsigned char magic[4] = {0, 0, 0, 0};
    static const unsigned char kMagic[4] = {0x76, 0x2f, 0x31, 0x01};
    if (!probe.read(reinterpret_cast<char*>(magic), 4) || !std::equal(magic, magic + 4, kMagic))
      return Status::badInput(path + ": not an OpenEXR file (it does not start with the EXR magic number 76 2f 31 01)");
  }
  if (Status st = checkExrHeader(path, "image"); !st) return st;
  auto in = ImageInput::open(path);
  if (!in) return Status::badInput(path + ": cannot open image: " + OIIO::geterror());
  if (std::string(in->format_name()) != "openexr")
    return Status::badInput(path + ": not an OpenEXR file (it reads as " + in->format_name() + ")");
  const ImageSpec& spec = in->spec();
  if (spec.deep) return Status::badInput(path + ": deep EXR images are not supported");
  auto channel = [&](const char* name) { return spec.channelindex(name); };
  const int idx[6] = {channel("R"), channel("G"), channel("B"), channel("A"), channel("Z"), channel("samples")};
  for (int c = 0; c < 3; ++c)
    if (idx[c] < 0)
      return Status::badInput(path + ": the EXR has no channel " + std::string(1, "RGB"[c]) +
                              " (it needs R, G and B; A, Z are optional)");
  // A small file may declare a huge image: its float buffer and the film (the film's
  // doubles, ≤ 96 bytes a pixel with normals) are checked against the memory budget first.
  if (Status st = memory::check(memory::checkedProduct({std::uint64_t(std::max(0, spec.width)),
                                                        std::uint64_t(std::max(0, spec.height)),
                                                        std::uint64_t(std::max(0, spec.nchannels)) * 4 + 96}),
                                path + ": the EXR's data window (" + std::to_string(spec.width) + "x" +
                                    std::to_string(spec.height) + ", " + std::to_string(spec.nchannels) + " channels)");
      !st)
    return st;
  std::vector<float> pixels(std::size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, TypeDesc::FLOAT, pixels.data()))
    return Status::badInput(path + ": cannot read image: " + in->geterror());
  Film film;
  film.resize(spec.width, spec.height);
  const int nidx[3] = {channel("N.X"), channel("N.Y"), channel("N.Z")};
  const bool normals = nidx[0] >= 0 && nidx[1] >= 0 && nidx[2] >= 0;
  if (normals) film.normal.assign(film.pixelCount() * 3, 0.0);
  const int hitIdx = channel("Zhit");
  if (hitIdx >= 0) film.depthHit.assign(film.pixelCount(), 0.0);
  for (std::size_t i = 0; i < film.pixelCount(); ++i) {
    const float* p = &pixels[i * spec.nchannels];
    for (int c = 0; c < 4; ++c) film.rgba[4 * i + c] = idx[c] >= 0 ? p[idx[c]] : 1.0f;  // only A can be absent
    if (idx[4] >= 0) film.depth[i] = p[idx[4]];
    if (idx[5] >= 0) film.samples[i] = std::uint32_t(p[idx[5]]);
    if (normals)
      for (int c = 0; c < 3; ++c) film.normal[3 * i + c] = p[nidx[c]];
    if (hitIdx >= 0) film.depthHit[i] = p[hitIdx];
  }
  if (channels) *channels = ExrChannels{idx[3] >= 0, idx[4] >= 0, idx[5] >= 0, normals};
  if (metadata) {
    for (const ParamValue& pv : spec.extra_attribs) {
      const std::string name = pv.name().string();
      if (name.rfind("peakcast:", 0) == 0 && pv.type() == TypeDesc::STRING)
        (*metadata)[name.substr(9)] = pv.get_string();
    }
  }
  return film;
}

Status checkPngComplete(const std::string& path, const std::string& where) {
  std::ifstream in(path, std::ios::binary);
  unsigned char head[8];
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (!in.read(reinterpret_cast<char*>(head), 8) || !std::equal(head, head + 8, kSignature)) return Status::ok();
  in.seekg(0, std::ios::end);
  const std::uint64_t size = std::uint64_t(std::streamoff(in.tellg()));
  const std::string prefix = where + ": " + path + ": cannot read the TF image: truncated PNG (";
  std::uint64_t pos = 8;
  while (true) {
    unsigned char chunk[8];  // length (big-endian), type
    in.clear();
    in.seekg(std::streamoff(pos));
    if (pos + 8 > size || !in.read(reinterpret_cast<char*>(chunk), 8)) {
      return Status::badInput(prefix + "it ends at byte " + std::to_string(size) + " without an IEND chunk)");
    }
    const std::uint64_t length = (std::uint64_t(chunk[0]) << 24) | (std::uint64_t(chunk[1]) << 16) |
                                 (std::uint64_t(chunk[2]) << 8) | std::uint64_t(chunk[3]);
    // libpng itself refuses a length over 2^31 − 1 (png_get_uint_31), before reading on.
    if (length > 0x7fffffffu) return Status::ok();
    std::string type;
    for (int i = 4; i < 8; ++i) {
      const unsigned char c = chunk[i];
      type += std::isalpha(c) ? char(c) : '?';
    }
    if (pos + 12 + length > size) {
      return Status::badInput(prefix + "chunk '" + type + "' at byte " + std::to_string(pos) + " needs " +
                              std::to_string(12 + length) + " bytes, the file has " + std::to_string(size - pos) +
                              " left)");
    }
    if (std::equal(chunk + 4, chunk + 8, "IEND")) return Status::ok();
    pos += 12 + length;
  }
}

namespace {

const unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};
const unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

/// The first `n` bytes of `path` (fewer when the file is shorter).
std::string leadingBytes(const std::string& path, std::size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string s(n, '\0');
  in.read(s.data(), std::streamsize(n));
  s.resize(std::size_t(std::max<std::streamsize>(0, in.gcount())));
  return s;
}

bool startsWith(const std::string& bytes, const unsigned char* magic, std::size_t n) {
  return bytes.size() >= n && std::equal(magic, magic + n, reinterpret_cast<const unsigned char*>(bytes.data()));
}

}  // namespace

Status checkExrHeader(const std::string& path, const std::string& where) {
  if (!startsWith(leadingBytes(path, 4), kExrMagic, 4)) return Status::ok();
  std::ifstream in(path, std::ios::binary);
  in.seekg(0, std::ios::end);
  const std::uint64_t fileSize = std::uint64_t(std::streamoff(in.tellg()));
  const std::string prefix = where + ": " + path + ": corrupt OpenEXR header (";
  unsigned char version[4];
  in.seekg(4);
  if (!in.read(reinterpret_cast<char*>(version), 4)) return Status::badInput(prefix + "it ends inside the version field)");
  const bool multipart = (version[1] & 0x10) != 0;  // version field bit 12
  std::uint64_t pos = 8;
  // A zero-terminated name or type of at most 255 characters (long-name files; 31 otherwise).
  auto token = [&](std::string& out) {
    out.clear();
    int c = 0;
    while ((c = in.get()) != EOF && c != 0 && out.size() < 256) out += char(c);
    pos += out.size() + 1;
    return c == 0;
  };
  std::string name, type;
  while (true) {
    while (true) {
      if (!token(name)) return Status::badInput(prefix + "an attribute name runs to byte " + std::to_string(pos) + ")");
      if (name.empty()) break;  // the header's end
      if (!token(type)) return Status::badInput(prefix + "attribute '" + name + "' has no type)");
      unsigned char b[4];
      if (!in.read(reinterpret_cast<char*>(b), 4)) return Status::badInput(prefix + "attribute '" + name + "' has no size)");
      pos += 4;
      const std::uint64_t size = std::uint64_t(b[0]) | (std::uint64_t(b[1]) << 8) | (std::uint64_t(b[2]) << 16) |
                                 (std::uint64_t(b[3]) << 24);
      if (size > fileSize - std::min(fileSize, pos))
        return Status::badInput(prefix + "attribute '" + name + "' (" + type + ") declares " + std::to_string(size) +
                                " bytes, the file has " + std::to_string(fileSize - std::min(fileSize, pos)) + " left)");
      pos += size;
      in.seekg(std::streamoff(pos));
    }
    // Multi-part files list headers until an empty one; single-part files have one.
    if (!multipart || in.peek() == 0 || in.peek() == EOF) return Status::ok();
  }
}

Status checkTfImageFile(const std::string& path, const std::string& where) {
  const std::string head = leadingBytes(path, 8);
  if (!startsWith(head, kPngSignature, 8) && !startsWith(head, kExrMagic, 4))
    return Status::badInput(where + ": " + path + ": a TF image must be a PNG or OpenEXR file (RGBA); this one " +
                            (head.empty() ? std::string("is empty or unreadable") : std::string("is neither")));
  if (Status st = checkPngComplete(path, where); !st) return st;
  return checkExrHeader(path, where);
}

Expected<TfImage> readTfImage(const std::string& path, const std::string& where) {
  if (Status st = checkTfImageFile(path, where); !st) return st;
  // TF texels are non-premultiplied RGBA: ask OIIO not to associate alpha on read (it would
  // multiply a PNG's colours by alpha).
  ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = ImageInput::open(path, &config);
  if (!in) return Status::badInput(where + ": " + path + ": cannot read the TF image: " + OIIO::geterror());
  const ImageSpec& spec = in->spec();
  if (spec.nchannels != 4)
    return Status::badInput(where + ": " + path + ": a TF image needs 4 channels (RGBA), it has " +
                            std::to_string(spec.nchannels));
  if (spec.depth > 1) return Status::badInput(where + ": " + path + ": volume images are not TFs");
  // The header's size is checked against the TF memory budget (as makeTextureFromRgba does)
  // before anything is allocated for it: a small file may claim a huge image.
  const std::uint64_t bytes = std::uint64_t(std::max(spec.width, 0)) * std::uint64_t(std::max(spec.height, 0)) * 16;
  if (spec.width < 1 || spec.height < 1 || bytes > kDefaultTfMemoryBudget)
    return Status::badInput(where + ": " + path + ": a " + std::to_string(spec.width) + "×" +
                            std::to_string(spec.height) + " TF image exceeds the TF memory budget of " +
                            std::to_string(kDefaultTfMemoryBudget >> 20) + " MiB of RGBA float texels");
  // Read, then flipped into place: two copies of 16 bytes per texel, within the memory budget.
  if (Status st = memory::check(memory::checkedProduct({std::uint64_t(spec.width), std::uint64_t(spec.height), 32}),
                                where + ": " + path + ": a " + std::to_string(spec.width) + "×" +
                                    std::to_string(spec.height) + " TF image");
      !st)
    return st;
  std::vector<float> pixels(std::size_t(spec.width) * spec.height * 4);
  if (!in->read_image(0, 0, 0, 4, TypeDesc::FLOAT, pixels.data()))
    return Status::badInput(where + ": " + path + ": cannot read the TF image: " + in->geterror());
  TfImage tf;
  tf.dims = spec.height == 1 ? 1 : 2;
  tf.res = {spec.width, spec.height, 1};
  tf.rgba.resize(pixels.size());
  // Flip rows: texel j of axis 1 is image row (height − 1 − j).
  for (int j = 0; j < spec.height; ++j)
    for (int i = 0; i < spec.width; ++i)
      for (int c = 0; c < 4; ++c)
        tf.rgba[4 * (std::size_t(j) * spec.width + i) + c] =
            pixels[4 * (std::size_t(spec.height - 1 - j) * spec.width + i) + c];
  return tf;
}

}  // namespace peakcast::io
