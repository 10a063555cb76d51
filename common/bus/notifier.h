// Wakes the threads blocked on one bus's endpoints (WaitAny, WaitForMatched).
// Backends call Notify() from their data-available and matched callbacks —
// vendor threads — after the state changed. A waiter re-checks its condition
// *outside* the lock, using a generation counter against lost wake-ups: vendor
// calls (unread counts, matched status) are never made while holding mu_, so a
// vendor callback that holds a vendor lock while notifying cannot deadlock
// with a waiter that queries the vendor. Thread-safe.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace uavloc::bus {

class Notifier {
 public:
  Notifier() = default;
  Notifier(const Notifier&) = delete;
  Notifier& operator=(const Notifier&) = delete;

  // Some endpoint state changed: waiters re-check their conditions.
  void Notify() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++generation_;
    }
    cv_.notify_all();
  }

  // Sticky: every current and future Wait() returns false at once (shutdown).
  void Wake() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      woken_ = true;
    }
    cv_.notify_all();
  }
  bool woken() const {
    std::lock_guard<std::mutex> lock(mu_);
    return woken_;
  }

  // Blocks until ready() holds (true), Wake() (false) or `timeout` has passed
  // (then returns ready()). ready() is called without any lock held.
  template <class Ready>
  bool Wait(Ready&& ready, std::chrono::nanoseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      uint64_t seen;
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (woken_) return false;
        seen = generation_;
      }
      if (ready()) return true;
      std::unique_lock<std::mutex> lock(mu_);
      const bool changed =
          cv_.wait_until(lock, deadline, [&] { return woken_ || generation_ != seen; });
      if (woken_) return false;
      if (!changed) {
        lock.unlock();
        return ready();
      }
    }
  }

 private:
  mutable std::mutex mu_;
  std::condition_variable cv_;
  uint64_t generation_ = 0;
  bool woken_ = false;
};

}  // namespace uavloc::bus
