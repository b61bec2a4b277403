// peakcast GLSL — the segment integrators (ALGORITHMS.md §2–§4, §8, §9), one function per
// mode as in src/integrators/, in the CPU float lane's order of operations.

struct Segment {
  float t0, t1, ell;
  bool last;        // the ray's last segment (C5: it owns its back endpoint)
  vec4 f0, f1;      // f(R(t0)), f(R(t1)) (only what the mode reads is evaluated)
  float tm1, t2;    // spline stencil: b_{i−1}, b_{i+2} or the linear ghosts' t
  vec4 fm1, f2;     // f(R(b_{i−1})), f(R(b_{i+2})) or the linear ghosts
};

struct SegmentResult {
  float alpha;
  vec3 color;       // premultiplied
  float tShade;
};

SegmentResult pcNoContribution() {
  SegmentResult r;
  r.alpha = 0.0f;
  r.color = vec3(0.0f);
  r.tShade = 0.0f;
  return r;
}

// RayContext::classify: one counted TF sample.
TfSample pcClassify(vec4 u) {
  gSamples += 1u;
  return pcEvalTf(u);
}

// RayContext::segmentAlpha: the scene's opacity law.
float pcSegmentAlpha(float kappa, float ell) {
  return pcLawAlpha(P.rules.x, P.rules.y, kappa, ell, P.law.x, P.law.y, P.law.z, gTexScale);
}

// RayContext::tfSampleCount: n = max(1, ⌈x⌉), capped at max_tf_samples (a cap hit is counted).
int pcTfSampleCount(float x) {
  double n = max(double(1), double(ceil(x)));
  if (!(n <= double(P.rules2.w))) {  // also catches NaN
    gCapHits += 1u;
    return P.rules2.w;
  }
  return int(n);
}

// ‖W ⊙ (f1 − f0)‖₂ / Δs summed axis by axis (chordSampleCount).
float pcChordTexels(vec4 f0, vec4 f1) {
  precise float sq = 0.0f;
  for (int m = 0; m < PC_M; ++m) {
    precise float d = P.tfRes[m] * (f1[m] - f0[m]);
    sq = sq + d * d;
  }
  precise float x = sqrt(sq) / P.law.w;
  return x;
}

// shadeSegment: one lighting factor at tShade for TF point u on a premultiplied result.
void pcShadeSegment(inout SegmentResult r, float tShade, vec4 u) {
  r.tShade = tShade;
#if PC_SHADING
  if (r.alpha == 0.0f) return;
  r.color = pcShadeScaled(pcPosition(tShade), u, r.color, r.alpha);
#endif
}

