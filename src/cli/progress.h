// peakcast CLI — a progress line with an ETA on stderr (docs/cli.md "Progress").
//
// Shown when stderr is a terminal and the work has run for kAutoDelaySeconds (quick renders
// stay quiet), or always with --progress; never with -q unless --progress is given. On a
// terminal the line is redrawn in place; elsewhere each update is its own line.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "peakcast/renderer.h"

namespace peakcast::cli {

/// "H:MM:SS".
inline std::string clockTime(double seconds) {
  char b[32];
  const long t = long(seconds + 0.5);
  std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return b;
}

class ProgressLine {
 public:
  static constexpr double kAutoDelaySeconds = 2.0;  ///< auto mode: renders shorter than this show nothing

  /// `force`: --progress; `quiet`: -q.
  ProgressLine(std::string label, bool force, bool quiet)
      : label_(std::move(label)), tty_(::isatty(STDERR_FILENO) != 0), show_(force || (!quiet && tty_)),
        delay_(force ? 0.0 : kAutoDelaySeconds), start_(std::chrono::steady_clock::now()) {}
  ~ProgressLine() { endLine(); }

  /// A RenderProgress that draws this line (valid while the ProgressLine lives).
  /// `tileWork`: the work estimate per tile (render/work_estimate.h): the percentage and the
  /// ETA count estimated work, not tiles, so a slow tile does not throw the ETA off.
  /// `estimateSeconds`: the estimate's time, shown as the ETA until the first tile finishes.
  RenderProgress renderProgress(std::vector<double> tileWork = {}, double estimateSeconds = -1.0) {
    RenderProgress p;
    estimate_ = estimateSeconds;
    if (show_) p.report = [this](std::uint64_t done, std::uint64_t total, double f) { update(done, total, "tiles", f); };
    p.tileWork = std::move(tileWork);
    return p;
  }

  /// `fraction` of the work done (< 0: done / total).
  void update(std::uint64_t done, std::uint64_t total, const char* unit, double fraction = -1.0) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (!show_ || elapsed < delay_) return;
    if (fraction < 0.0) fraction = total ? double(done) / double(total) : 1.0;
    char pct[16];
    std::snprintf(pct, sizeof pct, "%3.0f%%", 100.0 * fraction);
    const std::string eta = fraction > 0.0 ? clockTime(elapsed * (1.0 - fraction) / fraction)
                            : estimate_ >= 0.0 ? "~" + clockTime(std::max(0.0, estimate_ - elapsed)) + " (estimate)"
                                               : std::string("?");
    std::cerr << (tty_ ? "\r\033[K" : "") << "peakcast: " << label_ << " " << pct << " (" << done << "/" << total << " "
              << unit << "), elapsed " << clockTime(elapsed) << ", ETA " << eta << (tty_ ? "" : "\n") << std::flush;
    drawn_ = true;
    if (done == total) endLine();
  }

  /// Ends a line drawn in place (before other output).
  void endLine() {
    if (drawn_ && tty_) std::cerr << "\n" << std::flush;
    drawn_ = false;
  }

 private:
  std::string label_;
  bool tty_, show_;
  double delay_;
  std::chrono::steady_clock::time_point start_;
  bool drawn_ = false;
  double estimate_ = -1.0;
};

}  // namespace peakcast::cli
