// peakcast GLSL — `peak-spline` (src/integrators/peak_spline.h); the host compiles this file alone for the mode.
#include "mode_common.glsl"
#include "peak_common.glsl"

// What the march loop (raycast.comp.glsl) evaluates for this mode.
#define PC_NEEDS_F0 1
#define PC_STENCIL 1  // f at b_{i−1}, b_{i+2} (or the linear ghosts)

// §9: Hermite curve through f0, f1 with tangents m0 = κℓ(f1 − f−1)/(t1 − t−1),
// m1 = κℓ(f2 − f0)/(t2 − t0) (κ = 1 Catmull–Rom, 2 paper-literal), sampled as peak-chord,
// each sample clamped into [0,1]^M.
SegmentResult pcIntegrate(Segment s) {
  float kappa = P.splinePaperTangents == 0 ? 1.0f : 2.0f;
  precise float w0 = kappa * s.ell / (s.t1 - s.tm1);
  precise float w1 = kappa * s.ell / (s.t2 - s.t0);
  precise vec4 m0 = w0 * (s.f1 - s.fm1);
  precise vec4 m1 = w1 * (s.f2 - s.f0);
  int n;
  float denom;
  if (P.splinePolygonLength == 0) {
    pcPeakStepping(s.f0, s.f1, n, denom);
  } else {
    // The Bézier control polygon f0, f0 + m0/3, f1 − m1/3, f1, its length in texels.
    vec4 p0 = s.f0;
    precise vec4 p1 = s.f0 + m0 / 3.0f;
    precise vec4 p2 = s.f1 - m1 / 3.0f;
    vec4 p3 = s.f1;
    precise float length = 0.0f;
    for (int k = 0; k < 3; ++k) {
      vec4 a = k == 0 ? p0 : (k == 1 ? p1 : p2);
      vec4 b = k == 0 ? p1 : (k == 1 ? p2 : p3);
      precise float sq = 0.0f;
      for (int m = 0; m < PC_M; ++m) {
        precise float d = P.tfRes[m] * (b[m] - a[m]);
        sq = sq + d * d;
      }
      length = length + sqrt(sq);
    }
    precise float x = length / P.ds;
    pcStepsForLength(x, n, denom);
  }
  int jmax = s.last ? n : n - 1;
  PeakBest best = pcNoPeak();
  for (int j = 0; j <= jmax; ++j) {
    precise float sj = j == n ? 1.0f : float(j) / denom;
    precise float s2 = sj * sj;
    precise float s3 = s2 * sj;
    precise float h00 = 2.0f * s3 - 3.0f * s2 + 1.0f;
    precise float h10 = s3 - 2.0f * s2 + sj;
    precise float h01 = -2.0f * s3 + 3.0f * s2;
    precise float h11 = s3 - s2;
    precise vec4 v = h00 * s.f0 + h10 * m0 + h01 * s.f1 + h11 * m1;
    vec4 F = vec4(0.0f);
    for (int m = 0; m < PC_M; ++m) F[m] = clamp(v[m], 0.0f, 1.0f);  // the curve can overshoot
    pcKeepFirstMax(best, sj, F);
  }
  return pcPeakComposite(s, best);
}
