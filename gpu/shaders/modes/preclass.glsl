// peakcast GLSL — `preclass` (src/integrators/preclass.h); the host compiles this file alone for the mode.
#include "mode_common.glsl"

layout(binding = PC_UNIT_PRECLASS) uniform sampler3D uPreclass;

// §2 preclass: (â, p̂) interpolated from the node table (RGBA32F: a, a·c), α = corr(â, ℓ),
// C = p̂·α/â, shaded at R(t*).
SegmentResult pcIntegrate(Segment s) {
  precise float m = (s.t0 + s.t1) * 0.5f;
  float tStar = P.tagMid == 0 ? s.t1 : m;
  vec3 p = pcPosition(tStar);
  vec3 x = pcNodeIndex(p, P.gridOrigin.xyz, P.gridInvSpacing.xyz, P.gridDims.xyz);
#ifdef PC_EXACT_TRILINEAR
  ivec3 i0 = min(ivec3(floor(x)), P.dims.xyz - ivec3(2));
  precise vec3 w = x - vec3(i0);
  precise vec4 c00 = texelFetch(uPreclass, i0, 0) + w.x * (texelFetch(uPreclass, i0 + ivec3(1, 0, 0), 0) - texelFetch(uPreclass, i0, 0));
  precise vec4 c10 = texelFetch(uPreclass, i0 + ivec3(0, 1, 0), 0) + w.x * (texelFetch(uPreclass, i0 + ivec3(1, 1, 0), 0) - texelFetch(uPreclass, i0 + ivec3(0, 1, 0), 0));
  precise vec4 c01 = texelFetch(uPreclass, i0 + ivec3(0, 0, 1), 0) + w.x * (texelFetch(uPreclass, i0 + ivec3(1, 0, 1), 0) - texelFetch(uPreclass, i0 + ivec3(0, 0, 1), 0));
  precise vec4 c11 = texelFetch(uPreclass, i0 + ivec3(0, 1, 1), 0) + w.x * (texelFetch(uPreclass, i0 + ivec3(1, 1, 1), 0) - texelFetch(uPreclass, i0 + ivec3(0, 1, 1), 0));
  precise vec4 c0 = c00 + w.y * (c10 - c00);
  precise vec4 c1 = c01 + w.y * (c11 - c01);
  precise vec4 q = c0 + w.z * (c1 - c0);
#else
  vec4 q = texture(uPreclass, pcNodeTexcoord(x, P.gridDims.xyz));
#endif
  gSamples += 1u;  // one classification (a table lookup) per segment
  SegmentResult r = pcNoContribution();
  float a = q.x;
  if (!(a > 0.0f)) return r;
  float kappa = a >= 1.0f ? pcInf() : -pcLog1p(-a);
  r.alpha = pcSegmentAlpha(kappa, s.ell);
  if (r.alpha == 0.0f) return r;
  vec3 color = vec3(q.y / a, q.z / a, q.w / a);
  vec3 shaded = color;
#if PC_SHADING
  shaded = pcShade(tStar, pcPoint(p), color);
#endif
  r.color = shaded * r.alpha;
  r.tShade = tStar;
  return r;
}
