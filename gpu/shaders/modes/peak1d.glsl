// peakcast GLSL — `peak1d` (src/integrators/peak1d.h); the host compiles this file alone for the mode.
#include "mode_common.glsl"

// What the march loop (raycast.comp.glsl) evaluates for this mode.
#define PC_NEEDS_F0 1

// §6 peak1d (peak1d.h, tf/peak_table.h): the sorted peaks are PcLobe records from
// PC_PEAK_FIRST on (mean.x = v, mean.y = 1 for a Dirac, mean.z = a_iso, colorHeight.rgb =
// c_iso); PC_PEAK_COUNT of them, at most PC_PEAK_MAX per segment. Detection exact (binary
// search, PC_PEAK_TABLE 0) or Knoll's table (`peakTable`, W_p = PC_PEAK_TABLE_RES, candidates
// verified by the exact half-open rule); solver `reference` (Illinois, PC_PEAK_REFERENCE 1) or
// `gpu` (PC_PEAK_ITERATIONS plain regula falsi steps).
layout(std430, binding = PC_BINDING_INTS) readonly buffer PcIntBuffer { int peakTable[]; };

float pcPeakValue(int i) { return lobes[PC_PEAK_FIRST + i].mean.x; }

int pcDetectPeaks(float sf, float sb, bool last, inout int idx[4]) {
  int count = 0;
#if PC_PEAK_TABLE
  int W = PC_PEAK_TABLE_RES;
  double gi = double(sf) * double(W), gj = double(sb) * double(W);  // peakBin
  int i = !(gi > 0.0lf) ? 0 : (gi >= double(W - 1) ? W - 1 : int(gi));
  int j = !(gj > 0.0lf) ? 0 : (gj >= double(W - 1) ? W - 1 : int(gj));
  int e = (i * W + j) * PC_PEAK_MAX;
  for (int k = 0; k < PC_PEAK_MAX && peakTable[e + k] >= 0; ++k)
    if (pcPeakOnSegment(pcPeakValue(peakTable[e + k]), sf, sb, last)) idx[count++] = peakTable[e + k];
  if (i == j && sf > sb)  // a diagonal entry is stored ascending: ray order descends
    for (int a = 0, b = count - 1; a < b; ++a, --b) {
      int t = idx[a];
      idx[a] = idx[b];
      idx[b] = t;
    }
#else
  int n = PC_PEAK_COUNT;
  if (sf < sb) {
    int lo = 0, hi = n;  // lower_bound: the first v ≥ s_f
    while (lo < hi) {
      int mid = (lo + hi) / 2;
      if (pcPeakValue(mid) < sf) lo = mid + 1;
      else hi = mid;
    }
    for (int i = lo; i < n && count < PC_PEAK_MAX; ++i) {
      if (!pcPeakOnSegment(pcPeakValue(i), sf, sb, last)) break;
      idx[count++] = i;
    }
  } else if (sf > sb) {
    int lo = 0, hi = n;  // upper_bound: the first v > s_f, then walk down
    while (lo < hi) {
      int mid = (lo + hi) / 2;
      if (!(sf < pcPeakValue(mid))) lo = mid + 1;
      else hi = mid;
    }
    for (int i = lo - 1; i >= 0 && count < PC_PEAK_MAX; --i) {
      if (!pcPeakOnSegment(pcPeakValue(i), sf, sb, last)) break;
      idx[count++] = i;
    }
  }
#endif
  return count;
}

// §6.3 (Peak1d::solve): bracketed regula falsi for f(R(t)) = v from g0, g1 of opposite signs.
float pcSolvePeak(float v, float t0, float g0, float t1, float g1, float ell) {
  if (g0 == 0.0f) return t0;
  if (g1 == 0.0f) return t1;
  bool reference = PC_PEAK_REFERENCE != 0;
  int K = reference ? 64 : PC_PEAK_ITERATIONS;
  float tol = 1e-9f * ell;
  float lo = t0, glo = g0, hi = t1, ghi = g1;
  float c = hi;
  int kept = 0;
  for (int it = 0; it < K; ++it) {
    gSolverIterations += 1u;
    float cOld = c;
    precise float cn = hi - ghi * (hi - lo) / (ghi - glo);
    c = clamp(cn, lo, hi);
    float gc = pcPoint(pcPosition(c)).x - v;
    if (gc == 0.0f) return c;
    if ((gc < 0.0f) == (glo < 0.0f)) {
      lo = c;
      glo = gc;
      if (reference && kept == 1) ghi = ghi * 0.5f;  // hi retained twice: Illinois
      kept = 1;
    } else {
      hi = c;
      ghi = gc;
      if (reference && kept == -1) glo = glo * 0.5f;
      kept = -1;
    }
    if (reference && abs(c - cOld) <= tol) break;  // from the first iteration (c starts at t1)
  }
  return c;
}

// §6.4 with C4's (α, T) pair: the peak samples in ray order, then the regular `back` sample.
SegmentResult pcIntegrate(Segment s) {
  float sf = s.f0.x, sb = s.f1.x;
  int idx[4] = int[4](0, 0, 0, 0);
  int n = PC_PEAK_COUNT > 0 ? pcDetectPeaks(sf, sb, s.last, idx) : 0;
  SegmentResult r = pcNoContribution();
  float T = 1.0f;
  bool any = false;
  float tPrev = s.t0, fPrev = sf;
  for (int k = 0; k < n; ++k) {
    PcLobe p = lobes[PC_PEAK_FIRST + idx[k]];
    float v = p.mean.x;
    float t = pcSolvePeak(v, tPrev, fPrev - v, s.t1, sb - v, s.ell);
    tPrev = t;
    fPrev = v;
    vec4 u = vec4(v, 0.0f, 0.0f, 0.0f);
    float a;
    vec3 c;
    if (p.mean.y != 0.0f) {  // a Dirac
      a = p.mean.z;
      if (P.peakCorrected != 0) a = pcSegmentAlpha(-pcLog1p(-a), s.ell);
      c = p.colorHeight.rgb;
    } else {
      TfSample smp = pcClassify(u);
      float rho = -pcExpm1(-smp.kappa);
      a = P.peakCorrected != 0 ? pcSegmentAlpha(smp.kappa, s.ell) : rho;
      c = smp.color;
    }
    if (a == 0.0f) continue;  // zero-opacity no-op: no shading
    vec3 premul = pcShade(t, u, c) * a;
    r.color = r.color + premul * T;
    r.alpha = r.alpha + T * a;
    T = T * (1.0f - a);
    if (!any) r.tShade = t;
    any = true;
  }
#if PC_PEAK_REPLACES
  if (n > 0) {
    if (T == 0.0f) r.alpha = 1.0f;
    return r;
  }
#endif
  TfSample smp = pcClassify(s.f1);
  float ar = pcSegmentAlpha(smp.kappa, s.ell);
  if (ar == 0.0f) return r;
  if (!any) {  // a single sample: returned unchanged (C4, I11)
    r.alpha = ar;
    r.color = pcShade(s.t1, s.f1, smp.color) * ar;
    r.tShade = s.t1;
    return r;
  }
  vec3 premul = pcShade(s.t1, s.f1, smp.color) * ar;
  r.color = r.color + premul * T;
  r.alpha = r.alpha + T * ar;
  T = T * (1.0f - ar);
  if (T == 0.0f) r.alpha = 1.0f;
  return r;
}
