// peakcast GLSL — `peak-separable` (src/integrators/peak_separable.h); the host compiles this file alone for the mode.
#include "mode_common.glsl"

// What the march loop (raycast.comp.glsl) evaluates for this mode.
#define PC_NEEDS_F0 1

// §7 peak-separable (peak_separable.h): per channel m its sorted peaks, PcLobe records
// PC_SEP_FIRST_m .. + PC_SEP_COUNT_m (mean.x = v); the first peak of each channel on the
// segment (P_max = 1, exact detection), one bisection over the candidates (PC_BISECT_REFERENCE:
// until hi − lo ≤ 10⁻⁹ℓ, ≤ 60 halvings; else PC_BISECT_STEPS), linear refinement in the root's
// channel m*, the snapped point classified with constant opacity, shaded with ∇f^{m*}.
bool pcFirstPeak(int first, int n, float sf, float sb, bool last, out float v) {
  v = 0.0f;
  if (n == 0) return false;
  if (sf < sb) {
    int lo = 0, hi = n;  // lower_bound
    while (lo < hi) {
      int mid = (lo + hi) / 2;
      if (lobes[first + mid].mean.x < sf) lo = mid + 1;
      else hi = mid;
    }
    if (lo < n && pcPeakOnSegment(lobes[first + lo].mean.x, sf, sb, last)) {
      v = lobes[first + lo].mean.x;
      return true;
    }
  } else if (sf > sb) {
    int lo = 0, hi = n;  // upper_bound − 1
    while (lo < hi) {
      int mid = (lo + hi) / 2;
      if (!(sf < lobes[first + mid].mean.x)) lo = mid + 1;
      else hi = mid;
    }
    if (lo - 1 >= 0 && pcPeakOnSegment(lobes[first + lo - 1].mean.x, sf, sb, last)) {
      v = lobes[first + lo - 1].mean.x;
      return true;
    }
  }
  return false;
}

bool pcStraddles(float g0, float g1) { return g0 == 0.0f || g1 == 0.0f || ((g0 < 0.0f) != (g1 < 0.0f)); }

// RayContext::shadeAxis: the normal of axis m's channel under the TF-sensitivity rule.
vec3 pcShadeAxis(float t, vec4 u, vec3 color, int m) {
#if PC_SHADING && PC_NORMAL == PC_NORMAL_SELECT
  vec3 p = pcPosition(t);
  vec3 g = PC_SHADE_GRADIENT(0, p);
#if PC_NUM_SHADE > 1
  if (m == 1) g = PC_SHADE_GRADIENT(1, p);
#endif
#if PC_NUM_SHADE > 2
  if (m == 2) g = PC_SHADE_GRADIENT(2, p);
#endif
#if PC_NUM_SHADE > 3
  if (m == 3) g = PC_SHADE_GRADIENT(3, p);
#endif
  return pcLight(g, gDir, color, 1.0f);
#else
  return pcShade(t, u, color);
#endif
}

SegmentResult pcIntegrate(Segment s) {
  int firsts[4] = int[4](PC_SEP_FIRST_0, PC_SEP_FIRST_1, PC_SEP_FIRST_2, PC_SEP_FIRST_3);
  int counts[4] = int[4](PC_SEP_COUNT_0, PC_SEP_COUNT_1, PC_SEP_COUNT_2, PC_SEP_COUNT_3);
  bool isCand[4] = bool[4](false, false, false, false);
  vec4 v = vec4(0.0f);
  int nC = 0;
  int firstCand = -1;
  for (int m = 0; m < PC_M; ++m) {
    float vm;
    if (pcFirstPeak(firsts[m], counts[m], s.f0[m], s.f1[m], s.last, vm)) {
      isCand[m] = true;
      v[m] = vm;
      if (firstCand < 0) firstCand = m;
      ++nC;
    }
  }
  SegmentResult r = pcNoContribution();
  float T = 1.0f;
  bool any = false;
  if (nC > 0) {
    int mStar = -1;
    float tPeak = s.t0;
    for (int m = 0; m < PC_M && mStar < 0; ++m)
      if (isCand[m] && s.f0[m] == v[m]) mStar = m;  // closed front (C5): the root is t0
    vec4 up;
    if (mStar >= 0) {
      up = s.f0;
    } else {
      float lo = s.t0, hi = s.t1;
      vec4 flo = s.f0, fhi = s.f1;
      bool reference = PC_BISECT_REFERENCE != 0;
      int K = reference ? 60 : PC_BISECT_STEPS;
      float tol = 1e-9f * s.ell;
      for (int it = 0; it < K; ++it) {
        if (reference && hi - lo <= tol) break;
        gSolverIterations += 1u;
        precise float c = (lo + hi) * 0.5f;
        vec4 fc = pcPoint(pcPosition(c));
        bool left = false;
        for (int m = 0; m < PC_M && !left; ++m) left = isCand[m] && pcStraddles(flo[m] - v[m], fc[m] - v[m]);
        if (left) {
          hi = c;
          fhi = fc;
        } else {
          lo = c;
          flo = fc;
        }
      }
      for (int m = 0; m < PC_M && mStar < 0; ++m)
        if (isCand[m] && pcStraddles(flo[m] - v[m], fhi[m] - v[m])) mStar = m;
      if (mStar < 0) mStar = firstCand;
      float den = fhi[mStar] - flo[mStar];
      precise float tMid = (lo + hi) * 0.5f;
      precise float tLin = lo + (v[mStar] - flo[mStar]) / den * (hi - lo);
      tPeak = clamp(den == 0.0f ? tMid : tLin, lo, hi);
      up = pcPoint(pcPosition(tPeak));
    }
    up[mStar] = v[mStar];  // snapped (§7)
    TfSample smp = pcClassify(up);
    float rho = -pcExpm1(-smp.kappa);
    float a = P.peakCorrected == 0 ? rho : pcSegmentAlpha(smp.kappa, s.ell);
    if (a > 0.0f) {
      r.color = pcShadeAxis(tPeak, up, smp.color, mStar) * a;
      r.alpha = a;
      r.tShade = tPeak;
      T = 1.0f - a;
      any = true;
    }
  }
  TfSample smp = pcClassify(s.f1);
  float ar = pcSegmentAlpha(smp.kappa, s.ell);
  if (ar == 0.0f) return r;
  if (!any) {
    r.alpha = ar;
    r.color = pcShade(s.t1, s.f1, smp.color) * ar;
    r.tShade = s.t1;
    return r;
  }
  r.color = r.color + (pcShade(s.t1, s.f1, smp.color) * ar) * T;
  r.alpha = r.alpha + T * ar;
  T = T * (1.0f - ar);
  if (T == 0.0f) r.alpha = 1.0f;
  return r;
}
