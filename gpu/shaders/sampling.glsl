// peakcast GLSL — parameters, the ray's context, volume reconstruction and the TF-space point
// (docs/algorithms.md §1.2, §11.2, §11.3). Mirrors src/volume/sampler.h in the CPU float lane.

layout(std430, binding = PC_BINDING_PARAMS) readonly buffer PcParamsBuffer { PcParams P; };
layout(binding = PC_UNIT_CHANNEL0) uniform sampler3D uChannel[PC_MAX_CHANNELS];

// The ray in float, as RayContext holds it (Vec3<float>::from the double ray).
vec3 gOrigin;
vec3 gDir;
float gTexScale;   // ℓ_tex/ℓ (voreen, inviwo laws)
uint gSamples;     // TF classifications on this ray
uint gCapHits;     // segments whose TF-space sample count hit max_tf_samples
uint gSolverIterations;  // root-solver iterations (peak1d)

float pcInf() { return uintBitsToFloat(0x7f800000u); }

// R(t) = o + t·d in float, never fused (the CPU runs with -ffp-contract=off).
vec3 pcPosition(float t) {
  precise vec3 p = gOrigin + gDir * t;
  return p;
}

#ifdef PC_EXACT_TRILINEAR
// TrilinearCell of src/volume/sampler.h, operation for operation: i0 = min(⌊x⌋, N − 2),
// w = x − i0, lerps along x, then y, then z, each a + w(b − a).
float pcTrilinear(sampler3D tex, vec3 x) {
  ivec3 i0 = min(ivec3(floor(x)), P.dims.xyz - ivec3(2));
  precise vec3 w = x - vec3(i0);
  float c000 = texelFetch(tex, i0, 0).r;
  float c100 = texelFetch(tex, i0 + ivec3(1, 0, 0), 0).r;
  float c010 = texelFetch(tex, i0 + ivec3(0, 1, 0), 0).r;
  float c110 = texelFetch(tex, i0 + ivec3(1, 1, 0), 0).r;
  float c001 = texelFetch(tex, i0 + ivec3(0, 0, 1), 0).r;
  float c101 = texelFetch(tex, i0 + ivec3(1, 0, 1), 0).r;
  float c011 = texelFetch(tex, i0 + ivec3(0, 1, 1), 0).r;
  float c111 = texelFetch(tex, i0 + ivec3(1, 1, 1), 0).r;
  precise float c00 = c000 + w.x * (c100 - c000);
  precise float c10 = c010 + w.x * (c110 - c010);
  precise float c01 = c001 + w.x * (c101 - c001);
  precise float c11 = c011 + w.x * (c111 - c011);
  precise float c0 = c00 + w.y * (c10 - c00);
  precise float c1 = c01 + w.y * (c11 - c01);
  precise float v = c0 + w.z * (c1 - c0);
  return v;
}
#endif

// Analytic fields (src/volume/analytic.h, C6) in float, one function per kind (the host
// calls the slot's kind with a constant slot, so only the fields a scene has are compiled).
float pcMarschnerLobb(int slot, vec3 p) {
  vec3 lo = P.channels[slot].lo.xyz;
  vec3 e = P.channels[slot].extent.xyz;
  precise float x = 2.0f * (p.x - lo.x) / e.x - 1.0f;
  precise float y = 2.0f * (p.y - lo.y) / e.y - 1.0f;
  precise float z = 2.0f * (p.z - lo.z) / e.z - 1.0f;
  if (P.channels[slot].info.z != 0) {  // ρ_ML(y, z, x)
    float t = x;
    x = y;
    y = z;
    z = t;
  }
  vec4 ml = P.channels[slot].ml;
  precise float r = sqrt(x * x + y * y);
  float rhoR = cos(ml.x * cos(ml.y * r));
  precise float v = (1.0f - sin(ml.y * z) + ml.z * (1.0f + rhoR)) / ml.w;
  return v;
}

