#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"

namespace flotilla {

// A child process started with posix_spawn, optionally with its stdout captured through a
// pipe. The destructor kills (SIGKILL) and reaps a child still running, so none is leaked.
class Subprocess {
 public:
  // `env`: extra NAME=value entries added to (and overriding) the inherited environment.
  static Result<Subprocess> Spawn(const std::vector<std::string>& argv, bool capture_stdout,
                                  const std::vector<std::string>& env = {});
  Subprocess(Subprocess&& other) noexcept;
  Subprocess& operator=(Subprocess&& other) = delete;
  Subprocess(const Subprocess&) = delete;
  ~Subprocess();

  pid_t pid() const { return pid_; }
  void Signal(int sig) const;
  // Reads captured stdout to EOF (returns "" without capture).
  std::string ReadAll();
  // The next line of captured stdout (without the newline), or nullopt at EOF or when none
  // is complete within `timeout` (0: only what is already there).
  std::optional<std::string> ReadLine(std::chrono::milliseconds timeout);
  // Whether captured stdout reached its end.
  bool at_eof() const { return eof_; }
  // Waits for exit: the exit code, or 128 + signal number if it was killed.
  int Wait();
  // True once the child has exited (reaps it without blocking; Wait() then returns its code).
  bool Exited();
  // Once reaped: Wait()'s value, and the signal that ended the child (0 if it exited).
  int exit_code() const { return exit_code_; }
  int term_signal() const { return term_signal_; }

 private:
  Subprocess() = default;
  pid_t pid_ = -1;
  int out_fd_ = -1;
  bool reaped_ = false;
  std::string pending_;  // read but not yet returned by ReadLine
  bool eof_ = false;     // the child closed its stdout
  int exit_code_ = -1;   // valid once reaped_
  int term_signal_ = 0;  // valid once reaped_
};

// The running executable's own path (/proc/self/exe), to spawn helper roles of itself.
std::string SelfExecutable();
// "SIGABRT (Aborted)" for SIGABRT; "signal N" for a number without a name.
std::string SignalName(int sig);
// This machine's host name (gethostname), as status messages report it.
std::string HostName();

}  // namespace flotilla
