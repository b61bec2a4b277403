#include "volume/gradient_magnitude.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "volume/analytic.h"

namespace peakcast {

namespace {

/// max over nodes of ‖Δf‖², Δ_m the node-centred difference quotient in index units.
/// Nodes z ∈ [z0, z1) (a slab's own nodes, #22: each node counted by one rank; their
/// neighbours are stored ghosts).
template <class ValueAt>
double maxSquaredNodeDifference(const glm::ivec3& n, int z0, int z1, const ValueAt& value) {
  return tbb::parallel_reduce(
      tbb::blocked_range<int>(z0, z1), 0.0,
      [&](const tbb::blocked_range<int>& r, double best) {
        for (int k = r.begin(); k != r.end(); ++k)
          for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
              const int idx[3] = {i, j, k};
              double g2 = 0.0;
              for (int m = 0; m < 3; ++m) {
                int a[3] = {i, j, k}, b[3] = {i, j, k};
                a[m] = std::min(idx[m] + 1, n[m] - 1);  // one-sided at the faces
                b[m] = std::max(idx[m] - 1, 0);
                const double d = (value(a[0], a[1], a[2]) - value(b[0], b[1], b[2])) / double(a[m] - b[m]);
                g2 += d * d;
              }
              best = std::max(best, g2);
            }
        return best;
      },
      [](double x, double y) { return std::max(x, y); });
}

}  // namespace

double maxNodeGradientMagnitude(const Volume& volume, int channelIndex, double lo, double hi) {
  if (!(hi > lo)) return 0.0;
  const Channel& ch = volume.channels[channelIndex];
  const glm::ivec3 n = volume.dims;
  double g2 = 0.0;
  if (ch.kind == FieldKind::kGrid) {
    const float* d = ch.data.data();
    const NodeAddressing at = volume.addressing();
    g2 = maxSquaredNodeDifference(n, volume.ownZBegin(), volume.ownZEnd(), [&](int i, int j, int k) { return double(d[at(i, j, k)]); });
  } else {
    const AnalyticField f(volume, ch);
    g2 = maxSquaredNodeDifference(n, volume.ownZBegin(), volume.ownZEnd(), [&](int i, int j, int k) {
      const glm::dvec3 w = volume.origin + glm::dvec3(i, j, k) * volume.spacing;
      return f.eval(Vec3<double>::from(w));
    });
  }
  return std::sqrt(g2) / (hi - lo);
}

}  // namespace peakcast
