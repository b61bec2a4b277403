// The extremes matrix: every DVR mode × every extreme of docs/algorithms.md §14 — Δt, Δs, W, a
// zero-length chord, grazing / edge / face-plane rays, the eye inside the box, both
// projections, reference opacity 1, Gaussians of exponent 2^14 and 2^30, NaN/Inf voxels, a
// channel with no finite value, denormal opacities, 8- and 16-bit data.
//
// Every case asserts: a valid film (expectFiniteFilm: RGB and alpha finite in range, depth
// finite or +∞); every ray that misses the box (§1.4 slab test, recomputed here) is the
// background exactly with alpha 0; bounded work (segments ≤ rays_hit·(diag/Δt + 2), samples
// ≤ segments·(the mode's per-segment bound), cap hits ≤ segments); and the case's own
// invariant where one applies (§15 I1, I11, C5, §14.1–§14.3). Images are 1×1 to 4×4 and the
// volume is an 8³ box, so the whole matrix stays within seconds.
//
// Each mode runs with one TF kind it accepts (kProfiles), so that together the modes cover
// 1-D and 2-D textures (linear and nearest), Gaussian lobes, sup-of-Gaussians and a product.
// Parameter names are `<mode>_<case>` with '-' written '_' and exponents as `1em4` (gtest
// names allow only letters, digits and '_').
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "io/volume_io.h"
#include "render/scene_builders.h"
#include "test_util.h"

