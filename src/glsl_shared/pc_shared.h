// peakcast — the structs and pure functions the GLSL ray caster and its C++ host share
// (STYLE.md: OSPRay's *Shared.h idea). This file is valid GLSL 4.50 and valid C++20 against
// GLM: the host expands it into the shaders itself, and C++ includes it after
// src/glsl_shared/pc_prelude.h, which maps the GLSL names onto GLM. The C++ side static_asserts
// every std430 size and offset (gpu/host/layout_check.h).
//
// Rules for code in here: only GLSL types (float, double, int, uint, vecN, dvecN, ivecN);
// every literal exactly representable in float (C++ double arithmetic on such literals then
// matches GLSL's float literals converted to double); no arrays as parameters; output
// parameters through PC_OUT/PC_INOUT.
#ifndef PEAKCAST_GPU_PC_SHARED_H
#define PEAKCAST_GPU_PC_SHARED_H

#ifdef __cplusplus
#include "pc_prelude.h"
#else
#define PC_FN
#define PC_OUT(T) out T
#define PC_INOUT(T) inout T
#define PC_NAMESPACE_BEGIN
#define PC_NAMESPACE_END
#endif

PC_NAMESPACE_BEGIN

// ---- identifiers shared by host and shader ------------------------------------------------

// Opacity laws (render.opacity_law, src/core/opacity.h) and corrections (§1.5).
#define PC_LAW_NATIVE 0
#define PC_LAW_VTK 1
#define PC_LAW_OSPRAY 2
#define PC_LAW_VOREEN 3
#define PC_LAW_INVIWO 4
#define PC_CORR_EXACT 0
#define PC_CORR_POW 1
#define PC_CORR_NONE 2

// Field kinds of a channel slot (peakcast::FieldKind).
#define PC_FIELD_GRID 0
#define PC_FIELD_MARSCHNER_LOBB 1
#define PC_FIELD_RAMP 2
#define PC_FIELD_SPHERE 3

// TF-space axis kinds (peakcast::TfAxisKind).
#define PC_AXIS_CHANNEL 0
#define PC_AXIS_GRADIENT 1
#define PC_AXIS_INVERSE_GRADIENT 2

// Shading normal rules (§11.2): a fixed channel, the TF-sensitivity choice among the axes'
// channels, the gradient of the classified opacity, or the average of per-channel shading.
#define PC_NORMAL_CHANNEL 0
#define PC_NORMAL_SELECT 1
#define PC_NORMAL_TF_GRADIENT 2
#define PC_NORMAL_AVERAGE 3

#define PC_MAX_DIMS 4        // kMaxTfDims
#define PC_MAX_CHANNELS 6    // channel slots (3-D textures or analytic fields) one scene may bind
#define PC_MAX_TF_TEXTURES 4 // TF textures per dimension (a product has at most 4 factors)

// Texture units. Every sampler of a program has its own unit (GL forbids two sampler types on
// one unit), so the layout is fixed: channels, then 1-D/2-D/3-D TF textures, then tables.
#define PC_UNIT_CHANNEL0 0
#define PC_UNIT_TF1D0 6
#define PC_UNIT_TF2D0 10
#define PC_UNIT_TF3D0 14
#define PC_UNIT_PREINT 18
#define PC_UNIT_PRECLASS 19

// Pixel flags (PcPixel::flags).
#define PC_PIXEL_HIT 1u
#define PC_PIXEL_TERMINATED_EARLY 2u

// SSBO bindings.
#define PC_BINDING_PARAMS 0
#define PC_BINDING_PIXELS 1
#define PC_BINDING_LOBES 2
#define PC_BINDING_DOUBLES 3  // preint-box's summed-area tables, in double as on the CPU
#define PC_BINDING_INTS 4     // peak1d's Knoll table (peak indices, −1 for none)
#define PC_BINDING_PROBE 5    // GPU probe (PC_PROBE): PcProbeHeader, then PcProbeSegment records

// Probe record flags (PcProbeSegment::counts.w).
#define PC_PROBE_LAST 1
#define PC_PROBE_STENCIL 2
#define PC_PROBE_CAPPED 4

// ---- std430 structs -------------------------------------------------------------------------

