// peakcast GLSL — Blinn–Phong with central-difference normals (docs/algorithms.md §11), as Shader
// in src/integrators/shading.h: headlight, two-sided, specular weighted by α, clamped to [0, α].

const float kMinGradientNorm = 1e-8f;  // ε_g of §11.1 (shading.h kMinGradientNorm)

vec3 pcLight(vec3 g, vec3 dir, vec3 color, float alpha) {
  precise float norm = sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
  if (!(norm > kMinGradientNorm)) return color;
  precise vec3 n = g * (1.0f / norm);
  vec3 V = -dir;
  precise float nv = n.x * V.x + n.y * V.y + n.z * V.z;
  if (nv < 0.0f) n = -n;  // two-sided
  vec3 Ldir = V;          // headlight
  precise vec3 H = Ldir + V;
  precise float hl = sqrt(H.x * H.x + H.y * H.y + H.z * H.z);
  H = H * (1.0f / hl);
  precise float ndl = max(0.0f, n.x * Ldir.x + n.y * Ldir.y + n.z * Ldir.z);
  precise float ndh = max(0.0f, n.x * H.x + n.y * H.y + n.z * H.z);
  float spec = pow(ndh, P.shading.w);
  precise vec3 c = P.shading.x * color + P.shading.y * color * ndl + P.shading.z * spec * alpha;
  return clamp(c, vec3(0.0f), vec3(alpha));
}

// §11.2 `tf-gradient`: ∇(a∘f) by central differences of the classified reference opacity.
vec3 pcTfGradient(vec3 p) {
  vec3 g = vec3(0.0f);
  for (int m = 0; m < 3; ++m) {
    vec3 a, b;
    float span;
    pcStencil(p, m, a, b, span);
    if (!(span > 0.0f)) continue;
    float fa = -pcExpm1(-pcEvalTf(pcPoint(a)).kappa);
    float fb = -pcExpm1(-pcEvalTf(pcPoint(b)).kappa);
    g[m] = (fa - fb) / span;
  }
  return g;
}

// The normal rule and its channels are compile-time (PC_NORMAL, PC_NUM_SHADE,
// PC_SHADE_SLOTk: the slot of shading channel k), so a scene compiles only its own rule.
#define PC_SHADE_GRADIENT(k, p) pcGradient(PC_SHADE_SLOT##k, P.shadeChannels[k].norm.x, p)

#if PC_NORMAL == PC_NORMAL_SELECT
// §11.2 `channel` for M > 1 without a named channel: m* = argmax_m S_m‖∇f^m‖, S_m from
// one-sided TF differences with δ_m = 1/W_m (ties to the lowest m).
void pcSelectStep(int m, vec3 g, vec4 u, float a0, inout vec3 best, inout float bestScore) {
  float delta = P.shadeChannels[m].norm.y;
  vec4 v = u;
  v[m] = min(1.0f, u[m] + delta);
  float ap = -pcExpm1(-pcEvalTf(v).kappa);
  v[m] = max(0.0f, u[m] - delta);
  float am = -pcExpm1(-pcEvalTf(v).kappa);
  float S = max(abs(ap - a0), abs(am - a0));
  float score = S * sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
  if (score > bestScore) {
    bestScore = score;
    best = g;
  }
}

vec3 pcSelectGradient(vec3 p, vec4 u) {
  float a0 = -pcExpm1(-pcEvalTf(u).kappa);
  vec3 best = vec3(0.0f);
  float bestScore = -1.0f;
  pcSelectStep(0, PC_SHADE_GRADIENT(0, p), u, a0, best, bestScore);
#if PC_NUM_SHADE > 1
  pcSelectStep(1, PC_SHADE_GRADIENT(1, p), u, a0, best, bestScore);
#endif
#if PC_NUM_SHADE > 2
  pcSelectStep(2, PC_SHADE_GRADIENT(2, p), u, a0, best, bestScore);
#endif
#if PC_NUM_SHADE > 3
  pcSelectStep(3, PC_SHADE_GRADIENT(3, p), u, a0, best, bestScore);
#endif
  return best;
}
#endif

// Shader::shadeScaled: the colour (or a premultiplied colour with opacity α) at p for TF
// point u under the scene's normal rule.
vec3 pcShadeScaled(vec3 p, vec4 u, vec3 color, float alpha) {
#if PC_NORMAL == PC_NORMAL_AVERAGE
  vec3 sum = pcLight(PC_SHADE_GRADIENT(0, p), gDir, color, alpha);
#if PC_NUM_SHADE > 1
  sum = sum + pcLight(PC_SHADE_GRADIENT(1, p), gDir, color, alpha);
#endif
#if PC_NUM_SHADE > 2
  sum = sum + pcLight(PC_SHADE_GRADIENT(2, p), gDir, color, alpha);
#endif
#if PC_NUM_SHADE > 3
  sum = sum + pcLight(PC_SHADE_GRADIENT(3, p), gDir, color, alpha);
#endif
  return sum * (1.0f / float(PC_NUM_SHADE));
#elif PC_NORMAL == PC_NORMAL_TF_GRADIENT
  return pcLight(pcTfGradient(p), gDir, color, alpha);
#elif PC_NORMAL == PC_NORMAL_SELECT
  return pcLight(pcSelectGradient(p, u), gDir, color, alpha);
#else
  return pcLight(PC_SHADE_GRADIENT(0, p), gDir, color, alpha);
#endif
}

// RayContext::shade: the shaded colour at ray parameter t; unchanged when shading is off.
vec3 pcShade(float t, vec4 u, vec3 color) {
  return pcShadeScaled(pcPosition(t), u, color, 1.0f);
}
