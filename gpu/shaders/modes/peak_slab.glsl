// peakcast GLSL — `peak-slab` (src/integrators/peak_slab.h): every texel the step's slab covers
#include "peak_scanline.glsl"

// Per step j of N and axis of |Δ| = a: the texels [lo, hi] visited (§10).
void pcScanOffsets(int j, int a, int N, out int lo, out int hi) {
  lo = j == 0 ? 0 : pcFloorDiv(a * (2 * j - 1) + N, 2 * N);
  hi = max(lo, pcCeilDiv(a * (2 * j + 1) - N, 2 * N));
}
