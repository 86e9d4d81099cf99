#include "common/stop_signal.h"

#include <pthread.h>
#include <signal.h>

namespace flotilla {
namespace {

sigset_t StopSet() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR1);  // used only to wake the waiter at destruction
  return set;
}

}  // namespace

StopSignal::StopSignal() {
  const sigset_t set = StopSet();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  waiter_ = std::thread([this, set] {
    int sig = 0;
    sigwait(&set, &sig);
    if (sig != SIGUSR1) signal_ = sig;
    stop_ = true;
  });
}

StopSignal::~StopSignal() {
  if (!stop_) pthread_kill(waiter_.native_handle(), SIGUSR1);
  waiter_.join();
}

}  // namespace flotilla
