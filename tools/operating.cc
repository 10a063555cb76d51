// Shared by the operator tools (contract in tools/operating.h).
#include "tools/operating.h"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <sstream>

#include "common/config.h"
#include "common/node/node_runtime.h"
#include "tools/process_security.h"

namespace uavloc::cli {

proto::Config ResolveToolConfig(const std::string& config_path, const std::vector<std::string>& sets,
                                const std::string& vendor, const std::string& identity) {
  proto::Config config = LoadConfig(config_path, sets);
  if (!vendor.empty()) {
    config.mutable_topology()->set_vendor(node::ParseVendor(vendor));
  } else if (config.topology().vendor() == proto::INPROC) {
    config.mutable_topology()->set_vendor(proto::FASTDDS);  // as deploy/launch
  }
  if (config.topology().vendor() == proto::INPROC)
    throw std::invalid_argument(
        "--vendor inproc: a tool in its own process hears nobody; pass --vendor fastdds or "
        "cyclonedds (the run's processes interoperate with either)");
  EnableSecurity(config_path, sets, vendor, config, identity);
  return config;
}

std::string RoleName(bus::MemberRole role) {
  switch (role) {
    case bus::MemberRole::kWorld:
      return "world";
    case bus::MemberRole::kAgent:
      return "agent";
    case bus::MemberRole::kTrainer:
      return "trainer";
  }
  return "?";
}

static std::string StateName(const bus::MemberMsg& m, bool alive) {
  if (m.state == bus::MemberState::kLeaving) return "left";
  if (!alive) return "gone";
  if (m.paused) return "paused";
  switch (m.state) {
    case bus::MemberState::kJoining:
      return "joining";
    case bus::MemberState::kReady:
      return "ready";
    case bus::MemberState::kRunning:
      return "running";
    case bus::MemberState::kLeaving:
      break;
  }
  return "left";
}

proto::MemberStatus ToStatus(const bus::MemberMsg& m, bool alive, int64_t silent_ms) {
  proto::MemberStatus s;
  s.set_role(RoleName(m.role));
  s.set_id(m.id);
  s.set_world_id(m.world_id);
  s.set_drone_id(m.drone_id);
  s.set_host(m.host);
  s.set_pid(m.pid);
  s.set_state(StateName(m, alive));
  s.set_policy_version(m.policy_version);
  s.set_heartbeat_age_ms(silent_ms);
  s.set_progress(m.progress);
  s.set_rate(alive ? m.rate : 0.0);
  s.set_dropped_invalid(m.dropped_invalid);
  s.set_dropped_other(m.dropped_other);
  s.set_gone(!alive);
  s.set_incarnation(m.incarnation);
  s.set_control_seq(m.control_seq);
  s.set_control_ok(m.control_ok);
  s.set_control_note(m.control_note);
  s.set_cert_expiry(m.cert_expiry);
  return s;
}

MemberTable::MemberTable(const proto::Config& config, bus::Bus& bus)
    : bus_(bus),
      members_(std::chrono::milliseconds(config.topology().member_timeout_ms())),
      reader_(bus.Reader<bus::MemberMsg>(bus::Topic::kMember)) {}

void MemberTable::Drain() {
  const auto now = Membership::Clock::now();
  while (reader_->Take(&got_, 64) > 0)
    for (const bus::MemberMsg& m : got_) members_.Observe(m, now);
}

void MemberTable::Listen(std::chrono::milliseconds ms) {
  const auto until = Membership::Clock::now() + ms;
  for (;;) {
    Drain();
    const auto now = Membership::Clock::now();
    if (now >= until || bus_.woken()) return;
    bus_.WaitAny({reader_.get()},
                 std::chrono::duration_cast<std::chrono::milliseconds>(until - now));
  }
}

void MemberTable::ListenSettled(std::chrono::milliseconds min, std::chrono::milliseconds quiet,
                                std::chrono::milliseconds max, size_t expected) {
  const auto t0 = Membership::Clock::now();
  auto last_new = t0;
  size_t heard = 0;
  for (;;) {
    Listen(std::chrono::milliseconds(100));
    const auto now = Membership::Clock::now();
    if (const size_t n = Rows().size(); n > heard) heard = n, last_new = now;
    if (bus_.woken() || now - t0 >= max) return;
    if (now - t0 >= min && (heard >= expected || (heard > 0 && now - last_new >= quiet))) return;
  }
}

std::vector<proto::MemberStatus> MemberTable::Rows() const {
  std::vector<proto::MemberStatus> rows;
  members_.ForEach(Membership::Clock::now(), [&](const bus::MemberMsg& m, bool alive, int64_t ms) {
    rows.push_back(ToStatus(m, alive, ms));
  });
  auto rank = [](const proto::MemberStatus& s) {
    return s.role() == "trainer" ? 0 : s.role() == "world" ? 1 : 2;
  };
  std::stable_sort(rows.begin(), rows.end(), [&](const auto& a, const auto& b) {
    return rank(a) != rank(b) ? rank(a) < rank(b) : a.id() < b.id();
  });
  return rows;
}

// "2027-12-24 (365 d)" for a secure member, "-" without security; the days
// left make a certificate about to lapse stand out.
static std::string CertExpiry(int64_t unix_seconds) {
  if (unix_seconds <= 0) return "-";
  const std::time_t t = std::time_t(unix_seconds);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char day[16];
  std::strftime(day, sizeof day, "%Y-%m-%d", &tm);
  const int64_t left = (unix_seconds - int64_t(std::time(nullptr)) + 43200) / 86400;  // rounded
  return std::string(day) + (left < 0 ? " (expired)" : " (" + std::to_string(left) + " d)");
}

std::string FormatStatusTable(const proto::StatusReport& r) {
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof line, "%-8s %6s %-16s %7s %-8s %7s %8s %9s %9s %11s  %s\n", "ROLE",
                "ID", "HOST", "PID", "STATE", "VERSION", "AGE", "RATE/s", "PROGRESS", "DROPPED",
                "CERT EXPIRES");
  o << line;
  for (const proto::MemberStatus& m : r.members()) {
    std::string id = std::to_string(m.id());
    if (m.role() == "agent")
      id = std::to_string(m.world_id()) + "." + std::to_string(m.drone_id());
    const std::string age = std::to_string(m.heartbeat_age_ms() / 1000) + "." +
                            std::to_string(m.heartbeat_age_ms() % 1000 / 100) + "s";
    const std::string dropped =
        std::to_string(m.dropped_invalid()) + "/" + std::to_string(m.dropped_other());
    std::snprintf(line, sizeof line, "%-8s %6s %-16.16s %7d %-8s %7lld %8s %9.1f %9lld %11s  %s\n",
                  m.role().c_str(), id.c_str(), m.host().c_str(), m.pid(), m.state().c_str(),
                  static_cast<long long>(m.policy_version()), age.c_str(), m.rate(),
                  static_cast<long long>(m.progress()), dropped.c_str(),
                  CertExpiry(m.cert_expiry()).c_str());
    o << line;
  }
  int gone = 0;
  for (const proto::MemberStatus& m : r.members()) gone += m.gone();
  o << r.members_size() << " members (" << gone << " gone) on " << r.vendor() << " domain "
    << r.domain_id() << "; RATE = ticks/s (world, agent) or rounds/s (trainer); DROPPED = "
    << "invalid/stale samples\n";
  return o.str();
}


}  // namespace uavloc::cli
