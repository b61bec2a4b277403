// render.volume_box (docs/algorithms.md §1.2): the node-centred box (default) and the labelled
// OpenGL compatibility box [−½, N − ½] voxels with clamp-to-edge — box extents, reconstruction
// in the half-texel shell (grid and analytic, both lanes), gradients there, the scene key and
// what a render sees (a longer path through the box, rays that only cross the shell).
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "io/scene_io.h"
#include "peakcast/renderer.h"
#include "peakcast/volume.h"
#include "volume/sampler.h"

namespace peakcast {
namespace {

using io::Json;

/// f = i + 2j + 3k at node (i, j, k): affine, exact in float.
Volume rampGrid(glm::ivec3 dims, glm::dvec3 spacing, glm::dvec3 origin) {
  Volume v;
  v.dims = dims;
  v.spacing = spacing;
  v.origin = origin;
  Channel c;
  c.name = "value";
  c.data.resize(v.nodeCount());
  std::size_t n = 0;
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) c.data[n++] = float(i + 2 * j + 3 * k);
  sanitizeChannel(c);
  v.channels.push_back(c);
  return v;
}

TfSpace valueSpace(const Volume& v) {
  TfSpace s;
  TfAxis a;
  a.channel = "value";
  a.channelIndex = 0;
  a.lo = v.channels[0].lo;
  a.hi = v.channels[0].hi;
  s.axes.push_back(a);
  return s;
}

TEST(VolumeBox, ExtentsAreTheNodeHullOrExactlyHalfAVoxelWider) {
  const Volume v = rampGrid({5, 4, 3}, {0.5, 2.0, 1.5}, {-1.0, 3.0, 0.25});
  EXPECT_EQ(v.boxLo(VolumeBox::kNode), v.origin);
  EXPECT_EQ(v.boxHi(VolumeBox::kNode), v.origin + glm::dvec3(4, 3, 2) * v.spacing);
  EXPECT_EQ(v.boxLo(VolumeBox::kNode), v.boxLo());
  EXPECT_EQ(v.boxHi(VolumeBox::kNode), v.boxHi());
  // [−½, N − ½]·h + o, exactly (all values here are dyadic).
  EXPECT_EQ(v.boxLo(VolumeBox::kOpenGlHalfTexel), glm::dvec3(-1.25, 2.0, -0.5));
  EXPECT_EQ(v.boxHi(VolumeBox::kOpenGlHalfTexel), glm::dvec3(-1.0 + 4.5 * 0.5, 3.0 + 3.5 * 2.0, 0.25 + 2.5 * 1.5));
  EXPECT_STREQ(volumeBoxName(VolumeBox::kNode), "node");
  EXPECT_STREQ(volumeBoxName(VolumeBox::kOpenGlHalfTexel), "opengl-half-texel");
}

// Clamp-to-edge: at index −0.25 (inside the shell) every lane reads node 0's value exactly; at
// N − 0.75 the last node's; inside the node hull the option changes no bit.
template <class L>
void expectClampToEdge() {
  const Volume v = rampGrid({5, 4, 3}, {0.5, 2.0, 1.5}, {-1.0, 3.0, 0.25});
  const TfSpace space = valueSpace(v);
  const TfSpaceSampler node(v, space), gl(v, space, VolumeBox::kOpenGlHalfTexel);
  const double range = v.channels[0].hi - v.channels[0].lo;  // 16
  auto at = [&](double i, double j, double k) {
    const glm::dvec3 w = v.origin + glm::dvec3(i, j, k) * v.spacing;
    return Vec3<L>(L(w.x), L(w.y), L(w.z));
  };
  L u = L(-1);
  gl.eval(at(-0.25, 1.0, 1.0), &u);
  EXPECT_EQ(u, L((0 + 2 + 3) / range));  // node (0, 1, 1)
  gl.eval(at(4.25, 2.0, 0.0), &u);
  EXPECT_EQ(u, L((4 + 4 + 0) / range));  // node (4, 2, 0)
  gl.eval(at(-0.5, -0.5, -0.5), &u);     // the box corner: node 0
  EXPECT_EQ(u, L(0));
  gl.eval(at(4.5, 3.5, 2.5), &u);        // the far corner: the last node
  EXPECT_EQ(u, L(1));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int n = 0; n < 500; ++n) {
    const Vec3<L> p = at(U(rng) * 4, U(rng) * 3, U(rng) * 2);
    L a = L(-1), b = L(-2);
    node.eval(p, &a);
    gl.eval(p, &b);
    ASSERT_EQ(a, b) << "inside the node hull the option must not change a bit";
  }
}

