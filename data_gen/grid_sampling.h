// peakcast data_gen — sampling a field at the grid nodes in parallel. Every node is computed
// on its own from its box coordinate q, so the result is the same for any thread count.
#pragma once

#include <cstdint>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/interrupt.h"
#include "data_gen/generator.h"
#include "peakcast/volume.h"

namespace peakcast::datagen {

/// Box coordinate of node i on an axis of n ≥ 2 nodes: i/(n−1), exactly 0 and 1 at the ends.
inline double nodeCoord(int i, int n) { return double(i) / double(n - 1); }

/// Calls body(k) for every z slice k in [0, nz), in parallel. Once the interrupt flag is set
/// (core/interrupt.h) the remaining slices are skipped: generate() then fails as interrupted,
/// so a large volume stops within one slice per thread (#24).
template <class Body>
void forEachSlice(int nz, const Body& body) {
  tbb::parallel_for(tbb::blocked_range<int>(0, nz), [&](const tbb::blocked_range<int>& r) {
    for (int k = r.begin(); k != r.end(); ++k) {
      if (interruptRequested()) return;
      body(k);
    }
  });
}

/// A volume (spacing 1, origin 0) whose channels `wanted` (indices into `infos`) hold
/// float(values(q)[c]) at every node; `values` writes all `total` channels at q. Channel
/// ranges are the min/max over the nodes (§1.2).
template <class Values>
Volume sampleField(const glm::ivec3& dims, const std::vector<ChannelInfo>& infos, const std::vector<int>& wanted,
                   const Values& values, int total) {
  Volume v;
  v.dims = dims;
  const std::uint64_t n = v.nodeCount();
  for (int c : wanted) {
    Channel ch;
    ch.name = infos[c].name;
    ch.kind = FieldKind::kGrid;
    ch.data.resize(n);
    v.channels.push_back(std::move(ch));
  }
  forEachSlice(dims.z, [&](int k) {
    std::vector<double> out(std::size_t(total), 0.0);
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) {
        const glm::dvec3 q(nodeCoord(i, dims.x), nodeCoord(j, dims.y), nodeCoord(k, dims.z));
        values(q, out.data());
        const std::uint64_t idx = (std::uint64_t(k) * dims.y + j) * dims.x + i;
        for (std::size_t w = 0; w < wanted.size(); ++w) v.channels[w].data[idx] = float(out[wanted[w]]);
      }
  });
  for (Channel& ch : v.channels) sanitizeChannel(ch);
  return v;
}

}  // namespace peakcast::datagen
