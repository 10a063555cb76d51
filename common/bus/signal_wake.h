// SIGINT / SIGTERM -> Bus::Wake() (or any callback), without code in a signal
// handler: the constructor blocks both signals in the calling thread, which
// every thread started afterwards inherits, and one thread takes them with
// sigwait() and runs the callback in ordinary thread context (so it may lock,
// allocate and call Bus::Wake(), none of which is async-signal-safe).
//
//   int main() {
//     bus::SignalWake stop([&] { bus->Wake(); });   // before any other thread
//     ... node loop until its waits return false ...
//   }
//
// Contract: construct it in main() before any thread exists (threads created
// earlier keep SIGINT unblocked and may receive it with the default action,
// killing the process). One instance at a time. The callback runs once per
// signal, on the SignalWake thread. The destructor joins that thread (no
// thread is left behind) and restores the calling thread's signal mask.
#pragma once

#include <atomic>
#include <csignal>
#include <functional>
#include <thread>

namespace uavloc::bus {

class SignalWake {
 public:
  explicit SignalWake(std::function<void()> on_signal);
  ~SignalWake();
  SignalWake(const SignalWake&) = delete;
  SignalWake& operator=(const SignalWake&) = delete;

  // Signals received so far.
  int signals() const { return signals_.load(); }

 private:
  std::function<void()> on_signal_;
  sigset_t set_{};
  sigset_t old_{};
  std::atomic<bool> stop_{false};
  std::atomic<int> signals_{0};
  std::thread thread_;
};

}  // namespace uavloc::bus
