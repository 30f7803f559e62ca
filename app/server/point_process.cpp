#include "app/server/point_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

extern char** environ;

namespace pdrig::app::server {

std::string shell_quote(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) {
    if (!out.empty()) out += ' ';
    out += '\'';
    for (char c : a) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    out += '\'';
  }
  return out;
}

namespace {

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (auto at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

std::string signal_reason(int sig) {
  const char* name = sigabbrev_np(sig);
  std::string r = std::string("killed by SIG") + (name ? name : std::to_string(sig));
  if (sig == SIGKILL) r += " (killed from outside, e.g. by the out-of-memory killer)";
  else if (sig == SIGSEGV || sig == SIGABRT || sig == SIGBUS || sig == SIGFPE || sig == SIGILL) r += " (the simulator crashed)";
  return r;
}

}  // namespace

PointProcess::PointProcess(const std::vector<std::string>& argv, const std::string& launcher, int threads, int nice) {
  // Everything the child needs is built before fork: after it, only async-signal-safe calls.
  std::vector<std::string> args = argv;
  if (!launcher.empty())
    args = {"/bin/sh", "-c",
            replace_all(replace_all(launcher, "{command}", shell_quote(argv)), "{threads}", std::to_string(threads))};
  std::vector<char*> cargv;
  for (auto& a : args) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "OMP_NUM_THREADS=", 16) != 0) env.emplace_back(*e);
  env.push_back("OMP_NUM_THREADS=" + std::to_string(threads));
  std::vector<char*> cenv;
  for (auto& e : env) cenv.push_back(e.data());
  cenv.push_back(nullptr);

  int p[2];
  if (::pipe2(p, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  pid_ = ::fork();
  if (pid_ < 0) {
    const int err = errno;
    ::close(p[0]);
    ::close(p[1]);
    throw std::runtime_error(std::string("fork: ") + std::strerror(err));
  }
  if (pid_ == 0) {
    ::setpgid(0, 0);
    ::setpriority(PRIO_PROCESS, 0, nice);
    ::dup2(p[1], 1);
    ::dup2(p[1], 2);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    ::syscall(SYS_close_range, 3u, ~0u, 0u);  // sockets, the session file: the daemon's alone
    ::execve(cargv[0], cargv.data(), cenv.data());
    const char msg[] = "cannot execute the simulator\n";
    (void)!::write(2, msg, sizeof msg - 1);
    ::_exit(127);
  }
  ::setpgid(pid_, pid_);  // also here: no race with a kill before the child ran
  // Also here: once the supervisor reports the child running, it already runs at `nice`.
  ::setpriority(PRIO_PROCESS, static_cast<id_t>(pid_), nice);
  ::close(p[1]);
  fd_ = p[0];
  ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) | O_NONBLOCK);
}

PointProcess::~PointProcess() {
  if (!reaped_ && pid_ > 0) {
    signal_group(SIGKILL);
    int st;
    ::waitpid(pid_, &st, 0);
  }
  if (fd_ >= 0) ::close(fd_);
}

void PointProcess::read_available(const std::function<void(const std::string&)>& on_line) {
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n <= 0) break;
    partial_.append(buf, static_cast<std::size_t>(n));
    for (auto nl = partial_.find('\n'); nl != std::string::npos; nl = partial_.find('\n')) {
      std::string line = partial_.substr(0, nl);
      partial_.erase(0, nl + 1);
      if (!line.empty() && line.rfind("progress ", 0) != 0) last_line_ = line;
      on_line(line);
    }
    if (partial_.size() > 65536) partial_.clear();  // a runaway line without newline
  }
}

std::optional<std::string> PointProcess::poll_exit() {
  if (reaped_) return std::nullopt;
  int st = 0;
  if (::waitpid(pid_, &st, WNOHANG) != pid_) return std::nullopt;
  reaped_ = true;
  read_available([](const std::string&) {});
  if (WIFEXITED(st)) {
    if (WEXITSTATUS(st) == 0) return std::string();
    return "exited with status " + std::to_string(WEXITSTATUS(st)) + (last_line_.empty() ? "" : ": " + last_line_);
  }
  if (WIFSIGNALED(st)) return signal_reason(WTERMSIG(st));
  return std::string("ended abnormally");
}

void PointProcess::signal_group(int sig) {
  if (pid_ > 0 && !reaped_) ::kill(-pid_, sig);
}

}  // namespace pdrig::app::server
