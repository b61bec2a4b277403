// Distributed rendering (#22) without MPI: K ranks simulated in one process, each loading only
// its z slab of a raw volume (plus ghosts) and rendering its own segments; the partials joined
// by dist::compositeSlabs must be the one-process image up to the over operator's association.
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/memory_budget.h"
#include "dist/distributed.h"
#include "io/scene_io.h"
#include "peakcast/modes.h"
#include "peakcast/renderer.h"
#include "dist/dist_scenes.h"
#include "test_util.h"

namespace peakcast {
namespace {

using test::TempDir;

using test::kSpace1d;
using test::kSpace2d;
using test::kTf1d;
using test::kTf2d;
using test::kNx;
using test::kNy;
using test::kNz;
using test::sceneText;
using test::writeVolume;

/// Values the ranks report, reduced as MPI would: a first pass records every rank's values,
/// a second loads with the reduced ones.
struct Reductions {
  std::map<std::string, std::pair<double, double>> range;
  std::map<std::string, double> maxima;
};

io::SlabRequest requestFor(int ranks, int r, Reductions* record, const Reductions* reduced) {
  io::SlabRequest q;
  q.slabOf = [ranks, r](const glm::ivec3& dims, const glm::dvec3& spacing, double dt) {
    return dist::slabOf(dist::slabBounds(dims.z, ranks), dims.z, r, dist::ghostLayers(dt, 1.0, spacing.z));
  };
  q.minMax = [record, reduced](const std::string& what, double& lo, double& hi) {
    if (record != nullptr) {
      auto [it, fresh] = record->range.emplace(what, std::pair(lo, hi));
      if (!fresh) it->second = {std::min(it->second.first, lo), std::max(it->second.second, hi)};
    }
    if (reduced != nullptr) std::tie(lo, hi) = reduced->range.at(what);
  };
  q.max = [record, reduced](const std::string& what, double v) {
    if (record != nullptr) record->maxima[what] = std::max(record->maxima.count(what) ? record->maxima[what] : v, v);
    return reduced != nullptr ? reduced->maxima.at(what) : v;
  };
  return q;
}

/// Renders `text` as K ranks and composites; returns the final film (and the partials' scenes'
/// stored node counts through `stored`).
Film renderAsRanks(const std::string& path, const io::Json& patch, int ranks, std::vector<std::uint64_t>* stored = nullptr) {
  Reductions recorded;
  for (int r = 0; r < ranks; ++r) {
    const io::SlabRequest q = requestFor(ranks, r, &recorded, nullptr);
    EXPECT_TRUE(io::loadScene(path, patch, nullptr, &q)) << "rank " << r;
  }
  std::vector<Film> partials;
  Scene last;
  for (int r = 0; r < ranks; ++r) {
    const io::SlabRequest q = requestFor(ranks, r, nullptr, &recorded);
    Expected<io::LoadedScene> l = io::loadScene(path, patch, nullptr, &q);
    EXPECT_TRUE(l) << l.status().message();
    if (!l) return Film{};
    const Volume& v = *l->scene.volume;
    if (stored != nullptr) stored->push_back(v.channels.empty() ? 0 : v.channels[0].data.size());
    const std::vector<int> bounds = dist::slabBounds(v.dims.z, ranks);
    Expected<Film> f = renderPartial(l->scene, dist::ownerOf(bounds, v.origin.z, v.spacing.z, r));
    EXPECT_TRUE(f) << f.status().message();
    if (!f) return Film{};
    partials.push_back(std::move(*f));
    last = l->scene;
  }
  std::vector<const Film*> views;
  for (const Film& f : partials) views.push_back(&f);
  return dist::compositeSlabs(last, views, 0, last.camera.height);
}

double maxDifference(const Film& a, const Film& b, double* depthDiff = nullptr) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) d = std::max(d, std::fabs(a.rgba[i] - b.rgba[i]));
  if (depthDiff != nullptr) {
    *depthDiff = 0.0;
    for (std::size_t i = 0; i < a.depth.size(); ++i)
      if (a.depth[i] != b.depth[i]) *depthDiff = std::max(*depthDiff, std::fabs(a.depth[i] - b.depth[i]));
  }
  return d;
}

