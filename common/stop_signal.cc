#include "common/stop_signal.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>

namespace flotilla {
namespace {

// The write end of the pipe the handler writes to. A signal handler can reach nothing
// else, so this one process-wide value is unavoidable; StopSignal owns what it names.
volatile sig_atomic_t g_signal_pipe = -1;

void OnSignal(int sig) {
  const int saved = errno;
  const unsigned char byte = static_cast<unsigned char>(sig);
  if (g_signal_pipe >= 0) (void)!write(g_signal_pipe, &byte, 1);
  errno = saved;
}

}  // namespace

StopSignal::StopSignal() {
  if (pipe(pipe_) != 0) return;  // without a pipe the default actions stay in force
  g_signal_pipe = pipe_[1];
  struct sigaction sa = {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  waiter_ = std::thread([this] {
    unsigned char byte = 0;
    ssize_t n;
    do {
      n = read(pipe_[0], &byte, 1);
    } while (n < 0 && errno == EINTR);
    if (n == 1 && byte != 0) signal_ = byte;
    stop_ = true;
  });
}

StopSignal::~StopSignal() {
  if (pipe_[1] < 0) return;
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
  g_signal_pipe = -1;
  const unsigned char wake = 0;
  (void)!write(pipe_[1], &wake, 1);
  if (waiter_.joinable()) waiter_.join();
  close(pipe_[0]);
  close(pipe_[1]);
}

}  // namespace flotilla
