#include "io/histogram.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <variant>

#include <OpenImageIO/imageio.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "volume/sampler.h"

namespace peakcast::io {

namespace {

/// Nodes binned per parallel batch: bounds the index buffer (4 bytes a node) whatever the
/// volume size, while the counts are added serially in node order.
constexpr std::uint64_t kNodesPerBatch = std::uint64_t(1) << 22;

}  // namespace

std::vector<float> JointHistogram::logScaled() const {
  std::vector<float> v(counts.size(), 0.0f);
  if (maxCount == 0) return v;
  const double denom = std::log1p(double(maxCount));
  for (std::size_t k = 0; k < counts.size(); ++k) v[k] = float(std::log1p(double(counts[k])) / denom);
  return v;
}

Expected<int> resolveHistogramAxis(const TfSpace& space, const std::string& spec, const std::string& where) {
  const int M = space.dims();
  if (!spec.empty() && spec.find_first_not_of("0123456789") == std::string::npos) {
    const long long m = spec.size() > 9 ? -1 : std::stoll(spec);
    if (m < 0 || m >= M)
      return Status::badInput(where + ": axis " + spec + " is out of range (the scene's tf_space has " +
                              std::to_string(M) + " axes, 0-based)");
    return int(m);
  }
  std::vector<int> all, plain;
  for (int m = 0; m < M; ++m) {
    if (space.axes[m].channel != spec) continue;
    all.push_back(m);
    if (!space.axes[m].derived()) plain.push_back(m);
  }
  if (all.size() == 1) return all[0];
  if (plain.size() == 1) return plain[0];
  std::string names;
  for (int m = 0; m < M; ++m)
    names += (m ? ", " : "") + std::to_string(m) + " = " + tfAxisKindName(space.axes[m].kind) + " '" +
             space.axes[m].channel + "'";
  if (all.empty())
    return Status::badInput(where + ": '" + spec + "' is neither an axis index nor the channel of an axis (" +
                            names + ")");
  return Status::badInput(where + ": '" + spec + "' names several axes; give the index (" + names + ")");
}

std::array<int, 2> defaultHistogramResolution(const Scene& scene, int axisA, int axisB) {
  if (const auto* t = std::get_if<TextureTf>(&scene.tf))
    if (axisA >= 0 && axisA < t->dims && axisB >= 0 && axisB < t->dims) return {t->res[axisA], t->res[axisB]};
  return {256, 256};
}

/// Bins every grid node of `v` by `binOf(u)` of its TF-space point u (the renderer's sampler at
/// the node's world position) into `counts`: batched and parallel, the counts independent of
/// the thread count.
template <class BinOf>
void countNodes(const Volume& v, const TfSpace& space, std::vector<std::uint64_t>& counts, const BinOf& binOf) {
  const TfSpaceSampler sampler(v, space);
  const std::uint64_t nodes = v.nodeCount();
  const std::uint64_t nx = std::uint64_t(v.dims.x), nxy = nx * std::uint64_t(v.dims.y);
  std::vector<std::uint32_t> bins(std::size_t(std::min(nodes, kNodesPerBatch)));
  for (std::uint64_t first = 0; first < nodes; first += kNodesPerBatch) {
    const std::uint64_t n = std::min(kNodesPerBatch, nodes - first);
    tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, n, 4096), [&](const tbb::blocked_range<std::uint64_t>& r) {
      double u[kMaxTfDims];
      for (std::uint64_t q = r.begin(); q != r.end(); ++q) {
        const std::uint64_t node = first + q;
        const glm::dvec3 ijk(double(node % nx), double((node % nxy) / nx), double(node / nxy));
        sampler.eval(Vec3<double>::from(v.origin + ijk * v.spacing), u);
        bins[q] = binOf(u);
      }
    });
    for (std::uint64_t q = 0; q < n; ++q) ++counts[bins[q]];
  }
}

Expected<JointHistogram> computeJointHistogram(const Scene& scene, int axisA, int axisB, std::array<int, 2> res) {
  if (!scene.volume) return Status::badInput("histogram: the scene has no volume");
  const int M = scene.tfSpace.dims();
  for (int a : {axisA, axisB})
    if (a < 0 || a >= M)
      return Status::badInput("histogram: axis " + std::to_string(a) + " is out of range (tf_space has " +
                              std::to_string(M) + " axes)");
  if (axisA == axisB) return Status::badInput("histogram: the two axes must differ (both are " + std::to_string(axisA) + ")");
  if (res[0] < 1 || res[1] < 1) return Status::badInput("histogram: resolutions must be ≥ 1");
  if (std::uint64_t(res[0]) * std::uint64_t(res[1]) > kMaxHistogramBins)
    return Status::badInput("histogram: " + std::to_string(res[0]) + " × " + std::to_string(res[1]) +
                            " bins exceed the limit of 2^26");

  JointHistogram h;
  h.axisA = axisA;
  h.axisB = axisB;
  h.res = res;
  h.counts.assign(std::size_t(res[0]) * res[1], 0);
  countNodes(*scene.volume, scene.tfSpace, h.counts, [&](const double* u) {
    const int i = histogramBin(u[axisA], res[0]), j = histogramBin(u[axisB], res[1]);
    return std::uint32_t(std::size_t(j) * res[0] + i);
  });
  h.total = scene.volume->nodeCount();
  h.maxCount = *std::max_element(h.counts.begin(), h.counts.end());
  return h;
}

