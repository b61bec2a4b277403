// peakcast GLSL — the scanline peak modes (src/integrators/peak_scanline.h): each variant's file
// includes this, then defines pcScanOffsets (its per-step texel offsets).
#include "mode_common.glsl"
#include "peak_common.glsl"

// What the march loop (raycast.comp.glsl) evaluates for these modes.
#define PC_NEEDS_F0 1

// §10 scanline modes (peak_scanline.h): the nearest texels of the TF texture (uTf<d>[0],
// PC_TF_TEXDIMS = d) between the endpoints' texels, p = min(⌊uW⌋, W − 1); Δ = p1 − p0,
// N = max|Δ_m|, steps j = 0..N−1 (C5) or 0..N on the ray's last segment. Per step and axis the
// variant's offsets [lo, hi] (pcScanOffsets) are visited as a product with axis 0 most
// significant; strict '>' keeps the first maximum.
// ⌊a/b⌋ and ⌈a/b⌉ for b > 0 (scan_detail in peak_scanline.h), written with non-negative
// operands only: GLSL leaves % of a negative operand undefined.
int pcFloorDiv(int a, int b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}
int pcCeilDiv(int a, int b) {
  return a >= 0 ? (a + b - 1) / b : -((-a) / b);
}

// Per step j of N and axis of |Δ| = a: the texels [lo, hi] visited (the mode's file defines it).
void pcScanOffsets(int j, int a, int N, out int lo, out int hi);

vec4 pcTfTexel(ivec3 q) {
#if PC_TF_TEXDIMS == 1
  return texelFetch(uTf1[0], q.x, 0);
#elif PC_TF_TEXDIMS == 2
  return texelFetch(uTf2[0], q.xy, 0);
#else
  return texelFetch(uTf3[0], q, 0);
#endif
}

SegmentResult pcIntegrate(Segment s) {
  ivec3 W = ivec3(1);
  ivec3 p0 = ivec3(0), ad = ivec3(0), sg = ivec3(1);
  int N = 0;
  for (int m = 0; m < PC_M; ++m) {
    W[m] = int(P.tfRes[m]);
    p0[m] = max(min(int(floor(s.f0[m] * float(W[m]))), W[m] - 1), 0);
    int p1 = max(min(int(floor(s.f1[m] * float(W[m]))), W[m] - 1), 0);
    int d = p1 - p0[m];
    ad[m] = abs(d);
    sg[m] = d < 0 ? -1 : 1;
    N = max(N, ad[m]);
  }
  int jmax = s.last ? N : max(N - 1, 0);
  float best = -1.0f, kappaBest = 0.0f;
  vec3 colorBest = vec3(0.0f);
  int jBest = 0;
  ivec3 texelBest = ivec3(0);
  bool extinction = PC_TF_EXTINCTION != 0;
  for (int j = 0; j <= jmax; ++j) {
    ivec3 lo = ivec3(0), hi = ivec3(0);
    for (int m = 0; m < PC_M; ++m) {
      if (N == 0) continue;
      int a = ad[m];
      pcScanOffsets(j, a, N, lo[m], hi[m]);
    }
    for (int o0 = lo.x; o0 <= hi.x; ++o0)
      for (int o1 = lo.y; o1 <= hi.y; ++o1)
        for (int o2 = lo.z; o2 <= hi.z; ++o2) {
          ivec3 q = p0 + sg * ivec3(o0, o1, o2);
          gSamples += 1u;  // each texel visit is one TF sample
          vec4 t = pcTfTexel(q);
          float x = t.a;
          float kappa = pcKappaFromAlpha(x, extinction ? 1 : 0, pcInf());
          float a = -pcExpm1(-kappa);
          if (a > best) {
            best = a;
            kappaBest = kappa;
            colorBest = x > 0.0f ? vec3(t.r / x, t.g / x, t.b / x) : vec3(0.0f);
            jBest = j;
            texelBest = q;
          }
        }
  }
  vec4 u = vec4(0.0f);
  for (int m = 0; m < PC_M; ++m) u[m] = (float(texelBest[m]) + 0.5f) / float(W[m]);
  float sBest = N == 0 ? 0.0f : float(jBest) / float(N);
  return pcPeakComposite(s, PeakBest(best, sBest, kappaBest, u, colorBest));
}
