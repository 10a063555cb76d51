// In-process backend: a process-global broker keyed by domain id, so several
// buses ("participants", usually one per node thread) in one process talk.
// Semantics follow the DDS QoS of topics.h: per-instance KEEP_LAST depth in
// every reader queue (the oldest sample of an instance is overwritten, never
// blocks), and TRANSIENT_LOCAL writers keep their last `depth` samples per
// instance and replay them to readers that join later. Delivery is synchronous
// and lossless; messages are copied into recycled slots (keep_last_queue.h),
// so a steady stream does not allocate.
// Locking: a domain mutex guards the endpoint lists and is held while a write
// is delivered; each reader's queue has its own mutex (order: domain, reader).
#include <algorithm>
#include <array>
#include <map>
#include <mutex>
#include <string>

#include "common/bus/backends.h"
#include "common/bus/keep_last_queue.h"
#include "common/bus/notifier.h"

namespace uavloc::bus {
namespace {

struct TopicState {
  std::vector<Endpoint*> writers;  // InprocWriter<T> of the topic's T
  std::vector<Endpoint*> readers;  // InprocReader<T>
};

struct Domain {
  std::mutex mu;
  std::array<TopicState, kNumTopics> topics;
};

// The broker: one Domain per id while any bus or endpoint of it is alive.
std::shared_ptr<Domain> GetDomain(int id) {
  static std::mutex mu;
  static std::map<int, std::weak_ptr<Domain>> domains;
  std::lock_guard<std::mutex> lock(mu);
  std::weak_ptr<Domain>& slot = domains[id];
  std::shared_ptr<Domain> d = slot.lock();
  if (!d) {
    d = std::make_shared<Domain>();
    slot = d;
  }
  return d;
}

void Erase(std::vector<Endpoint*>* v, Endpoint* e) {
  v->erase(std::remove(v->begin(), v->end(), e), v->end());
}

template <class T>
class InprocWriter;

template <class T>
class InprocReader final : public TopicReader<T> {
 public:
  InprocReader(const TopicSpec& spec, std::shared_ptr<Notifier> notifier,
               std::shared_ptr<Domain> domain)
      : TopicReader<T>(spec, std::move(notifier)),
        domain_(std::move(domain)),
        where_(std::string("inproc reader ") + spec.name),
        queue_(spec.qos.depth) {
    std::lock_guard<std::mutex> lock(domain_->mu);
    TopicState& t = State();
    t.readers.push_back(this);
    for (Endpoint* w : t.writers) {
      auto* writer = static_cast<InprocWriter<T>*>(w);
      if (spec.qos.durability == Durability::kTransientLocal) writer->ReplayTo(this);
      writer->NotifyMatched();
    }
  }
  ~InprocReader() override {
    std::lock_guard<std::mutex> lock(domain_->mu);
    Erase(&State().readers, this);
    for (Endpoint* w : State().writers) static_cast<InprocWriter<T>*>(w)->NotifyMatched();
  }

  // Called with the domain mutex held.
  void Deliver(const T& msg) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      queue_.Push(InstanceKey(msg), msg);
    }
    this->notifier_->Notify();
  }
  void NotifyMatched() { this->notifier_->Notify(); }

  bool HasData() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return !queue_.empty();
  }
  int Matched() const override {
    std::lock_guard<std::mutex> lock(domain_->mu);
    return int(State().writers.size());
  }
  int Take(std::vector<T>* out, int max) override {
    std::lock_guard<std::mutex> lock(mu_);
    int n = 0;
    while (n < max && !queue_.empty()) {
      if (int(out->size()) <= n) out->resize(size_t(n) + 1);
      queue_.Pop(&(*out)[size_t(n)]);
      if (this->Accept((*out)[size_t(n)], where_.c_str())) ++n;
    }
    out->resize(size_t(n));
    return n;
  }

 private:
  TopicState& State() const { return domain_->topics[static_cast<int>(this->spec_.topic)]; }
  std::shared_ptr<Domain> domain_;
  std::string where_;
  mutable std::mutex mu_;
  KeepLastQueue<T> queue_;
};

template <class T>
class InprocWriter final : public TopicWriter<T> {
 public:
  InprocWriter(const TopicSpec& spec, std::shared_ptr<Notifier> notifier,
               std::shared_ptr<Domain> domain)
      : TopicWriter<T>(spec, std::move(notifier)),
        domain_(std::move(domain)),
        history_(spec.qos.depth) {
    std::lock_guard<std::mutex> lock(domain_->mu);
    State().writers.push_back(this);
    for (Endpoint* r : State().readers) static_cast<InprocReader<T>*>(r)->NotifyMatched();
  }
  ~InprocWriter() override {
    std::lock_guard<std::mutex> lock(domain_->mu);
    Erase(&State().writers, this);
    for (Endpoint* r : State().readers) static_cast<InprocReader<T>*>(r)->NotifyMatched();
  }

  bool WriteUnchecked(const T& msg) override {
    std::lock_guard<std::mutex> lock(domain_->mu);
    for (Endpoint* r : State().readers) static_cast<InprocReader<T>*>(r)->Deliver(msg);
    if (this->spec_.qos.durability == Durability::kTransientLocal)
      history_.Push(InstanceKey(msg), msg);
    return true;
  }
  int Matched() const override {
    std::lock_guard<std::mutex> lock(domain_->mu);
    return int(State().readers.size());
  }

  // Called with the domain mutex held.
  void ReplayTo(InprocReader<T>* reader) const {
    history_.ForEach([&](const T& msg) { reader->Deliver(msg); });
  }
  void NotifyMatched() { this->notifier_->Notify(); }

 private:
  TopicState& State() const { return domain_->topics[static_cast<int>(this->spec_.topic)]; }
  std::shared_ptr<Domain> domain_;
  KeepLastQueue<T> history_;  // transient-local topics only; guarded by domain_->mu
};

class InprocBus final : public Bus {
 public:
  InprocBus(int domain_id, const std::string& name)
      : Bus(proto::INPROC, domain_id, name), domain_(GetDomain(domain_id)) {}

 protected:
  std::unique_ptr<Endpoint> NewWriter(const TopicSpec& spec, const std::string&) override {
    return VisitKind(spec.kind, [&]<class T>(Tag<T>) -> std::unique_ptr<Endpoint> {
      return std::make_unique<InprocWriter<T>>(spec, notifier(), domain_);
    });
  }
  std::unique_ptr<Endpoint> NewReader(const TopicSpec& spec) override {
    return VisitKind(spec.kind, [&]<class T>(Tag<T>) -> std::unique_ptr<Endpoint> {
      return std::make_unique<InprocReader<T>>(spec, notifier(), domain_);
    });
  }

 private:
  std::shared_ptr<Domain> domain_;
};

}  // namespace

std::unique_ptr<Bus> MakeInprocBus(int domain_id, const std::string& name) {
  return std::make_unique<InprocBus>(domain_id, name);
}

}  // namespace uavloc::bus
