// peakcast GLSL — the segment integrators (docs/algorithms.md §2–§4, §8, §9), one function per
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

#if PC_MODE >= PC_MODE_PEAK_CHORD
// peakStepping (§8, S10): n from the chord; s_j = j/n (`corrected`) or j·d_s with
// d_s = Δs/‖W ⊙ Δf‖ (`literal`, unless the cap widened it).
void pcStepsForLength(float x, out int n, out float denom) {
  uint capsBefore = gCapHits;
  n = pcTfSampleCount(x);
  denom = float(n);
  if (P.rules2.x != 0 && gCapHits == capsBefore && x > 0.0f) denom = x;
}

void pcPeakStepping(vec4 f0, vec4 f1, out int n, out float denom) { pcStepsForLength(pcChordTexels(f0, f1), n, denom); }

// The running first maximum of the reference opacity a over a segment's TF-space samples.
struct PeakBest {
  float rho, s, kappa;
  vec4 u;
  vec3 color;
};

PeakBest pcNoPeak() { return PeakBest(-1.0f, 0.0f, 0.0f, vec4(0.0f), vec3(0.0f)); }

// Classifies F (at s along the segment) and keeps it if its a beats the best so far (strict
// '>': the first maximum wins, as peakChordIntegrate does).
void pcKeepFirstMax(inout PeakBest b, float sj, vec4 F) {
  TfSample smp = pcClassify(F);
  float a = -pcExpm1(-smp.kappa);
  if (a > b.rho) b = PeakBest(a, sj, smp.kappa, F, smp.color);
}

