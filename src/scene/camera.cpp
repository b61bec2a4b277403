#include "peakcast/camera.h"

#include <cmath>
#include <sstream>

#include <glm/geometric.hpp>

#include "glsl_shared/pc_camera.h"

namespace peakcast {

namespace {
bool finite3(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
}  // namespace

Status Camera::validate(const std::string& where) const {
  std::ostringstream s;
  if (givenBasis) {
    const Basis& b = *givenBasis;
    if (!finite3(eye)) return Status::badInput(where + ".basis.origin: must be finite");
    for (const auto& [v, name] : {std::pair(b.right, "right"), std::pair(b.up, "up"), std::pair(b.forward, "forward")})
      if (!finite3(v) || glm::length(v) == 0.0)
        return Status::badInput(where + ".basis." + name + ": must be finite and non-zero");
    // Independent vectors (a pixel's direction never vanishes): |det| against the product of
    // the lengths, so the test does not depend on their scale.
    const double det = glm::dot(glm::cross(b.right, b.up), b.forward);
    if (!(std::abs(det) > 1e-12 * glm::length(b.right) * glm::length(b.up) * glm::length(b.forward)))
      return Status::badInput(where + ".basis: right, up and forward must be linearly independent");
  } else {
    if (!finite3(eye)) return Status::badInput(where + ".eye: must be finite");
    if (!finite3(target)) return Status::badInput(where + ".target: must be finite");
    if (!finite3(up)) return Status::badInput(where + ".up: must be finite");
    const glm::dvec3 f = target - eye;
    if (glm::length(f) == 0.0) return Status::badInput(where + ".target: must differ from eye");
    if (glm::length(glm::cross(glm::normalize(f), up)) < 1e-12)
      return Status::badInput(where + ".up: must not be parallel to the view direction (target − eye)");
  }
  if (projection == Projection::kPerspective && !(fovDeg > 0.0 && fovDeg < 180.0)) {
    s << where << ".fov_deg = " << fovDeg << ": must lie in (0, 180) degrees";
    return Status::badInput(s.str());
  }
  if (projection == Projection::kOrthographic && !(std::isfinite(orthoHalfHeight) && orthoHalfHeight > 0.0)) {
    s << where << ".height = " << orthoHalfHeight << ": the orthographic half-height must be finite and > 0";
    return Status::badInput(s.str());
  }
  if (width < 1 || height < 1) {
    s << where << ".size = [" << width << ", " << height << "]: the image needs at least 1×1 pixels";
    return Status::badInput(s.str());
  }
  if (width > 65536 || height > 65536 || std::int64_t(width) * height > (std::int64_t(1) << 28)) {
    s << where << ".size = [" << width << ", " << height << "]: at most 65536 per side and 2^28 pixels";
    return Status::badInput(s.str());
  }
  return Status::ok();
}

Camera::Basis Camera::basis() const {
  if (givenBasis) return *givenBasis;
  // C1: e_f = normalize(target − eye), e_r = normalize(e_f × up), e_u = e_r × e_f.
  Basis b;
  b.forward = glm::normalize(target - eye);
  b.right = glm::normalize(glm::cross(b.forward, up));
  b.up = glm::cross(b.right, b.forward);
  return b;
}

void Camera::ray(int p, int q, glm::dvec3& origin, glm::dvec3& direction) const {
  // §1.4 / C1: pixel centres, q counted from the top; the function the GLSL path runs too.
  gpu::pcPixelRay(gpu::pcCameraOf(*this), p, q, origin, direction);
}

}  // namespace peakcast
