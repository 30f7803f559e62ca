#pragma once
// One supervised simulator child process of the live twin: `pdrig sim-point ...`
// started by fork/exec, in its own process group (so a launcher such as mpirun or srun
// and everything it starts can be killed together), at a lower CPU priority (nice), with
// OMP_NUM_THREADS set, its stdout and stderr on one pipe read without blocking. The
// child inherits no descriptor of the daemon but the pipe (sockets and the session file
// stay the daemon's). Not thread-safe: one owner thread (the twin's supervisor).
#include <sys/types.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace pdrig::app::server {

class PointProcess {
 public:
  /// Starts argv (argv[0] an absolute path), or `/bin/sh -c launcher` with {command}
  /// replaced by the quoted argv and {threads} by `threads`. Throws std::runtime_error
  /// when fork or pipe fail.
  PointProcess(const std::vector<std::string>& argv, const std::string& launcher, int threads, int nice);
  /// Kills the process group (SIGKILL) if still running and reaps the child.
  ~PointProcess();
  PointProcess(const PointProcess&) = delete;
  PointProcess& operator=(const PointProcess&) = delete;

  int fd() const { return fd_; }
  pid_t pid() const { return pid_; }
  /// Reads what the pipe holds now; calls on_line for each complete line.
  void read_available(const std::function<void(const std::string&)>& on_line);
  /// nullopt while running; after the exit "" for success (status 0), else the reason
  /// ("exited with status 1: <last output line>", "killed by SIGKILL (...)").
  std::optional<std::string> poll_exit();
  /// Signal to the whole process group.
  void signal_group(int sig);

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  bool reaped_ = false;
  std::string partial_, last_line_;
};

/// The argv quoted for /bin/sh.
std::string shell_quote(const std::vector<std::string>& argv);

}  // namespace pdrig::app::server
