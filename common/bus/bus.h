// The typed pub/sub bus that node code is written against (DESIGN §4, STYLE
// "one place knows the vendor"). Three backends behind one interface:
//   INPROC      a process-global broker keyed by domain id: several "participants"
//               (threads) of one process talk; keep-last + transient-local as DDS;
//   FASTDDS     eProsima Fast DDS 2.9 (common/bus/fastdds/);
//   CYCLONEDDS  Eclipse Cyclone DDS 0.10 (common/bus/cyclonedds/).
// Topics, message types and QoS come from topics.h; messages from messages.h.
//
//   auto bus = MakeBus(proto::FASTDDS, /*domain_id=*/7, "world0");
//   auto obs = bus->Writer<ObservationMsg>(Topic::kObservation);
//   auto act = bus->Reader<ActionMsg>(Topic::kAction);
//   obs->WaitForMatched(1, Millis(5000));
//   obs->Write(msg);
//   std::vector<ActionMsg> got;
//   while (act->WaitAny(Millis(1000))) act->Take(&got, 16);
//
// Contracts:
// - Thread safety: every method of Bus, TopicWriter and TopicReader may be called
//   from any thread concurrently.
// - Waiting blocks on a condition fed by the vendor's listener callbacks (never
//   polls). Bus::Wake() (e.g. from the thread that handles SIGINT, see
//   signal_wake.h) makes every current and future wait on this bus return false.
// - Received samples are converted and validated (validate.h); invalid ones are
//   dropped, counted (TopicReader::dropped(), InvalidCount()) and logged once per
//   kind. Hostile input never throws out of Take().
// - Matching: a writer's WaitForMatched() does not mean the reader has matched
//   the writer yet, and the first volatile sample can then be lost
//   (DDS_NOTES). Before the first volatile write, wait on both sides (as the
//   tests do) or handshake; transient-local topics need neither.
// - Lifetime: writers and readers keep their participant alive, so they may be
//   destroyed after their Bus (whose destruction wakes it: their waits then
//   return false at once). Destroying everything joins every thread the
//   backend started for this participant (vendor-global threads such as Fast
//   DDS's log thread live until exit).
// - Setup errors (participant, topic, endpoint creation) throw std::runtime_error
//   naming the vendor call; bad arguments throw std::invalid_argument. Write()
//   and Take() never throw: they return false / 0 and count the failure.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include "common/bus/messages.h"
#include "common/bus/partition.h"
#include "common/bus/topics.h"
#include "common/bus/validate.h"
#include "common/proto/config.pb.h"

namespace uavloc::bus {

class Notifier;
using Millis = std::chrono::milliseconds;

// Project-level error codes; each vendor backend maps its return codes to these
// in exactly one function.
enum class BusError {
  kOk,
  kError,
  kUnsupported,
  kBadParameter,
  kPreconditionNotMet,
  kOutOfResources,
  kNotEnabled,
  kImmutablePolicy,
  kInconsistentPolicy,
  kAlreadyDeleted,
  kTimeout,
  kNoData,
  kIllegalOperation,
};
const char* BusErrorName(BusError e);
const char* VendorName(proto::Vendor v);  // "inproc", "fastdds", "cyclonedds"
bool VendorAvailable(proto::Vendor v);    // compiled into this build

// A writer or reader of one topic. Not copyable.
class Endpoint {
 public:
  virtual ~Endpoint();
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;

  const TopicSpec& spec() const { return spec_; }
  // Matched remote endpoints now: readers for a writer, writers for a reader
  // (including those of the same participant).
  virtual int Matched() const = 0;
  // Blocks until Matched() >= n; false on timeout or Wake().
  bool WaitForMatched(int n, Millis timeout);

 protected:
  Endpoint(const TopicSpec& spec, std::shared_ptr<Notifier> notifier);
  friend class Bus;  // Bus::WaitAny checks that a reader is its own
  const TopicSpec& spec_;
  std::shared_ptr<Notifier> notifier_;
};

template <class T>
class TopicWriter : public Endpoint {
 public:
  // Validates, then publishes. False if `msg` is invalid (logged once per
  // writer, counted in rejected()) or the vendor write failed (e.g. a reliable
  // writer blocked past its timeout; counted in failed()).
  bool Write(const T& msg) {
    std::string why;  // allocates only on failure
    if (!Validate(msg, &why)) {
      RejectInvalid(why);
      return false;
    }
    return WriteUnchecked(msg);
  }
  // Publishes without validation: for tests of the receivers' defences.
  virtual bool WriteUnchecked(const T& msg) = 0;

  int64_t rejected() const { return rejected_.load(std::memory_order_relaxed); }
  int64_t failed() const { return failed_.load(std::memory_order_relaxed); }

