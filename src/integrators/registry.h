// peakcast — the one list that maps mode names to integrator types (STYLE.md). The renderer
// dispatches once per render, never per sample.
//
// A mode is a struct with
//   static constexpr std::string_view kName;          // as in modes.h
//   struct Tables;                                     // what it precomputes (NoTables: none)
//   template <class Tf> static Expected<Tables> buildTables(const Scene&, const Tf&);
//   template <class L, class Tf> static SegmentResult<L> integrate(Segment<L, Tf>&, const Tables&);
// and the facts of integrators/mode_facts.h. buildTables runs once per render, before any ray,
// and only for the mode in use, so a scene never pays for a table it does not need. Adding a
// mode: its file, its GLSL file, one case here, one line in modes.h, its tests
// (docs/modes.md).
#pragma once

#include <utility>

#include "integrators/chord_integrate.h"
#include "integrators/peak1d.h"
#include "integrators/peak_chord.h"
#include "integrators/peak_separable.h"
#include "integrators/peak_dda.h"
#include "integrators/peak_slab.h"
#include "integrators/peak_spline.h"
#include "integrators/peak_wu.h"
#include "integrators/postclass.h"
#include "integrators/preclass.h"
#include "integrators/preint.h"
#include "integrators/preint_box.h"
#include "core/check.h"
#include "peakcast/modes.h"

namespace peakcast {

/// Calls f(ModeType{}) for the integrator of `mode`.
template <class F>
decltype(auto) dispatchMode(Mode mode, F&& f) {
  switch (mode) {
    case Mode::kPostclass:
      return std::forward<F>(f)(Postclass{});
    case Mode::kPreclass:
      return std::forward<F>(f)(Preclass{});
    case Mode::kPreint:
      return std::forward<F>(f)(Preint{});
    case Mode::kChordIntegrate:
      return std::forward<F>(f)(ChordIntegrate{});
    case Mode::kPreintBox:
      return std::forward<F>(f)(PreintBox{});
    case Mode::kPeak1d:
      return std::forward<F>(f)(Peak1d{});
    case Mode::kPeakSeparable:
      return std::forward<F>(f)(PeakSeparable{});
    case Mode::kPeakChord:
      return std::forward<F>(f)(PeakChord{});
    case Mode::kPeakSpline:
      return std::forward<F>(f)(PeakSpline{});
    case Mode::kPeakDda:
      return std::forward<F>(f)(PeakDda{});
    case Mode::kPeakWu:
      return std::forward<F>(f)(PeakWu{});
    case Mode::kPeakSlab:
      return std::forward<F>(f)(PeakSlab{});
  }
  PEAKCAST_UNREACHABLE("dispatchMode: " << int(mode) << " is not a Mode");
}

}  // namespace peakcast
