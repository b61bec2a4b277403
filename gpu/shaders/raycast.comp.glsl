// peakcast GLSL — the ray caster: one compute invocation per pixel, the march loop of
// docs/algorithms.md §1.4–§1.6 written once (src/render/march.h), the mode's segment integrator
// chosen at compile time (mode.glsl: gpu/shaders/modes/<mode>.glsl). The host prepends #version, the defines (PC_M, PC_SHADING,
// PC_NORMAL, PC_EXACT_TRILINEAR, …) and expands the includes itself (gpu/host/shader_program.cpp).

#include "pc_shared.h"
#include "sampling.glsl"
#include "tf.glsl"
#include "generated_scene.glsl"
#if PC_SHADING
#include "shading.glsl"
#else
vec3 pcShade(float t, vec4 u, vec3 color) { return color; }
#endif
// mode.glsl: the host maps it to the mode's own file, gpu/shaders/modes/<ModeT::kGlsl>.
#include "mode.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
layout(std430, binding = PC_BINDING_PIXELS) writeonly buffer PcPixelBuffer { PcPixel pixels[]; };
#ifdef PC_PROBE
// `peakcast probe --backend gpu`: the host dispatches the probed pixel alone (a 1×1 tile), and
// that invocation writes its ray and, for the first probeRecords.length() segments, one record
// each. Recording only reads values the march computed (f0, f1 re-read through pcPoint, as
// the CPU probe re-reads them), so the probed pixel is the one the march composites.
layout(std430, binding = PC_BINDING_PROBE) writeonly buffer PcProbeBuffer {
  PcProbeHeader probeHeader;
  PcProbeSegment probeRecords[];
};
#endif


