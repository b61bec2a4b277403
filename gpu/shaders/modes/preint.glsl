// peakcast GLSL — `preint` (src/integrators/preint.h); the host compiles this file alone for the mode.
#include "mode_common.glsl"

// What the march loop (raycast.comp.glsl) evaluates for this mode.
#define PC_NEEDS_F0 1

layout(binding = PC_UNIT_PREINT) uniform sampler2D uPreint;

// §3.3 table lookup: texel (j, i) holds entry (front s_i, back s_j) as (C, α); bilinear
// between nodes s_i = i/(W_pi − 1) through node-centred texture coordinates, or the nearest
// node; then α' = corr(α, ℓ) over the table's Δt, C' = C·α'/α, shaded at the midpoint.
SegmentResult pcIntegrate(Segment s) {
  float sf = s.f0.x, sb = s.f1.x;
  float W = P.preintRes;
  gSamples += 1u;  // the lookup is this segment's one TF sample
  vec4 e;
  if (P.preintNearest != 0) {
    int Wi = int(W);
    int i = clamp(int(floor(sf * (W - 1.0f) + 0.5f)), 0, Wi - 1);
    int j = clamp(int(floor(sb * (W - 1.0f) + 0.5f)), 0, Wi - 1);
    e = texelFetch(uPreint, ivec2(j, i), 0);
  } else {
    e = texture(uPreint, vec2(pcTableTexcoord(sb, W), pcTableTexcoord(sf, W)));
  }
  SegmentResult r = pcNoContribution();
  float alpha = min(1.0f, e.a);
  if (alpha == 0.0f) return r;  // zero-opacity no-op (§1.5)
  float a = pcCorrOpacity(alpha, s.ell, P.preintDt);
  if (a == 0.0f) return r;
  r.alpha = a;
  r.color = e.rgb * (a / alpha);
  precise float tm = (s.t0 + s.t1) * 0.5f;
  precise float um = (sf + sb) * 0.5f;
  pcShadeSegment(r, tm, vec4(um, 0.0f, 0.0f, 0.0f));
  return r;
}
