// peakcast — interruption without data loss (docs/cli.md "Interruption").
//
// One process-wide flag, set by an async-signal-safe SIGINT/SIGTERM handler and polled by the
// renderer (per row of pixels, and inside a ray every kInterruptPollSegments segments), the
// table builders, the sweep loop and the CLI before it commits outputs. A polled command stops
// within kInterruptPollSegments segments per thread, whatever Δt, returns Status::interrupted(),
// and AtomicOutputs removes its temporary files, so no partial output appears and no previous
// output is touched. A second signal kills the process at once (default disposition), after
// the handler has unlinked every registered temporary file (unlink is async-signal-safe).
#pragma once

#include <cstdint>
#include <string>

#include "peakcast/status.h"

namespace peakcast {

/// Installs the SIGINT/SIGTERM handlers. `cooperative`: the first signal only sets the flag
/// (the command polls it and stops cleanly); otherwise, and on a second signal, the handler
/// unlinks the registered temporary files and re-raises the signal with its default action.
void installInterruptHandlers(bool cooperative);

/// True once SIGINT or SIGTERM arrived (or requestInterrupt was called). Cheap: one relaxed
/// atomic load, safe to poll from any thread.
bool interruptRequested();
/// A ray polls the flag every this many segments (#24): one segment costs at most
/// max_tf_samples TF samples, so a stop takes ≲ 0.1 s at the default cap.
inline constexpr std::int64_t kInterruptPollSegments = 1024;
static_assert((kInterruptPollSegments & (kInterruptPollSegments - 1)) == 0, "a power of two (a mask)");
/// interruptRequested(), counted: the marcher's poll (interruptPolls() lets a test count it).
bool pollInterrupt();
/// How many times pollInterrupt() ran in this process.
std::uint64_t interruptPolls();
/// The signal that interrupted (SIGINT, SIGTERM), 0 if none.
int interruptSignal();
/// The Status of an interrupted command: "interrupted by SIGINT; <what>" (default: "no output
/// was written").
Status interruptedStatus(const std::string& what = "");
/// The exit code of an interrupted command: 128 + the signal (130 SIGINT, 143 SIGTERM).
int interruptExitCode();

/// Sets / clears the flag as a signal would (tests; `sig` is recorded as the signal).
void requestInterrupt(int sig);
void clearInterrupt();

/// Registers a temporary file the handler unlinks before a signal kills the process. Returns
/// a slot (or −1 when all slots are taken or the path is too long: then only the normal
/// clean-up applies). Paths up to 4095 bytes, at most 256 at once.
int registerTempFile(const std::string& path);
void unregisterTempFile(int slot);

}  // namespace peakcast
