// peakcast — one computer of each truth cache entry among processes that share the cache
// folder (sharded sweeps, docs/sweeps.md "Sharded sweeps"): a lock file beside the entry,
// created with O_CREAT | O_EXCL, kept fresh by a heartbeat, taken over when its owner is dead.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "peakcast/status.h"

namespace peakcast::eval {

/// A lock whose file was not touched for this long belongs to an owner that died on another
/// host (or is stopped): a waiter removes it and computes the entry itself. Twelve missed
/// heartbeats, so a loaded machine or a slow shared file system does not lose a live lock.
inline constexpr double kCacheLockStaleSeconds = 60.0;
/// How often the owner's heartbeat thread refreshes the lock file's mtime.
inline constexpr double kCacheLockHeartbeatSeconds = 5.0;
/// How often a waiter looks for the entry (and at the lock).
inline constexpr double kCacheLockPollSeconds = 0.5;

struct CacheLockOptions {
  double staleSeconds = kCacheLockStaleSeconds;
  double heartbeatSeconds = kCacheLockHeartbeatSeconds;
  double pollSeconds = kCacheLockPollSeconds;
  /// Told once when the entry is another process's to compute (the lock's path and owner),
  /// and when a stale lock is taken over; default: nothing said.
  std::function<void(const std::string&)> note;
};

/// The owner of a lock file while it lives: the file holds {"host", "pid", "start"} (one JSON
/// line), its mtime is refreshed every heartbeatSeconds by a thread, and it is removed by
/// release() or the destructor — only if the file at the path is still the one this lock
/// created (a waiter that judged it stale may have replaced it).
class CacheLock {
 public:
  CacheLock(CacheLock&&) noexcept;
  CacheLock& operator=(CacheLock&&) noexcept;
  ~CacheLock();
  /// Stops the heartbeat and removes the lock file (idempotent).
  void release();
  /// The lock file's path ("" once released).
  const std::string& path() const;

  struct State;  ///< the file descriptor, the heartbeat thread and its stop flag (cache_lock.cpp)
  /// Made by lockCacheEntry only (State is private to cache_lock.cpp).
  explicit CacheLock(std::unique_ptr<State> state);

 private:
  std::unique_ptr<State> state_;
};

/// The owner's identity as a lock file records it, parsed (host "" when the file was empty or
/// unreadable: an owner killed between creating and writing it).
struct CacheLockOwner {
  std::string host;
  long long pid = 0;
  long long start = 0;  ///< seconds since the epoch
};

/// The owner a lock file names; std::nullopt when there is no file at `lockPath`.
std::optional<CacheLockOwner> readCacheLock(const std::string& lockPath);

/// Whether the lock file at `lockPath` is stale: its owner's pid is dead on this host, or its
/// mtime is older than `staleSeconds`. False when there is no lock file.
bool cacheLockIsStale(const std::string& lockPath, double staleSeconds);

/// Either the cache entry is ready (`ready()` is true: returns std::nullopt, read it) or this
/// process now holds `lockPath` and must compute and write the entry, then drop the lock.
/// While another live owner holds the lock it polls every pollSeconds until the entry appears
/// or the lock goes (an owner that failed: then it takes the lock itself). A stale lock
/// (cacheLockIsStale) is removed and taken over. Fails with kInterrupted on SIGINT/SIGTERM
/// while waiting, and with kFailure naming the path when the lock cannot be created for any
/// reason other than its existence (a read-only cache folder).
Expected<std::optional<CacheLock>> lockCacheEntry(const std::string& lockPath, const std::function<bool()>& ready,
                                                  const CacheLockOptions& options = {});

/// This host's name (gethostname), as lock files record it.
std::string cacheLockHost();

}  // namespace peakcast::eval