#if PC_MODE == PC_MODE_POSTCLASS
// (S4): tag point t1 (`back`) or the midpoint (`mid`); α = corr(a, ℓ), C = α·shade(c).
SegmentResult pcIntegrate(Segment s) {
  float tStar;
  vec4 u;
  if (P.rules.z == 0) {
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
#endif

#if PC_MODE == PC_MODE_PRECLASS
layout(binding = PC_UNIT_PRECLASS) uniform sampler3D uPreclass;

// §2 preclass: (â, p̂) interpolated from the node table (RGBA32F: a, a·c), α = corr(â, ℓ),
// C = p̂·α/â, shaded at R(t*).
SegmentResult pcIntegrate(Segment s) {
  precise float m = (s.t0 + s.t1) * 0.5f;
  float tStar = P.rules.z == 0 ? s.t1 : m;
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
#endif

#if PC_MODE == PC_MODE_PREINT
layout(binding = PC_UNIT_PREINT) uniform sampler2D uPreint;

// §3.3 table lookup: texel (j, i) holds entry (front s_i, back s_j) as (C, α); bilinear
// between nodes s_i = i/(W_pi − 1) through node-centred texture coordinates, or the nearest
// node; then α' = corr(α, ℓ) over the table's Δt, C' = C·α'/α, shaded at the midpoint.
SegmentResult pcIntegrate(Segment s) {
  float sf = s.f0.x, sb = s.f1.x;
  float W = P.preint.x;
  gSamples += 1u;  // the lookup is this segment's one TF sample
  vec4 e;
  if (P.rules3.w != 0) {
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
  float a = pcCorrOpacity(alpha, s.ell, P.preint.y);
  if (a == 0.0f) return r;
  r.alpha = a;
  r.color = e.rgb * (a / alpha);
  precise float tm = (s.t0 + s.t1) * 0.5f;
  precise float um = (sf + sb) * 0.5f;
  pcShadeSegment(r, tm, vec4(um, 0.0f, 0.0f, 0.0f));
  return r;
}
#endif

#if PC_MODE == PC_MODE_CHORD_INTEGRATE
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
#endif

#if PC_MODE == PC_MODE_PEAK_CHORD || PC_MODE == PC_MODE_PEAK_SPLINE
// peakStepping (§8, S10): n from the chord; s_j = j/n (`corrected`) or j·d_s with
// d_s = Δs/‖W ⊙ Δf‖ (`literal`, unless the cap widened it).
void pcPeakStepping(vec4 f0, vec4 f1, out int n, out float denom) {
  uint capsBefore = gCapHits;
  float x = pcChordTexels(f0, f1);
  n = pcTfSampleCount(x);
  denom = float(n);
  if (P.rules2.x != 0 && gCapHits == capsBefore && x > 0.0f) denom = x;
}

// peakComposite: ρ̄ = 0 → an exact no-op; otherwise t_ρ̄ = t0 + s_ρ̄·ℓ (S9), α = ρ̄ (`constant`)
// or corr(a, ℓ) (`corrected`), colour shaded at R(t_ρ̄).
SegmentResult pcPeakComposite(Segment s, float best, float kappaBest, float sBest, vec4 uBest, vec3 colorBest) {
  SegmentResult r = pcNoContribution();
  if (!(best > 0.0f)) return r;
  precise float tPeak = s.t0 + sBest * s.ell;
  r.alpha = P.rules.w == 0 ? best : pcSegmentAlpha(kappaBest, s.ell);
  if (r.alpha == 0.0f) return r;
  r.color = pcShade(tPeak, uBest, colorBest) * r.alpha;
  r.tShade = tPeak;
  return r;
}
#endif

#if PC_MODE == PC_MODE_PEAK_CHORD
// §8: the chord sample of largest reference opacity (strict '>': the first maximum wins) over
// s_j, j = 0..n−1 (C5), and s = 1 (f1 itself) on the ray's last segment.
SegmentResult pcIntegrate(Segment s) {
  int n;
  float denom;
  pcPeakStepping(s.f0, s.f1, n, denom);
  int jmax = s.last ? n : n - 1;
  float best = -1.0f, sBest = 0.0f, kappaBest = 0.0f;
  vec4 uBest = vec4(0.0f);
  vec3 colorBest = vec3(0.0f);
  for (int j = 0; j <= jmax; ++j) {
    precise float sj = j == n ? 1.0f : float(j) / denom;
    precise vec4 F = s.f0 + sj * (s.f1 - s.f0);
    if (j == n) F = s.f1;
    TfSample smp = pcClassify(F);
    float a = -pcExpm1(-smp.kappa);
    if (a > best) {
      best = a;
      sBest = sj;
      kappaBest = smp.kappa;
      colorBest = smp.color;
      uBest = F;
    }
  }
  return pcPeakComposite(s, best, kappaBest, sBest, uBest, colorBest);
}
#endif

#if PC_MODE == PC_MODE_PEAK_SPLINE
// §9: Hermite curve through f0, f1 with tangents m0 = κℓ(f1 − f−1)/(t1 − t−1),
// m1 = κℓ(f2 − f0)/(t2 − t0) (κ = 1 Catmull–Rom, 2 paper-literal), sampled as peak-chord,
// each sample clamped into [0,1]^M.
SegmentResult pcIntegrate(Segment s) {
  float kappa = P.rules2.y == 0 ? 1.0f : 2.0f;
  precise float w0 = kappa * s.ell / (s.t1 - s.tm1);
  precise float w1 = kappa * s.ell / (s.t2 - s.t0);
  precise vec4 m0 = w0 * (s.f1 - s.fm1);
  precise vec4 m1 = w1 * (s.f2 - s.f0);
  int n;
  float denom;
  if (P.rules2.z == 0) {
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
    precise float x = length / P.law.w;
    uint capsBefore = gCapHits;
    n = pcTfSampleCount(x);
    denom = float(n);
    if (P.rules2.x != 0 && gCapHits == capsBefore && x > 0.0f) denom = x;
  }
  int jmax = s.last ? n : n - 1;
  float best = -1.0f, sBest = 0.0f, kappaBest = 0.0f;
  vec4 uBest = vec4(0.0f);
  vec3 colorBest = vec3(0.0f);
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
    TfSample smp = pcClassify(F);
    float a = -pcExpm1(-smp.kappa);
    if (a > best) {
      best = a;
      sBest = sj;
      kappaBest = smp.kappa;
      colorBest = smp.color;
      uBest = F;
    }
  }
  return pcPeakComposite(s, best, kappaBest, sBest, uBest, colorBest);
}
#endif
