#include "eval/peers/vtk_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "eval/peers/peer_cases.h"
#include "render/march.h"

namespace peakcast::peers {

namespace {

/// ClipRayAgainstVolume(): the box faces move in by 0.01 voxel, then the clipped chord's ends
/// by 0.1% of its length.
constexpr double kFaceInsetVoxels = 0.01;
constexpr double kChordInset = 0.001;
/// UpdateColorTable(): opacities at or below 10⁻⁴ are not corrected for the step.
constexpr double kCorrectionFloor = 1e-4;

/// The piecewise-linear TF through the nodes, as vtkPiecewiseFunction / vtkColorTransferFunction
/// evaluate it (linear in value, opacity and colour separately, clamped beyond the end nodes).
void lookup(const std::vector<TfNode>& n, double v, double& a, double rgb[3]) {
  if (v <= n.front().value || n.size() == 1) {
    a = n.front().a, rgb[0] = n.front().r, rgb[1] = n.front().g, rgb[2] = n.front().b;
    return;
  }
  if (v >= n.back().value) {
    a = n.back().a, rgb[0] = n.back().r, rgb[1] = n.back().g, rgb[2] = n.back().b;
    return;
  }
  const auto it = std::upper_bound(n.begin(), n.end(), v, [](double x, const TfNode& k) { return x < k.value; });
  const TfNode& hi = *it;
  const TfNode& lo = *(it - 1);
  const double w = (v - lo.value) / (hi.value - lo.value);
  a = lo.a + w * (hi.a - lo.a);
  rgb[0] = lo.r + w * (hi.r - lo.r);
  rgb[1] = lo.g + w * (hi.g - lo.g);
  rgb[2] = lo.b + w * (hi.b - lo.b);
}

}  // namespace

Film renderVtkModel(const Scene& scene, const PeerSetup& setup, int threads) {
  const Camera& cam = scene.camera;
  const Volume& vol = *scene.volume;
  const Channel& ch = vol.channels.at(std::size_t(scene.tfSpace.axes[0].channelIndex));
  const double dt = scene.render.dt;
  const double exponent = dt / setup.unitDistance;
  const glm::dvec3 bg = scene.render.background;
  const glm::dvec3 inset = kFaceInsetVoxels * vol.spacing;
  const glm::dvec3 lo = vol.boxLo() + inset, hi = vol.boxHi() - inset;
  const glm::dvec3 fwd = cam.basis().forward;
  Film film;
  film.resize(cam.width, cam.height);
  tbb::task_arena arena(std::max(1, threads));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, cam.height), [&](const tbb::blocked_range<int>& rows) {
      for (int q = rows.begin(); q != rows.end(); ++q)
        for (int p = 0; p < cam.width; ++p) {
          glm::dvec3 o, d;
          cam.ray(p, q, o, d);
          double* out = &film.rgba[4 * (std::size_t(q) * cam.width + p)];
          double tIn, tOut;
          double C[3] = {0.0, 0.0, 0.0}, T = 1.0;
          if (clipRay(o, d, lo, hi, tIn, tOut)) {
            const double len = tOut - tIn;
            const double s = tIn + kChordInset * len, e = tOut - kChordInset * len;
            // peakcast's ray origin is the eye (perspective) or the image plane (orthographic);
            // VTK's is the ray's point on the near plane.
            const double anchor =
                cam.projection == Projection::kPerspective ? setup.nearPlane / glm::dot(d, fwd) : setup.nearPlane;
            for (double k = std::floor((s - anchor) / dt) + 1.0;; k += 1.0) {
              const double t = anchor + k * dt;
              if (t > e) break;
              const double v = evalChannel(vol, ch, o + t * d);
              double a, rgb[3];
              lookup(setup.nodes, v, a, rgb);
              if (a <= 0.0) continue;
              const double alpha = a > kCorrectionFloor ? 1.0 - std::pow(1.0 - a, exponent) : a;
              for (int c = 0; c < 3; ++c) C[c] += T * alpha * rgb[c];
              T *= 1.0 - alpha;
              if (T < kVtkFixedPointErt) break;
            }
          }
          for (int c = 0; c < 3; ++c) out[c] = C[c] + T * bg[c];
          out[3] = 1.0 - T;
        }
    });
  });
  return film;
}

}  // namespace peakcast::peers
