#include "core/interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace peakcast {

namespace {

static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

std::atomic<std::uint64_t> gPolls{0};  ///< pollInterrupt() calls
std::atomic<int> gSignal{0};       ///< 0: not interrupted; else the signal
std::atomic<int> gSignalCount{0};  ///< signals received
std::atomic<bool> gCooperative{false};

constexpr int kSlots = 256;
constexpr std::size_t kMaxPath = 4096;
/// Slot states: 0 free, 1 being written, 2 holds a path the handler may unlink.
std::atomic<int> gSlotState[kSlots];
char gSlotPath[kSlots][kMaxPath];

void unlinkRegistered() {
  for (int i = 0; i < kSlots; ++i)
    if (gSlotState[i].load(std::memory_order_acquire) == 2) ::unlink(gSlotPath[i]);
}

extern "C" void onSignal(int sig) {
  const int saved = errno;
  int expected = 0;
  gSignal.compare_exchange_strong(expected, sig);
  const int n = gSignalCount.fetch_add(1) + 1;
  if (!gCooperative.load() || n > 1) {
    // Async-signal-safe only: unlink, sigaction, raise.
    unlinkRegistered();
    struct sigaction dfl;
    std::memset(&dfl, 0, sizeof dfl);
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    ::sigaction(sig, &dfl, nullptr);
    ::raise(sig);
  }
  errno = saved;
}

const char* signalName(int sig) {
  return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal";
}

}  // namespace

void installInterruptHandlers(bool cooperative) {
  gCooperative.store(cooperative);
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

bool interruptRequested() { return gSignal.load(std::memory_order_relaxed) != 0; }
bool pollInterrupt() {
  gPolls.fetch_add(1, std::memory_order_relaxed);
  return interruptRequested();
}
std::uint64_t interruptPolls() { return gPolls.load(std::memory_order_relaxed); }
int interruptSignal() { return gSignal.load(); }

Status interruptedStatus(const std::string& what) {
  const int sig = interruptSignal();
  return Status::interrupted(std::string("interrupted by ") + signalName(sig ? sig : SIGINT) + "; " +
                             (what.empty() ? std::string("no output was written") : what));
}

int interruptExitCode() {
  const int sig = interruptSignal();
  return 128 + (sig ? sig : SIGINT);
}

void requestInterrupt(int sig) { gSignal.store(sig ? sig : SIGINT); }
void clearInterrupt() {
  gSignal.store(0);
  gSignalCount.store(0);
}

int registerTempFile(const std::string& path) {
  if (path.size() + 1 > kMaxPath) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!gSlotState[i].compare_exchange_strong(expected, 1)) continue;
    std::memcpy(gSlotPath[i], path.c_str(), path.size() + 1);
    gSlotState[i].store(2, std::memory_order_release);
    return i;
  }
  return -1;
}

void unregisterTempFile(int slot) {
  if (slot >= 0 && slot < kSlots) gSlotState[slot].store(0, std::memory_order_release);
}

}  // namespace peakcast
