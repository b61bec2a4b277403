// Small scenes built from JSON text, shared by the render tests (the same loader users use).
#pragma once

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "io/scene_io.h"
#include "peakcast/renderer.h"

namespace peakcast::test {

inline Scene sceneFromJson(const std::string& text, const io::Json& patch = io::Json()) {
  auto s = io::loadSceneText(text, "test-scene", "", patch);
  if (!s) ADD_FAILURE() << s.status().message();
  return s.value().scene;
}

inline Film renderOrDie(const Scene& scene, RenderStats* stats = nullptr) {
  auto f = render(scene, stats);
  if (!f) ADD_FAILURE() << f.status().message();
  return f.value();
}

/// The demo scene shrunk to w×h (shaded, Marschner–Lobb, sharp TF).
inline Scene smallDemo(int w, int h, const io::Json& extra = io::Json()) {
  io::Json patch{{"camera", {{"size", {w, h}}}}};
  if (!extra.is_null()) patch.merge_patch(extra);
  return sceneFromJson(io::demoSceneJson(), patch);
}

/// I8: renders `base` at threads {1, 2, all} × tiles {1, 16, 64} and expects every film to
/// equal `ref` bit for bit (colour and depth). `label` goes into failure messages.
inline void expectSameAcrossThreadsAndTiles(const Scene& base, const Film& ref, const std::string& label = "") {
  for (int threads : {1, 2, 0}) {
    for (int tile : {1, 16, 64}) {
      Scene s = base;
      s.render.threads = threads;
      s.render.tileSize = tile;
      const Film f = renderOrDie(s);
      EXPECT_EQ(f.rgba, ref.rgba) << label << " threads " << threads << " tile " << tile;
      EXPECT_EQ(f.depth, ref.depth) << label << " threads " << threads << " tile " << tile;
    }
  }
}

/// Every pixel of `f` is a valid film value: RGB finite in [0, 1 + 1e-6] (composited over a
/// background in [0, 1]³; the slack covers colours recovered from float premultiplied texels),
/// alpha finite in [0, 1], depth finite and ≥ 0 or +∞, and a pixel with depth +∞ (nothing
/// contributed) has alpha exactly 0. Reports up to 3 offending pixels with `label`; returns
/// true when every pixel passes.
inline bool expectFiniteFilm(const Film& f, const std::string& label = "") {
  int bad = 0;
  EXPECT_EQ(f.rgba.size(), 4 * f.pixelCount()) << label;
  EXPECT_EQ(f.depth.size(), f.pixelCount()) << label;
  if (f.rgba.size() != 4 * f.pixelCount() || f.depth.size() != f.pixelCount()) return false;
  for (std::size_t i = 0; i < f.pixelCount(); ++i) {
    const double* px = &f.rgba[4 * i];
    bool ok = true;
    for (int c = 0; c < 3; ++c) ok = ok && std::isfinite(px[c]) && px[c] >= 0.0 && px[c] <= 1.0 + 1e-6;
    ok = ok && std::isfinite(px[3]) && px[3] >= 0.0 && px[3] <= 1.0;
    const double d = f.depth[i];
    ok = ok && !std::isnan(d) && d >= 0.0 && (std::isfinite(d) || px[3] == 0.0);  // +∞: nothing contributed
    if (!ok && ++bad <= 3)
      ADD_FAILURE() << label << ": pixel (" << i % std::size_t(f.width) << ", " << i / std::size_t(f.width)
                    << ") rgba = (" << px[0] << ", " << px[1] << ", " << px[2] << ", " << px[3] << "), depth = " << d;
  }
  if (bad > 3) ADD_FAILURE() << label << ": " << bad << " invalid pixels in all";
  return bad == 0;
}

}  // namespace peakcast::test
