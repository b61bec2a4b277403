#include "gpu/device/pfm.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>

namespace peakcast::bundle {

namespace {

constexpr int kMaxSide = 1 << 16;  // far above any image here; keeps w·h·c within memory

float swapBytes(float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  u = (u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24);
  std::memcpy(&v, &u, 4);
  return v;
}

}  // namespace

Status writePfm(const std::string& path, const PfmImage& image) {
  std::ofstream f(path, std::ios::binary);
  if (!f) return Status::failure(path + ": cannot be written");
  f << (image.channels == 3 ? "PF" : "Pf") << "\n" << image.width << " " << image.height << "\n-1.0\n";
  const std::size_t row = std::size_t(image.width) * std::size_t(image.channels);
  std::vector<float> buffer(row);
  for (int y = image.height - 1; y >= 0; --y) {  // bottom row first
    for (std::size_t i = 0; i < row; ++i) {
      const float v = image.pixels[std::size_t(y) * row + i];
      buffer[i] = std::endian::native == std::endian::little ? v : swapBytes(v);
    }
    f.write(reinterpret_cast<const char*>(buffer.data()), std::streamsize(row * sizeof(float)));
  }
  f.close();
  if (!f) return Status::failure(path + ": writing failed");
  return Status::ok();
}

Expected<PfmImage> readPfm(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Status::badInput(path + ": cannot be opened");
  std::string magic;
  long long w = 0, h = 0;
  double scale = 0.0;
  if (!(f >> magic >> w >> h >> scale) || (magic != "PF" && magic != "Pf"))
    return Status::badInput(path + ": not a PFM file (expected \"PF\" or \"Pf\", width, height and scale)");
  if (w < 1 || h < 1 || w > kMaxSide || h > kMaxSide)
    return Status::badInput(path + ": size " + std::to_string(w) + "x" + std::to_string(h) + " out of range");
  if (!std::isfinite(scale) || scale == 0.0) return Status::badInput(path + ": scale must be finite and non-zero");
  f.get();  // the single whitespace character before the payload
  PfmImage image;
  image.width = int(w);
  image.height = int(h);
  image.channels = magic == "PF" ? 3 : 1;
  const std::size_t row = std::size_t(w) * std::size_t(image.channels);
  image.pixels.resize(row * std::size_t(h));
  const bool swap = (scale < 0.0) != (std::endian::native == std::endian::little);
  for (long long y = h - 1; y >= 0; --y) {
    float* dst = image.pixels.data() + std::size_t(y) * row;
    if (!f.read(reinterpret_cast<char*>(dst), std::streamsize(row * sizeof(float))))
      return Status::badInput(path + ": payload shorter than " + std::to_string(w) + "x" + std::to_string(h) + "x" +
                              std::to_string(image.channels) + " floats");
    if (swap)
      for (std::size_t i = 0; i < row; ++i) dst[i] = swapBytes(dst[i]);
  }
  return image;
}

Status writeFilmPfm(const Film& film, const std::string& stem) {
  PfmImage rgb{film.width, film.height, 3, {}}, alpha{film.width, film.height, 1, {}};
  rgb.pixels.resize(film.pixelCount() * 3);
  alpha.pixels.resize(film.pixelCount());
  for (std::size_t p = 0; p < film.pixelCount(); ++p) {
    for (int c = 0; c < 3; ++c) rgb.pixels[3 * p + c] = float(film.rgba[4 * p + c]);
    alpha.pixels[p] = float(film.rgba[4 * p + 3]);
  }
  if (Status s = writePfm(stem + ".pfm", rgb); !s) return s;
  return writePfm(stem + ".alpha.pfm", alpha);
}

Expected<Film> readFilmPfm(const std::string& stem) {
  Expected<PfmImage> rgb = readPfm(stem + ".pfm");
  if (!rgb) return rgb.status();
  Expected<PfmImage> alpha = readPfm(stem + ".alpha.pfm");
  if (!alpha) return alpha.status();
  if (rgb->channels != 3 || alpha->channels != 1)
    return Status::badInput(stem + ".pfm / .alpha.pfm: expected an RGB (PF) and a one-channel (Pf) map");
  if (rgb->width != alpha->width || rgb->height != alpha->height)
    return Status::badInput(stem + ".pfm and " + stem + ".alpha.pfm differ in size");
  Film film;
  film.resize(rgb->width, rgb->height);
  for (std::size_t p = 0; p < film.pixelCount(); ++p) {
    for (int c = 0; c < 3; ++c) film.rgba[4 * p + c] = double(rgb->pixels[3 * p + c]);
    film.rgba[4 * p + 3] = double(alpha->pixels[p]);
  }
  return film;
}

}  // namespace peakcast::bundle
