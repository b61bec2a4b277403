// Rendering a scene file with a JSON merge patch, for tests that compare whole images
// (skipping, the packet lane): the film and stats, with load or render failures reported
// through GoogleTest; and the packet-lane tests' ISA guard and bit comparison.
#pragma once

#include <cstring>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "io/scene_io.h"
#include "peakcast/renderer.h"
#include "volume/sampler_packet.h"

namespace peakcast::test {

/// a with the RFC 7386 merge patch b applied.
inline io::Json merged(io::Json a, const io::Json& b) {
  a.merge_patch(b);
  return a;
}

struct Rendered {
  Film film;
  RenderStats stats;
};

/// `file` loaded with `overrides` and rendered; an empty film (and a test failure) when either fails.
inline Rendered renderWith(const std::string& file, const io::Json& overrides) {
  Expected<io::LoadedScene> l = io::loadScene(file, overrides);
  EXPECT_TRUE(l) << l.status().message();
  Rendered r;
  if (!l) return r;
  Expected<Film> f = render(l->scene, &r.stats);
  EXPECT_TRUE(f) << f.status().message();
  if (f) r.film = std::move(*f);
  return r;
}

/// Restores automatic ISA choice when a test that forced one ends (also on failure).
struct TargetGuard {
  ~TargetGuard() { (void)setSimdTarget("auto"); }
};

inline bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

}  // namespace peakcast::test
