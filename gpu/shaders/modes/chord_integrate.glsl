// peakcast GLSL — `chord-integrate` (src/integrators/chord_integrate.h; preint `exact` too); the host compiles this file alone for the mode.
#include "mode_common.glsl"

// What the march loop (raycast.comp.glsl) evaluates for this mode.
#define PC_NEEDS_F0 1

// (S8) / §3.2: n midpoint samples of the chord, each of length ℓ/n, composited front to back
// carrying (α_seg, T_seg) (C4); one lighting factor at the segment midpoint. preint `exact`
// runs this too (I3).
SegmentResult pcIntegrate(Segment s) {
  int n = pcTfSampleCount(pcChordTexels(s.f0, s.f1));
  precise float subEll = s.ell / float(n);
  precise float invN = 1.0f / float(n);
  SegmentResult r = pcNoContribution();
  float T = 1.0f;
  for (int j = 0; j < n; ++j) {
    precise float sj = (float(j) + 0.5f) * invN;
    precise vec4 F = s.f0 + sj * (s.f1 - s.f0);
    TfSample smp = pcClassify(F);
    float a = pcSegmentAlpha(smp.kappa, subEll);
    if (a == 0.0f) continue;  // adds exactly nothing
    precise float w = T * a;
    r.alpha = r.alpha + w;
    r.color = r.color + smp.color * w;
    T = T * (1.0f - a);
    if (T == 0.0f) {  // opaque: α_seg is 1 exactly (§14.3)
      r.alpha = 1.0f;
      break;
    }
  }
  if (r.alpha == 0.0f) return r;  // zero-opacity no-op: no shading
  precise float tm = (s.t0 + s.t1) * 0.5f;
  precise vec4 um = (s.f0 + s.f1) * 0.5f;
  pcShadeSegment(r, tm, um);
  return r;
}