// peakComposite: ρ̄ = 0 → an exact no-op; otherwise t_ρ̄ = t0 + s_ρ̄·ℓ (S9), α = ρ̄ (`constant`)
// or corr(a, ℓ) (`corrected`), colour shaded at R(t_ρ̄).
SegmentResult pcPeakComposite(Segment s, PeakBest b) {
  SegmentResult r = pcNoContribution();
  if (!(b.rho > 0.0f)) return r;
  precise float tPeak = s.t0 + b.s * s.ell;
  r.alpha = P.rules.w == 0 ? b.rho : pcSegmentAlpha(b.kappa, s.ell);
  if (r.alpha == 0.0f) return r;
  r.color = pcShade(tPeak, b.u, b.color) * r.alpha;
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
  PeakBest best = pcNoPeak();
  for (int j = 0; j <= jmax; ++j) {
    precise float sj = j == n ? 1.0f : float(j) / denom;
    precise vec4 F = s.f0 + sj * (s.f1 - s.f0);
    if (j == n) F = s.f1;
    pcKeepFirstMax(best, sj, F);
  }
  return pcPeakComposite(s, best);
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
#endif

#if PC_MODE == PC_MODE_PEAK_DDA || PC_MODE == PC_MODE_PEAK_WU || PC_MODE == PC_MODE_PEAK_SLAB
// §10 scanline modes (peak_scanline.h): the nearest texels of the TF texture (uTf<d>[0],
// PC_TF_TEXDIMS = d) between the endpoints' texels, p = min(⌊uW⌋, W − 1); Δ = p1 − p0,
// N = max|Δ_m|, steps j = 0..N−1 (C5) or 0..N on the ray's last segment. Per step and axis the
// offsets [lo, hi] — dda ⌊(2j|Δ| + N)/(2N)⌋; wu ⌊j|Δ|/N⌋ (+1 with a remainder); slab
// ⌊(|Δ|(2j−1) + N)/(2N)⌋ (0 at j = 0) to ⌈(|Δ|(2j+1) − N)/(2N)⌉ — visited as a product with
// axis 0 most significant; strict '>' keeps the first maximum.
// ⌊a/b⌋ and ⌈a/b⌉ for b > 0 (scan_detail in peak_scanline.h), written with non-negative
// operands only: GLSL leaves % of a negative operand undefined.
int pcFloorDiv(int a, int b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}
int pcCeilDiv(int a, int b) {
  return a >= 0 ? (a + b - 1) / b : -((-a) / b);
}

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
#if PC_MODE == PC_MODE_PEAK_DDA
      lo[m] = pcFloorDiv(2 * j * a + N, 2 * N);
      hi[m] = lo[m];
#elif PC_MODE == PC_MODE_PEAK_WU
      lo[m] = pcFloorDiv(j * a, N);
      hi[m] = (j * a) % N != 0 ? lo[m] + 1 : lo[m];
#else
      lo[m] = j == 0 ? 0 : pcFloorDiv(a * (2 * j - 1) + N, 2 * N);
      hi[m] = max(lo[m], pcCeilDiv(a * (2 * j + 1) - N, 2 * N));
#endif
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
#endif

#if PC_MODE == PC_MODE_PREINT_BOX
// §5 preint-box (preint_box.h): the mean κ and κ·c over the segment's TF-space box from
// summed-area tables, evaluated in double from double tables (PreintBox::Tables, uploaded as
// they are: float tables would cancel in the four-term differences). Layout of `boxData`:
// sat[c] ((W0+1)(W1+1) each, c = κ, κr, κg, κb), rows[c] (W1·(W0+1)), cols[c] (W0·(W1+1)),
// texel[c] (W0·W1).
layout(std430, binding = PC_BINDING_DOUBLES) readonly buffer PcDoubleBuffer { double boxData[]; };

const double kMinBoxWidth = 1e-9lf;  // ε_box of §5 (PreintBox::kMinBoxWidth)

int pcBoxSatBase(int c) { return c * (P.tile.z + 1) * (P.tile.w + 1); }
int pcBoxRowsBase(int c) { return 4 * (P.tile.z + 1) * (P.tile.w + 1) + c * P.tile.w * (P.tile.z + 1); }
int pcBoxColsBase(int c) { return pcBoxRowsBase(4) + c * P.tile.z * (P.tile.w + 1); }
int pcBoxTexelBase(int c) { return pcBoxColsBase(4) + c * P.tile.z * P.tile.w; }

// Linear interpolation of a prefix-sum array of W + 1 entries at coordinate x·W.
double pcBoxPrefix(int base, int W, double x) {
  double g = clamp(x, 0.0lf, 1.0lf) * double(W);
  int k = min(int(g), W - 1);
  return boxData[base + k] + (g - double(k)) * (boxData[base + k + 1] - boxData[base + k]);
}

// S(x, y): bilinear interpolation of the SAT at (x W0, y W1).
double pcBoxSat(int c, double x, double y) {
  int w0 = P.tile.z, w1 = P.tile.w;
  double gx = clamp(x, 0.0lf, 1.0lf) * double(w0), gy = clamp(y, 0.0lf, 1.0lf) * double(w1);
  int i = min(int(gx), w0 - 1), j = min(int(gy), w1 - 1);
  double wx = gx - double(i), wy = gy - double(j);
  int b = pcBoxSatBase(c), s = w0 + 1;
  double a = boxData[b + j * s + i] + wx * (boxData[b + j * s + i + 1] - boxData[b + j * s + i]);
  double e = boxData[b + (j + 1) * s + i] + wx * (boxData[b + (j + 1) * s + i + 1] - boxData[b + (j + 1) * s + i]);
  return a + wy * (e - a);
}

SegmentResult pcIntegrate(Segment s) {
  int w0 = P.tile.z, w1 = P.tile.w;
  double x0 = min(double(s.f0.x), double(s.f1.x)), x1 = max(double(s.f0.x), double(s.f1.x));
  double y0 = min(double(s.f0.y), double(s.f1.y)), y1 = max(double(s.f0.y), double(s.f1.y));
  int i0 = min(int(x0 * double(w0)), w0 - 1), i1 = min(int(x1 * double(w0)), w0 - 1);
  int j0 = min(int(y0 * double(w1)), w1 - 1), j1 = min(int(y1 * double(w1)), w1 - 1);
  bool wideX = x1 - x0 > kMinBoxWidth && i0 != i1;
  bool wideY = y1 - y0 > kMinBoxWidth && j0 != j1;
  double mean[4];
  for (int c = 0; c < 4; ++c) {
    if (wideX && wideY) {
      double S = pcBoxSat(c, x1, y1) - pcBoxSat(c, x0, y1) - pcBoxSat(c, x1, y0) + pcBoxSat(c, x0, y0);
      mean[c] = S / ((x1 - x0) * (y1 - y0));
    } else if (wideX) {
      int row = pcBoxRowsBase(c) + j0 * (w0 + 1);
      mean[c] = (pcBoxPrefix(row, w0, x1) - pcBoxPrefix(row, w0, x0)) / (x1 - x0);
    } else if (wideY) {
      int col = pcBoxColsBase(c) + i0 * (w1 + 1);
      mean[c] = (pcBoxPrefix(col, w1, y1) - pcBoxPrefix(col, w1, y0)) / (y1 - y0);
    } else {
      mean[c] = boxData[pcBoxTexelBase(c) + j0 * w0 + i0];
    }
  }
  gSamples += 1u;  // one box lookup per segment
  SegmentResult r = pcNoContribution();
  if (!(mean[0] > 0.0lf)) return r;
  r.alpha = pcSegmentAlpha(float(mean[0]), s.ell);  // α = 1 − exp(−τ̄ℓ)
  if (r.alpha == 0.0f) return r;
  r.color = vec3(float(mean[1] / mean[0]), float(mean[2] / mean[0]), float(mean[3] / mean[0])) * r.alpha;
  precise float tm = (s.t0 + s.t1) * 0.5f;
  precise vec4 um = (s.f0 + s.f1) * 0.5f;
  pcShadeSegment(r, tm, vec4(um.x, um.y, 0.0f, 0.0f));
  return r;
}
#endif

#if PC_MODE == PC_MODE_PEAK1D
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
    if (reference && it > 0 && abs(c - cOld) <= tol) break;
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
      if (P.rules.w != 0) a = pcSegmentAlpha(-pcLog1p(-a), s.ell);
      c = p.colorHeight.rgb;
    } else {
      TfSample smp = pcClassify(u);
      float rho = -pcExpm1(-smp.kappa);
      a = P.rules.w != 0 ? pcSegmentAlpha(smp.kappa, s.ell) : rho;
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
#endif

#if PC_MODE == PC_MODE_PEAK_SEPARABLE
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
    float a = P.rules.w == 0 ? rho : pcSegmentAlpha(smp.kappa, s.ell);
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
#endif
