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

}  // namespace peakcast::test
