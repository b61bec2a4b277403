// peakcast GLSL — what the TF-space peak modes share (peak_chord.h's peakStepping and peakComposite):
// the stepping, the running first maximum, the composite.
#include "mode_common.glsl"

// peakStepping (§8, S10): n from the chord; s_j = j/n (`corrected`) or j·d_s with
// d_s = Δs/‖W ⊙ Δf‖ (`literal`, unless the cap widened it).
void pcStepsForLength(float x, out int n, out float denom) {
  uint capsBefore = gCapHits;
  n = pcTfSampleCount(x);
  denom = float(n);
  if (P.chordLiteral != 0 && gCapHits == capsBefore && x > 0.0f) denom = x;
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
  r.alpha = P.peakCorrected == 0 ? b.rho : pcSegmentAlpha(b.kappa, s.ell);
  if (r.alpha == 0.0f) return r;
  r.color = pcShade(tPeak, b.u, b.color) * r.alpha;
  r.tShade = tPeak;
  return r;
}