TEST(Distributed, SlabsPartitionTheNodesAndTheSegments) {
  for (int nz : {2, 3, 26, 64, 101})
    for (int k = 1; k <= 5; ++k) {
      const std::vector<int> b = dist::slabBounds(nz, k);
      ASSERT_EQ(b.front(), 0);
      ASSERT_EQ(b.back(), nz - 1);
      int own = 0;
      for (int r = 0; r < k; ++r) {
        EXPECT_LE(b[std::size_t(r)], b[std::size_t(r) + 1]);
        // Cells differ by at most one between slabs.
        EXPECT_LE(std::abs((b[std::size_t(r) + 1] - b[std::size_t(r)]) - (nz - 1) / k), 1) << nz << " " << k;
        const NodeSlab s = dist::slabOf(b, nz, r, 3);
        EXPECT_EQ(s.ownBegin, own);
        own = s.ownEnd;
        EXPECT_LE(s.storedBegin, s.ownBegin);
        EXPECT_GE(s.storedEnd, std::min(nz, s.ownEnd + 1));
      }
      EXPECT_EQ(own, nz);
    }
  // Owners' z ranges tile the line: every z has exactly one owner.
  const std::vector<int> b = dist::slabBounds(26, 3);
  for (double z : {-1e9, 0.5, 0.5 + 8 * 0.9, 0.5 + 8 * 0.9 + 1e-12, 12.0, 23.0, 1e9}) {
    int owners = 0;
    for (int r = 0; r < 3; ++r) {
      const SegmentOwner o = dist::ownerOf(b, 0.5, 0.9, r);
      owners += (z >= o.zLo && z < o.zHi) ? 1 : 0;
    }
    EXPECT_EQ(owners, 1) << z;
  }
}

TEST(Distributed, EveryModeInDoubleEqualsOneProcessWithin1e12) {
  TempDir dir;
  writeVolume(dir);
  int modes = 0;
  for (const ModeInfo& m : kModes) {
    test::writeText(dir.file("s.json"), sceneText(std::string(m.name), kSpace1d, kTf1d));
    Expected<io::LoadedScene> one = io::loadScene(dir.file("s.json"));
    ASSERT_TRUE(one) << one.status().message();
    Expected<Film> ref = render(one->scene);
    if (!ref) {  // a mode this scene does not suit (e.g. peak-separable needs sup-gaussians)
      EXPECT_EQ(ref.status().code(), ErrorCode::kBadInput) << m.name;
      continue;
    }
    ++modes;
    double alphaMax = 0.0;
    for (std::size_t i = 0; i < ref->pixelCount(); ++i) alphaMax = std::max(alphaMax, ref->rgba[4 * i + 3]);
    EXPECT_GT(alphaMax, 0.2) << m.name << ": the scene must show something";
    for (int k = 1; k <= 4; ++k) {
      const Film f = renderAsRanks(dir.file("s.json"), io::Json(), k);
      ASSERT_EQ(f.rgba.size(), ref->rgba.size());
      double depth = 0.0;
      EXPECT_LE(maxDifference(f, *ref, &depth), 1e-12) << m.name << " on " << k << " ranks";
      EXPECT_EQ(depth, 0.0) << m.name << " on " << k << " ranks: the first contribution's t";
      // Work, not image: a rank classifies its first segment's front breakpoint afresh where
      // one process reused it from the segment before (a few per rank boundary crossed).
      std::uint32_t extra = 0;
      bool fewer = false;
      for (std::size_t i = 0; i < ref->pixelCount(); ++i) {
        fewer = fewer || f.samples[i] < ref->samples[i];
        extra = std::max(extra, f.samples[i] - std::min(f.samples[i], ref->samples[i]));
      }
      EXPECT_FALSE(fewer) << m.name << " on " << k << " ranks";
      EXPECT_LE(extra, std::uint32_t(4 * (k - 1))) << m.name << " on " << k << " ranks";
    }
  }
  EXPECT_GE(modes, 9) << "most DVR modes render this scene";
}

TEST(Distributed, FloatAndPacketLanesAndADerivedAxisHoldTheirTolerance) {
  TempDir dir;
  writeVolume(dir);
  for (const char* mode : {"postclass", "peak-chord"})
    for (const char* precision : {"double", "float", "packet"}) {
      test::writeText(dir.file("s.json"), sceneText(mode, kSpace2d, kTf2d));
      const io::Json patch{{"render", {{"precision", precision}}}};
      Expected<io::LoadedScene> one = io::loadScene(dir.file("s.json"), patch);
      ASSERT_TRUE(one) << one.status().message();
      Expected<Film> ref = render(one->scene);
      ASSERT_TRUE(ref) << ref.status().message();
      for (int k : {2, 3}) {
        const Film f = renderAsRanks(dir.file("s.json"), patch, k);
        ASSERT_EQ(f.rgba.size(), ref->rgba.size());
        // float lanes: the composite is joined in double, the one-process march in float.
        const double tol = std::string(precision) == "double" ? 1e-12 : 2e-6;
        EXPECT_LE(maxDifference(f, *ref), tol) << mode << " " << precision << " on " << k << " ranks";
      }
    }
}

