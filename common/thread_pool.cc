// The persistent pool of in-process training (contract in thread_pool.h).
// One loop at a time: Run publishes it under the mutex with a new generation,
// every thread (the caller too) takes indices from an atomic counter, and Run
// returns only once no worker is inside the loop any more, and the next Run
// publishes only then — so a slow worker never mixes two loops.
//
// Waiting spins for up to kSpin before it blocks: the loops of a training
// step follow each other within microseconds (a policy step, a few µs of
// sampling, the env step), the update's minibatches within Adam's ~1 ms, and a
// thread that sleeps waits for a wake-up and, on a busy machine, for the
// scheduler to hand its core back (measured on single.textproto with other
// work running: 1.74–1.84x on 2 threads with 50 µs, 1.86–2.00x with 1 ms).
// Longer gaps (checkpoints, evaluation) still put the workers to sleep.
#include "common/thread_pool.h"

#include <chrono>

namespace uavloc {
namespace {

constexpr auto kSpin = std::chrono::microseconds(1000);

// Spins until done() or kSpin has passed; returns done().
template <typename Done>
bool SpinFor(Done done) {
  const auto until = std::chrono::steady_clock::now() + kSpin;
  for (int i = 0;; ++i) {
    if (done()) return true;
    if ((i & 63) == 63 && std::chrono::steady_clock::now() > until) return false;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
}

}  // namespace

ThreadPool::ThreadPool(int threads) {
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { Work(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lk(mu_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

int ThreadPool::Resolve(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? int(hw) : 1;
}

void ThreadPool::Run(int n, Trampoline call, void* fn) {
  {
    // A worker woken too late for the previous loop may still be leaving it
    // (finding no index left): wait, so that it never reads this loop half-written.
    std::unique_lock lk(mu_);
    done_.wait(lk, [this] { return busy_.load() == 0; });
    call_ = call, fn_ = fn, n_ = n;
    next_.store(0), pending_.store(n);
    error_ = nullptr;
    generation_.fetch_add(1);
  }
  wake_.notify_all();
  Drain();
  SpinFor([this] { return pending_.load() == 0 && busy_.load() == 0; });
  std::unique_lock lk(mu_);
  done_.wait(lk, [this] { return pending_.load() == 0 && busy_.load() == 0; });
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void ThreadPool::Drain() {
  for (;;) {
    const int i = next_.fetch_add(1);
    if (i >= n_) return;
    try {
      call_(fn_, i);
    } catch (...) {
      std::lock_guard lk(mu_);
      if (!error_) error_ = std::current_exception();
    }
    if (pending_.fetch_sub(1) == 1) {
      std::lock_guard lk(mu_);  // the caller checks pending_ under mu_: no lost wake-up
      done_.notify_one();
    }
  }
}

void ThreadPool::Work() {
  uint64_t seen = 0;
  for (;;) {
    SpinFor([&] { return generation_.load() != seen; });
    std::unique_lock lk(mu_);
    wake_.wait(lk, [&] { return stop_ || generation_.load() != seen; });
    if (stop_) return;
    seen = generation_.load();
    busy_.fetch_add(1);
    lk.unlock();
    Drain();
    lk.lock();
    if (busy_.fetch_sub(1) == 1) done_.notify_one();
  }
}

}  // namespace uavloc