float pcRamp(int slot, vec3 p) {
  vec4 a = P.channels[slot].ramp;
  precise float v = a.x * p.x + a.y * p.y + a.z * p.z;
  float range = P.channels[slot].misc.x;
  if (!(range > 0.0f)) return 0.0f;
  precise float w = (v - a.w) / range;
  return w;
}

float pcSphere(int slot, vec3 p) {
  vec3 d = p - P.channels[slot].sphere.xyz;
  precise float len = sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  float rmax = P.channels[slot].sphere.w;
  if (!(rmax > 0.0f)) return 0.0f;
  precise float r = len / rmax;
  return r;
}

// Where an analytic field is read (GridView::analyticPoint): p itself, or under
// render.volume_box opengl-half-texel p clamped onto the node hull (clamp-to-edge, §1.2).
#ifdef PC_VOLUME_BOX_HALF_TEXEL
vec3 pcAnalyticPoint(vec3 p) { return clamp(p, P.nodeLo.xyz, P.nodeHi.xyz); }
#else
vec3 pcAnalyticPoint(vec3 p) { return p; }
#endif

// A grid channel at world point p: trilinear on the node-centred grid (§1.2). The exact path
// clamps the index to [0, N − 1] as TrilinearCell does, which under opengl-half-texel is the
// clamp-to-edge of the shell; the texture unit under opengl-half-texel takes OpenGL's own
// cell-centred coordinate over the larger box and lets CLAMP_TO_EDGE clamp.
float pcGridValue(int slot, sampler3D tex, vec3 p) {
#ifdef PC_EXACT_TRILINEAR
  return pcTrilinear(tex, pcNodeIndex(p, P.gridOrigin.xyz, P.gridInvSpacing.xyz, P.gridDims.xyz));
#elif defined(PC_VOLUME_BOX_HALF_TEXEL)
  return texture(tex, pcCellTexcoord(p, P.gridBoxLo.xyz, P.gridInvSpacing.xyz, P.gridDims.xyz)).r;
#else
  vec3 x = pcNodeIndex(p, P.gridOrigin.xyz, P.gridInvSpacing.xyz, P.gridDims.xyz);
  return texture(tex, pcNodeTexcoord(x, P.gridDims.xyz)).r;
#endif
}

// float pcChannelValue(int slot, vec3 p), float pcPoint… are generated per scene
// (gpu/host/tf_codegen.cpp): each slot's field kind and texture are compile-time constants.
float pcChannelValue(int slot, vec3 p);

// The central-difference stencil of axis m around p: p ± h_m e_m, both points clamped into
// the box, and the span a_m − b_m they cover (0 where the box is thinner than the stencil).
void pcStencil(vec3 p, int m, out vec3 a, out vec3 b, out float span) {
  a = p;
  b = p;
  a[m] = min(p[m] + P.gridSpacing[m], P.gridBoxHi[m]);
  b[m] = max(p[m] - P.gridSpacing[m], P.gridBoxLo[m]);
  span = a[m] - b[m];
}

// ChannelSampler::gradient: central differences with step h_m (pcStencil), divided by the
// span covered, scaled by the value range (§11.2).
vec3 pcGradient(int slot, float invRange, vec3 p) {
  vec3 g = vec3(0.0f);
  for (int m = 0; m < 3; ++m) {
    vec3 a, b;
    precise float span;
    pcStencil(p, m, a, b, span);
    precise float gm = (pcChannelValue(slot, a) - pcChannelValue(slot, b)) / span * invRange;
    g[m] = span > 0.0f ? gm : 0.0f;
  }
  return g;
}

// ChannelSampler::gradientMagnitudePerVoxel: g = ‖∇f̂‖ in normalised value per voxel (§11.3).
float pcGradientMagnitudePerVoxel(int slot, float invRange, vec3 p) {
  precise float g2 = 0.0f;
  for (int m = 0; m < 3; ++m) {
    float h = P.gridSpacing[m];
    vec3 a, b;
    precise float span;
    pcStencil(p, m, a, b, span);
    precise float d = (pcChannelValue(slot, a) - pcChannelValue(slot, b)) * (h / span) * invRange;
    if (span > 0.0f) g2 += d * d;
  }
  return sqrt(g2);
}

