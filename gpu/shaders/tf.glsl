// peakcast GLSL — transfer-function building blocks (docs/algorithms.md §1.3, C8, §12.1, §12.2),
// as src/tf/tf_eval.h evaluates them in the float lane. The host generates pcEvalTf from
// these for the scene's TF (gpu/host/tf_codegen.cpp).

struct TfSample {
  float kappa;  // optical depth per dt_ref, a = 1 − e^{−κ}
  vec3 color;   // non-premultiplied
};

layout(binding = PC_UNIT_TF1D0) uniform sampler1D uTf1[PC_MAX_TF_TEXTURES];
layout(binding = PC_UNIT_TF2D0) uniform sampler2D uTf2[PC_MAX_TF_TEXTURES];
layout(binding = PC_UNIT_TF3D0) uniform sampler3D uTf3[PC_MAX_TF_TEXTURES];
layout(std430, binding = PC_BINDING_LOBES) readonly buffer PcLobeBuffer { PcLobe lobes[]; };

// A texture lookup's premultiplied (x·c, x) → (κ, c): c = (x·c)/x when x > 0 (§1.3). The
// texture holds the TF's texels as the CPU stores them, with GL_LINEAR or GL_NEAREST and
// CLAMP_TO_EDGE: OpenGL's texel-centred convention is §1.3's (g = uW − ½, corners clamped).
TfSample pcTfFromPremultiplied(vec4 acc, int extinction) {
  TfSample s;
  float x = acc.a;
  s.kappa = pcKappaFromAlpha(x, extinction, pcInf());
  s.color = x > 0.0f ? vec3(acc.r / x, acc.g / x, acc.b / x) : vec3(0.0f);
  return s;
}

// Gaussian lobes (C8): x = h·exp(−½ Σ((u_m − μ_m)/σ_m)²); `max` keeps the first lobe
// attaining the maximum, `sum` weights colours by x.
TfSample pcTfLobes(int first, int count, int dims, vec4 u, int combineSum, int extinction) {
  float best = 0.0f;
  vec3 color = vec3(0.0f);
  for (int l = 0; l < count; ++l) {
    PcLobe lobe = lobes[first + l];
    precise float q = 0.0f;
    for (int m = 0; m < dims; ++m) {
      precise float z = (u[m] - lobe.mean[m]) / lobe.sigma[m];
      q = q + z * z;
    }
    precise float x = lobe.colorHeight.w * exp(-0.5f * q);
    if (combineSum == 0) {
      if (x > best) {
        best = x;
        color = lobe.colorHeight.rgb;
      }
    } else {
      best = best + x;
      color = color + lobe.colorHeight.rgb * x;
    }
  }
  if (combineSum != 0 && best > 0.0f) color = color * (1.0f / best);
  TfSample s;
  s.kappa = pcKappaFromAlpha(best, extinction, pcInf());
  s.color = color;
  return s;
}

// §12.1 (S13): ρ = max_m h·exp(−k (u_m − μ_m)²), colour of the first axis attaining it.
// Record `first`: mean = μ, sigma.x = k, sigma.y = h; records first+1.. hold the colours.
TfSample pcTfSupGaussian(int first, int dims, vec4 u, int extinction) {
  float best = 0.0f;
  vec3 color = vec3(0.0f);
  float k = lobes[first].sigma.x;
  float h = lobes[first].sigma.y;
  for (int m = 0; m < dims; ++m) {
    precise float d = u[m] - lobes[first].mean[m];
    precise float x = h * exp(-k * d * d);
    if (m == 0 || x > best) {
      best = x;
      color = lobes[first + 1 + m].colorHeight.rgb;
    }
  }
  TfSample s;
  s.kappa = pcKappaFromAlpha(best, extinction, pcInf());
  s.color = color;
  return s;
}

// Boxes: the largest height among the closed boxes containing u, colour of the first box
// attaining it; 0 outside every box. Records: mean = lo, sigma = hi.
TfSample pcTfBoxes(int first, int count, int dims, vec4 u, int extinction) {
  float best = 0.0f;
  vec3 color = vec3(0.0f);
  bool found = false;
  for (int b = 0; b < count; ++b) {
    PcLobe box = lobes[first + b];
    bool inside = true;
    for (int m = 0; m < dims && inside; ++m) inside = u[m] >= box.mean[m] && u[m] <= box.sigma[m];
    if (!inside) continue;
    if (!found || box.colorHeight.w > best) {
      best = box.colorHeight.w;
      color = box.colorHeight.rgb;
      found = true;
    }
  }
  TfSample s;
  s.kappa = pcKappaFromAlpha(best, extinction, pcInf());
  s.color = color;
  return s;
}

// One factor of a §12.2 product folded into (a, Σa_f, Σa_f c_f).
void pcProductAccumulate(TfSample f, inout float a, inout float wsum, inout vec3 csum) {
  float af = -pcExpm1(-f.kappa);
  a = a * af;
  wsum = wsum + af;
  csum = csum + f.color * af;
}

TfSample pcProductResult(float a, float wsum, vec3 csum) {
  TfSample s;
  s.kappa = pcKappaFromAlpha(a, 0, pcInf());
  s.color = wsum > 0.0f ? csum * (1.0f / wsum) : vec3(0.0f);
  return s;
}