/// The camera of §1.4 / C1 in double: the basis as Camera::basis() computes it on the host.
struct PcCamera {
  dvec4 eye;      ///< xyz: eye (pinhole) or image-plane centre (orthographic)
  dvec4 right;    ///< xyz: e_r
  dvec4 up;       ///< xyz: e_u
  dvec4 forward;  ///< xyz: e_f
  dvec4 frame;    ///< x: tan(φ/2) (pinhole) or h_y (orthographic), y: P_x/P_y, z: 1 = orthographic
  ivec4 size;     ///< x: P_x, y: P_y
  ivec4 pad0;
};

/// One channel slot: a 3-D texture (grid) or an analytic field (§12.4, C6), in float as the
/// CPU float lane rounds its doubles.
struct PcChannel {
  vec4 lo;         ///< xyz: box lo (analytic fields)
  vec4 extent;     ///< xyz: hi − lo of the box (Marschner–Lobb; C6 divides by it)
  vec4 ramp;       ///< xyz: gradient A, w: ramp minimum over the box corners
  vec4 sphere;     ///< xyz: centre, w: 1/R_max
  vec4 ml;         ///< x: 2π f_M, y: π/2, z: α, w: 2(1 + α)
  vec4 misc;       ///< x: 1/(ramp range)
  ivec4 info;      ///< x: PC_FIELD_*, y: texture unit offset, z: permute (y, z, x)
};

/// One TF-space axis (§1.2, §11.3).
struct PcAxis {
  ivec4 info;  ///< x: channel slot, y: PC_AXIS_*, z: reuse the previous derived axis' g
  vec4 norm;   ///< x: lo, y: 1/(hi − lo) (0 when hi = lo), z: base 1/(hi − lo) of a derived axis
};

/// A shading channel: the channel slot whose central-difference gradient gives a normal, and
/// the range that normalises it (§11.2).
struct PcShadeChannel {
  ivec4 info;  ///< x: channel slot
  vec4 norm;   ///< x: 1/(hi − lo) of the value range (0 when hi = lo), y: δ_m = 1/W_m
};

/// Everything a dispatch reads besides textures and TF parameters.
struct PcParams {
  PcCamera camera;
  dvec4 boxLo;      ///< xyz: volume box, double (§1.4 clipping)
  dvec4 boxHi;
  dvec4 march;      ///< x: Δt, y: dt_ref, z: Δs, w: ε_ert
  dvec4 texExtent;  ///< xyz: N ⊙ h (the voreen/inviwo laws' texture space)
  vec4 gridOrigin;      ///< xyz (float, as GridView's doubles rounded by the float lane)
  vec4 gridInvSpacing;  ///< xyz
  vec4 gridSpacing;     ///< xyz: h (gradient steps)
  vec4 gridBoxLo;       ///< xyz: box in float (gradient clamps)
  vec4 gridBoxHi;
  vec4 gridDims;        ///< xyz: N as float
  vec4 tfRes;           ///< W_m per axis as float (§1.3, Δs → TF-space steps)
  vec4 background;      ///< rgb: B
  // Named scalars in groups of four, each group on a 16-byte boundary (std430 lays four
  // scalars out as one vec4; pc_layout.h checks every offset).
  float dtRef;               ///< dt_ref (float)
  float vtkUnitDistance;     ///< render.vtk_unit_distance
  float osprayDensityScale;  ///< render.ospray_density_scale
  float ds;                  ///< Δs (float)
  vec4 shading;              ///< x: k_a, y: k_d, z: k_s, w: shininess
  float preintRes;           ///< W_pi, the preint table's resolution
  float preintDt;            ///< Δt the preint table was built for
  float pad0, pad1;
  float ert;                 ///< ε_ert (float)
  float pad2, pad3, pad4;
  ivec4 image;               ///< x, y: image size; z, w: this dispatch's pixel offset
  int opacityLaw;            ///< PC_LAW_*
  int correction;            ///< PC_CORR_*
  int tagMid;                ///< tag rule: 1 = mid, 0 = back
  int peakCorrected;         ///< peak opacity: 1 = corrected, 0 = constant
  int chordLiteral;          ///< chord stepping: 1 = literal, 0 = corrected
  int splinePaperTangents;   ///< spline tangents: 1 = paper-literal (κ = 2), 0 = Catmull–Rom
  int splinePolygonLength;   ///< spline length: 1 = polygon, 0 = chord
  int maxTfSamples;          ///< render.max_tf_samples (clamped to INT_MAX)
  int shadingOn;             ///< 1 when shading is enabled
  int normalRule;            ///< PC_NORMAL_*
  int shadeChannelCount;     ///< shading channels
  int preintNearest;         ///< preint lookup: 1 = nearest, 0 = bilinear
  ivec4 dims;           ///< xyz: N
  PcAxis axes[PC_MAX_DIMS];
  PcShadeChannel shadeChannels[PC_MAX_DIMS];
  PcChannel channels[PC_MAX_CHANNELS];
  int tileW, tileH;      ///< this dispatch's tile size (the pixel buffer holds one tile)
  int boxW0, boxW1;      ///< preint-box: the texture's W0, W1
  vec4 nodeLo;          ///< xyz: the node hull in float (render.volume_box opengl-half-texel: analytic clamp, §1.2)
  vec4 nodeHi;
};