TEST(Distributed, ARankStoresItsSlabAndGhostsOnlyAndFitsABudgetTheWholeVolumeDoesNot) {
  TempDir dir;
  writeVolume(dir);
  test::writeText(dir.file("s.json"), sceneText("postclass", kSpace1d, kTf1d));
  std::vector<std::uint64_t> stored;
  const Film f = renderAsRanks(dir.file("s.json"), io::Json(), 4, &stored);
  ASSERT_EQ(stored.size(), 4u);
  const std::uint64_t plane = std::uint64_t(kNx) * kNy, whole = plane * kNz;
  const int ghost = dist::ghostLayers(0.7, 1.0, 0.9);
  const std::vector<int> b = dist::slabBounds(kNz, 4);
  for (int r = 0; r < 4; ++r) {
    const NodeSlab s = dist::slabOf(b, kNz, r, ghost);
    EXPECT_EQ(stored[std::size_t(r)], plane * std::uint64_t(s.storedEnd - s.storedBegin)) << r;
    EXPECT_LT(stored[std::size_t(r)], whole) << r;
  }
  // A budget below the whole channel but above one slab: one process is refused, a rank loads.
  const std::uint64_t budget = (whole * 8) * 3 / 4;  // float32 file + float32 channel, 3/4 of it
  struct Restore {
    std::uint64_t was = memory::budget();
    ~Restore() { memory::setBudget(was); }
  } restore;
  memory::setBudget(budget);
  Expected<io::LoadedScene> one = io::loadScene(dir.file("s.json"));
  ASSERT_FALSE(one);
  EXPECT_EQ(one.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(one.status().message().find("channel 'value'"), std::string::npos) << one.status().message();
  Reductions none;
  const io::SlabRequest q = requestFor(4, 1, &none, nullptr);
  Expected<io::LoadedScene> rank = io::loadScene(dir.file("s.json"), io::Json(), nullptr, &q);
  EXPECT_TRUE(rank) << rank.status().message();
}


TEST(Distributed, ARawNrrdIsReadAsItsSlabAndRendersAsOneProcess) {
  TempDir dir;
  writeVolume(dir);
  // The same values as a detached raw NRRD (x fastest, little-endian float).
  test::writeText(dir.file("v.nhdr"), "NRRD0004\ntype: float\ndimension: 3\nsizes: 19 17 64\nencoding: raw\n"
                                      "endian: little\nspacings: 1.0 1.1 0.9\nspace origin: (-2.0,1.0,0.5)\n"
                                      "data file: v.raw\n\n");
  std::string text = sceneText("postclass", kSpace1d, kTf1d);
  text.replace(text.find("v.json"), 6, "v.nhdr");
  test::writeText(dir.file("s.json"), text);
  Expected<io::LoadedScene> one = io::loadScene(dir.file("s.json"));
  ASSERT_TRUE(one) << one.status().message();
  Expected<Film> ref = render(one->scene);
  ASSERT_TRUE(ref);
  std::vector<std::uint64_t> stored;
  const Film f = renderAsRanks(dir.file("s.json"), io::Json(), 3, &stored);
  ASSERT_EQ(f.rgba.size(), ref->rgba.size());
  EXPECT_LE(maxDifference(f, *ref), 1e-12);
  // Read as a slab, not read whole and cut: a budget below the whole file's arrays (VTK's
  // float array plus the float channel) but above one slab's loads the rank.
  const std::uint64_t whole = std::uint64_t(kNx) * kNy * kNz * 8;
  struct Restore {
    std::uint64_t was = memory::budget();
    ~Restore() { memory::setBudget(was); }
  } restore;
  memory::setBudget(whole * 6 / 10);
  EXPECT_FALSE(io::loadScene(dir.file("s.json")));
  Reductions none;
  const io::SlabRequest q = requestFor(3, 1, &none, nullptr);
  Expected<io::LoadedScene> rank = io::loadScene(dir.file("s.json"), io::Json(), nullptr, &q);
  ASSERT_TRUE(rank) << rank.status().message();
  EXPECT_FALSE(rank->scene.volume->slab.whole());
  EXPECT_LT(rank->scene.volume->channels[0].data.size(), std::size_t(kNx) * kNy * kNz * 6 / 10);
}

}  // namespace
}  // namespace peakcast
