// peakcast oracle — `isosurface-mesh`: the isosurface of one channel at v, extracted with VTK
// and traced with Embree from the scene's camera; the geometric truth peak modes are checked
// against (docs/algorithms.md §13 "Peak modes ... their geometric truth is the analytic isosurface
// depth", §15 I4). Not a DVR mode: peakcast::render() refuses it, the CLI routes it here.
#pragma once

#include <cstdint>

#include "peakcast/image.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"
#include "scene/isosurface_target.h"

namespace peakcast::oracle {

struct OracleStats {
  IsoTarget target;               ///< what was extracted (channel, value, colour)
  std::uint64_t rays = 0;         ///< pixels traced
  std::uint64_t raysHit = 0;      ///< rays that hit the mesh
  std::uint64_t triangles = 0;
  std::uint64_t vertices = 0;
  double extractionSeconds = 0.0; ///< node sampling (analytic channels) + VTK contouring
  double bvhSeconds = 0.0;        ///< Embree device, scene and BVH build
  double traceSeconds = 0.0;      ///< rays only
  int threads = 0;
};

/// Renders the scene's isosurface (scene.render.isosurface, resolved by resolveIsosurface)
/// with the scene's camera, one ray per pixel centre (§1.4, the rays DVR modes march), tiles
/// over TBB with scene.render.threads / tile (a pixel depends on nothing else: the same bits
/// for any thread count or tile size).
///
/// Per pixel, on a hit: depth = t of the closest triangle along the unit ray direction, in
/// world units from the ray origin (what Film::depth of a DVR mode holds for its first
/// contribution); normal = the unit mesh normal (render.isosurface.normals: interpolated
/// vertex normals or the face normal) turned toward the camera; RGB = Blinn–Phong (S12) of the
/// target's base colour with render.shading's k_a, k_d, k_s, p and a headlight, whether or not
/// shading is enabled for DVR; alpha 1. On a miss: depth +∞, normal 0, RGB = background,
/// alpha 0. samples = 0 everywhere.
///
/// The mesh is that of the trilinear reconstruction of the channel's node values (analytic
/// channels are sampled at the nodes first): its own error against an analytic surface is the
/// trilinear + chord error of the mesh, plus VTK's float32 vertex coordinates.
/// Fails with kBadInput (message naming `file: render.isosurface.<field>`) when the target
/// does not resolve or the surface is empty; kFailure on a VTK or Embree failure.
Expected<Film> renderIsosurface(const Scene& scene, OracleStats* stats = nullptr);

}  // namespace peakcast::oracle
