// Channel layouts (peakcast/volume.h ChannelLayout, `render.channel_layout`): bricked8 is a
// storage order only. Its addressing is a bijection of the nodes into the stored values, it
// round-trips, its padding repeats the last node of an axis, and every reader — trilinear
// evaluation, the packet kernel on every ISA, gradient stencils, macrocells, the preclass node
// table, g_norm — gives the same bits as linear, so whole images are bit-identical (every
// conformance scene, every lane).
#include <algorithm>
#include <cstring>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "eval/conformance/conformance.h"
#include "io/convert.h"
#include "io/scene_io.h"
#include "io/volume_io.h"
#include "peakcast/renderer.h"
#include "peakcast/volume.h"
#include "render/render_helpers.h"
#include "test_util.h"
#include "volume/gradient_magnitude.h"
#include "volume/sampler.h"
#include "volume/sampler_packet.h"

// Under AddressSanitizer (≈ 10× slower) the conformance comparison runs the packet lane only:
// it reads grids through both the SIMD kernel and TrilinearCell<float> (shading, tables).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PEAKCAST_LAYOUT_TEST_LANES {"packet"}
#endif
#endif
#ifndef PEAKCAST_LAYOUT_TEST_LANES
#define PEAKCAST_LAYOUT_TEST_LANES {"double", "float", "packet"}
#endif