namespace peakcast {
namespace {

using io::Json;
using test::renderOrDie;
using test::sceneFromJson;

// ---------------------------------------------------------------------------------------------
// Modes and the TF each one runs with.

enum class TfKind { kPwl1d, kTexture2d, kLobes2d, kSupGauss2d, kProduct2d };

struct Profile {
  std::string_view mode;  ///< as in kModes
  TfKind kind;
  const char* filter;     ///< texture kinds: the lookup filter
};

// preint-box needs a nearest 2-D texture, the scanline modes a texture, peak-separable a
// separable TF, preint and peak1d M = 1; the rest accept anything.
constexpr Profile kProfiles[] = {
    {"postclass", TfKind::kPwl1d, "linear"},
    {"preclass", TfKind::kLobes2d, "linear"},
    {"preint", TfKind::kPwl1d, "linear"},
    {"chord-integrate", TfKind::kProduct2d, "linear"},
    {"preint-box", TfKind::kTexture2d, "nearest"},
    {"peak1d", TfKind::kPwl1d, "linear"},
    {"peak-separable", TfKind::kSupGauss2d, "linear"},
    {"peak-chord", TfKind::kSupGauss2d, "linear"},
    {"peak-spline", TfKind::kTexture2d, "linear"},
    {"peak-dda", TfKind::kTexture2d, "nearest"},
    {"peak-wu", TfKind::kPwl1d, "nearest"},
    {"peak-slab", TfKind::kTexture2d, "linear"},
};
// Modes in kModes that are not segment integrators (the mesh oracle): not in the matrix.
constexpr std::string_view kNonDvrModes[] = {"isosurface-mesh"};

int dims(const Profile& p) { return p.kind == TfKind::kPwl1d ? 1 : 2; }
bool isScanline(const Profile& p) { return p.mode == "peak-dda" || p.mode == "peak-wu" || p.mode == "peak-slab"; }
bool isPeakMarch(const Profile& p) { return p.mode == "peak-chord" || p.mode == "peak-spline"; }

// ---------------------------------------------------------------------------------------------
// The cases.

enum class Case {
  kDt1em4, kDt1em2, kDt1, kDt8, kDtOverDiagonal,
  kDs1em3, kDs0p5, kDs2, kDs64, kDs1e6,
  kW1, kW2, kW256, kW4096, kW65536,
  kZeroChord,
  kFacePlanesNear, kFacePlanesFar, kGrazeEdge, kParallelOutside,
  kEyeInside, kEyeOnCorner, kOrthographic, kPerspective,
  kOpacity1, kGauss2p14, kGauss2p30,
  kNanInfVoxels, kAllNanChannel, kDenormal, kDenormalFloat, kUint8, kUint16,
};

struct CaseInfo {
  Case id;
  const char* name;
};
constexpr CaseInfo kCases[] = {
    {Case::kDt1em4, "dt_1em4"}, {Case::kDt1em2, "dt_1em2"}, {Case::kDt1, "dt_1"}, {Case::kDt8, "dt_8"},
    {Case::kDtOverDiagonal, "dt_1e3"},
    {Case::kDs1em3, "ds_1em3"}, {Case::kDs0p5, "ds_0p5"}, {Case::kDs2, "ds_2"}, {Case::kDs64, "ds_64"},
    {Case::kDs1e6, "ds_1e6"},
    {Case::kW1, "W_1"}, {Case::kW2, "W_2"}, {Case::kW256, "W_256"}, {Case::kW4096, "W_4096"},
    {Case::kW65536, "W_65536"},
    {Case::kZeroChord, "zero_chord"},
    {Case::kFacePlanesNear, "face_planes_near"}, {Case::kFacePlanesFar, "face_planes_far"},
    {Case::kGrazeEdge, "graze_edge"}, {Case::kParallelOutside, "parallel_outside"},
    {Case::kEyeInside, "eye_inside"}, {Case::kEyeOnCorner, "eye_on_corner"},
    {Case::kOrthographic, "orthographic"}, {Case::kPerspective, "perspective"},
    {Case::kOpacity1, "opacity_1"}, {Case::kGauss2p14, "gauss_2p14"}, {Case::kGauss2p30, "gauss_2p30"},
    {Case::kNanInfVoxels, "nan_inf_voxels"}, {Case::kAllNanChannel, "all_nan_channel"},
    {Case::kDenormal, "denormal"}, {Case::kDenormalFloat, "denormal_float"},
    {Case::kUint8, "uint8"}, {Case::kUint16, "uint16"},
};

/// W = 65536 only for 1-D textures and analytic TFs (a 2-D texture of 65536 × 4 texels would
/// only test the JSON reader; the 2-D textures stop at 4096 × 4).
bool applies(const Profile& p, Case c) { return c != Case::kW65536 || p.kind != TfKind::kTexture2d; }

struct Param {
  const Profile* profile;
  CaseInfo c;
};

std::vector<Param> allParams() {
  std::vector<Param> out;
  for (const ModeInfo& m : kModes)
    for (const Profile& p : kProfiles)
      if (p.mode == m.name)
        for (const CaseInfo& c : kCases)
          if (applies(p, c.id)) out.push_back({&p, c});
  return out;
}

std::string paramName(const ::testing::TestParamInfo<Param>& info) {
  std::string s(info.param.profile->mode);
  std::replace(s.begin(), s.end(), '-', '_');
  return s + "_" + info.param.c.name;
}

// ---------------------------------------------------------------------------------------------
// Scene pieces (JSON, loaded by the same loader users use).

constexpr int kDims = 8;                    // box [0, 7]^3
constexpr double kBoxHi = kDims - 1.0;
constexpr int kDefaultW = 256;
constexpr double kDenormalAlpha = 1e-39;    // §14.3: below FLT_MIN, a float denormal
constexpr double kOpaqueExtinction = 1e300; // a = 1 − e^{−1e300} = 1 exactly, κ finite
constexpr double kPeakExtinction = 50.0;    // a = 1 − e^{−50} = 1 in double

Json rgb(double r, double g, double b) { return Json::array({r, g, b}); }
const Json kWarm = rgb(1.0, 0.8, 0.3), kCool = rgb(0.2, 0.4, 1.0), kRed = rgb(0.9, 0.2, 0.1);

enum class Shape { kBump, kOpaque, kDenormal, kGauss };

// 1-D piecewise-linear, opacity meaning. The bump is a plateau a = 0.3 on [0.35, 0.65] (a C7
// peak at 0.5, and constant around 0.5 for the zero-chord I1 check) over a floor of 0.02.
Json pwl1d(int W, const char* filter, Shape shape) {
  Json pts = Json::array();
  if (shape == Shape::kBump) {
    pts = Json::array({Json::array({0.0, 0.02, kCool}), Json::array({0.3, 0.02, kCool}),
                       Json::array({0.35, 0.3, kWarm}), Json::array({0.65, 0.3, kWarm}),
                       Json::array({0.7, 0.02, kRed}), Json::array({1.0, 0.02, kRed})});
  } else {
    const double x = shape == Shape::kOpaque ? 1.0 : kDenormalAlpha;
    pts = Json::array({Json::array({0.0, x, kWarm}), Json::array({1.0, x, kWarm})});
  }
  return {{"type", "piecewise-linear"}, {"alpha", "opacity"}, {"resolution", W}, {"filter", filter}, {"points", pts}};
}

// W × min(W, 4) explicit texels, opacity meaning; every colour component > 0.
Json texture2d(int W, const char* filter, Shape shape) {
  const int W1 = std::min(W, 4);
  Json rgba = Json::array();
  for (int j = 0; j < W1; ++j)
    for (int i = 0; i < W; ++i) {
      const double u0 = (i + 0.5) / W;
      double x = std::abs(u0 - 0.5) < 0.15 ? 0.3 : 0.02;
      if (shape == Shape::kOpaque) x = 1.0;
      if (shape == Shape::kDenormal) x = kDenormalAlpha;
      rgba.push_back(0.1 + 0.9 * u0);
      rgba.push_back((j + 0.5) / W1);
      rgba.push_back(0.5);
      rgba.push_back(x);
    }
  return {{"type", "texture"}, {"resolution", {W, W1}}, {"filter", filter}, {"alpha", "opacity"}, {"rgba", rgba}};
}

// σ of a Gaussian of exponent k: x = h·exp(−k(u − μ)²) = h·exp(−½((u − μ)/σ)²).
double sigmaOf(double k) { return 1.0 / std::sqrt(2.0 * k); }
// σ of the other axes of an M-D Gaussian: the feature is a ridge u_0 = μ, which rays cross.
constexpr double kRidgeSigma = 1e3;

// A Gaussian of exponent k on axis 0 rasterised into an M-D texture of W texels per axis,
// centred on a texel centre so the one-texel spike survives rasterisation.
Json rasterGauss(int M, int W, const char* filter, double k) {
  const double mu = (W / 2 + 0.5) / W;
  Json mean = Json::array(), sig = Json::array();
  for (int m = 0; m < M; ++m) mean.push_back(mu), sig.push_back(m == 0 ? sigmaOf(k) : kRidgeSigma);
  return {{"type", "gaussian"}, {"rasterize", W}, {"filter", filter},
          {"lobes", Json::array({Json{{"mean", mean}, {"sigma", sig}, {"height", kPeakExtinction}, {"color", kWarm}}})}};
}

Json lobes(int M, int W, Shape shape, double k) {
  auto lobe = [&](double mean, double sigma, double height, const Json& color, double sigmaRest = -1.0) {
    Json mu = Json::array(), sig = Json::array();
    for (int m = 0; m < M; ++m) mu.push_back(mean), sig.push_back(m > 0 && sigmaRest > 0.0 ? sigmaRest : sigma);
    return Json{{"mean", mu}, {"sigma", sig}, {"height", height}, {"color", color}};
  };
  Json ls = Json::array();
  switch (shape) {
    case Shape::kBump:
      ls.push_back(lobe(0.5, 0.25, 0.5, kWarm));
      ls.push_back(lobe(0.2, 0.1, 0.3, kCool));
      break;
    case Shape::kOpaque: ls.push_back(lobe(0.5, 10.0, kOpaqueExtinction, kWarm)); break;
    case Shape::kDenormal: ls.push_back(lobe(0.5, 10.0, kDenormalAlpha, kWarm)); break;
    case Shape::kGauss: ls.push_back(lobe(0.5, sigmaOf(k), kPeakExtinction, kWarm, kRidgeSigma)); break;
  }
  return {{"type", "gaussian"}, {"effective_resolution", W}, {"lobes", ls}};
}

Json supGauss(int M, int W, Shape shape, double k) {
  double kk = 64.0, h = 0.5;
  if (shape == Shape::kOpaque) kk = 1.0, h = kOpaqueExtinction;
  if (shape == Shape::kDenormal) kk = 1.0, h = kDenormalAlpha;
  if (shape == Shape::kGauss) kk = k, h = kPeakExtinction;
  Json centres = Json::array();
  for (int m = 0; m < M; ++m) centres.push_back(0.5);
  return {{"type", "sup-gaussian"}, {"k", kk}, {"centres", centres}, {"height", h}, {"effective_resolution", W}};
}

// Axis 0: a 1-D texture (or a 1-D sup-of-Gaussians for kGauss); axis 1: a broad 1-D lobe.
Json product2d(int W, Shape shape, double k) {
  Json f0 = shape == Shape::kGauss ? supGauss(1, W, shape, k) : pwl1d(W, "linear", shape);
  Json f1;
  switch (shape) {
    case Shape::kBump: f1 = lobes(1, W, Shape::kBump, 0); break;
    case Shape::kOpaque: f1 = lobes(1, W, Shape::kOpaque, 0); break;
    case Shape::kDenormal:  // a1 = 1 − e^{−50}: the product's opacity is the denormal a0
    case Shape::kGauss:
      f1 = {{"type", "gaussian"}, {"effective_resolution", W},
            {"lobes", Json::array({Json{{"mean", Json::array({0.5})},
                                        {"sigma", Json::array({shape == Shape::kGauss ? 0.3 : 10.0})},
                                        {"height", kPeakExtinction}, {"color", kCool}}})}};
      break;
  }
  f0["axes"] = Json::array({0});
  f1["axes"] = Json::array({1});
  return {{"type", "product"}, {"factors", {f0, f1}}};
}

Json tfJson(const Profile& p, int W, Shape shape, double k = 0.0) {
  switch (p.kind) {
    case TfKind::kPwl1d:
      return shape == Shape::kGauss ? rasterGauss(1, 4096, p.filter, k) : pwl1d(W, p.filter, shape);
    case TfKind::kTexture2d:
      return shape == Shape::kGauss ? rasterGauss(2, 256, p.filter, k) : texture2d(W, p.filter, shape);
    case TfKind::kLobes2d: return lobes(2, W, shape, k);
    case TfKind::kSupGauss2d: return supGauss(2, W, shape, k);
    case TfKind::kProduct2d: return product2d(W, shape, k);
  }
  return Json();
}

Json analyticVolume() {
  return {{"dims", {kDims, kDims, kDims}},
          {"fields", Json::array({Json{{"name", "a"}, {"generator", "marschner-lobb"}},
                                  Json{{"name", "b"}, {"generator", "ramp"}, {"gradient", {1.0, 0.5, 0.25}}}})}};
}

// Both channels constant: a zero-gradient ramp is 0 (C6), mapped to û = 0.5 by the range [−1, 1].
Json constantVolume() {
  return {{"dims", {kDims, kDims, kDims}},
          {"fields", Json::array({Json{{"name", "a"}, {"generator", "ramp"}, {"gradient", {0, 0, 0}}},
                                  Json{{"name", "b"}, {"generator", "ramp"}, {"gradient", {0, 0, 0}}}})}};
}

Json tfSpace(const Profile& p, bool constant) {
  Json axes = Json::array();
  for (const char* c : {"a", "b"}) {
    if (int(axes.size()) == dims(p)) break;
    Json a{{"channel", c}};
    if (constant) a["range"] = {-1.0, 1.0};
    axes.push_back(a);
  }
  return axes;
}

Json perspective(const Json& eye, const Json& target, double fov, int w, int h, const Json& up = {0, 0, 1}) {
  return {{"projection", "perspective"}, {"eye", eye}, {"target", target}, {"up", up}, {"fov_deg", fov}, {"size", {w, h}}};
}
Json orthographic(const Json& eye, const Json& target, double height, int w, int h, const Json& up) {
  return {{"projection", "orthographic"}, {"eye", eye}, {"target", target}, {"up", up}, {"height", height}, {"size", {w, h}}};
}
// Along +z through the whole box: every ray has t_in = 3, t_out = 10, path 7.
Json throughBoxCamera(int n) { return orthographic({3.5, 3.5, -3.0}, {3.5, 3.5, 0.0}, 2.0, n, n, {0, 1, 0}); }

// ---------------------------------------------------------------------------------------------
// Raw volumes (§1.2 sanitising, 8/16-bit data): bytes written here, loaded by the scene loader.

constexpr int kNodes = kDims * kDims * kDims;

template <class T>
void writeLittleEndian(const std::string& path, const std::vector<T>& values) {
  std::vector<unsigned char> bytes;
  for (T v : values) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
    bytes.insert(bytes.end(), b, b + sizeof(T));
  }
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

std::string writeSidecar(const test::TempDir& dir, const std::string& dtype) {
  Json j{{"peakcast_raw", 1}, {"dims", {kDims, kDims, kDims}}, {"dtype", dtype}, {"byte_order", "little"},
         {"channels", Json::array({Json{{"name", "a"}, {"file", "a.raw"}}, Json{{"name", "b"}, {"file", "b.raw"}}})}};
  const std::string path = dir.file("volume.json");
  test::writeText(path, j.dump());
  return path;
}

double smooth(int idx, double phase) {
  const int i = idx % kDims, j = (idx / kDims) % kDims, k = idx / (kDims * kDims);
  return 0.5 + 0.4 * std::sin(0.9 * i + 0.5 * j + phase) * std::cos(0.7 * k - phase);
}

// Non-finite voxels injected per channel, and the counts §1.2's report must give.
struct Injected {
  std::vector<int> nan, posInf, negInf;
};
const Injected kInjectedA{{0, 77, 300}, {123}, {200, kNodes - 1}};
const Injected kInjectedB{{5}, {6, 7}, {}};

std::vector<float> floatChannel(double phase, const Injected& inj) {
  std::vector<float> v(kNodes);
  for (int i = 0; i < kNodes; ++i) v[std::size_t(i)] = float(smooth(i, phase));
  for (int i : inj.nan) v[std::size_t(i)] = std::numeric_limits<float>::quiet_NaN();
  for (int i : inj.posInf) v[std::size_t(i)] = std::numeric_limits<float>::infinity();
  for (int i : inj.negInf) v[std::size_t(i)] = -std::numeric_limits<float>::infinity();
  return v;
}

template <class T>
std::vector<T> integerChannel(int mulI, int mulJ, int mulK) {
  const std::uint64_t range = std::uint64_t(std::numeric_limits<T>::max()) + 1;
  std::vector<T> v(kNodes);
  for (int idx = 0; idx < kNodes; ++idx) {
    const int i = idx % kDims, j = (idx / kDims) % kDims, k = idx / (kDims * kDims);
    v[std::size_t(idx)] = T(std::uint64_t(i * mulI + j * mulJ + k * mulK) % range);
  }
  v.front() = 0;  // both extremes of the type present
  v.back() = std::numeric_limits<T>::max();
  return v;
}

std::string writeRawVolume(const test::TempDir& dir, Case c) {
  switch (c) {
    case Case::kNanInfVoxels:
      writeLittleEndian(dir.file("a.raw"), floatChannel(0.0, kInjectedA));
      writeLittleEndian(dir.file("b.raw"), floatChannel(1.3, kInjectedB));
      return writeSidecar(dir, "float32");
    case Case::kAllNanChannel:
      writeLittleEndian(dir.file("a.raw"), std::vector<float>(kNodes, std::numeric_limits<float>::quiet_NaN()));
      writeLittleEndian(dir.file("b.raw"), floatChannel(1.3, {}));
      return writeSidecar(dir, "float32");
    case Case::kUint8:
      writeLittleEndian(dir.file("a.raw"), integerChannel<std::uint8_t>(37, 11, 5));
      writeLittleEndian(dir.file("b.raw"), integerChannel<std::uint8_t>(9, 3, 50));
      return writeSidecar(dir, "uint8");
    default:
      writeLittleEndian(dir.file("a.raw"), integerChannel<std::uint16_t>(9001, 1234, 777));
      writeLittleEndian(dir.file("b.raw"), integerChannel<std::uint16_t>(3, 20011, 4099));
      return writeSidecar(dir, "uint16");
  }
}

bool isRawCase(Case c) {
  return c == Case::kNanInfVoxels || c == Case::kAllNanChannel || c == Case::kUint8 || c == Case::kUint16;
}

// ---------------------------------------------------------------------------------------------
// The scene of one (mode, case).

int caseW(Case c) {
  switch (c) {
    case Case::kW1: return 1;
    case Case::kW2: return 2;
    case Case::kW4096: return 4096;
    case Case::kW65536: return 65536;
    default: return kDefaultW;
  }
}

Json caseScene(const Profile& p, Case c, const std::string& rawSidecar) {
  const bool constant = c == Case::kZeroChord;
  Shape shape = Shape::kBump;
  double k = 0.0;
  if (c == Case::kOpacity1) shape = Shape::kOpaque;
  if (c == Case::kDenormal || c == Case::kDenormalFloat) shape = Shape::kDenormal;
  if (c == Case::kGauss2p14) shape = Shape::kGauss, k = 16384.0;
  if (c == Case::kGauss2p30) shape = Shape::kGauss, k = 1073741824.0;
  const int W = caseW(c);

  Json doc{{"peakcast", 1}};
  doc["volume"] = rawSidecar.empty() ? (constant ? constantVolume() : analyticVolume()) : Json{{"file", rawSidecar}};
  doc["tf_space"] = tfSpace(p, constant);
  doc["transfer_function"] = tfJson(p, W, shape, k);
  doc["camera"] = perspective({14, 12, 10}, {3.5, 3.5, 3.5}, 40.0, 4, 4);  // 12 of 16 rays hit
  Json render{{"mode", std::string(p.mode)}, {"dt", 1.0}, {"ds", 2.0}};
  const Json background = rgb(0.25, 0.5, 0.75);  // misses must be exactly this

  switch (c) {
    case Case::kDt1em4:  // ~1.2e5 segments per ray: one ray
      render["dt"] = 1e-4;
      doc["camera"]["size"] = {1, 1};
      break;
    case Case::kDt1em2:
      render["dt"] = 1e-2;
      doc["camera"]["size"] = {2, 2};
      break;
    case Case::kDt1: break;
    case Case::kDt8: render["dt"] = 8.0; break;
    case Case::kDtOverDiagonal: render["dt"] = 1e3; break;  // the box diagonal is 7√3 ≈ 12.1
    case Case::kDs1em3:
      render["ds"] = 1e-3;
      render["max_tf_samples"] = 2048;  // n ≈ 256·|Δf|/10⁻³ per segment: the cap must bite
      break;
    case Case::kDs0p5: render["ds"] = 0.5; break;
    case Case::kDs2: render["ds"] = 2.0; break;
    case Case::kDs64: render["ds"] = 64.0; break;
    case Case::kDs1e6: render["ds"] = 1e6; break;
    case Case::kZeroChord:
      doc["camera"] = throughBoxCamera(2);
      render["dt"] = 0.7;  // first and last segments shorter than Δt
      break;
    case Case::kFacePlanesNear:
      // Ray origins x, y ∈ {2, 1, 0, −1} (exact): rays in the faces x = 0 and y = 0, along the
      // edge x = y = 0, and parallel to those faces one unit outside (misses).
      doc["camera"] = orthographic({0.5, 0.5, -5.0}, {0.5, 0.5, 0.0}, 2.0, 4, 4, {0, 1, 0});
      render["background"] = background;
      break;
    case Case::kFacePlanesFar:  // origins x, y ∈ {8, 7, 6, 5}: the faces x = 7, y = 7
      doc["camera"] = orthographic({6.5, 6.5, -5.0}, {6.5, 6.5, 0.0}, 2.0, 4, 4, {0, 1, 0});
      render["background"] = background;
      break;
    case Case::kGrazeEdge:
      // The central ray only touches the edge x = y = 0 (a miss, or a chord of rounding size);
      // its neighbours, ~4e-8 beside it at the edge, cut tiny chords from the box or pass outside.
      doc["camera"] = perspective({-5.0, 5.0, 3.5}, {0.0, 0.0, 3.5}, 1e-6, 3, 3);
      render["background"] = background;
      break;
    case Case::kParallelOutside:  // parallel to the face x = 0, one denormal outside it
      doc["camera"] = orthographic({-5e-324, 3.5, -5.0}, {-5e-324, 3.5, 0.0}, 1.0, 1, 1, {0, 1, 0});
      render["background"] = background;
      break;
    case Case::kEyeInside:
      doc["camera"] = perspective({3.5, 3.2, 3.7}, {7, 7, 0}, 90.0, 4, 4);
      break;
    case Case::kEyeOnCorner:  // a 30° cone around the diagonal stays inside the octant
      doc["camera"] = perspective({0, 0, 0}, {7, 7, 7}, 30.0, 4, 4);
      break;
    case Case::kOrthographic:
      doc["camera"] = orthographic({20, 15, 11}, {3.5, 3.5, 3.5}, 6.0, 4, 4, {0, 0, 1});
      render["background"] = background;
      break;
    case Case::kPerspective:  // close and wide: 7 of 25 rays hit, at up to ~45° off axis
      doc["camera"] = perspective({9, 8, 7}, {3.5, 3.5, 3.5}, 100.0, 5, 5);
      render["background"] = background;
      break;
    case Case::kOpacity1: doc["camera"] = throughBoxCamera(2); break;
    case Case::kDenormalFloat: render["precision"] = "float"; break;
    default: break;
  }
  if (p.mode == "preint" && (W >= 4096 || shape == Shape::kGauss)) {
    // A table of W_pi = W nodes would hold W² entries (512 MiB at 4096; 65536 is refused, see
    // ExtremesRejections): the texture keeps its W, the table is coarser (and, at 65536, its
    // sub-sample lattice too).
    render["preint"] = {{"resolution", 257}};
    if (W == 65536) render["preint"]["substeps"] = 16;
  }
  if (p.mode == "preint" && (c == Case::kDs1em3 || c == Case::kDs0p5 || c == Case::kDs2 || c == Case::kDs64 ||
                             c == Case::kDs1e6))
    render["preint"] = {{"variant", "exact"}};  // the table does not read Δs
  doc["render"] = render;
  return doc;
}

// ---------------------------------------------------------------------------------------------
// Checks.

/// §1.4's slab test, recomputed: the rays the renderer must treat as misses.
bool rayHitsBox(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& lo, const glm::dvec3& hi) {
  double tIn = 0.0, tOut = 0.0;
  return test::referenceSlab(o, d, lo, hi, tIn, tOut);
}

std::vector<bool> hitMask(const Scene& s) {
  std::vector<bool> hit;
  for (int q = 0; q < s.camera.height; ++q)
    for (int p = 0; p < s.camera.width; ++p) {
      glm::dvec3 o, d;
      s.camera.ray(p, q, o, d);
      hit.push_back(rayHitsBox(o, d, s.volume->boxLo(), s.volume->boxHi()));
    }
  return hit;
}

bool usesChordCount(const Profile& p, const Scene& s) {
  return p.mode == "chord-integrate" || isPeakMarch(p) ||
         (p.mode == "preint" && s.render.preint.variant == PreintVariant::kExact);
}

int maxTextureRes(const Scene& s) {
  const auto* t = std::get_if<TextureTf>(&s.tf);
  return t ? std::max({t->res[0], t->res[1], t->res[2]}) : 1;
}

/// TF samples one segment may take (RayContext counts): one classification for the
/// single-sample modes, n ≤ max_tf_samples for the quadratures, n + 1 for the peak marches
/// (C5: the ray's last segment also samples s = 1), P_max + 1 for peak1d, peak + regular for
/// peak-separable, and (N + 1) steps of ≤ 3^{M−1} texels, N < W, for the scanline modes.
double perSegmentSampleBound(const Profile& p, const Scene& s) {
  const double cap = double(s.render.maxTfSamples);
  if (usesChordCount(p, s)) return cap + 1.0;
  if (p.mode == "peak1d") return s.render.peak1d.maxPeaks + 1.0;
  if (p.mode == "peak-separable") return 2.0;
  if (isScanline(p)) return double(maxTextureRes(s)) * std::pow(3.0, dims(p) - 1);
  return 1.0;  // postclass, preclass, preint table, preint-box
}

bool singleSampleMode(const Profile& p, const Scene& s) {
  return p.mode == "postclass" || p.mode == "preclass" || p.mode == "preint-box" ||
         (p.mode == "preint" && s.render.preint.variant == PreintVariant::kTable);
}

void checkWork(const Profile& p, const Scene& s, const Film& f, const RenderStats& st, const std::vector<bool>& hit,
               const std::string& label) {
  const std::uint64_t rays = std::uint64_t(s.camera.width) * std::uint64_t(s.camera.height);
  const std::uint64_t hits = std::uint64_t(std::count(hit.begin(), hit.end(), true));
  EXPECT_EQ(st.rays, rays) << label;
  EXPECT_EQ(st.raysHit, hits) << label << ": the renderer's hits differ from §1.4's slab test";
  const glm::dvec3 e = s.volume->boxHi() - s.volume->boxLo();
  const double diag = std::sqrt(glm::dot(e, e));
  EXPECT_LE(double(st.segments), double(st.raysHit) * (diag / s.render.dt + 2.0)) << label;
  EXPECT_GE(st.samples, st.segments) << label << ": every segment classifies at least once";
  EXPECT_LE(double(st.samples), double(st.segments) * perSegmentSampleBound(p, s)) << label;
  if (singleSampleMode(p, s)) { EXPECT_EQ(st.samples, st.segments) << label; }
  EXPECT_LE(st.tfSampleCapHits, st.segments) << label;
  EXPECT_LE(st.raysCapped, st.raysHit) << label;
  EXPECT_EQ(st.raysCapped > 0, st.tfSampleCapHits > 0) << label;
  if (!usesChordCount(p, s)) { EXPECT_EQ(st.tfSampleCapHits, 0u) << label; }
  EXPECT_LE(st.terminatedEarly, st.raysHit) << label;
  std::uint64_t filmSamples = 0;
  for (std::uint32_t n : f.samples) filmSamples += n;
  EXPECT_EQ(filmSamples, st.samples) << label;
}

void checkMisses(const Scene& s, const Film& f, const std::vector<bool>& hit, const std::string& label) {
  const glm::dvec3 B = s.render.background;
  for (std::size_t i = 0; i < f.pixelCount(); ++i) {
    if (hit[i]) continue;
    const double* px = &f.rgba[4 * i];
    EXPECT_TRUE(px[0] == B.x && px[1] == B.y && px[2] == B.z && px[3] == 0.0 && f.depth[i] == HUGE_VAL)
        << label << ": missed pixel " << i << " is (" << px[0] << ", " << px[1] << ", " << px[2] << ", " << px[3]
        << "), depth " << f.depth[i] << ", not the background";
  }
}

// Reference opacity a = 1 − e^{−κ} and colour of the scene's TF at u (nearest texel for the
// scanline modes, which read stored texels whatever the filter, §10).
TfValue tfAt(const Profile& p, const Scene& s, const double* u) {
  if (isScanline(p)) {
    TextureTf t = std::get<TextureTf>(s.tf);
    t.filter = TfFilter::kNearest;
    return evalTf(TransferFunction(t), u);
  }
  return evalTf(s.tf, u);
}

void expectNearRel(double got, double want, double rel, const std::string& what) {
  EXPECT_NEAR(got, want, rel * std::abs(want)) << what;
}

// Zero-length chords (§14.1): f0 = f1 = (0.5, 0.5) on every segment of every ray.
void checkZeroChord(const Profile& p, const Scene& s, const Film& f, const RenderStats& st, const std::string& label) {
  const double u[2] = {0.5, 0.5};
  const TfValue v = tfAt(p, s, u);
  const double a = -std::expm1(-v.kappa);
  ASSERT_GT(a, 0.0) << label;
  ASSERT_EQ(st.raysHit, st.rays) << label;
  ASSERT_EQ(st.segments % st.rays, 0u) << label << ": every ray has the same lattice";
  const std::uint64_t nSeg = st.segments / st.rays;
  double T;
  double tol = 1e-12;
  if (isPeakMarch(p) || isScanline(p)) {
    // peak-chord n = 1, ρ̄ = a(f0); peak-spline's curve is constant; scanline N = 0, one texel
    // (§14.1). Constant peak opacity: every segment composites α = a exactly.
    T = 1.0;
    for (std::uint64_t i = 0; i < nSeg; ++i) T *= 1.0 - a;
  } else {
    // I1: T = (1 − a)^{L/dt_ref}, L = 7 — postclass, preclass, preint (the TF is constant over
    // the table's footprint at 0.5; 1e-9 by C10), chord-integrate (n = 1 at f0), preint-box (a
    // point box: its texel), peak1d and peak-separable (no peak on an empty half-open interval,
    // only the regular sample).
    T = std::pow(1.0 - a, 7.0 / s.dtRef());
    if (p.mode == "preint") tol = 1e-9;
  }
  for (std::size_t i = 0; i < f.pixelCount(); ++i) {
    const double* px = &f.rgba[4 * i];
    expectNearRel(px[3], 1.0 - T, tol, label + " alpha, pixel " + std::to_string(i));
    for (int c = 0; c < 3; ++c) expectNearRel(px[c], v.color[c] * (1.0 - T), tol, label + " colour " + std::to_string(c));
  }
  if (p.mode == "peak1d" || p.mode == "peak-separable") {
    // I11 (and its peak-separable twin): no peak on any segment, so the image is postclass
    // rule `back`, bit for bit.
    Scene post = s;
    post.render.mode = Mode::kPostclass;
    post.render.tagRule = TagRule::kBack;
    const Film g = renderOrDie(post);
    EXPECT_EQ(f.rgba, g.rgba) << label << ": differs from postclass rule back";
    EXPECT_EQ(f.depth, g.depth) << label;
  }
}

void checkCase(const Profile& p, Case c, const Scene& s, const Film& f, const RenderStats& st,
               const std::vector<bool>& hit, const std::string& label) {
  const std::uint64_t hits = st.raysHit;
  switch (c) {
    case Case::kDtOverDiagonal:  // §14.1: one segment [t_in, t_out] per hit ray
      EXPECT_EQ(st.segments, hits) << label;
      break;
    case Case::kDs1em3:
      if (usesChordCount(p, s)) {  // §14.2: n is capped, and the cap hits are counted
        EXPECT_GT(st.tfSampleCapHits, 0u) << label;
        EXPECT_GT(st.raysCapped, 0u) << label;
      }
      break;
    case Case::kDs1e6:
    case Case::kW1:
      // n = 1 (Δs → ∞, or W = 1: ‖W ⊙ Δf‖/Δs < 1): one midpoint sample per segment, or s = 0
      // plus s = 1 on the ray's last segment (C5) for the peak marches.
      if (usesChordCount(p, s) && !isPeakMarch(p)) { EXPECT_EQ(st.samples, st.segments) << label; }
      if (isPeakMarch(p)) { EXPECT_EQ(st.samples, st.segments + hits - st.terminatedEarly) << label; }
      if (c == Case::kW1 && isScanline(p)) { EXPECT_EQ(st.samples, st.segments) << label << ": N = 0 (§14.2)"; }
      break;
    case Case::kZeroChord: checkZeroChord(p, s, f, st, label); break;
    case Case::kFacePlanesNear:
    case Case::kFacePlanesFar:
      // The box is closed: rays in a face plane or along an edge are hits (finite, checked
      // above); the ones outside are misses (the background, checked above).
      EXPECT_EQ(hits, 9u) << label;
      break;
    case Case::kParallelOutside: EXPECT_EQ(hits, 0u) << label; break;
    case Case::kEyeInside:
    case Case::kEyeOnCorner: EXPECT_EQ(hits, st.rays) << label << ": t_in = 0 for every ray"; break;
    case Case::kOpacity1:
      // §14.3: a = 1 gives α = 1 for ℓ > 0 and T = 0 exactly, so the ray stops after its first
      // segment even with ε_ert = 0. preint-box clamps a ≤ 1 − 10⁻⁶: T ≈ 10^{−42} over the
      // path of 7, so the output alpha still rounds to 1 but the rays run to t_out.
      for (std::size_t i = 0; i < f.pixelCount(); ++i) EXPECT_EQ(f.rgba[4 * i + 3], 1.0) << label << " pixel " << i;
      if (p.mode != "preint-box") {
        EXPECT_EQ(st.segments, hits) << label;
        EXPECT_EQ(st.terminatedEarly, hits) << label;
      }
      break;
    case Case::kGauss2p14:
    case Case::kGauss2p30: {
      // Modes that cannot step over the peak composite a(μ) = 1 − e^{−50} = 1 on some ray,
      // however narrow the Gaussian: peak1d's solver and peak-separable's snapped bisection
      // locate it, and a scanline visits every texel index between its endpoints' texels, so
      // it reaches the spike's texel whenever the chord crosses it. Chord and spline marches
      // sample at Δs/W and may miss it (the aliasing peak finding is about): finite is all.
      double maxAlpha = 0.0;
      for (std::size_t i = 0; i < f.pixelCount(); ++i) maxAlpha = std::max(maxAlpha, f.rgba[4 * i + 3]);
      if (p.mode == "peak1d" || p.mode == "peak-separable" || isScanline(p)) { EXPECT_EQ(maxAlpha, 1.0) << label; }
      break;
    }
    case Case::kNanInfVoxels:
      for (int m = 0; m < dims(p); ++m) {
        const Channel& ch = s.volume->channels[std::size_t(s.volume->findChannel(m == 0 ? "a" : "b"))];
        const Injected& inj = m == 0 ? kInjectedA : kInjectedB;
        EXPECT_EQ(ch.sanitized.nan, inj.nan.size()) << label << " " << ch.name;
        EXPECT_EQ(ch.sanitized.posInf, inj.posInf.size()) << label << " " << ch.name;
        EXPECT_EQ(ch.sanitized.negInf, inj.negInf.size()) << label << " " << ch.name;
        for (float x : ch.data) ASSERT_TRUE(std::isfinite(x)) << label << ": a non-finite voxel reached the renderer";
        EXPECT_TRUE(std::isfinite(ch.lo) && std::isfinite(ch.hi) && ch.lo < ch.hi) << label;
      }
      break;
    case Case::kUint8:
    case Case::kUint16:
      for (int m = 0; m < dims(p); ++m) {
        const Channel& ch = s.volume->channels[std::size_t(s.volume->findChannel(m == 0 ? "a" : "b"))];
        EXPECT_EQ(ch.lo, 0.0) << label;
        EXPECT_EQ(ch.hi, c == Case::kUint8 ? 255.0 : 65535.0) << label;
        EXPECT_EQ(ch.sanitized.total(), 0u) << label;
      }
      break;
    case Case::kDenormal: {
      // §14.3: a = 10⁻³⁹ gives a tiny non-zero result in double: every hit ray contributes a
      // colour of order 10⁻³⁹ (C4 keeps α_seg > 0), while 1 − T rounds to 0; the same bits for
      // any thread count and tile size (I8).
      for (std::size_t i = 0; i < f.pixelCount(); ++i) {
        if (!hit[i]) continue;
        const double* px = &f.rgba[4 * i];
        EXPECT_TRUE(std::isfinite(f.depth[i])) << label << " pixel " << i << ": nothing contributed";
        for (int k = 0; k < 3; ++k) {
          EXPECT_GT(px[k], 0.0) << label << " pixel " << i << " channel " << k;
          EXPECT_LT(px[k], 1e-30) << label << " pixel " << i << " channel " << k;
        }
        EXPECT_LT(px[3], 1e-30) << label;
      }
      test::expectSameAcrossThreadsAndTiles(s, f, label);
      break;
    }
    default: break;
  }
}

// ---------------------------------------------------------------------------------------------

class ExtremesMatrix : public ::testing::TestWithParam<Param> {};

TEST_P(ExtremesMatrix, FiniteBoundedAndInvariant) {
  const Profile& p = *GetParam().profile;
  const Case c = GetParam().c.id;
  const std::string label = std::string(p.mode) + " " + GetParam().c.name;
  test::TempDir dir;
  const std::string sidecar = isRawCase(c) ? writeRawVolume(dir, c) : std::string();
  auto loaded = io::loadSceneText(caseScene(p, c, sidecar).dump(), "extremes", "");
  if (c == Case::kAllNanChannel) {
    // A scene refuses a channel with no finite value (#24), naming the axis and the channel;
    // the volume itself still sanitises it to constant 0 (§1.2).
    ASSERT_FALSE(loaded) << label;
    EXPECT_EQ(loaded.status().code(), ErrorCode::kBadInput) << label;
    EXPECT_NE(loaded.status().message().find("channel: 'a'"), std::string::npos) << loaded.status().message();
    EXPECT_NE(loaded.status().message().find("no finite values"), std::string::npos) << loaded.status().message();
    Expected<Volume> v = io::readVolume(sidecar, {}, "volume.file");
    ASSERT_TRUE(v) << v.status().message();
    const Channel& ch = v->channels[std::size_t(v->findChannel("a"))];
    EXPECT_EQ(ch.sanitized.nan, std::uint64_t(kNodes)) << label;
    EXPECT_EQ(ch.lo, 0.0) << label;
    EXPECT_EQ(ch.hi, 0.0) << label;
    for (float x : ch.data) ASSERT_EQ(x, 0.0f) << label;
    return;
  }
  ASSERT_TRUE(loaded) << label << ": " << loaded.status().message();
  const Scene& s = loaded->scene;
  RenderStats st;
  auto film = render(s, &st);
  ASSERT_TRUE(film) << label << ": " << film.status().message();
  const Film& f = *film;
  ASSERT_EQ(f.width, s.camera.width);
  ASSERT_EQ(f.height, s.camera.height);
  if (!test::expectFiniteFilm(f, label)) return;
  double alphaSum = 0.0;
  for (std::size_t i = 0; i < f.pixelCount(); ++i) alphaSum += f.rgba[4 * i + 3];
  RecordProperty("rays_hit", std::to_string(st.raysHit));
  RecordProperty("segments", std::to_string(st.segments));
  RecordProperty("samples", std::to_string(st.samples));
  RecordProperty("cap_hits", std::to_string(st.tfSampleCapHits));
  RecordProperty("terminated", std::to_string(st.terminatedEarly));
  RecordProperty("mean_alpha", std::to_string(alphaSum / double(f.pixelCount())));
  const std::vector<bool> hit = hitMask(s);
  checkMisses(s, f, hit, label);
  checkWork(p, s, f, st, hit, label);
  checkCase(p, c, s, f, st, hit, label);
}

INSTANTIATE_TEST_SUITE_P(Extremes, ExtremesMatrix, ::testing::ValuesIn(allParams()), paramName);

// Every mode of kModes is in the matrix, except the named non-DVR ones.
TEST(ExtremesMatrixCoverage, EveryDvrModeHasAProfile) {
  for (const ModeInfo& m : kModes) {
    const bool profiled = std::any_of(std::begin(kProfiles), std::end(kProfiles), [&](const Profile& p) { return p.mode == m.name; });
    const bool nonDvr = std::find(std::begin(kNonDvrModes), std::end(kNonDvrModes), m.name) != std::end(kNonDvrModes);
    EXPECT_TRUE(profiled != nonDvr) << m.name << ": add it to kProfiles (a DVR mode) or kNonDvrModes";
  }
}

// ---------------------------------------------------------------------------------------------
// Extremes a mode refuses: a bad-input Status whose message names the field (§14.1, §14.2).

std::string baseScene(const Json& patch) {
  Json doc = caseScene(kProfiles[0], Case::kDt1, "");
  doc.merge_patch(patch);
  return doc.dump();
}

void expectLoadRejected(const Json& patch, const std::vector<std::string>& needles) {
  auto r = io::loadSceneText(baseScene(patch), "extremes", "");
  ASSERT_FALSE(r) << patch.dump();
  EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
  for (const std::string& n : needles) EXPECT_NE(r.status().message().find(n), std::string::npos) << r.status().message();
}

void expectRenderRejected(const Json& patch, const std::vector<std::string>& needles) {
  const Scene s = sceneFromJson(baseScene(patch));
  auto r = render(s);
  ASSERT_FALSE(r) << patch.dump();
  EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
  for (const std::string& n : needles) EXPECT_NE(r.status().message().find(n), std::string::npos) << r.status().message();
}

TEST(ExtremesRejections, PreintTableNeedsTwoNodesAndFitsItsBudget) {
  // §14.2: W_pi = 1 is refused; a W = 1 TF itself renders (the default W_pi is max(2, W)).
  expectLoadRejected({{"render", {{"mode", "preint"}, {"preint", {{"resolution", 1}}}}}},
                     {"render.preint.resolution", "W_pi ≥ 2"});
  Json w1{{"render", {{"mode", "preint"}}}, {"transfer_function", {{"resolution", 1}}}};
  EXPECT_TRUE(render(sceneFromJson(baseScene(w1))));
  // The default W_pi = W = 65536 would be a 65536² table: refused before allocating.
  expectRenderRejected({{"render", {{"mode", "preint"}}}, {"transfer_function", {{"resolution", 65536}}}},
                       {"render.preint.resolution", "budget"});
}

// §14.2 "W huge": a 65536² RGBA float texture (64 GiB) is refused before any allocation.
TEST(ExtremesRejections, HugeTextureIsRefusedByTheMemoryBudget) {
  Json doc = caseScene(kProfiles[0], Case::kDt1, "");
  doc["tf_space"] = tfSpace(*std::find_if(std::begin(kProfiles), std::end(kProfiles),
                                          [](const Profile& p) { return dims(p) == 2; }),
                            false);
  doc["transfer_function"] = rasterGauss(2, 65536, "linear", 16384.0);
  auto r = io::loadSceneText(doc.dump(), "extremes", "");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(r.status().message().find("transfer_function.rasterize"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("budget"), std::string::npos) << r.status().message();
}

TEST(ExtremesRejections, StepsAndResolutions) {
  expectLoadRejected({{"render", {{"dt", 0.0}}}}, {"render", "dt"});
  expectLoadRejected({{"render", {{"dt", -1.0}}}}, {"render", "dt"});
  expectLoadRejected({{"render", {{"ds", 0.0}}}}, {"render", "ds"});
  expectLoadRejected({{"render", {{"max_tf_samples", 0}}}}, {"render.max_tf_samples"});
  expectLoadRejected({{"transfer_function", {{"resolution", 0}}}}, {"transfer_function.resolution"});
  expectLoadRejected({{"volume", {{"dims", {1, 8, 8}}}}}, {"dims"});
  // §14.1: Δt = 10⁻⁹ on a diagonal of 12.1 would give > 2^31 segments per ray.
  expectRenderRejected({{"render", {{"dt", 1e-9}}}}, {"render.dt", "2^31"});
}

}  // namespace
}  // namespace peakcast
