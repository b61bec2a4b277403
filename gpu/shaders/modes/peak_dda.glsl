// peakcast GLSL — `peak-dda` (src/integrators/peak_dda.h): Bresenham, the nearest texel per step
#include "peak_scanline.glsl"

// Per step j of N and axis of |Δ| = a: the texels [lo, hi] visited (§10).
void pcScanOffsets(int j, int a, int N, out int lo, out int hi) {
  lo = pcFloorDiv(2 * j * a + N, 2 * N);
  hi = lo;
}
