// Shared by the operator tools `uavloc status`, `ctl` and `watch`
// (docs/operating.md, DESIGN §7 "Operation"): they are ordinary participants
// on the run's domain. status and watch only read; ctl writes Control and
// reads Member. None of them is waited for by the runtime: the nodes count
// only members of their topology, so a tool that is slow or vanishes cannot
// stall a run.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/bus/bus.h"
#include "common/bus/signal_wake.h"
#include "common/node/membership.h"
#include "common/proto/config.pb.h"
#include "common/proto/operating.pb.h"

namespace uavloc::cli {

// --config, --set and --vendor as the runtime processes resolve them, except
// that a config naming INPROC gets Fast DDS: what deploy/launch starts the
// processes of such a config with (deploy/launch --help says why). With
// security.enabled the tool then loads `identity` (tools/process_security.h):
// "monitor" for status and watch, "ctl" for ctl.
proto::Config ResolveToolConfig(const std::string& config_path, const std::vector<std::string>& sets,
                                const std::string& vendor, const std::string& identity);

// --config, --set and --vendor, which every operator tool takes.
struct ToolArgs {
  std::string config_path, vendor;
  std::vector<std::string> sets;
  void AddTo(CLI::App& app) {
    app.add_option("--config", config_path, "the run's config (text-format proto)")->required();
    app.add_option("--set", sets, "override a config field, a.b=value (repeatable)");
    app.add_option("--vendor", vendor,
                   "fastdds or cyclonedds (default topology.vendor; INPROC configs: fastdds, as "
                   "deploy/launch); either hears a run of both");
  }
  proto::Config Resolve(const std::string& identity) const {
    return ResolveToolConfig(config_path, sets, vendor, identity);
  }
};

// A tool's participant on the run's domain; SIGINT / SIGTERM wake it (every
// wait on it returns, woken() turns true). The signal handling is set up
// before the participant exists, whose threads must inherit the blocked mask.
class ToolBus {
 public:
  ToolBus(const proto::Config& config, const std::string& participant_name)
      : wake_([this] {
          if (bus_) bus_->Wake();
        }) {
    bus_ = bus::MakeBus(config.topology().vendor(), config.topology().domain_id(),
                        participant_name);
  }
  bus::Bus& operator*() { return *bus_; }
  bus::Bus* operator->() { return bus_.get(); }

 private:
  std::unique_ptr<bus::Bus> bus_;  // declared first: null before wake_ exists
  bus::SignalWake wake_;
};

// The members a tool has heard, by their Member heartbeats.
class MemberTable {
 public:
  explicit MemberTable(const proto::Config& config, bus::Bus& bus);
  // Takes every pending heartbeat.
  void Drain();
  // Drains and waits up to `ms` for heartbeats (returns early on Wake()).
  void Listen(std::chrono::milliseconds ms);
  // Listens at least `min`; returns then once `expected` members are heard,
  // else goes on while nobody has been heard or the last new member came less
  // than `quiet` ago, `max` in all. Under load a fresh participant can take
  // seconds to discover busy peers (measured with Fast DDS on 2 busy cores: 6
  // of 10 listens of 1 s heard nobody, 3 of 10 listens of 3 s missed a
  // member; a secure trainer came more than 1 s after the other three), so a
  // fixed listen either waits long or misses some.
  void ListenSettled(std::chrono::milliseconds min, std::chrono::milliseconds quiet,
                     std::chrono::milliseconds max, size_t expected);
  // Everyone heard so far, gone ones included, trainer first, then worlds
  // and agents by id.
  std::vector<proto::MemberStatus> Rows() const;
  const Membership& membership() const { return members_; }
  const bus::ReaderBase* reader() const { return reader_.get(); }

 private:
  bus::Bus& bus_;
  Membership members_;
  std::unique_ptr<bus::TopicReader<bus::MemberMsg>> reader_;
  std::vector<bus::MemberMsg> got_;
};

// A heartbeat as a report row.
proto::MemberStatus ToStatus(const bus::MemberMsg& m, bool alive, int64_t silent_ms);
std::string RoleName(bus::MemberRole role);

// The aligned table `uavloc status` prints.
std::string FormatStatusTable(const proto::StatusReport& report);

}  // namespace uavloc::cli