Expected<AxisSpread> axisSpread(const Scene& scene, int axis, double quantileLo, double quantileHi) {
  if (!scene.volume) return Status::badInput("histogram: the scene has no volume");
  if (axis < 0 || axis >= scene.tfSpace.dims())
    return Status::badInput("histogram: axis " + std::to_string(axis) + " is out of range");
  constexpr int kBins = 1 << 16;
  std::vector<std::uint64_t> counts(kBins, 0);
  countNodes(*scene.volume, scene.tfSpace, counts, [&](const double* u) { return std::uint32_t(histogramBin(u[axis], kBins)); });
  const std::uint64_t nodes = scene.volume->nodeCount();
  const TfAxis& a = scene.tfSpace.axes[std::size_t(axis)];
  AxisSpread s;
  s.rangeLo = a.lo;
  s.rangeHi = a.hi;
  s.quantileLo = quantileLo;
  s.quantileHi = quantileHi;
  // The bins holding the quantiles: lo from the bin's lower edge, hi from its upper edge.
  const double span = a.hi - a.lo;
  std::uint64_t seen = 0;
  int iLo = 0, iHi = kBins - 1;
  const double wantLo = quantileLo * double(nodes), wantHi = quantileHi * double(nodes);
  bool haveLo = false;
  for (int i = 0; i < kBins; ++i) {
    seen += counts[std::size_t(i)];
    if (!haveLo && double(seen) > wantLo) {
      iLo = i;
      haveLo = true;
    }
    if (double(seen) >= wantHi) {
      iHi = i;
      break;
    }
  }
  s.lo = a.lo + span * double(iLo) / kBins;
  s.hi = a.lo + span * double(iHi + 1) / kBins;
  return s;
}

Status writeHistogramImage(const JointHistogram& h, const std::string& path,
                           const std::map<std::string, std::string>& metadata) {
  using namespace OIIO;
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".exr" && ext != ".png")
    return Status::badInput(path + ": a histogram is written as .exr or .png");
  const bool exr = ext == ".exr";
  const int W = h.res[0], H = h.res[1];
  const std::vector<float> v = h.logScaled();
  ImageSpec spec(W, H, 4, exr ? TypeDesc::FLOAT : TypeDesc::UINT8);
  spec.channelnames = {"R", "G", "B", "A"};
  spec.alpha_channel = 3;
  // R = G = B = A: the colour is not premultiplied, so no writer may divide it by alpha.
  spec.attribute("oiio:UnassociatedAlpha", 1);
  spec.attribute("Software", "peakcast " PEAKCAST_VERSION);
  if (exr) {
    spec.attribute("compression", "zip");
    for (const auto& [k, val] : metadata) spec.attribute("peakcast:" + k, val);
  }
  std::vector<float> f;
  std::vector<unsigned char> b;
  if (exr) f.resize(std::size_t(W) * H * 4);
  else b.resize(std::size_t(W) * H * 4);
  for (int row = 0; row < H; ++row) {
    const int j = H - 1 - row;  // the bottom row is bin 0 of axis B (image_io.h)
    for (int i = 0; i < W; ++i) {
      const float x = v[std::size_t(j) * W + i];
      const std::size_t o = 4 * (std::size_t(row) * W + i);
      for (int c = 0; c < 4; ++c) {
        if (exr) f[o + c] = x;
        else b[o + c] = (unsigned char)std::lround(std::clamp(x, 0.0f, 1.0f) * 255.0f);
      }
    }
  }
  auto out = ImageOutput::create(path);
  if (!out) return Status::failure(path + ": cannot create an image writer: " + OIIO::geterror());
  const bool ok = exr ? out->open(path, spec) && out->write_image(TypeDesc::FLOAT, f.data()) && out->close()
                      : out->open(path, spec) && out->write_image(TypeDesc::UINT8, b.data()) && out->close();
  if (!ok) return Status::failure(path + ": cannot write the histogram: " + out->geterror());
  return Status::ok();
}

}  // namespace peakcast::io