/// What one pixel's invocation writes back (read into a peakcast::Film).
struct PcPixel {
  vec4 rgba;     ///< RGB composited over B, A = 1 − T
  float depth;   ///< t of the first contribution, +∞ where none
  uint samples;  ///< TF classifications
  uint segments;
  uint capHits;  ///< segments that hit max_tf_samples
  uint flags;    ///< PC_PIXEL_*
  uint solverIterations;  ///< root-solver iterations (peak1d's regula falsi)
  uint pad1;
  uint pad2;
};

/// The GPU probe's ray record (PC_PROBE, `peakcast probe --backend gpu`): what the one probed
/// invocation saw, written once at its end.
struct PcProbeHeader {
  dvec4 ray;   ///< x: t_in, y: t_out, z: k_first, w: k_last (the shader's own values, double)
  ivec4 info;  ///< x: segments marched, y: hit (1/0), z: terminated early (1/0)
  ivec4 pad;   ///< std430 rounds the struct up to its dvec4 alignment (32): 64 bytes
};

/// One segment of the probed ray, in the fields of peakcast::ProbeSegment the GLSL path has.
struct PcProbeSegment {
  vec4 t;         ///< x: t0, y: t1, z: ℓ, w: t_shade (0 where α = 0)
  vec4 f0;        ///< u = f(R(t0)) by pcPoint, the shader's own reconstruction
  vec4 f1;        ///< u = f(R(t1))
  vec4 fm1;       ///< peak-spline stencil (PC_PROBE_STENCIL): f(b_{i−1}) or the linear ghost
  vec4 f2;        ///< f(b_{i+2}) or the ghost
  vec4 stencilT;  ///< x: t_{−1}, y: t_2
  vec4 color;     ///< rgb: premultiplied C_seg, w: α_seg
  vec4 acc;       ///< rgb: Σ T·C_seg after the segment, w: T after it
  ivec4 counts;   ///< x: TF samples, y: solver iterations, z: segment index, w: PC_PROBE_* flags
};

/// A Gaussian lobe (C8), a box, or a factor's parameters, as vec4 records in one SSBO.
struct PcLobe {
  vec4 mean;
  vec4 sigma;
  vec4 colorHeight;  ///< rgb: colour, w: height
};

// ---- pure functions -------------------------------------------------------------------------

/// §1.4 / C1: the ray through the centre of pixel (p, q), q counted from the top; the same
/// arithmetic, in the same order, as Camera::ray (src/scene/camera.cpp).
PC_FN void pcPixelRay(PcCamera cam, int p, int q, PC_OUT(dvec3) origin, PC_OUT(dvec3) direction) {
  const double s = cam.frame.x;
  const double aspect = cam.frame.y;
  const double x = (double(2) * (double(p) + double(0.5)) / double(cam.size.x) - double(1)) * s * aspect;
  const double y = (double(1) - double(2) * (double(q) + double(0.5)) / double(cam.size.y)) * s;
  const dvec3 right = dvec3(cam.right.x, cam.right.y, cam.right.z);
  const dvec3 up = dvec3(cam.up.x, cam.up.y, cam.up.z);
  const dvec3 forward = dvec3(cam.forward.x, cam.forward.y, cam.forward.z);
  const dvec3 eye = dvec3(cam.eye.x, cam.eye.y, cam.eye.z);
  if (cam.frame.z == double(0)) {
    origin = eye;
    direction = normalize(forward + x * right + y * up);
  } else {
    origin = eye + x * right + y * up;
    direction = forward;
  }
}

