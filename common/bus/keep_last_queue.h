// A FIFO with DDS KEEP_LAST semantics: at most `depth` samples per instance key;
// pushing one more drops the oldest of that instance (other instances keep
// theirs). Used by the in-process backend for reader queues and for the
// transient-local history of writers.
// Samples live in a ring of slots that are recycled, never freed: Push()
// copy-assigns into a slot (reusing its vectors' capacity) and Pop() swaps the
// slot with the caller's object, so a steady stream does not allocate.
// Not thread-safe (the owner locks).
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace uavloc::bus {

template <class T>
class KeepLastQueue {
 public:
  explicit KeepLastQueue(int depth) : depth_(depth < 1 ? 1 : depth) {}

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }

  void Push(uint64_t key, const T& value) {
    if (size_ >= size_t(depth_) && CountKey(key) >= size_t(depth_)) {
      // Move the oldest sample of this instance to the back, shifting the
      // younger ones forward, and overwrite it there.
      size_t i = 0;
      while (At(i).key != key) ++i;
      for (; i + 1 < size_; ++i) std::swap(At(i), At(i + 1));
      At(size_ - 1).key = key;
      At(size_ - 1).value = value;
      return;
    }
    if (size_ == ring_.size()) Grow();
    Slot& s = At(size_);
    s.key = key;
    s.value = value;
    ++size_;
  }

  // Swaps the oldest sample into *out (whose old contents are recycled).
  void Pop(T* out) {
    std::swap(*out, ring_[head_].value);
    head_ = (head_ + 1) % ring_.size();
    --size_;
  }

  // f(const T&) for every sample, oldest first.
  template <class F>
  void ForEach(F&& f) const {
    for (size_t i = 0; i < size_; ++i) f(ring_[(head_ + i) % ring_.size()].value);
  }

 private:
  struct Slot {
    uint64_t key = 0;
    T value{};
  };
  Slot& At(size_t i) { return ring_[(head_ + i) % ring_.size()]; }
  size_t CountKey(uint64_t key) {
    size_t n = 0;
    for (size_t i = 0; i < size_; ++i) n += At(i).key == key ? 1 : 0;
    return n;
  }
  void Grow() {
    std::vector<Slot> bigger(ring_.empty() ? 4 : ring_.size() * 2);
    for (size_t i = 0; i < size_; ++i) std::swap(bigger[i], At(i));
    ring_.swap(bigger);
    head_ = 0;
  }

  int depth_;
  std::vector<Slot> ring_;
  size_t head_ = 0;
  size_t size_ = 0;
};

}  // namespace uavloc::bus
