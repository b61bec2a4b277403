#include "eval/sweep/cache_lock.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "core/interrupt.h"
#include "core/json_reader.h"

namespace peakcast::eval {

namespace fs = std::filesystem;

struct CacheLock::State {
  std::string path;
  int fd = -1;  ///< the lock file this process created (its inode tells it from a successor's)
  std::thread heartbeat;
  std::mutex m;
  std::condition_variable cv;
  bool stop = false;
};

namespace {

double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

/// kill(pid, 0): alive unless the system says there is no such process.
bool pidAlive(long long pid) {
  if (pid <= 0) return false;
  return ::kill(pid_t(pid), 0) == 0 || errno != ESRCH;
}

/// The lock at `path` when it is stale, with its inode (so a takeover removes that file only).
bool staleLock(const std::string& path, double staleSeconds, struct stat* st, CacheLockOwner* owner) {
  if (::stat(path.c_str(), st) != 0) return false;
  const std::optional<CacheLockOwner> o = readCacheLock(path);
  if (o) *owner = *o;
  if (o && !o->host.empty() && o->host == cacheLockHost() && !pidAlive(o->pid)) return true;
  const double mtime = double(st->st_mtim.tv_sec) + 1e-9 * double(st->st_mtim.tv_nsec);
  return nowSeconds() - mtime > staleSeconds;
}

/// Removes the stale lock `path` if it is still the file judged stale (inode `judged`): moved
/// aside first (rename is atomic, so of two waiters only one moves it), then checked. A fresh
/// lock moved aside by mistake (another waiter took over between the look and the rename) is
/// linked back unless a newer one is already there.
void takeOver(const std::string& path, const struct stat& judged) {
  const std::string aside = path + ".stale." + cacheLockHost() + "." + std::to_string(::getpid());
  if (::rename(path.c_str(), aside.c_str()) != 0) return;  // gone already: try again
  struct stat st {};
  if (::stat(aside.c_str(), &st) == 0 && (st.st_ino != judged.st_ino || st.st_dev != judged.st_dev))
    (void)::link(aside.c_str(), path.c_str());
  ::unlink(aside.c_str());
}

std::string describe(const std::string& path, const CacheLockOwner& o) {
  std::ostringstream s;
  s << path << " (host " << (o.host.empty() ? "?" : o.host) << ", pid " << o.pid << ")";
  return s.str();
}

}  // namespace

std::string cacheLockHost() {
  char b[256] = {};
  if (::gethostname(b, sizeof b - 1) != 0) return "localhost";
  return b;
}

std::optional<CacheLockOwner> readCacheLock(const std::string& lockPath) {
  std::ifstream in(lockPath, std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  CacheLockOwner o;
  try {
    const io::Json j = io::Json::parse(ss.str());
    o.host = j.at("host").get<std::string>();
    o.pid = j.at("pid").get<long long>();
    o.start = j.value("start", 0LL);
  } catch (...) {
    return CacheLockOwner{};  // empty or torn: only its age can make it stale
  }
  return o;
}

bool cacheLockIsStale(const std::string& lockPath, double staleSeconds) {
  struct stat st {};
  CacheLockOwner o;
  return staleLock(lockPath, staleSeconds, &st, &o);
}

CacheLock::CacheLock(std::unique_ptr<State> state) : state_(std::move(state)) {}
CacheLock::CacheLock(CacheLock&&) noexcept = default;
CacheLock& CacheLock::operator=(CacheLock&& other) noexcept {
  if (this != &other) {
    release();
    state_ = std::move(other.state_);
  }
  return *this;
}
CacheLock::~CacheLock() { release(); }

const std::string& CacheLock::path() const {
  static const std::string kNone;
  return state_ ? state_->path : kNone;
}

void CacheLock::release() {
  if (!state_) return;
  {
    std::lock_guard<std::mutex> l(state_->m);
    state_->stop = true;
  }
  state_->cv.notify_all();
  if (state_->heartbeat.joinable()) state_->heartbeat.join();
  struct stat mine {}, there {};
  if (::fstat(state_->fd, &mine) == 0 && ::stat(state_->path.c_str(), &there) == 0 && mine.st_ino == there.st_ino &&
      mine.st_dev == there.st_dev)
    ::unlink(state_->path.c_str());
  ::close(state_->fd);
  state_.reset();
}

Expected<std::optional<CacheLock>> lockCacheEntry(const std::string& lockPath, const std::function<bool()>& ready,
                                                  const CacheLockOptions& options) {
  std::error_code ec;
  if (fs::path(lockPath).has_parent_path()) fs::create_directories(fs::path(lockPath).parent_path(), ec);
  bool told = false;
  for (;;) {
    if (ready()) return std::optional<CacheLock>();
    const int fd = ::open(lockPath.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0644);
    if (fd >= 0) {
      const std::string line = io::Json{{"host", cacheLockHost()}, {"pid", (long long)::getpid()},
                                        {"start", (long long)nowSeconds()}}.dump() + "\n";
      if (::write(fd, line.data(), line.size()) != ssize_t(line.size())) {
        const int err = errno;
        ::close(fd);
        ::unlink(lockPath.c_str());
        return Status::failure(lockPath + ": cannot write the cache lock: " + std::strerror(err));
      }
      auto state = std::make_unique<CacheLock::State>();
      state->path = lockPath;
      state->fd = fd;
      const auto period = std::chrono::duration<double>(options.heartbeatSeconds);
      CacheLock::State* s = state.get();
      state->heartbeat = std::thread([s, period] {
        std::unique_lock<std::mutex> l(s->m);
        while (!s->cv.wait_for(l, period, [s] { return s->stop; })) ::futimens(s->fd, nullptr);
      });
      CacheLock lock(std::move(state));
      // The previous owner may have finished between the look above and the create.
      if (ready()) return std::optional<CacheLock>();
      return std::optional<CacheLock>(std::move(lock));
    }
    if (errno != EEXIST)
      return Status::failure(lockPath + ": cannot create the cache lock: " + std::strerror(errno));
    struct stat st {};
    CacheLockOwner owner;
    if (staleLock(lockPath, options.staleSeconds, &st, &owner)) {
      if (options.note) options.note("taking over the stale lock " + describe(lockPath, owner));
      takeOver(lockPath, st);
      continue;
    }
    if (!told && options.note && ::access(lockPath.c_str(), F_OK) == 0) {
      options.note("waiting for " + describe(lockPath, owner) + " to finish this entry");
      told = true;
    }
    // Sleep in short steps, so an interrupt is seen within 0.1 s.
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(options.pollSeconds);
    while (std::chrono::steady_clock::now() < until) {
      if (interruptRequested()) return interruptedStatus("waiting for " + lockPath);
      std::this_thread::sleep_for(std::chrono::milliseconds(std::min<long long>(
          100, std::max<long long>(1, std::chrono::duration_cast<std::chrono::milliseconds>(
                                          until - std::chrono::steady_clock::now()).count()))));
    }
  }
}

}  // namespace peakcast::eval
