// peakcast — placing a file's grid where the scanner put it (#20 item 6): a header's axis
// steps (NRRD `space directions`, MetaImage `TransformMatrix`, VTK image `Direction`, NIfTI
// q-/s-form) made into an axis-aligned peakcast grid by flipping and permuting axes; an
// oblique grid is refused, naming the file.
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "peakcast/status.h"

namespace peakcast::io {

/// A grid as its file places it: file axis m steps by the world vector step[m], and file node
/// (0, 0, 0) sits at `origin`.
struct AxisFrame {
  glm::dvec3 step[3] = {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1)};
  glm::dvec3 origin{0.0};
};

/// The signed permutation that makes an AxisFrame axis-aligned: file axis m runs along world
/// axis world[m], reversed when flip[m]; dims, spacing and origin (the box's low corner) of the
/// world-ordered grid.
struct AxisAlignment {
  int world[3] = {0, 1, 2};
  bool flip[3] = {false, false, false};
  glm::ivec3 dims{2, 2, 2};
  glm::dvec3 spacing{1.0}, origin{0.0};
  bool permuted() const { return world[0] != 0 || world[1] != 1 || world[2] != 2; }
  bool flipped() const { return flip[0] || flip[1] || flip[2]; }
  bool identity() const { return !permuted() && !flipped(); }
  /// What was done, for Volume::orientation and provenance (`source` names the header field).
  std::string describe(const std::string& source) const;
};

/// The alignment of `frame` for a grid of `fileDims` nodes, or kBadInput naming `where` when a
/// step is not along one world axis (within 1e-9 of its length), two steps share an axis, or a
/// step is zero or not finite.
Expected<AxisAlignment> alignAxes(const AxisFrame& frame, const glm::ivec3& fileDims, const std::string& where);

/// A linear x-fastest channel of `fileDims` nodes, reordered into the world-ordered grid of `a`.
std::vector<float> applyAlignment(const std::vector<float>& data, const glm::ivec3& fileDims, const AxisAlignment& a);

}  // namespace peakcast::io
