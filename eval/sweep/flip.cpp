#include "eval/sweep/flip.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string_view>

#include <nlohmann/json.hpp>

extern char** environ;

namespace peakcast::eval {

namespace {

// Compile-time defaults, defined for this file alone (eval/sweep/CMakeLists.txt).
#ifdef PEAKCAST_FLIP_PYTHON
constexpr const char* kDefaultPython = PEAKCAST_FLIP_PYTHON;
#else
constexpr const char* kDefaultPython = "";
#endif
#ifdef PEAKCAST_FLIP_SCRIPT
constexpr const char* kDefaultScript = PEAKCAST_FLIP_SCRIPT;
#else
constexpr const char* kDefaultScript = "";
#endif

// flip_metric.py's exit codes (its doc comment).
constexpr int kExitBadInput = 2;
constexpr int kExitNotInstalled = 3;

std::string envOr(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

/// $PEAKCAST_PYTHON, else the build's default when that file exists, else python3 from PATH.
std::string interpreter() {
  if (const char* v = std::getenv("PEAKCAST_PYTHON"); v && *v) return v;
  std::error_code ec;
  if (*kDefaultPython && std::filesystem::exists(kDefaultPython, ec)) return kDefaultPython;
  return "python3";
}

std::string script() { return envOr("PEAKCAST_FLIP_SCRIPT", kDefaultScript); }

struct ProcessResult {
  int exitCode = -1;  ///< the exit status, or −1 when a signal ended the process
  int signal = 0;     ///< that signal
  std::string out, err;
};

/// Runs `args` (args[0] searched on PATH when it has no slash; no shell) with standard input
/// from /dev/null, and collects its standard output and error until it exits. Fails only
/// when the process cannot be started; the message is strerror's.
Expected<ProcessResult> runProcess(const std::vector<std::string>& args) {
  int outPipe[2], errPipe[2];
  if (::pipe2(outPipe, O_CLOEXEC) != 0) return Status::failure(std::strerror(errno));
  if (::pipe2(errPipe, O_CLOEXEC) != 0) {
    const int e = errno;
    ::close(outPipe[0]);
    ::close(outPipe[1]);
    return Status::failure(std::strerror(e));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, outPipe[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, errPipe[1], STDERR_FILENO);
  // The child starts with no signal blocked and SIGPIPE at its default, whatever this thread has.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, pipeOnly;
  sigemptyset(&none);
  sigemptyset(&pipeOnly);
  sigaddset(&pipeOnly, SIGPIPE);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &pipeOnly);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int spawnError = ::posix_spawnp(&pid, argv[0], &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(outPipe[1]);
  ::close(errPipe[1]);
  if (spawnError != 0) {
    ::close(outPipe[0]);
    ::close(errPipe[0]);
    return Status::failure(std::strerror(spawnError));
  }

  // Both pipes at once, so a child that fills one while we wait on the other cannot stall.
  ProcessResult r;
  pollfd fds[2] = {{outPipe[0], POLLIN, 0}, {errPipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&r.out, &r.err};
  int openPipes = 2;
  char buf[65536];
  while (openPipes > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      const ssize_t n = ::read(fds[i].fd, buf, sizeof buf);
      if (n > 0) {
        sinks[i]->append(buf, std::size_t(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --openPipes;
      }
    }
  }
  for (const pollfd& f : fds)
    if (f.fd >= 0) ::close(f.fd);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return Status::failure(std::string("waitpid: ") + std::strerror(errno));
  }
  if (WIFEXITED(status)) {
    r.exitCode = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    r.signal = WTERMSIG(status);
  }
  return r;
}

/// The last non-empty line of `text` (a Python traceback ends with the exception).
std::string lastLine(const std::string& text) {
  std::string_view s = text;
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.remove_suffix(1);
  const std::size_t nl = s.rfind('\n');
  return std::string(nl == std::string_view::npos ? s : s.substr(nl + 1));
}

/// Runs flip_metric.py with `args`; its JSON object, or a Status that names the interpreter
/// and the script and carries the script's last line on stderr.
Expected<nlohmann::json> runScript(const std::vector<std::string>& args) {
  const std::string python = interpreter(), path = script();
  const std::string who = "FLIP (" + python + " " + (path.empty() ? "<no script>" : path) + ")";
  if (path.empty())
    return Status::failure(who + ": no script: this build does not know eval/flip/flip_metric.py; "
                                 "set PEAKCAST_FLIP_SCRIPT to its path");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return Status::failure(who + ": the script " + path + " does not exist (set PEAKCAST_FLIP_SCRIPT)");
  std::vector<std::string> argv = {python, path};
  argv.insert(argv.end(), args.begin(), args.end());
  Expected<ProcessResult> run = runProcess(argv);
  if (!run)
    return Status::failure(who + ": cannot run the interpreter " + python + ": " + run.status().message() +
                           " (set PEAKCAST_PYTHON to a Python 3 with flip-evaluator)");
  const ProcessResult& r = *run;
  const std::string line = lastLine(r.err);
  if (r.signal != 0)
    return Status::failure(who + ": killed by signal " + std::to_string(r.signal) + (line.empty() ? "" : ": " + line));
  if (r.exitCode == kExitNotInstalled)
    return Status::failure(who + ": the Python package flip-evaluator is not installed for " + python +
                           " (scripts/install-deps.sh installs it into /opt/peakcast/venv; or set "
                           "PEAKCAST_PYTHON to an interpreter that has it: pip install 'flip-evaluator==1.7')");
  if (r.exitCode == kExitBadInput) return Status::badInput(who + ": " + line);
  if (r.exitCode != 0)
    return Status::failure(who + ": exited with status " + std::to_string(r.exitCode) +
                           (line.empty() ? "" : ": " + line));
  nlohmann::json j = nlohmann::json::parse(r.out, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("flip_evaluator") || !j["flip_evaluator"].is_string())
    return Status::failure(who + ": unexpected output (not a JSON object with \"flip_evaluator\"): " +
                           lastLine(r.out));
  return j;
}

struct Probe {
  Status status;
  std::string version;
};

const Probe& probe() {
  static const Probe p = [] {
    Probe q;
    Expected<nlohmann::json> j = runScript({"--version"});
    if (j)
      q.version = (*j)["flip_evaluator"].get<std::string>();
    else
      q.status = j.status();
    return q;
  }();
  return p;
}

}  // namespace

Expected<std::vector<double>> meanFlip(const std::vector<std::pair<std::string, std::string>>& pngPairs) {
  if (pngPairs.empty()) return std::vector<double>{};
  std::vector<std::string> args;
  for (const auto& [reference, test] : pngPairs) {
    args.push_back(reference);
    args.push_back(test);
  }
  Expected<nlohmann::json> j = runScript(args);
  if (!j) return j.status();
  const nlohmann::json& means = (*j)["mean_flip"];
  const std::string who = "FLIP (" + interpreter() + " " + script() + ")";
  if (!means.is_array() || means.size() != pngPairs.size())
    return Status::failure(who + ": \"mean_flip\" is not an array of " + std::to_string(pngPairs.size()) + " numbers");
  std::vector<double> out;
  out.reserve(means.size());
  for (const nlohmann::json& m : means) {
    if (!m.is_number()) return Status::failure(who + ": \"mean_flip\" holds a non-number: " + m.dump());
    out.push_back(m.get<double>());
  }
  return out;
}

Status flipAvailable() { return probe().status; }

std::string flipVersion() { return probe().version; }

}  // namespace peakcast::eval