 protected:
  using Endpoint::Endpoint;
  void RejectInvalid(const std::string& why);
  std::atomic<int64_t> rejected_{0};
  std::atomic<int64_t> failed_{0};
};

class ReaderBase : public Endpoint {
 public:
  // True when Take() has (possibly invalid) samples to look at. Never blocks.
  virtual bool HasData() const = 0;
  // Blocks until HasData(); false on timeout or Wake().
  bool WaitAny(Millis timeout);
  // Matched writers that publish in `partition` (partition.h): what a node
  // waits for per drone, since Matched() also counts writers of other
  // partitions — a captured drone's writer must not stand in for another's.
  // INPROC has no partitions: Matched().
  virtual int MatchedIn(const std::string& partition) const { (void)partition; return Matched(); }
  // Samples this reader dropped as invalid.
  int64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 protected:
  using Endpoint::Endpoint;
  // Backends call this once per converted sample: false (counted, logged once
  // per kind) if it fails Validate().
  template <class T>
  bool Accept(const T& msg, const char* where) {
    std::string why;
    if (Validate(msg, &why)) return true;
    dropped_.fetch_add(1, std::memory_order_relaxed);
    RecordInvalid(KindOf<T>::kValue, where, why);
    return false;
  }
  // The same, and for a per-drone topic (partition.h) also false (counted,
  // logged once per kind) if the key is not the partition of the writer it
  // came from; `writer_partitions` null = unknown writer, not checked.
  template <class T>
  bool AcceptFrom(const T& msg, const char* where,
                  const std::vector<std::string>* writer_partitions) {
    if (!Accept(msg, where)) return false;
    std::string why;
    if (writer_partitions == nullptr ||
        KeyMatchesPartition(msg, *writer_partitions, PartitionRequired(), &why))
      return true;
    dropped_.fetch_add(1, std::memory_order_relaxed);
    RecordInvalid(KindOf<T>::kValue, where, why);
    return false;
  }
  static bool PartitionRequired();  // a secure process (security.h)
  std::atomic<int64_t> dropped_{0};
};

template <class T>
class TopicReader : public ReaderBase {
 public:
  // Replaces *out with up to `max` valid samples and returns how many. Samples
  // of one writer and instance come in write order; different instances may
  // come grouped by instance (Fast DDS does). Never blocks. Reuses the
  // capacity of *out's elements: steady-state takes do not allocate in-process.
  virtual int Take(std::vector<T>* out, int max) = 0;

 protected:
  using ReaderBase::ReaderBase;
};

// Logs the first invalid message a writer refuses (bus.cc).
void LogRejectedWrite(const TopicSpec& spec, const std::string& why);

template <class T>
void TopicWriter<T>::RejectInvalid(const std::string& why) {
  if (rejected_.fetch_add(1, std::memory_order_relaxed) == 0) LogRejectedWrite(spec_, why);
}

// One participant on one domain. Not copyable.
class Bus {
 public:
  virtual ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  // Throws std::invalid_argument if T is not the message type of `topic`.
  // `partition`: the DDS partition to publish in ("" = the default one); the
  // agents publish per-drone topics in DronePartition(w, d) (partition.h).
  // Readers of per-drone topics hear every partition. INPROC ignores partitions.
  template <class T>
  std::unique_ptr<TopicWriter<T>> Writer(Topic topic, const std::string& partition = "") {
    CheckKind(topic, KindOf<T>::kValue);
    return std::unique_ptr<TopicWriter<T>>(
        static_cast<TopicWriter<T>*>(NewWriter(Spec(topic), partition).release()));
  }
  template <class T>
  std::unique_ptr<TopicReader<T>> Reader(Topic topic) {
    CheckKind(topic, KindOf<T>::kValue);
    return std::unique_ptr<TopicReader<T>>(
        static_cast<TopicReader<T>*>(NewReader(Spec(topic)).release()));
  }

  // Blocks until one of `readers` (all created by this bus) has data: true;
  // false on timeout or Wake(). Throws std::invalid_argument for a foreign reader.
  bool WaitAny(std::initializer_list<const ReaderBase*> readers, Millis timeout);

  // Shutdown: every current and future wait on this bus returns false.
  void Wake();
  bool woken() const;

  proto::Vendor vendor() const { return vendor_; }
  int domain_id() const { return domain_id_; }
  const std::string& name() const { return name_; }

 protected:
  Bus(proto::Vendor vendor, int domain_id, std::string name);
  // Backends return a TopicWriter<T> / TopicReader<T> for T of spec.kind.
  virtual std::unique_ptr<Endpoint> NewWriter(const TopicSpec& spec,
                                              const std::string& partition) = 0;
  virtual std::unique_ptr<Endpoint> NewReader(const TopicSpec& spec) = 0;
  const std::shared_ptr<Notifier>& notifier() const { return notifier_; }

 private:
  static void CheckKind(Topic topic, MsgKind kind);
  proto::Vendor vendor_;
  int domain_id_;
  std::string name_;
  std::shared_ptr<Notifier> notifier_;
};

// Creates a participant. domain_id in [0, 232] (DDS port arithmetic); throws
// std::invalid_argument for a bad domain, VENDOR_UNSET or a vendor not compiled
// in (UAVLOC_WITH_DDS=OFF), std::runtime_error if the vendor refuses.
// The DDS backends load deploy/dds/{fastdds_profile,cyclonedds}.xml unless
// FASTRTPS_DEFAULT_PROFILES_FILE / CYCLONEDDS_URI are set (dds_config.h).
// After SetProcessSecurity() (security.h) every DDS participant is created with
// DDS Security from those files, or not at all: a vendor that refuses them
// throws std::runtime_error, never falls back to an insecure participant.
std::unique_ptr<Bus> MakeBus(proto::Vendor vendor, int domain_id,
                             const std::string& participant_name);

}  // namespace uavloc::bus
