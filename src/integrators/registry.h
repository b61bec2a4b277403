// peakcast — the one list that maps mode names to integrator types (STYLE.md). The renderer
// dispatches once per render, never per sample.
#pragma once

#include <utility>

#include "integrators/postclass.h"
#include "peakcast/modes.h"

namespace peakcast {

/// Calls f(ModeType{}) for the integrator of `mode`.
template <class F>
decltype(auto) dispatchMode(Mode mode, F&& f) {
  switch (mode) {
    case Mode::kPostclass:
      return std::forward<F>(f)(Postclass{});
  }
  return std::forward<F>(f)(Postclass{});
}

}  // namespace peakcast
