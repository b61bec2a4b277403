// The distributed tests' scene (#22): a raw float32 volume with one NaN node on a non-cubic
// grid, an oblique shaded camera; shared by the in-process and the mpirun tests.
#pragma once

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace peakcast::test {

constexpr int kNx = 19, kNy = 17, kNz = 64;

/// A smooth two-bump field with one NaN node (sanitised with the whole volume's range) on a
/// non-cubic grid, as a float32 raw file + sidecar.
inline std::string writeVolume(const TempDir& dir) {
  std::vector<float> v(std::size_t(kNx) * kNy * kNz);
  for (int z = 0; z < kNz; ++z)
    for (int y = 0; y < kNy; ++y)
      for (int x = 0; x < kNx; ++x) {
        const double a = std::exp(-((x - 6.0) * (x - 6.0) + (y - 8.0) * (y - 8.0)) / 30.0 - (z - 22.0) * (z - 22.0) / 180.0);
        const double b = std::exp(-((x - 12.0) * (x - 12.0) + (y - 7.0) * (y - 7.0)) / 18.0 - (z - 44.0) * (z - 44.0) / 110.0);
        v[std::size_t((z * kNy + y) * kNx + x)] = float(40.0 * a + 60.0 * b + 5.0 * std::sin(0.7 * x + 0.12 * z));
      }
  v[std::size_t((50 * kNy + 3) * kNx + 4)] = std::nanf("");
  {
    std::ofstream f(dir.file("v.raw"), std::ios::binary);
    f.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(float)));
  }
  test::writeText(dir.file("v.json"), R"({"peakcast_raw": 1, "dims": [19, 17, 64], "dtype": "float32",
    "spacing": [1.0, 1.1, 0.9], "origin": [-2.0, 1.0, 0.5],
    "channels": [{"name": "value", "file": "v.raw"}]})");
  return dir.file("v.json");
}

inline std::string sceneText(const std::string& mode, const std::string& tfSpace, const std::string& tf) {
  return R"({"peakcast": 1, "volume": {"file": "v.json"},
    "tf_space": )" + tfSpace + R"(, "transfer_function": )" + tf + R"(,
    "camera": {"eye": [70.0, -45.0, 62.0], "target": [7.0, 9.8, 28.85], "up": [0, 0, 1], "fov_deg": 35, "size": [36, 30]},
    "render": {"mode": ")" + mode + R"(", "dt": 0.7, "ds": 2.0, "background": [0.1, 0.2, 0.3],
               "shading": {"model": "blinn-phong", "gradient": "value"}}})";
}

inline const std::string kSpace1d = R"([{"channel": "value"}])";
inline const std::string kTf1d = R"({"type": "piecewise-linear", "resolution": 128,
  "points": [[0.0, 0.0, [0.1, 0.1, 0.1]], [0.35, 0.0, [0.2, 0.4, 0.9]], [0.45, 0.6, [0.2, 0.4, 0.9]],
             [0.55, 0.0, [0.9, 0.8, 0.2]], [0.8, 0.9, [0.9, 0.2, 0.1]], [1.0, 0.3, [1, 1, 1]]]})";
// A 2-D space with a derived axis: its g_norm is a reduction over the ranks' own nodes.
inline const std::string kSpace2d = R"([{"channel": "value"}, {"gradient_magnitude_of": "value"}])";
inline const std::string kTf2d = R"({"type": "gaussian", "alpha": "extinction", "rasterize": 64,
  "lobes": [{"mean": [0.5, 0.3], "sigma": [0.1, 0.2], "height": 0.8, "color": [0.9, 0.5, 0.2]},
            {"mean": [0.8, 0.6], "sigma": [0.05, 0.3], "height": 2.0, "color": [0.2, 0.7, 1.0]}]})";

}  // namespace peakcast::test
