// A child process with its stdout and stderr in a log file; killed (SIGKILL) if still running
// when destroyed. Used by `hopper demo` to run a server and workers, and by the tests.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace hopper {

class ChildProcess {
 public:
  // args[0] is the program's path. If it cannot be started, running() is false at once.
  ChildProcess(std::vector<std::string> args, const std::filesystem::path& log);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  void signal(int number) const;
  bool running();
  // The exit code (128 + signal for a killed process), or -1 if it is still running after the
  // timeout.
  int wait_exit(std::chrono::milliseconds timeout);
  std::string log() const;

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
};

}  // namespace hopper
