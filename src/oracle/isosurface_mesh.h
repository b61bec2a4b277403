// peakcast oracle — isosurface extraction with VTK (vtkFlyingEdges3D or vtkMarchingCubes) from
// a channel's node values, in world coordinates.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "peakcast/render_options.h"
#include "peakcast/status.h"
#include "peakcast/volume.h"

namespace peakcast::oracle {

/// A triangle mesh in world coordinates. VTK stores the points as float; `points` holds them
/// exactly, widened to double.
struct IsoMesh {
  std::vector<glm::dvec3> points;
  /// Unit per-vertex normals (the extractor's central-difference gradients of the node
  /// values), one per point; empty when not requested.
  std::vector<glm::dvec3> normals;
  std::vector<std::uint32_t> triangles;  ///< 3 point indices per triangle
  std::size_t triangleCount() const { return triangles.size() / 3; }
};

/// Node values of `channel` as float32, x fastest: the channel's own data for a grid channel,
/// the channel sampled at the nodes (sampleToGrid) for an analytic one. The oracle's mesh is
/// then that of the trilinear reconstruction of these values.
std::vector<float> nodeValues(const Volume& volume, const Channel& channel);

/// Extracts the isosurface f = value of channel `channelIndex` with `extractor`, node (i, j, k)
/// at origin + (i, j, k)⊙spacing. Vertices lie on grid edges, placed by linear interpolation of
/// the two node values (exact for the trilinear field along the edge). Fails with kBadInput,
/// naming `where` (e.g. "scene.json: render.isosurface.value"), when the surface is empty; with
/// kFailure if VTK returns no triangles for a value strictly inside the node range.
Expected<IsoMesh> extractIsosurface(const Volume& volume, int channelIndex, double value, IsoExtractor extractor,
                                    bool withNormals, const std::string& where);

}  // namespace peakcast::oracle
