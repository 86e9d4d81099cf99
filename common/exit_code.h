#pragma once

#include "common/status.h"

namespace flotilla {

// The exit codes of every Flotilla executable, in one place (the README lists them).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // the work failed: I/O, transport, internal
inline constexpr int kExitBadInput = 2;  // bad flags, config or checkpoint: the message says which

inline int ExitCode(const Status& s) {
  if (s.ok()) return kExitOk;
  return s.kind() == ErrorKind::kBadInput ? kExitBadInput : kExitFailure;
}

}  // namespace flotilla
