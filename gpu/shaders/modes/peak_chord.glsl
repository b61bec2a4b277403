// peakcast GLSL — `peak-chord` (src/integrators/peak_chord.h); the host compiles this file alone for the mode.
#include "mode_common.glsl"
#include "peak_common.glsl"

// What the march loop (raycast.comp.glsl) evaluates for this mode.
#define PC_NEEDS_F0 1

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
