// peakcast GLSL — `peak-wu` (src/integrators/peak_wu.h): Wu, both texels straddling the ideal line
#include "peak_scanline.glsl"

// Per step j of N and axis of |Δ| = a: the texels [lo, hi] visited (§10).
void pcScanOffsets(int j, int a, int N, out int lo, out int hi) {
  lo = pcFloorDiv(j * a, N);
  hi = (j * a) % N != 0 ? lo + 1 : lo;
}