/// §1.4 slab test in double, as clipRay (src/render/march.h): an axis with d_m = 0 is
/// unconstrained inside [lo_m, hi_m] and a miss outside (no 0·∞); t_in = max(0, max near),
/// t_out = min far. False for a miss (t_out ≤ t_in).
PC_FN bool pcClipRay(dvec3 o, dvec3 d, dvec3 lo, dvec3 hi, PC_OUT(double) tIn, PC_OUT(double) tOut) {
  tIn = double(0);
  bool bounded = false;
  tOut = double(0);
  for (int m = 0; m < 3; ++m) {
    if (d[m] == double(0)) {
      if (o[m] < lo[m] || o[m] > hi[m]) return false;
      continue;
    }
    double a = (lo[m] - o[m]) / d[m];
    double b = (hi[m] - o[m]) / d[m];
    if (a > b) {
      const double tmp = a;
      a = b;
      b = tmp;
    }
    tIn = tIn < a ? a : tIn;                          // std::max(tIn, a)
    tOut = !bounded ? b : (b < tOut ? b : tOut);     // std::min(tOut, b), tOut starting at +∞
    bounded = true;
  }
  // Every direction has a non-zero component (it is normalised), so tOut is bounded here.
  return bounded && tOut > tIn;
}

/// §1.4 / C2: the lattice points k_first..k_last strictly inside (t_in, t_out), t_k = k·Δt, as
/// latticeRange (src/render/march.h) with k held in a double (exact below 2^53; rays have at
/// most 2^31 segments, §14.1). k_last < k_first when there is none.
PC_FN void pcLatticeRange(double tIn, double tOut, double dt, PC_OUT(double) kFirst, PC_OUT(double) kLast) {
  kFirst = floor(tIn / dt) + double(1);
  while ((kFirst - double(1)) * dt > tIn) kFirst -= double(1);
  while (kFirst * dt <= tIn) kFirst += double(1);
  kLast = ceil(tOut / dt) - double(1);
  while ((kLast + double(1)) * dt < tOut) kLast += double(1);
  while (kLast * dt >= tOut) kLast -= double(1);
}

/// Breakpoint b_i of a ray with n segments (§1.4): b_0 = t_in, b_n = t_out, else
/// (k_first + i − 1)·Δt, rounded once to float (as the CPU float lane does).
PC_FN float pcBreakpoint(int i, int n, double tIn, double tOut, double kFirst, double dt) {
  if (i == 0) return float(tIn);
  if (i == n) return float(tOut);
  return float((kFirst + double(i) - double(1)) * dt);
}

/// expm1 without a library expm1 (GLSL has none): Kahan's form (u − 1)·x / log u with
/// u = e^x, accurate to a few ulp when exp and log are; x exactly when u rounds to 1.
PC_FN float pcExpm1(float x) {
  const float u = exp(x);
  if (u == 1.0f) return x;
  const float um1 = u - 1.0f;
  if (um1 == -1.0f) return -1.0f;
  if (isinf(u)) return u;
  return um1 * x / log(u);
}

/// log1p without a library log1p: Goldberg's form log(u)·x / (u − 1) with u = 1 + x; x
/// exactly when u rounds to 1; −∞ at x = −1.
PC_FN float pcLog1p(float x) {
  const float u = 1.0f + x;
  if (u == 1.0f) return x;
  if (u == 0.0f) return log(u);
  return log(u) * x / (u - 1.0f);
}

/// corr(a, ℓ) of (S2) with §1.5's numerics: ℓ = 0 → 0, a ≥ 1 → 1, else
/// −expm1((ℓ/dt_ref)·log1p(−a)) (corrOpacity in src/core/opacity.h).
PC_FN float pcCorrOpacity(float a, float ell, float dtRef) {
  if (ell == 0.0f) return 0.0f;
  if (a >= 1.0f) return 1.0f;
  return -pcExpm1((ell / dtRef) * pcLog1p(-a));
}

/// α from the optical depth per dt_ref κ under the native law (alphaFromKappa in
/// src/core/opacity.h): ℓ = 0 or κ = 0 → 0, κ = ∞ → 1; `exact` 1 − e^{−κℓ/dt_ref}, `pow'
/// 1 − (1 − a)^{ℓ/dt_ref}, `none` a.
PC_FN float pcAlphaFromKappa(float kappa, float ell, float dtRef, int correction) {
  if (ell == 0.0f || kappa == 0.0f) return 0.0f;
  if (isinf(kappa)) return 1.0f;
  if (correction == PC_CORR_EXACT) return -pcExpm1(-(kappa * (ell / dtRef)));
  const float a = -pcExpm1(-kappa);
  if (correction == PC_CORR_POW) return 1.0f - pow(1.0f - a, ell / dtRef);
  return a;
}

