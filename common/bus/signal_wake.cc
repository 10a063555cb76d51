#include "common/bus/signal_wake.h"

#include <pthread.h>

#include <cstring>
#include <stdexcept>

namespace uavloc::bus {

SignalWake::SignalWake(std::function<void()> on_signal) : on_signal_(std::move(on_signal)) {
  sigemptyset(&set_);
  sigaddset(&set_, SIGINT);
  sigaddset(&set_, SIGTERM);
  if (int e = pthread_sigmask(SIG_BLOCK, &set_, &old_); e != 0)
    throw std::runtime_error(std::string("SignalWake: pthread_sigmask: ") + std::strerror(e));
  thread_ = std::thread([this] {
    for (;;) {
      int sig = 0;
      if (sigwait(&set_, &sig) != 0) continue;
      if (stop_.load()) return;
      signals_.fetch_add(1);
      if (on_signal_) on_signal_();
    }
  });
}

SignalWake::~SignalWake() {
  stop_.store(true);
  // Directed at our thread, which has the signal blocked: sigwait() takes it.
  pthread_kill(thread_.native_handle(), SIGTERM);
  thread_.join();
  pthread_sigmask(SIG_SETMASK, &old_, nullptr);
}

}  // namespace uavloc::bus
