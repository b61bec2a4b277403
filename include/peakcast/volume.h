// peakcast — volumes: named channels on a node-centred grid, or analytic fields
// (docs/algorithms.md §1.2, §12.4, C6).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "peakcast/enum_names.h"
#include "peakcast/status.h"

namespace peakcast {

/// How a channel's value at a world point is obtained.
enum class FieldKind {
  kGrid,           ///< float32 node values, trilinear reconstruction (§1.2)
  kMarschnerLobb,  ///< ρ_ML of §12.4 on the box mapped onto [-1,1]^3 (C6)
  kRamp,           ///< affine A·x, normalised by its min/max over the box corners (C6)
  kSphere,         ///< |x − centre| / R_max, R_max the largest centre-to-corner distance (C6)
};

const char* fieldKindName(FieldKind kind);

/// The volume box and the reconstruction outside the node hull (`render.volume_box`, §1.2).
/// `node` [S, default]: the box is the closed hull of the nodes, [o, o + (N − 1)⊙h]. `opengl-
/// half-texel`: the labelled compatibility option for GPU comparisons — OpenGL's cell-centred
/// box [o − ½h, o + (N − ½)⊙h] (index space [−½, N − ½]) with clamp-to-edge reconstruction:
/// the index coordinate is clamped to [0, N − 1] before the trilinear weights, so the half
/// voxel shell outside the node hull repeats the face values. Analytic fields keep their
/// definition over the node hull and are evaluated at the point clamped into it (the same
/// clamp-to-edge); gradient stencils are clamped into the larger box.
enum class VolumeBox { kNode, kOpenGlHalfTexel };
inline constexpr EnumName<VolumeBox> kVolumeBoxNames[] = {{VolumeBox::kNode, "node"},
                                                        {VolumeBox::kOpenGlHalfTexel, "opengl-half-texel"}};
constexpr std::span<const EnumName<VolumeBox>> enumNames(VolumeBox) { return kVolumeBoxNames; }
inline const char* volumeBoxName(VolumeBox box) { return enumName(box).data(); }

/// How a grid channel's node values are ordered in memory (`render.channel_layout`). A
/// storage choice only: every reader goes through NodeAddressing, the same eight values enter
/// the same arithmetic, and no image changes by a bit (tests/volume/channel_layout_test.cpp).
/// `linear`: x + N_x·(y + N_y·z). `bricked8`: 8³ bricks of 512 nodes (2 KiB), the bricks and
/// the nodes inside each x-fastest; each axis is padded to a multiple of 8 with copies of its
/// last node. The option's default `auto` picks with autoChannelLayout()
/// (eval/results/perf/layout.md measures the trade).
enum class ChannelLayout { kLinear, kBricked8 };
inline constexpr EnumName<ChannelLayout> kChannelLayoutNames[] = {{ChannelLayout::kLinear, "linear"},
                                                                {ChannelLayout::kBricked8, "bricked8"}};
constexpr std::span<const EnumName<ChannelLayout>> enumNames(ChannelLayout) { return kChannelLayoutNames; }
inline const char* channelLayoutName(ChannelLayout layout) { return enumName(layout).data(); }

/// Where node (x, y, z) of a grid channel lives: one term per axis, summed,
/// off_m(i) = (i >> shift)·outer[m] + (i & mask)·inner[m]. Linear is shift 0, mask 0 and
/// outer = (1, N_x, N_x·N_y); bricked8 is shift 3, mask 7, inner = (1, 8, 64) and outer the
/// brick strides. Separable, so a cell's eight corners are base + {0, dx} + {0, dy} + {0, dz}.
/// `bias` is the offset of the first stored node: 0 for a whole volume; for a z slab
/// (Volume::slab, #22) the offset node (0, 0, z0) would have, so the slab's nodes keep their
/// global indices and every reader the same arithmetic.
struct NodeAddressing {
  int shift = 0;
  std::int64_t mask = 0;
  std::int64_t outer[3] = {1, 0, 0}, inner[3] = {0, 0, 0};
  std::int64_t bias = 0;
  std::int64_t axis(int m, std::int64_t i) const { return (i >> shift) * outer[m] + (i & mask) * inner[m]; }
  std::int64_t operator()(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return axis(0, x) + axis(1, y) + axis(2, z) - bias;
  }
};

/// The z slab of nodes a distributed rank holds (#22, src/dist/distributed.h): nodes
/// z ∈ [storedBegin, storedEnd) are stored (its own nodes plus ghost layers), and it answers
/// for nodes [ownBegin, ownEnd) (reductions over nodes, e.g. g_norm, count each node once).
/// The volume keeps its global dims, origin and box; a channel's data holds only the stored
/// slab, linear. storedEnd == 0: the whole volume.
struct NodeSlab {
  int storedBegin = 0, storedEnd = 0;
  int ownBegin = 0, ownEnd = 0;
  bool whole() const { return storedEnd == 0; }
};

/// Parameters of the analytic fields (ignored for kGrid).
struct AnalyticParams {
  glm::dvec3 rampGradient{1.0, 0.0, 0.0};  ///< A of the ramp, world units
  glm::dvec3 sphereCentre{0.0};            ///< world position of the sphere's centre
  bool permuteYZX = false;                 ///< ML evaluated as ρ_ML(y, z, x) (C6)
  double mlFrequency = 6.0;                ///< f_M
  double mlAlpha = 0.25;                   ///< α of ρ_ML
};

/// Counts of non-finite voxels replaced at load (§1.2).
struct SanitizeReport {
  std::uint64_t nan = 0, negInf = 0, posInf = 0;
  std::uint64_t total() const { return nan + negInf + posInf; }
};

struct Channel {
  std::string name;
  FieldKind kind = FieldKind::kGrid;
  std::vector<float> data;  ///< kGrid only: Volume::storageCount() values in Volume::layout
  AnalyticParams analytic;
  double lo = 0.0, hi = 0.0;  ///< min/max over the finite values (grid) or the analytic range
  SanitizeReport sanitized;
};

/// A volume: N_x×N_y×N_z nodes (each ≥ 2) at origin + (i,j,k)⊙spacing. The box is the closed
/// hull of the nodes (node-centred, §1.2 [S]); analytic channels use the same box.
struct Volume {
  glm::ivec3 dims{2, 2, 2};
  glm::dvec3 spacing{1.0, 1.0, 1.0};
  glm::dvec3 origin{0.0, 0.0, 0.0};
  std::vector<Channel> channels;
  std::string source;  ///< file path or generator name, for reports
  /// What the reader did with the file's axis directions (e.g. an axis flipped so the box is
  /// the scanner's); empty when the format has none. `peakcast info` prints it.
  std::string orientation;
  /// The order of every grid channel's values; readers fill linear volumes, and
  /// setChannelLayout() reorders them.
  ChannelLayout layout = ChannelLayout::kLinear;
  /// The stored z slab (#22); whole() for every volume outside a distributed render.
  NodeSlab slab;

