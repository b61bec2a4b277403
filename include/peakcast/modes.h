// peakcast — the mode vocabulary shared by the CLI, scene files, outputs and tables
// (DESIGN.md "Modes").
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace peakcast {

enum class Mode {
  kPostclass,
  kPreclass,
  kPreint,
  kChordIntegrate,
  kPreintBox,
  kPeak1d,
  kPeakSeparable,
  kPeakChord,
  kPeakSpline,
  kPeakDda,
  kPeakWu,
  kPeakSlab,
};

/// The isosurface-mesh oracle's name where a mode is named (scene files' render.mode, --mode):
/// not a Mode — it is not a segment integrator; the scene parser sets
/// RenderOptions::isosurfaceMesh and the CLI routes the scene to src/oracle.
inline constexpr std::string_view kIsosurfaceMeshName = "isosurface-mesh";

/// Family facts of a mode, read by the scene parser, the sweep and the GLSL host instead of
/// lists of mode names (a new mode states its facts here, once).
enum ModeFact : unsigned {
  kUsesDs = 1u << 0,         ///< steps in TF space Δs texels apart: render.ds applies
  kPeaks = 1u << 1,          ///< composites peak samples: render.peak_opacity applies
  kChordStepping = 1u << 2,  ///< samples a TF-space curve by (S10): render.chord_stepping applies
  kScanline = 1u << 3,       ///< scans the nearest texels of the TF texture (§10)
};

struct ModeInfo {
  Mode mode;
  std::string_view name;
  std::string_view summary;
  unsigned facts = 0;  ///< ModeFact bits
  constexpr bool has(ModeFact f) const { return (facts & f) != 0; }
};

/// Every implemented mode, in the order of DESIGN.md's table.
inline constexpr ModeInfo kModes[] = {
    {Mode::kPostclass, "postclass",
     "Riemann sum of postclassified samples with opacity correction (docs/algorithms.md §2)"},
    {Mode::kPreclass, "preclass", "classify at the nodes, interpolate the classified field (§2)"},
    {Mode::kPreint, "preint",
     "1D preintegration: (C, α) table over (s_f, s_b), or the exact segment quadrature (§3)", kUsesDs},
    {Mode::kChordIntegrate, "chord-integrate",
     "integrate colour and opacity along the TF-space chord (§4)", kUsesDs},
    {Mode::kPreintBox, "preint-box", "simplified Kraus-style box integral over the endpoints' TF-space hull (§5)"},
    {Mode::kPeak1d, "peak1d",
     "1D peak finding: peaks of the TF and Diracs found per segment, bracketed secant solve (§6)", kPeaks},
    {Mode::kPeakSeparable, "peak-separable",
     "separable M-D TFs (sup-of-Gaussians): one bisection per segment over all channels (§7)", kPeaks},
    {Mode::kPeakChord, "peak-chord",
     "peak finding by ray marching along the TF-space chord, step Δs texels (§8)",
     kUsesDs | kPeaks | kChordStepping},
    {Mode::kPeakSpline, "peak-spline",
     "peak finding along a Catmull–Rom curve through the 4-sample stencil, step Δs texels (§9)",
     kUsesDs | kPeaks | kChordStepping},
    {Mode::kPeakDda, "peak-dda",
     "scanline peak finding: Bresenham scan of the nearest TF texels between the endpoints' texels (§10)",
     kPeaks | kScanline},
    {Mode::kPeakWu, "peak-wu",
     "scanline peak finding: Wu scan, both texels straddling the ideal line per step (§10)",
     kPeaks | kScanline},
    {Mode::kPeakSlab, "peak-slab",
     "scanline peak finding: every texel the step's slab of the ideal line covers (§10)",
     kPeaks | kScanline},
};

/// Name of a mode as used in files and on the command line.
std::string_view modeName(Mode mode);
/// Parses a mode name; std::nullopt if it names no implemented mode.
std::optional<Mode> parseMode(std::string_view name);
/// The mode's entry of kModes.
const ModeInfo& modeInfo(Mode mode);
/// Comma-separated list of the implemented mode names, for error messages and --help (the
/// oracle's name is not among them: messages that accept it add it).
std::string modeNameList();
/// What render.mode and --mode accept, for their messages: modeNameList() and the oracle.
std::string renderModeNameList();

}  // namespace peakcast
