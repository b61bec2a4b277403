#include "io/axis_alignment.h"

#include <cmath>
#include <cstddef>
#include <sstream>

#include <glm/geometric.hpp>

namespace peakcast::io {

std::string AxisAlignment::describe(const std::string& source) const {
  const char* axis = "xyz";
  if (identity()) return "the " + source + "'s axis directions are +x, +y, +z";
  std::ostringstream s;
  if (!permuted()) {  // flips only
    s << "axis ";
    bool first = true;
    for (int m = 0; m < 3; ++m)
      if (flip[m]) {
        s << (first ? "" : ", ") << axis[m];
        first = false;
      }
    s << " points down its world axis in the " << source << ": flipped on reading, so the box is the scanner's";
    return s.str();
  }
  s << "the " << source << "'s directions permute the axes: ";
  for (int m = 0; m < 3; ++m)
    s << (m ? ", " : "") << "file axis " << m << " → world " << (flip[m] ? "−" : "+") << axis[world[m]];
  s << "; reordered" << (flipped() ? " and flipped" : "") << " on reading, so the box is the scanner's";
  return s.str();
}

Expected<AxisAlignment> alignAxes(const AxisFrame& frame, const glm::ivec3& fileDims, const std::string& where) {
  AxisAlignment a;
  bool taken[3] = {false, false, false};
  const char* axis = "xyz";
  for (int m = 0; m < 3; ++m) {
    const glm::dvec3 d = frame.step[m];
    const double len = glm::length(d);
    std::ostringstream v;
    v << "(" << d.x << ", " << d.y << ", " << d.z << ")";
    if (!(std::isfinite(len) && len > 0.0))
      return Status::badInput(where + ": axis " + std::to_string(m) + "'s step " + v.str() + " is zero or not finite");
    int w = -1, along = 0;
    for (int k = 0; k < 3; ++k)
      if (std::abs(d[k]) > 1e-9 * len) {
        w = k;
        ++along;
      }
    if (along != 1)
      return Status::badInput(where + ": axis " + std::to_string(m) + "'s direction " + v.str() +
                              " is oblique: peakcast volumes are axis-aligned; resample the image onto an "
                              "axis-aligned grid (axis flips and permutations are applied, rotations are not)");
    if (taken[w])
      return Status::badInput(where + ": axes " + std::to_string(m) + " and another both step along world " +
                              std::string(1, axis[w]) + ": the direction matrix is singular");
    taken[w] = true;
    a.world[m] = w;
    a.flip[m] = d[w] < 0.0;
    a.dims[w] = fileDims[m];
    a.spacing[w] = std::abs(d[w]);
  }
  // The low corner: file node (0,0,0) plus the full extent of every flipped axis.
  glm::dvec3 lo = frame.origin;
  for (int m = 0; m < 3; ++m)
    if (a.flip[m]) lo += double(fileDims[m] - 1) * frame.step[m];
  // Exactly the axis's own coordinate: components off the axis were below 1e-9 of the step.
  for (int m = 0; m < 3; ++m) a.origin[a.world[m]] = lo[a.world[m]];
  return a;
}

std::vector<float> applyAlignment(const std::vector<float>& data, const glm::ivec3& fileDims, const AxisAlignment& a) {
  if (a.identity()) return data;
  std::vector<float> out(data.size());
  const std::size_t ox = std::size_t(a.dims.x), oxy = ox * std::size_t(a.dims.y);
  std::size_t src = 0;
  int idx[3];
  for (idx[2] = 0; idx[2] < fileDims.z; ++idx[2])
    for (idx[1] = 0; idx[1] < fileDims.y; ++idx[1])
      for (idx[0] = 0; idx[0] < fileDims.x; ++idx[0], ++src) {
        std::size_t w[3] = {0, 0, 0};
        for (int m = 0; m < 3; ++m)
          w[a.world[m]] = std::size_t(a.flip[m] ? fileDims[m] - 1 - idx[m] : idx[m]);
        out[w[0] + ox * w[1] + oxy * w[2]] = data[src];
      }
  return out;
}

}  // namespace peakcast::io
