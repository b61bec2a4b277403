// peakcast oracle — an Embree 3 scene of one triangle mesh and closest-hit queries on it.
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include <glm/vec3.hpp>

#include "oracle/isosurface_mesh.h"
#include "peakcast/status.h"

namespace peakcast::oracle {

/// The closest hit of a ray, or none (`hit` false).
struct MeshHit {
  bool hit = false;
  double t = 0.0;          ///< ray parameter: world units along a unit direction
  std::uint32_t triangle = 0;
  double b1 = 0.0, b2 = 0.0;  ///< barycentrics: point = (1 − b1 − b2) p0 + b1 p1 + b2 p2
};

/// Owns an Embree device and a committed scene (robust traversal, high build quality) built
/// from a mesh, which it keeps a reference to (the mesh must outlive the tracer). Embree
/// traverses in float; trace() then re-intersects the triangle it found in double
/// (Möller–Trumbore against the mesh's points), so t carries no float rounding of the ray
/// origin or of the traversal: only the choice of triangle at a shared edge is made in float.
class MeshTracer {
 public:
  /// Builds the BVH (multithreaded inside the calling TBB arena). kFailure if Embree cannot
  /// create a device or reports an error.
  static Expected<std::shared_ptr<const MeshTracer>> build(const IsoMesh& mesh);
  ~MeshTracer();
  MeshTracer(const MeshTracer&) = delete;
  MeshTracer& operator=(const MeshTracer&) = delete;

  /// Closest hit with t ∈ [0, ∞) of the ray origin + t·direction. Thread-safe and
  /// deterministic: the result depends on the ray and the mesh only.
  MeshHit trace(const glm::dvec3& origin, const glm::dvec3& direction) const;

 private:
  MeshTracer(const IsoMesh& mesh) : mesh_(mesh) {}
  friend struct EmbreeErrorCallback;
  const IsoMesh& mesh_;
  std::mutex errorMutex_;
  std::string error_;  // the first error Embree reported on this device
  void* device_ = nullptr;  // RTCDevice
  void* scene_ = nullptr;   // RTCScene
};

}  // namespace peakcast::oracle