  /// Stored z nodes [zBegin(), zEnd()): the slab's, or all.
  int zBegin() const { return slab.whole() ? 0 : slab.storedBegin; }
  int zEnd() const { return slab.whole() ? dims.z : slab.storedEnd; }
  /// Nodes this volume answers for in reductions: the slab's own nodes, or all.
  int ownZBegin() const { return slab.whole() ? 0 : slab.ownBegin; }
  int ownZEnd() const { return slab.whole() ? dims.z : slab.ownEnd; }

  glm::dvec3 boxLo() const { return origin; }
  glm::dvec3 boxHi() const { return origin + glm::dvec3(dims - 1) * spacing; }
  /// The box under `render.volume_box`: the node hull (kNode, the same as boxLo()/boxHi()),
  /// or [o − ½h, o + (N − ½)⊙h] (kOpenGlHalfTexel).
  glm::dvec3 boxLo(VolumeBox box) const { return box == VolumeBox::kNode ? boxLo() : origin - 0.5 * spacing; }
  glm::dvec3 boxHi(VolumeBox box) const {
    return box == VolumeBox::kNode ? boxHi() : origin + (glm::dvec3(dims) - 0.5) * spacing;
  }
  std::uint64_t nodeCount() const {
    return std::uint64_t(dims.x) * std::uint64_t(dims.y) * std::uint64_t(dims.z);
  }
  /// Values a grid channel stores: nodeCount() when linear; bricked8 pads each axis to a
  /// multiple of 8.
  std::uint64_t storageCount() const;
  /// Where node (x, y, z) lives in a grid channel's data.
  NodeAddressing addressing() const;
  /// Index of the named channel, or -1.
  int findChannel(const std::string& name) const;
  /// True when every channel is analytic (C9: dt_ref defaults to 1 world unit then).
  bool allAnalytic() const;
};

/// Checks dims (each ≥ 2, product representable), positive finite spacing and finite origin.
/// `where` prefixes the message ("vol.json: dims").
Status validateGeometry(const glm::ivec3& dims, const glm::dvec3& spacing,
                        const glm::dvec3& origin, const std::string& where);

/// Replaces non-finite values as §1.2 says (NaN, −∞ → lo; +∞ → hi, with lo/hi over the finite
/// values; all non-finite → constant 0), fills channel.lo/hi and channel.sanitized.
void sanitizeChannel(Channel& channel);

/// The same with the finite range given (a slab's, #22: the whole volume's range reduced over
/// the ranks; lo > hi: no finite value anywhere, so every value becomes 0).
void sanitizeChannel(Channel& channel, double lo, double hi);

/// [lo, hi] of the finite values (lo = +∞, hi = −∞ when there is none).
void finiteRange(const std::vector<float>& data, double& lo, double& hi);

/// Reorders every grid channel of `volume` into `layout` (one channel at a time, so the peak
/// is one channel's extra copy); a no-op when it is already so, and for a slab (kept linear). Padding nodes repeat the last
/// node of their axis, so a min/max over the stored values is the min/max over the nodes.
void setChannelLayout(Volume& volume, ChannelLayout layout);

/// `render.channel_layout: "auto"` (the default): bricked8 where it was measured to pay
/// (eval/results/perf/layout.md: 1.01–1.13× on 128³ march rows, 1.05–1.33× at 256³), i.e. for
/// ≥ 2^21 nodes (128³, 8 MiB a channel), unless padding would add more than 5 % or push the
/// storage to 2^31 values (the packet kernel's 32-bit offsets); linear for smaller volumes
/// (not measured; reordering would cost more than it could save) and without a grid channel.
ChannelLayout autoChannelLayout(const Volume& volume);

/// A grid channel's node values in linear order (x fastest), whatever the volume's layout:
/// for writers, the GL upload, histograms and peers.
std::vector<float> linearValues(const Volume& volume, const Channel& channel);

/// Keeps nodes z ∈ [slab.storedBegin, slab.storedEnd) of every grid channel of a whole, linear
/// volume and records the slab (#22: a generated or VTK-read volume, cut after reading).
void cropToSlab(Volume& volume, const NodeSlab& slab);

/// Makes an analytic channel over the volume's box; lo/hi are its exact range [0, 1].
Channel makeAnalyticChannel(const std::string& name, FieldKind kind, const AnalyticParams& params);

/// Samples an analytic channel at the nodes of `volume` into a kGrid channel (the same field
/// with trilinear reconstruction error, for tests and readers). The values are in linear
/// order whatever volume.layout is (to add the channel to a bricked volume, reorder it).
Channel sampleToGrid(const Volume& volume, const Channel& analytic);

/// Evaluates a channel exactly at a world point (analytic) or by trilinear reconstruction
/// (grid), in double. The point is clamped into the box (the node hull for kNode; for
/// kOpenGlHalfTexel into the larger box and then, clamp-to-edge, onto the node hull).
double evalChannel(const Volume& volume, const Channel& channel, const glm::dvec3& world,
                   VolumeBox box = VolumeBox::kNode);

}  // namespace peakcast