/// The step opacity of OpacityLaw::alpha (src/core/opacity.h) for the native law and the
/// peers' (vtk, ospray, voreen, inviwo); texScale = ℓ_tex/ℓ of the ray.
PC_FN float pcLawAlpha(int law, int correction, float kappa, float ell, float dtRef, float unitDistance,
                       float densityScale, float texScale) {
  if (law == PC_LAW_NATIVE) return pcAlphaFromKappa(kappa, ell, dtRef, correction);
  if (ell == 0.0f || kappa == 0.0f) return 0.0f;
  const float a = -pcExpm1(-kappa);
  if (law == PC_LAW_VTK) return a > 1e-4f ? 1.0f - pow(1.0f - a, ell / unitDistance) : a;
  if (law == PC_LAW_OSPRAY) return -pcExpm1(-(a * ell * densityScale));
  if (law == PC_LAW_VOREEN) return 1.0f - pow(1.0f - a, 200.0f * ell * texScale);
  return 1.0f - pow(1.0f - a, 150.0f * ell * texScale);
}

/// κ from a stored alpha x by its meaning (§1.3): opacity → −ln(1 − x) (∞ at x ≥ 1),
/// extinction → x. `inf` is +∞ (GLSL has no infinity literal; the caller passes one).
PC_FN float pcKappaFromAlpha(float x, int extinction, float inf) {
  if (extinction != 0) return x;
  if (x >= 1.0f) return inf;
  return -pcLog1p(-x);
}

/// §1.2 normalisation, after interpolation: clamp((f − lo)/(hi − lo), 0, 1), 0 when hi = lo.
PC_FN float pcNormalise(float lo, float invRange, float f) {
  if (invRange == 0.0f) return 0.0f;
  return clamp((f - lo) * invRange, 0.0f, 1.0f);
}

/// World point → continuous node index x = (p − o)/h, clamped into [0, N − 1] (TrilinearCell in
/// src/volume/sampler.h).
PC_FN vec3 pcNodeIndex(vec3 p, vec3 origin, vec3 invSpacing, vec3 dims) {
  const vec3 x = (p - origin) * invSpacing;
  return clamp(x, vec3(0.0f), dims - vec3(1.0f));
}

/// Node-centred texture coordinate (§1.2): node i of an N-node axis sits at the centre of
/// texel i, (i + ½)/N, so GL_LINEAR's i0 + w with g = uN − ½ is the node index itself and
/// linear filtering of N texels is the trilinear reconstruction between nodes. (OpenGL's
/// default x/N would put the box at [−½, N − ½] voxels, which §1.2 allows only as a labelled
/// compatibility option.)
PC_FN vec3 pcNodeTexcoord(vec3 nodeIndex, vec3 dims) {
  return (nodeIndex + vec3(0.5f)) / dims;
}

/// OpenGL's own cell-centred mapping for `render.volume_box` `opengl-half-texel` (§1.2): the
/// box [o − ½h, o + (N − ½)h] spans the texture, u = (p − box_lo)/(N h), node i again at texel
/// centre (i + ½)/N; CLAMP_TO_EDGE clamps the index to [0, N − 1] in the half-texel shell.
PC_FN vec3 pcCellTexcoord(vec3 p, vec3 boxLo, vec3 invSpacing, vec3 dims) {
  return (p - boxLo) * invSpacing / dims;
}

/// Node-centred coordinate of a derived table (§1.3, §3.3): value s ∈ [0, 1] on W nodes
/// s_i = i/(W − 1) → texture coordinate (s(W − 1) + ½)/W.
PC_FN float pcTableTexcoord(float s, float W) {
  return (s * (W - 1.0f) + 0.5f) / W;
}

/// §6.2's half-open peak rule (peakOnSegment in src/tf/peak_table.h): ascending
/// s_f ≤ v < s_b, descending s_b < v ≤ s_f, never on a constant segment; the ray's last segment
/// also accepts v = s_b (C5).
PC_FN bool pcPeakOnSegment(float v, float sf, float sb, bool last) {
  if (sf < sb) return (sf <= v && v < sb) || (last && v == sb);
  if (sf > sb) return (sb < v && v <= sf) || (last && v == sb);
  return false;
}

PC_NAMESPACE_END

#endif  // PEAKCAST_GPU_PC_SHARED_H