namespace peakcast {
namespace {

using io::Json;
using test::merged;
using test::Rendered;
using test::renderWith;

/// A grid volume of the given dims with two channels of irregular values.
Volume testVolume(const glm::ivec3& dims) {
  Volume v;
  v.dims = dims;
  v.spacing = glm::dvec3(1.0, 0.75, 1.25);
  v.origin = glm::dvec3(-2.0, 0.5, 3.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> value(-3.0f, 5.0f);
  for (const char* name : {"a", "b"}) {
    Channel c;
    c.name = name;
    c.data.resize(v.nodeCount());
    for (float& x : c.data) x = value(rng);
    sanitizeChannel(c);
    v.channels.push_back(std::move(c));
  }
  return v;
}

TEST(ChannelLayout, AddressingIsABijectionIntoStorage) {
  for (const glm::ivec3 dims : {glm::ivec3(2, 2, 2), glm::ivec3(8, 8, 8), glm::ivec3(10, 9, 17), glm::ivec3(33, 3, 16)}) {
    Volume v = testVolume(dims);
    const NodeAddressing lin = v.addressing();
    EXPECT_EQ(v.storageCount(), v.nodeCount());
    for (int z = 0; z < dims.z; ++z)
      for (int y = 0; y < dims.y; ++y)
        for (int x = 0; x < dims.x; ++x) ASSERT_EQ(lin(x, y, z), x + dims.x * (y + std::int64_t(dims.y) * z));
    setChannelLayout(v, ChannelLayout::kBricked8);
    const std::uint64_t padded = std::uint64_t((dims.x + 7) / 8 * 8) * ((dims.y + 7) / 8 * 8) * ((dims.z + 7) / 8 * 8);
    EXPECT_EQ(v.storageCount(), padded);
    EXPECT_EQ(v.channels[0].data.size(), padded);
    const NodeAddressing bri = v.addressing();
    std::set<std::int64_t> seen;
    for (int z = 0; z < dims.z; ++z)
      for (int y = 0; y < dims.y; ++y)
        for (int x = 0; x < dims.x; ++x) {
          const std::int64_t a = bri(x, y, z);
          ASSERT_GE(a, 0);
          ASSERT_LT(std::uint64_t(a), padded);
          ASSERT_TRUE(seen.insert(a).second) << "node (" << x << ", " << y << ", " << z << ") shares an address";
          // Within a brick, x, y, z strides 1, 8, 64.
          EXPECT_EQ(a & 511, (x & 7) + 8 * (y & 7) + 64 * (z & 7));
        }
  }
}

TEST(ChannelLayout, RoundTripsAndPadsWithTheLastNode) {
  const glm::ivec3 dims(10, 9, 17);
  const Volume linear = testVolume(dims);
  Volume bricked = linear;
  setChannelLayout(bricked, ChannelLayout::kBricked8);
  EXPECT_EQ(bricked.layout, ChannelLayout::kBricked8);
  for (std::size_t c = 0; c < linear.channels.size(); ++c) {
    const std::vector<float> back = linearValues(bricked, bricked.channels[c]);
    ASSERT_EQ(back.size(), linear.channels[c].data.size());
    EXPECT_EQ(std::memcmp(back.data(), linear.channels[c].data.data(), back.size() * sizeof(float)), 0);
    // A padding node repeats its axis' last node, so min/max over storage are the nodes'.
    const std::vector<float>& s = bricked.channels[c].data;
    EXPECT_EQ(*std::min_element(s.begin(), s.end()), float(linear.channels[c].lo));
    EXPECT_EQ(*std::max_element(s.begin(), s.end()), float(linear.channels[c].hi));
    const NodeAddressing a = bricked.addressing();
    EXPECT_EQ(s[std::size_t(a(15, 3, 20))], s[std::size_t(a(9, 3, 16))]);
  }
  Volume again = bricked;
  setChannelLayout(again, ChannelLayout::kLinear);
  EXPECT_EQ(again.storageCount(), linear.nodeCount());
  EXPECT_EQ(std::memcmp(again.channels[1].data.data(), linear.channels[1].data.data(),
                        linear.nodeCount() * sizeof(float)),
            0);
}

// Trilinear values (double and float lanes, both volume boxes), gradients and g_norm: the same
// bits from either layout, at points spread over the box and beyond its faces.
TEST(ChannelLayout, ReadersGiveTheSameBits) {
  const Volume linear = testVolume(glm::ivec3(19, 12, 9));
  Volume bricked = linear;
  setChannelLayout(bricked, ChannelLayout::kBricked8);
  std::mt19937 rng(3);
  const glm::dvec3 lo = linear.boxLo() - 1.0, hi = linear.boxHi() + 1.0;
  for (VolumeBox box : {VolumeBox::kNode, VolumeBox::kOpenGlHalfTexel}) {
    const ChannelSampler sl(linear, 0, linear.channels[0].lo, linear.channels[0].hi, box);
    const ChannelSampler sb(bricked, 0, linear.channels[0].lo, linear.channels[0].hi, box);
    for (int i = 0; i < 2000; ++i) {
      glm::dvec3 p;
      for (int m = 0; m < 3; ++m) p[m] = std::uniform_real_distribution<double>(lo[m], hi[m])(rng);
      ASSERT_EQ(evalChannel(linear, linear.channels[1], p, box), evalChannel(bricked, bricked.channels[1], p, box));
      const Vec3<float> pf = Vec3<float>::from(p);
      ASSERT_TRUE(test::sameBits(sl.value(pf), sb.value(pf)));
      const Vec3<double> gl = sl.gradient(Vec3<double>::from(p)), gb = sb.gradient(Vec3<double>::from(p));
      for (int m = 0; m < 3; ++m) ASSERT_EQ(gl[m], gb[m]);
    }
  }
  EXPECT_EQ(maxNodeGradientMagnitude(linear, 0, -3.0, 5.0), maxNodeGradientMagnitude(bricked, 0, -3.0, 5.0));
}

// The packet kernel on every ISA: the same bits from both layouts, for points in cells that
// straddle brick faces (i0 = 7, 15, …) and everywhere else.
TEST(ChannelLayout, PacketKernelEveryIsa) {
  const Volume linear = testVolume(glm::ivec3(21, 17, 12));
  Volume bricked = linear;
  setChannelLayout(bricked, ChannelLayout::kBricked8);
  PacketGrid pl, pb;
  ASSERT_TRUE(packetGridOf(GridView(linear), pl));
  ASSERT_TRUE(packetGridOf(GridView(bricked), pb));
  for (PacketGrid* g : {&pl, &pb}) {
    const Volume& v = g == &pl ? linear : bricked;
    g->nAxes = 2;
    for (int a = 0; a < 2; ++a) {
      g->axes[a].data = v.channels[std::size_t(a)].data.data();
      g->axes[a].out = a;
      g->axes[a].lo = float(v.channels[std::size_t(a)].lo);
      g->axes[a].invRange = float(1.0 / (v.channels[std::size_t(a)].hi - v.channels[std::size_t(a)].lo));
    }
  }
  std::mt19937 rng(11);
  const int n = 203;
  std::vector<float> xyz(3 * n);
  for (int j = 0; j < n; ++j)
    for (int m = 0; m < 3; ++m) {
      const double span = linear.boxHi()[m] - linear.boxLo()[m];
      xyz[std::size_t(3 * j + m)] = float(linear.boxLo()[m] + std::uniform_real_distribution<double>(-0.05, 1.05)(rng) * span);
    }
  test::TargetGuard guard;
  for (const std::string& target : simdTargets()) {
    ASSERT_TRUE(setSimdTarget(target));
    std::vector<float> ol(std::size_t(n) * kMaxTfDims, -1.0f), ob = ol;
    evalGridPoints(pl, xyz.data(), n, kMaxTfDims, ol.data());
    evalGridPoints(pb, xyz.data(), n, kMaxTfDims, ob.data());
    for (std::size_t i = 0; i < ol.size(); ++i) ASSERT_TRUE(test::sameBits(ol[i], ob[i])) << target << " entry " << i;
  }
}

// Every conformance scene (grids of 33³ and the generators' small presets, so cells straddle
// bricks and axes are padded), every lane, skipping on with small macrocells: bricked8 against
// linear, bit for bit, with the same work.
TEST(ChannelLayout, ConformanceScenesBitIdentical) {
  Expected<eval::ConformanceSuite> suite =
      eval::loadConformanceSuite(std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance");
  ASSERT_TRUE(suite) << suite.status().message();
  for (const eval::ConformanceScene& c : suite->scenes)
    for (const char* precision : PEAKCAST_LAYOUT_TEST_LANES) {
      const Json base{{"render", {{"precision", precision}, {"skipping", {{"macrocell", 4}}}}}};
      const Rendered lin = renderWith(c.sceneFile, merged(base, {{"render", {{"channel_layout", "linear"}}}}));
      const Rendered bri = renderWith(c.sceneFile, merged(base, {{"render", {{"channel_layout", "bricked8"}}}}));
      EXPECT_EQ(lin.stats.channelLayout, ChannelLayout::kLinear);
      EXPECT_EQ(bri.stats.channelLayout, ChannelLayout::kBricked8) << c.name;
      EXPECT_EQ(test::filmBitDifferences(lin.film, bri.film), 0) << c.name << " (" << precision << ")";
      EXPECT_EQ(lin.stats.samples, bri.stats.samples) << c.name << " (" << precision << ")";
      EXPECT_EQ(lin.stats.segmentsSkippedEmpty, bri.stats.segmentsSkippedEmpty) << c.name << " (" << precision << ")";
    }
}

// `auto`: bricked8 from 2^21 nodes up unless padding adds more than 5 % or storage reaches
// 2^31 values; linear below, and for analytic volumes.
TEST(ChannelLayout, AutoPicksBrickedForLargeGridsOnly) {
  auto volume = [](glm::ivec3 dims, FieldKind kind) {
    Volume v;
    v.dims = dims;
    Channel c;  // the choice reads dims and kinds only
    c.kind = kind;
    v.channels.push_back(c);
    return v;
  };
  EXPECT_EQ(autoChannelLayout(volume({256, 256, 256}, FieldKind::kGrid)), ChannelLayout::kBricked8);
  EXPECT_EQ(autoChannelLayout(volume({128, 128, 128}, FieldKind::kGrid)), ChannelLayout::kBricked8);
  EXPECT_EQ(autoChannelLayout(volume({255, 255, 255}, FieldKind::kGrid)), ChannelLayout::kBricked8);  // +1.2 %
  EXPECT_EQ(autoChannelLayout(volume({257, 257, 257}, FieldKind::kGrid)), ChannelLayout::kLinear);    // +8.4 %
  EXPECT_EQ(autoChannelLayout(volume({128, 128, 127}, FieldKind::kGrid)), ChannelLayout::kLinear);    // < 2^21
  EXPECT_EQ(autoChannelLayout(volume({1288, 1288, 1296}, FieldKind::kGrid)), ChannelLayout::kLinear);  // ≥ 2^31
  EXPECT_EQ(autoChannelLayout(volume({512, 512, 512}, FieldKind::kMarschnerLobb)), ChannelLayout::kLinear);
}

// The option loads the volume in that layout; by default (auto) a small volume stays linear.
TEST(ChannelLayout, OptionSetsTheVolumesLayout) {
  Expected<eval::ConformanceSuite> suite =
      eval::loadConformanceSuite(std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance");
  ASSERT_TRUE(suite) << suite.status().message();
  const std::string file = suite->scenes.front().sceneFile;
  Expected<io::LoadedScene> lin = io::loadScene(file, Json{{"render", {{"channel_layout", "linear"}}}});
  Expected<io::LoadedScene> bri = io::loadScene(file, Json{{"render", {{"channel_layout", "bricked8"}}}});
  Expected<io::LoadedScene> def = io::loadScene(file);
  ASSERT_TRUE(lin && bri && def);
  EXPECT_EQ(bri->scene.volume->layout, ChannelLayout::kBricked8);
  EXPECT_EQ(lin->scene.volume->layout, ChannelLayout::kLinear);
  EXPECT_EQ(def->scene.volume->layout, ChannelLayout::kLinear);  // a small preset: auto keeps linear
  const Volume& b = *bri->scene.volume;
  const Volume& l = *lin->scene.volume;
  ASSERT_EQ(b.channels.size(), l.channels.size());
  for (std::size_t c = 0; c < l.channels.size(); ++c) {
    if (l.channels[c].kind != FieldKind::kGrid) continue;
    const std::vector<float> back = linearValues(b, b.channels[c]);
    ASSERT_EQ(back.size(), l.channels[c].data.size());
    EXPECT_EQ(std::memcmp(back.data(), l.channels[c].data.data(), back.size() * sizeof(float)), 0) << c;
  }
}

// Writers store x fastest whatever the layout: a bricked volume written as raw and as .vti
// reads back as the linear one, value for value.
TEST(ChannelLayout, WritersStoreLinearOrder) {
  const test::TempDir dir;
  const Volume linear = testVolume(glm::ivec3(11, 6, 9));
  Volume bricked = linear;
  setChannelLayout(bricked, ChannelLayout::kBricked8);
  ASSERT_TRUE(io::writeRawVolume(bricked, dir.file("v.json")));
  ASSERT_TRUE(io::writeVtiVolume(bricked, dir.file("v.vti")));
  for (const std::string& file : {dir.file("v.json"), dir.file("v.vti")}) {
    Expected<Volume> back = io::readVolume(file, {}, file);
    ASSERT_TRUE(back) << back.status().message();
    EXPECT_EQ(back->layout, ChannelLayout::kLinear);
    ASSERT_EQ(back->channels.size(), linear.channels.size()) << file;
    for (std::size_t c = 0; c < linear.channels.size(); ++c) {
      ASSERT_EQ(back->channels[c].data.size(), linear.nodeCount()) << file;
      EXPECT_EQ(std::memcmp(back->channels[c].data.data(), linear.channels[c].data.data(),
                            linear.nodeCount() * sizeof(float)),
                0)
          << file << " channel " << c;
    }
  }
}

TEST(ChannelLayout, UnknownLayoutNamesTheField) {
  const test::TempDir dir;
  const std::string path = dir.file("s.json");
  test::writeText(path, R"({"peakcast": 1, "volume": {"generator": "sphere", "dims": [8, 8, 8], "sampled": true},
    "tf_space": [{"channel": "value"}], "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.5], "sigma": [0.1], "color": [1, 1, 1]}]},
    "camera": {"eye": [20, 3, 3], "target": [3.5, 3.5, 3.5], "up": [0, 1, 0], "fov_deg": 30, "size": [4, 4]},
    "render": {"mode": "postclass", "channel_layout": "morton"}})");
  Expected<io::LoadedScene> l = io::loadScene(path);
  ASSERT_FALSE(l);
  EXPECT_NE(l.status().message().find("channel_layout"), std::string::npos) << l.status().message();
  EXPECT_NE(l.status().message().find("bricked8"), std::string::npos) << l.status().message();
}

}  // namespace
}  // namespace peakcast