TEST(VolumeBox, ShellReadsTheFaceNodesInDouble) { expectClampToEdge<double>(); }
TEST(VolumeBox, ShellReadsTheFaceNodesInFloat) { expectClampToEdge<float>(); }

TEST(VolumeBox, EvalChannelClampsToEdge) {
  const Volume v = rampGrid({5, 4, 3}, {1.0, 1.0, 1.0}, {0.0, 0.0, 0.0});
  EXPECT_EQ(evalChannel(v, v.channels[0], {-0.25, 1.0, 1.0}, VolumeBox::kOpenGlHalfTexel), 5.0);
  EXPECT_EQ(evalChannel(v, v.channels[0], {-7.0, 1.0, 1.0}, VolumeBox::kOpenGlHalfTexel), 5.0);
  EXPECT_EQ(evalChannel(v, v.channels[0], {1.5, 1.25, 0.5}, VolumeBox::kOpenGlHalfTexel), 1.5 + 2.5 + 1.5);
}

// Analytic fields keep their definition over the node hull; in the shell they are read at
// the point clamped onto it (the analytic form of clamp-to-edge), so their range stays [0, 1].
TEST(VolumeBox, AnalyticFieldsReadTheClampedPoint) {
  Volume v;
  v.dims = {21, 21, 21};
  v.channels.push_back(makeAnalyticChannel("value", FieldKind::kMarschnerLobb, {}));
  const TfSpace space = [&] {
    TfSpace s;
    TfAxis a;
    a.channel = "value";
    a.channelIndex = 0;
    a.lo = 0.0;
    a.hi = 1.0;
    s.axes.push_back(a);
    return s;
  }();
  const TfSpaceSampler node(v, space), gl(v, space, VolumeBox::kOpenGlHalfTexel);
  const glm::dvec3 outside(-0.4, 10.3, 20.45), projected(0.0, 10.3, 20.0);
  double a = -1, b = -2;
  gl.eval(Vec3<double>::from(outside), &a);
  node.eval(Vec3<double>::from(projected), &b);
  EXPECT_EQ(a, b);
  EXPECT_EQ(evalChannel(v, v.channels[0], outside, VolumeBox::kOpenGlHalfTexel),
            evalChannel(v, v.channels[0], projected));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0.0, 20.0);
  for (int n = 0; n < 200; ++n) {
    const Vec3<float> p(float(U(rng)), float(U(rng)), float(U(rng)));
    float x = -1, y = -2;
    node.eval(p, &x);
    gl.eval(p, &y);
    ASSERT_EQ(x, y);
  }
}

// §11.2 in the shell: stencil points clamped into the larger box, each read clamp-to-edge,
// divided by the span covered. f = x (i + 2j + 3k along x, normalised by 1/16).
TEST(VolumeBox, GradientsUseTheClampedMappingInTheShell) {
  const Volume v = rampGrid({5, 4, 3}, {1.0, 1.0, 1.0}, {0.0, 0.0, 0.0});
  const ChannelSampler node(v, 0, 0.0, 16.0), gl(v, 0, 0.0, 16.0, VolumeBox::kOpenGlHalfTexel);
  // At x = −0.5 (the face of the larger box): a = 0.5 reads 0.5, b = −0.5 reads node 0 (0),
  // span 1 → ∂f/∂x = 0.5/16.
  EXPECT_EQ(gl.gradient(Vec3<double>(-0.5, 1.0, 1.0)).x, 0.5 / 16.0);
  // At x = 0.25: a = 1.25, b = −0.75 clamped to −0.5 (reads 0); span 1.75 → 1.25/1.75/16.
  EXPECT_EQ(gl.gradient(Vec3<double>(0.25, 1.0, 1.0)).x, 1.25 / 1.75 / 16.0);
  // The node box differences one-sidedly at the face instead: (1 − 0)/1.
  EXPECT_EQ(node.gradient(Vec3<double>(0.0, 1.0, 1.0)).x, 1.0 / 16.0);
  // Inside, one voxel from every face, both agree bit for bit.
  const Vec3<double> p(2.25, 1.5, 1.0);
  EXPECT_EQ(gl.gradient(p).x, node.gradient(p).x);
  EXPECT_EQ(gl.gradient(p).y, node.gradient(p).y);
  EXPECT_EQ(gl.gradientMagnitudePerVoxel(p), node.gradientMagnitudePerVoxel(p));
}

