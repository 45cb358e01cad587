// SIGTERM and SIGINT taken by sigwait on one thread, so that a program's shutdown runs as
// ordinary code rather than in a signal handler.
#pragma once

#include <pthread.h>
#include <signal.h>

namespace wire {

// Blocks SIGTERM and SIGINT in the calling thread and every thread it starts afterwards; call it
// before starting any, then wait for the returned set with sigwait.
inline sigset_t block_termination_signals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  return signals;
}

}  // namespace wire
