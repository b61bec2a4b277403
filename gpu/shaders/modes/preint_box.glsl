// peakcast GLSL — `preint-box` (src/integrators/preint_box.h); the host compiles this file alone for the mode.
#include "mode_common.glsl"

// What the march loop (raycast.comp.glsl) evaluates for this mode.
#define PC_NEEDS_F0 1

// §5 preint-box (preint_box.h): the mean κ and κ·c over the segment's TF-space box from
// summed-area tables, evaluated in double from double tables (PreintBox::Tables, uploaded as
// they are: float tables would cancel in the four-term differences). Layout of `boxData`:
// sat[c] ((W0+1)(W1+1) each, c = κ, κr, κg, κb), rows[c] (W1·(W0+1)), cols[c] (W0·(W1+1)),
// texel[c] (W0·W1).
layout(std430, binding = PC_BINDING_DOUBLES) readonly buffer PcDoubleBuffer { double boxData[]; };

const double kMinBoxWidth = 1e-9lf;  // ε_box of §5 (PreintBox::kMinBoxWidth)

int pcBoxSatBase(int c) { return c * (P.boxW0 + 1) * (P.boxW1 + 1); }
int pcBoxRowsBase(int c) { return 4 * (P.boxW0 + 1) * (P.boxW1 + 1) + c * P.boxW1 * (P.boxW0 + 1); }
int pcBoxColsBase(int c) { return pcBoxRowsBase(4) + c * P.boxW0 * (P.boxW1 + 1); }
int pcBoxTexelBase(int c) { return pcBoxColsBase(4) + c * P.boxW0 * P.boxW1; }

// Linear interpolation of a prefix-sum array of W + 1 entries at coordinate x·W.
double pcBoxPrefix(int base, int W, double x) {
  double g = clamp(x, 0.0lf, 1.0lf) * double(W);
  int k = min(int(g), W - 1);
  return boxData[base + k] + (g - double(k)) * (boxData[base + k + 1] - boxData[base + k]);
}

// S(x, y): bilinear interpolation of the SAT at (x W0, y W1).
double pcBoxSat(int c, double x, double y) {
  int w0 = P.boxW0, w1 = P.boxW1;
  double gx = clamp(x, 0.0lf, 1.0lf) * double(w0), gy = clamp(y, 0.0lf, 1.0lf) * double(w1);
  int i = min(int(gx), w0 - 1), j = min(int(gy), w1 - 1);
  double wx = gx - double(i), wy = gy - double(j);
  int b = pcBoxSatBase(c), s = w0 + 1;
  double a = boxData[b + j * s + i] + wx * (boxData[b + j * s + i + 1] - boxData[b + j * s + i]);
  double e = boxData[b + (j + 1) * s + i] + wx * (boxData[b + (j + 1) * s + i + 1] - boxData[b + (j + 1) * s + i]);
  return a + wy * (e - a);
}

SegmentResult pcIntegrate(Segment s) {
  int w0 = P.boxW0, w1 = P.boxW1;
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
