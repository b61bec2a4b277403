// peakcast GLSL — `postclass` (src/integrators/postclass.h); the host compiles this file alone for the mode.
#include "mode_common.glsl"

// What the march loop (raycast.comp.glsl) evaluates for this mode.
#define PC_F1_AT_BACK_TAG_ONLY 1  // f(R(t1)) only for tag rule `back` (P.tagMid == 0)

// (S4): tag point t1 (`back`) or the midpoint (`mid`); α = corr(a, ℓ), C = α·shade(c).
SegmentResult pcIntegrate(Segment s) {
  float tStar;
  vec4 u;
  if (P.tagMid == 0) {
    tStar = s.t1;
    u = s.f1;
  } else {
    precise float m = (s.t0 + s.t1) * 0.5f;
    tStar = m;
    u = pcPoint(pcPosition(tStar));
  }
  TfSample smp = pcClassify(u);
  SegmentResult r = pcNoContribution();
  r.alpha = pcSegmentAlpha(smp.kappa, s.ell);
  if (r.alpha == 0.0f) return r;  // zero-opacity no-op (§1.5): no shading
  r.color = pcShade(tStar, u, smp.color) * r.alpha;
  r.tShade = tStar;
  return r;
}
