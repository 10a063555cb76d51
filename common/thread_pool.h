// A small persistent pool for the data-parallel loops of in-process training
// (learner.threads): collection steps envs and runs the policy on blocks of
// rows, the update computes a minibatch's partial gradients. The threads are
// started once and sleep on a condition variable between loops, so a loop
// costs at most one wake-up, not a thread creation (a few hundred loops per
// update); waiting threads spin briefly first (thread_pool.cc says why).
//
// Determinism is the caller's: ParallelFor hands indices to whichever thread
// is free, so fn(i) must write only what belongs to i, and anything combined
// across indices must be combined afterwards in index order.
//
// Thread safety: ParallelFor may be called by one thread at a time (the
// owner's); fn runs concurrently on up to threads() threads, the caller
// included. Not copyable.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

namespace uavloc {

class ThreadPool {
 public:
  // threads >= 1 (values below are taken as 1): threads - 1 workers are
  // started; the calling thread is the last one.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return int(workers_.size()) + 1; }

  // Runs fn(i) for every i in [0, n) and returns when all have finished. The
  // first exception thrown by fn is rethrown here (the rest of the indices
  // still run). n <= 1 or a one-thread pool runs inline, in index order.
  template <typename F>
  void ParallelFor(int n, F&& fn) {
    if (n <= 1 || workers_.empty()) {
      for (int i = 0; i < n; ++i) fn(i);
      return;
    }
    using Fn = std::remove_reference_t<F>;  // may be const: cast back to what it was
    const Trampoline call = [](void* f, int i) { (*static_cast<Fn*>(f))(i); };
    Run(n, call, const_cast<void*>(static_cast<const void*>(&fn)));
  }

  // learner.threads: 0 = std::thread::hardware_concurrency() (1 if unknown).
  // More threads than free cores only cost: waiting threads spin (up to 1 ms)
  // on cores the working ones need.
  static int Resolve(int threads);

 private:
  using Trampoline = void (*)(void*, int);
  void Run(int n, Trampoline call, void* fn);
  void Work();   // worker loop
  void Drain();  // takes indices of the current loop until none are left

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable wake_, done_;
  // The current loop, published under mu_ with a new generation.
  Trampoline call_ = nullptr;
  void* fn_ = nullptr;
  int n_ = 0;
  // Written under mu_; atomic so that a spinning worker may watch it.
  std::atomic<uint64_t> generation_{0};
  bool stop_ = false;
  std::atomic<int> next_{0};     // next index to hand out
  std::atomic<int> pending_{0};  // indices not yet finished
  std::atomic<int> busy_{0};     // workers inside Drain (changed under mu_)
  std::exception_ptr error_;     // first exception of the loop (under mu_)
};

// pool->ParallelFor(n, fn), or the plain loop when there is no pool (the DDS
// agent, single-threaded by design, runs the same parts one after another).
template <typename F>
void ParallelFor(ThreadPool* pool, int n, F&& fn) {
  if (pool != nullptr) {
    pool->ParallelFor(n, fn);
  } else {
    for (int i = 0; i < n; ++i) fn(i);
  }
}

// Part p of `n` items cut into `parts` near-equal contiguous ranges [first, second).
inline std::pair<int, int> PartRange(int n, int parts, int p) {
  return {int(int64_t(n) * p / parts), int(int64_t(n) * (p + 1) / parts)};
}

}  // namespace uavloc