// A ramp scene with a constant TF opacity a = 0.1 per voxel, looked at orthographically along
// z: the path through the box is (N − 1)h = 8 voxels in the node box and N h = 9 under the
// option, so A = 1 − (1 − a)^8 or 1 − (1 − a)^9; a ray at x = −0.25 (the shell only) misses the node
// box and crosses 9 voxels of the larger one.
std::string slabScene(const std::string& box) {
  return std::string(R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [1, 0, 0], "dims": [9, 9, 9]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "piecewise-linear", "alpha": "opacity", "resolution": 16, "filter": "linear",
                          "points": [[0, 0.1, [1, 1, 1]], [1, 0.1, [1, 1, 1]]]},
    "camera": {"projection": "orthographic", "eye": [4, 4, 30], "target": [4, 4, 4], "up": [0, 1, 0],
               "height": 5, "size": [20, 20]},
    "render": {"mode": "postclass", "dt": 0.75)") +
         (box.empty() ? std::string() : ", \"volume_box\": \"" + box + "\"") + "}}";
}

Film renderText(const std::string& text, Precision precision) {
  Expected<io::LoadedScene> l = io::loadSceneText(text, "slab", "", Json{{"render", {{"precision", precisionName(precision)}}}});
  EXPECT_TRUE(l) << l.status().message();
  Expected<Film> f = render(l->scene);
  EXPECT_TRUE(f) << f.status().message();
  return *f;
}

TEST(VolumeBox, RenderedPathLengthGrowsByOneVoxel) {
  for (Precision precision : {Precision::kDouble, Precision::kFloat}) {
    SCOPED_TRACE(precisionName(precision));
    const double tol = precision == Precision::kDouble ? 1e-12 : 2e-6;
    const Film node = renderText(slabScene(""), precision);
    const Film gl = renderText(slabScene("opengl-half-texel"), precision);
    // Pixel (p, q) centre at x = −1 + (p + ½)/2, y = 9 − (q + ½)/2: p = 10, q = 10 is (4.25, 3.75).
    auto alpha = [](const Film& f, int p, int q) { return f.rgba[4 * (std::size_t(q) * f.width + p) + 3]; };
    const double keep = 1.0 - 0.1;  // a = 0.1: exact C7 in double, a float texel (within tol) in float
    EXPECT_NEAR(alpha(node, 10, 10), 1.0 - std::pow(keep, 8), tol);
    EXPECT_NEAR(alpha(gl, 10, 10), 1.0 - std::pow(keep, 9), tol);
    // x = −0.25: in the shell only.
    EXPECT_EQ(alpha(node, 1, 10), 0.0);
    EXPECT_NEAR(alpha(gl, 1, 10), 1.0 - std::pow(keep, 9), tol);
    // x = −0.75: outside both.
    EXPECT_EQ(alpha(gl, 0, 10), 0.0);
  }
}

TEST(VolumeBox, SceneKeyIsRecordedAndCheckedAndTheDefaultKeepsTheHash) {
  Expected<io::LoadedScene> absent = io::loadSceneText(slabScene(""), "slab", "", Json());
  Expected<io::LoadedScene> gl = io::loadSceneText(slabScene("opengl-half-texel"), "slab", "", Json());
  Expected<io::LoadedScene> viaPatch =
      io::loadSceneText(slabScene(""), "slab", "", Json{{"render", {{"volume_box", "opengl-half-texel"}}}});
  ASSERT_TRUE(absent && gl && viaPatch);
  EXPECT_EQ(absent->scene.render.volumeBox, VolumeBox::kNode);
  EXPECT_FALSE(absent->resolved["render"].contains("volume_box"));  // scenes without it keep their hash
  EXPECT_EQ(gl->scene.render.volumeBox, VolumeBox::kOpenGlHalfTexel);
  EXPECT_EQ(gl->resolved["render"]["volume_box"], "opengl-half-texel");
  EXPECT_EQ(viaPatch->resolved["render"]["volume_box"], "opengl-half-texel");
  EXPECT_EQ(viaPatch->hash, gl->hash);
  EXPECT_NE(gl->hash, absent->hash);
  Expected<io::LoadedScene> bad = io::loadSceneText(slabScene("cell"), "slab.json", "", Json());
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(bad.status().message().find("slab.json"), std::string::npos) << bad.status().message();
  EXPECT_NE(bad.status().message().find("volume_box"), std::string::npos) << bad.status().message();
}

}  // namespace
}  // namespace peakcast
