// Small scenes built from JSON text, shared by the render tests (the same loader users use).
#pragma once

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

}  // namespace peakcast::test
