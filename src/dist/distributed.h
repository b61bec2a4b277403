// peakcast — distributed rendering (#22): the volume cut into K z slabs, one per rank; each
// rank renders the segments whose front point lies in its slab (renderPartial), and the
// ranks' partial images are joined sort-last in visibility order. The pure parts live here
// (no MPI, so tests run K "ranks" in one process); the MPI driver is src/cli/distributed_render.cpp.
#pragma once

#include <cstdint>
#include <vector>

#include "peakcast/image.h"
#include "peakcast/render_options.h"
#include "peakcast/scene.h"
#include "peakcast/volume.h"

namespace peakcast::dist {

/// The z cut of a volume of `nz` nodes among `ranks` ranks: node indices k_0 = 0 < … ≤ k_K =
/// N_z − 1, k_b = ⌊b·(N_z − 1)/K + ½⌋, so slabs differ by at most one cell (unequal when
/// K does not divide N_z − 1). Slab r holds the cells between node planes k_r and k_{r+1}.
std::vector<int> slabBounds(int nz, int ranks);

/// Ghost node layers on each side of a slab for a step Δt (world units along a ray whose
/// direction has length at most `dirLength`) and node spacing h_z: 2·⌈Δt·|d|/h_z⌉ + 4. A
/// segment owned by the slab reaches at most Δt·|d| past its planes, the spline's stencil one
/// more step, trilinear cells, gradient stencils and derived axes 3 nodes more; every mode's
/// reads lie inside (tests/dist/distributed_test.cpp renders every mode against one process).
int ghostLayers(double dt, double dirLength, double hz);

/// Slab r of `bounds`: stored nodes [k_r − g, k_{r+1} + 1 + g) clamped to [0, N_z), own nodes
/// [k_r, k_{r+1}) (the last slab's also k_K = N_z − 1), so own nodes partition the grid.
NodeSlab slabOf(const std::vector<int>& bounds, int nz, int r, int ghost);

/// The segments slab r owns: z(R(t0)) ∈ [o_z + k_r·h_z, o_z + k_{r+1}·h_z), −∞ below the first
/// slab and +∞ above the last (every point of the box, and rounding just outside it, owned).
SegmentOwner ownerOf(const std::vector<int>& bounds, double originZ, double spacingZ, int r);

/// The longest ray direction of the camera (1 for a pinhole; |forward| for an orthographic
/// camera with a given basis), for ghostLayers.
double maxDirectionLength(const Camera& camera);

/// Rows [y0, y1) of the final image from the slabs' partial films (renderPartial: RGB = C of
/// the slab's run, A = its T), given in slab order (lowest z first). Per pixel the slabs are
/// joined in the ray's order (ascending z when d_z ≥ 0, else descending; with d_z = 0 one slab
/// holds the whole ray): C ← C + T·C_r, T ← T·T_r; then RGB = C + T·B and A = 1 − T, as a
/// one-process march ends. Depth is the first finite depth in that order; samples add. The
/// result differs from one process only by the association of the over operator. No Z_hit.
Film compositeSlabs(const Scene& scene, const std::vector<const Film*>& slabs, int y0, int y1);

/// The row band of rank b among `ranks` for an image `height` rows high (direct-send: rank b
/// composites band b): [⌊b·H/K⌋, ⌊(b+1)·H/K⌋).
void rowBand(int height, int ranks, int b, int& y0, int& y1);

/// A partial film's rows [y0, y1) as bytes (RGBT and depth as doubles, samples as uint32: 44
/// bytes a pixel), and back into rows [y0, y1) of `film` (sized beforehand).
std::vector<std::uint8_t> packRows(const Film& film, int y0, int y1);
void unpackRows(const std::vector<std::uint8_t>& bytes, Film& film, int y0, int y1);

}  // namespace peakcast::dist
