#include "common/bus/bus.h"

#include <cstdio>
#include <stdexcept>

#include "common/bus/backends.h"
#include "common/bus/notifier.h"
#include "common/bus/raw_writer.h"
#include "common/bus/security.h"

namespace uavloc::bus {

const char* BusErrorName(BusError e) {
  switch (e) {
    case BusError::kOk:
      return "ok";
    case BusError::kError:
      return "error";
    case BusError::kUnsupported:
      return "unsupported";
    case BusError::kBadParameter:
      return "bad parameter";
    case BusError::kPreconditionNotMet:
      return "precondition not met";
    case BusError::kOutOfResources:
      return "out of resources";
    case BusError::kNotEnabled:
      return "not enabled";
    case BusError::kImmutablePolicy:
      return "immutable policy";
    case BusError::kInconsistentPolicy:
      return "inconsistent policy";
    case BusError::kAlreadyDeleted:
      return "already deleted";
    case BusError::kTimeout:
      return "timeout";
    case BusError::kNoData:
      return "no data";
    case BusError::kIllegalOperation:
      return "illegal operation";
  }
  return "unknown error";
}

const char* VendorName(proto::Vendor v) {
  switch (v) {
    case proto::INPROC:
      return "inproc";
    case proto::FASTDDS:
      return "fastdds";
    case proto::CYCLONEDDS:
      return "cyclonedds";
    case proto::VENDOR_UNSET:
      break;
  }
  return "unset";
}

bool VendorAvailable(proto::Vendor v) {
  if (v == proto::INPROC) return true;
#if UAVLOC_WITH_DDS
  return v == proto::FASTDDS || v == proto::CYCLONEDDS;
#else
  return false;
#endif
}

const char* MsgKindName(MsgKind kind) {
  switch (kind) {
    case MsgKind::kObservation:
      return "Observation";
    case MsgKind::kAction:
      return "Action";
    case MsgKind::kMapDelta:
      return "MapDelta";
    case MsgKind::kGradient:
      return "Gradient";
    case MsgKind::kPolicyWeights:
      return "PolicyWeights";
    case MsgKind::kEpisodeStats:
      return "EpisodeStats";
    case MsgKind::kMember:
      return "Member";
    case MsgKind::kControl:
      return "Control";
  }
  return "?";
}

void LogRejectedWrite(const TopicSpec& spec, const std::string& why) {
  std::fprintf(stderr,
               "uavloc bus: refused to write an invalid %s on %s: %s (further refusals "
               "by this writer are counted, not logged)\n",
               MsgKindName(spec.kind), spec.name, why.c_str());
}

// ---------------------------------------------------------------- endpoints
Endpoint::Endpoint(const TopicSpec& spec, std::shared_ptr<Notifier> notifier)
    : spec_(spec), notifier_(std::move(notifier)) {}

Endpoint::~Endpoint() = default;

bool Endpoint::WaitForMatched(int n, Millis timeout) {
  return notifier_->Wait([&] { return Matched() >= n; }, timeout);
}

bool ReaderBase::PartitionRequired() { return ProcessSecurity().has_value(); }

bool ReaderBase::WaitAny(Millis timeout) {
  return notifier_->Wait([&] { return HasData(); }, timeout);
}

// ---------------------------------------------------------------- bus
Bus::Bus(proto::Vendor vendor, int domain_id, std::string name)
    : vendor_(vendor),
      domain_id_(domain_id),
      name_(std::move(name)),
      notifier_(std::make_shared<Notifier>()) {}

Bus::~Bus() { notifier_->Wake(); }

void Bus::Wake() { notifier_->Wake(); }
bool Bus::woken() const { return notifier_->woken(); }

bool Bus::WaitAny(std::initializer_list<const ReaderBase*> readers, Millis timeout) {
  for (const ReaderBase* r : readers) {
    if (r == nullptr) throw std::invalid_argument("Bus::WaitAny: null reader");
    if (r->notifier_ != notifier_)
      throw std::invalid_argument(std::string("Bus::WaitAny: reader of ") + r->spec().name +
                                  " belongs to another bus than '" + name_ + "'");
  }
  return notifier_->Wait(
      [&] {
        for (const ReaderBase* r : readers)
          if (r->HasData()) return true;
        return false;
      },
      timeout);
}

void Bus::CheckKind(Topic topic, MsgKind kind) {
  const int t = static_cast<int>(topic);
  if (t < 0 || t >= kNumTopics)
    throw std::invalid_argument("bus: topic index " + std::to_string(t) + " out of range");
  if (Spec(topic).kind != kind)
    throw std::invalid_argument(std::string("bus: topic ") + Spec(topic).name + " carries " +
                                MsgKindName(Spec(topic).kind) + ", not " + MsgKindName(kind));
}

std::unique_ptr<Bus> MakeBus(proto::Vendor vendor, int domain_id,
                             const std::string& participant_name) {
  if (domain_id < 0 || domain_id > 232)
    throw std::invalid_argument("bus: domain_id " + std::to_string(domain_id) +
                                " out of range [0, 232]");
  switch (vendor) {
    case proto::INPROC:
      return MakeInprocBus(domain_id, participant_name);
#if UAVLOC_WITH_DDS
    case proto::FASTDDS:
    case proto::CYCLONEDDS: {
      if (const auto& sec = ProcessSecurity()) CheckSecurityDomain(*sec, domain_id);
      auto bus = vendor == proto::FASTDDS ? MakeFastDdsBus(domain_id, participant_name)
                                          : MakeCycloneDdsBus(domain_id, participant_name);
      if (const auto& sec = ProcessSecurity())  // the backends made it secure or threw
        std::fprintf(stderr, "uavloc bus: DDS Security on: identity %s, %s participant '%s' "
                     "(PKI %s)\n", sec->identity.c_str(), VendorName(vendor),
                     participant_name.c_str(), sec->dir.c_str());
      return bus;
    }
#else
    case proto::FASTDDS:
    case proto::CYCLONEDDS:
      throw std::invalid_argument(std::string("bus: vendor ") + VendorName(vendor) +
                                  " is not compiled in (UAVLOC_WITH_DDS=OFF); use INPROC");
#endif
    case proto::VENDOR_UNSET:
      break;
  }
  throw std::invalid_argument("bus: vendor unset (allowed INPROC, FASTDDS, CYCLONEDDS)");
}

#if !UAVLOC_WITH_DDS
std::unique_ptr<RawWriterForTest> MakeRawWriterForTest(int, Topic) {
  throw std::invalid_argument("raw test writer: built without DDS (UAVLOC_WITH_DDS=OFF)");
}
#endif

}  // namespace uavloc::bus
