// peakcast GLSL — what every segment integrator shares (gpu/shaders/modes/<mode>.glsl, one per
// src/integrators/<mode>.h, in the CPU float lane's order of operations): the segment, its result,
// classification, the opacity law, TF-sample counts and shading.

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
  return pcLawAlpha(P.opacityLaw, P.correction, kappa, ell, P.dtRef, P.vtkUnitDistance, P.osprayDensityScale, gTexScale);
}

// RayContext::tfSampleCount: n = max(1, ⌈x⌉), capped at max_tf_samples (a cap hit is counted).
int pcTfSampleCount(float x) {
  double n = max(double(1), double(ceil(x)));
  if (!(n <= double(P.maxTfSamples))) {  // also catches NaN
    gCapHits += 1u;
    return P.maxTfSamples;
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
  precise float x = sqrt(sq) / P.ds;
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
