// peakcast — pinhole and orthographic cameras (docs/algorithms.md §1.4, C1).
#pragma once

#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include "peakcast/enum_names.h"
#include "peakcast/status.h"

namespace peakcast {

enum class Projection { kPerspective, kOrthographic };
inline constexpr EnumName<Projection> kProjectionNames[] = {{Projection::kPerspective, "perspective"},
                                                          {Projection::kOrthographic, "orthographic"}};
constexpr std::span<const EnumName<Projection>> enumNames(Projection) { return kProjectionNames; }

/// Look-at camera. Basis (C1): e_f = normalize(target − eye), e_r = normalize(e_f × up),
/// e_u = e_r × e_f. Pixel (p, q), q from the top, has its ray through the pixel centre:
/// x = (2(p+½)/P_x − 1)·s·P_x/P_y, y = (1 − 2(q+½)/P_y)·s with s = tan(fov/2) (perspective,
/// d = normalize(e_f + x e_r + y e_u), origin = eye) or s = half-height (orthographic,
/// origin = eye + x e_r + y e_u, d = e_f). The ray parameter t is world distance from the
/// origin; the sample lattice is anchored at t = 0.
///
/// `camera.basis` {origin, right, up, forward} replaces eye/target/up with another renderer's
/// basis, used as given (not normalised, not orthogonalised: the same formulas with e_r, e_u,
/// e_f read from the file), so its rays are that renderer's bit for bit; eye holds the origin.
struct Camera {
  Projection projection = Projection::kPerspective;
  glm::dvec3 eye{0.0, 0.0, -10.0};
  glm::dvec3 target{0.0};
  glm::dvec3 up{0.0, 1.0, 0.0};
  double fovDeg = 30.0;      ///< vertical field of view, degrees, in (0, 180)
  double orthoHalfHeight = 1.0;  ///< world units, > 0
  int width = 512, height = 512;

  /// Checks everything above; the message is prefixed by `where` ("scene.json: camera").
  Status validate(const std::string& where) const;

  struct Basis {
    glm::dvec3 right, up, forward;
  };
  /// camera.basis's vectors, used as given; absent: C1's basis from eye/target/up.
  std::optional<Basis> givenBasis;
  Basis basis() const;

  /// Origin and unit direction of the ray through pixel (p, q).
  void ray(int p, int q, glm::dvec3& origin, glm::dvec3& direction) const;
};

}  // namespace peakcast
