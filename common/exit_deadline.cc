#include "common/exit_deadline.h"

#include <unistd.h>

#include <cstdio>
#include <thread>

#include "common/log.h"

namespace flotilla {

void ExitIfStillRunningAfter(std::chrono::milliseconds after, int code) {
  std::thread([after, code] {
    std::this_thread::sleep_for(after);
    log::Warn("shutdown did not finish within {} ms (network interface gone?): exiting now",
              after.count());
    std::fflush(stdout);
    std::fflush(stderr);
    _exit(code);
  }).detach();
}

}  // namespace flotilla