void main() {
  ivec2 pix = ivec2(gl_GlobalInvocationID.xy) + P.image.zw;
  if (pix.x >= P.image.x || pix.y >= P.image.y || pix.x - P.image.z >= P.tileW || pix.y - P.image.w >= P.tileH) return;
  PcPixel px;
  px.rgba = vec4(P.background.rgb, 0.0f);
  px.depth = pcInf();
  px.samples = 0u;
  px.segments = 0u;
  px.capHits = 0u;
  px.flags = 0u;
  px.solverIterations = 0u;
  px.pad1 = 0u;
  px.pad2 = 0u;

  dvec3 o, d;
  pcPixelRay(P.camera, pix.x, pix.y, o, d);
  double tIn, tOut;
#ifdef PC_PROBE
  probeHeader.ray = dvec4(0.0);
  probeHeader.info = ivec4(0);
  probeHeader.pad = ivec4(0);
#endif
  if (pcClipRay(o, d, P.boxLo.xyz, P.boxHi.xyz, tIn, tOut)) {
    gOrigin = vec3(o);
    gDir = vec3(d);
    gTexScale = (P.opacityLaw == PC_LAW_VOREEN || P.opacityLaw == PC_LAW_INVIWO) ? float(length(d / P.texExtent.xyz)) : 1.0f;
    gSamples = 0u;
    gCapHits = 0u;
    gSolverIterations = 0u;
    double dt = P.march.x;
    double kFirst, kLast;
    pcLatticeRange(tIn, tOut, dt, kFirst, kLast);
    int n = kLast >= kFirst ? int(kLast - kFirst) + 2 : 1;
    vec3 C = vec3(0.0f);
    float T = 1.0f;
    float ert = P.ert;
    bool terminated = false;
    uint segments = 0u;

    Segment s;
    s.t0 = pcBreakpoint(0, n, tIn, tOut, kFirst, dt);
    s.t1 = s.t0;
    s.ell = 0.0f;
    s.last = false;
    s.f0 = vec4(0.0f);
    s.f1 = vec4(0.0f);
    s.fm1 = vec4(0.0f);
    s.f2 = vec4(0.0f);
    s.tm1 = 0.0f;
    s.t2 = 0.0f;
#ifdef PC_NEEDS_F0
    s.f0 = pcPoint(pcPosition(s.t0));
#endif
#ifdef PC_STENCIL
    // The four breakpoints b_{i−1}, b_i, b_{i+1}, b_{i+2} a spline segment reads, each
    // evaluated once (§1.6); linear ghosts replace b_{i−1} and b_{i+2} at the ray's ends (§9).
    float tA = 0.0f, tC = pcBreakpoint(1, n, tIn, tOut, kFirst, dt), tD = 0.0f;
    vec4 fA = vec4(0.0f), fC = pcPoint(pcPosition(tC)), fD = vec4(0.0f);
    if (2 <= n) {
      tD = pcBreakpoint(2, n, tIn, tOut, kFirst, dt);
      fD = pcPoint(pcPosition(tD));
    }
#endif
    for (int i = 0; i < n; ++i) {
      s.last = i + 1 == n;
#ifdef PC_STENCIL
      s.t1 = tC;
      s.f1 = fC;
      precise float ell = s.t1 - s.t0;
      s.ell = ell;
      precise float tGhostPrev = s.t0 - s.ell;
      precise float tGhostNext = s.t1 + s.ell;
      precise vec4 fGhostPrev = 2.0f * s.f0 - s.f1;
      precise vec4 fGhostNext = 2.0f * s.f1 - s.f0;
      s.tm1 = i > 0 ? tA : tGhostPrev;
      s.fm1 = i > 0 ? fA : fGhostPrev;
      s.t2 = i + 2 <= n ? tD : tGhostNext;
      s.f2 = i + 2 <= n ? fD : fGhostNext;
#else
      s.t1 = pcBreakpoint(i + 1, n, tIn, tOut, kFirst, dt);
#if defined(PC_F1_AT_BACK_TAG_ONLY)
      if (P.tagMid == 0) s.f1 = pcPoint(pcPosition(s.t1));
#elif defined(PC_NEEDS_F0)
      s.f1 = pcPoint(pcPosition(s.t1));
#endif
      precise float ell = s.t1 - s.t0;
      s.ell = ell;
#endif
#ifdef PC_PROBE
      uint samples0 = gSamples, caps0 = gCapHits, iterations0 = gSolverIterations;
#endif
      SegmentResult r = pcIntegrate(s);
      segments += 1u;
      if (r.alpha != 0.0f) {  // α_seg = 0 is an exact no-op (§1.5)
        if (isinf(px.depth)) px.depth = r.tShade;
        precise vec3 Cn = C + r.color * T;
        C = Cn;
        precise float Tn = T * (1.0f - r.alpha);
        T = Tn;
      }
#ifdef PC_PROBE
      if (i < probeRecords.length()) {
        PcProbeSegment rec;
        rec.t = vec4(s.t0, s.t1, s.ell, r.alpha != 0.0f ? r.tShade : 0.0f);
        rec.f0 = pcPoint(pcPosition(s.t0));
        rec.f1 = pcPoint(pcPosition(s.t1));
        rec.fm1 = s.fm1;
        rec.f2 = s.f2;
        rec.stencilT = vec4(s.tm1, s.t2, 0.0f, 0.0f);
        rec.color = vec4(r.color, r.alpha);
        rec.acc = vec4(C, T);
        int flags = (s.last ? PC_PROBE_LAST : 0) | (gCapHits != caps0 ? PC_PROBE_CAPPED : 0);
#ifdef PC_STENCIL
        flags |= PC_PROBE_STENCIL;
#endif
        rec.counts = ivec4(int(gSamples - samples0), int(gSolverIterations - iterations0), i, flags);
        probeRecords[i] = rec;
      }
#endif
      if (r.alpha != 0.0f && T <= ert) {
        terminated = !s.last;
        break;
      }
#ifdef PC_STENCIL
      tA = s.t0;
      fA = s.f0;
      tC = tD;
      fC = fD;
      if (i + 3 <= n) {
        tD = pcBreakpoint(i + 3, n, tIn, tOut, kFirst, dt);
        fD = pcPoint(pcPosition(tD));
      }
#endif
      s.t0 = s.t1;
      s.f0 = s.f1;
    }
    precise vec3 rgb = C + P.background.rgb * T;
    px.rgba = vec4(rgb, 1.0f - T);
    px.samples = gSamples;
    px.segments = segments;
    px.capHits = gCapHits;
    px.solverIterations = gSolverIterations;
    px.flags = PC_PIXEL_HIT | (terminated ? PC_PIXEL_TERMINATED_EARLY : 0u);
#ifdef PC_PROBE
    probeHeader.ray = dvec4(tIn, tOut, kFirst, kLast);
    probeHeader.info = ivec4(int(segments), 1, terminated ? 1 : 0, 0);
#endif
  }
  pixels[(pix.y - P.image.w) * P.tileW + (pix.x - P.image.z)] = px;
}
