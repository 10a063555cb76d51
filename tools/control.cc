#include "tools/control.h"

#include <atomic>
#include <chrono>
#include <map>

#include "common/node/node_runtime.h"

namespace uavloc::cli {
namespace {

using bus::ControlCommand;
using bus::MemberRole;

const std::map<std::string, ControlCommand> kCommandNames = {
    {"pause", ControlCommand::kPause},           {"resume", ControlCommand::kStart},
    {"checkpoint", ControlCommand::kCheckpoint}, {"eval", ControlCommand::kEval},
    {"stop", ControlCommand::kStop}};

// Microseconds since the epoch, and above every seq this process sent before:
// unique per command also when one process sends several (uavloc serve). A
// repeated seq would be taken for the command a member already carried out.
int64_t NextSeq() {
  static std::atomic<int64_t> last{0};
  const int64_t now = std::chrono::duration_cast<std::chrono::microseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  int64_t prev = last.load();
  int64_t next = std::max(now, prev + 1);
  while (!last.compare_exchange_weak(prev, next)) next = std::max(now, prev + 1);
  return next;
}

}  // namespace

bool IsControlCommand(const std::string& command) { return kCommandNames.count(command) > 0; }

int DefaultControlTimeoutS(const std::string& command) { return command == "eval" ? 300 : 30; }

proto::ControlReport SendControl(const proto::Config& config, bus::Bus& bus, MemberTable& table,
                                 bus::TopicWriter<bus::ControlMsg>& writer,
                                 const std::string& command, const std::string& suite,
                                 int timeout_s) {
  const ControlCommand cmd = kCommandNames.at(command);
  const auto t0 = node::Clock::now();
  const auto deadline = t0 + std::chrono::seconds(timeout_s);
  proto::ControlReport report;
  report.set_command(command);
  auto Finish = [&](bool ok, const std::string& error) {
    report.set_ok(ok);
    report.set_error(error);
    report.set_elapsed_ms(
        std::chrono::duration_cast<std::chrono::milliseconds>(node::Clock::now() - t0).count());
    return report;
  };

  // Who must answer: hear everyone first (one discovery plus a heartbeat).
  MemberRole acker = cmd == ControlCommand::kPause || cmd == ControlCommand::kStart
                         ? MemberRole::kWorld
                         : MemberRole::kTrainer;
  auto alive_ackers = [&] {
    std::vector<int32_t> ids;
    table.membership().ForEachAlive(acker, node::Clock::now(),
                                    [&](const bus::MemberMsg& m) { ids.push_back(m.id); });
    return ids;
  };
  const auto hear_until = t0 + std::chrono::milliseconds(std::max(3000, 3 * config.topology().heartbeat_ms()));
  while (node::Clock::now() < hear_until && !bus.woken()) table.Listen(std::chrono::milliseconds(100));
  std::vector<int32_t> ackers = alive_ackers();
  if (ackers.empty() && cmd == ControlCommand::kStop) {
    // A decentralized evaluation has no trainer: its worlds stop it (they
    // acknowledge by leaving; the loop below then waits for everyone to leave).
    acker = MemberRole::kWorld;
    ackers = alive_ackers();
  }
  while (ackers.empty() && node::Clock::now() < deadline && !bus.woken()) {
    table.Listen(std::chrono::milliseconds(200));
    ackers = alive_ackers();
  }
  if (ackers.empty())
    return Finish(false, "no live " + RoleName(acker) + " heard on " +
                             bus::VendorName(config.topology().vendor()) + " domain " +
                             std::to_string(config.topology().domain_id()) + " within " +
                             std::to_string(timeout_s) + " s (is the run up? same config?)");

  bus::ControlMsg c;
  c.seq = NextSeq();
  c.command = cmd;
  c.suite = suite;
  report.set_seq(c.seq);
  if (!writer.Write(c)) return Finish(false, "could not write Control");

  for (;;) {
    table.Drain();
    const auto now = node::Clock::now();
    std::vector<std::string> waiting;
    report.clear_acks();
    bool failed = false;
    std::string failures;
    for (int32_t id : ackers) {
      const bus::MemberMsg* m = table.membership().Last(acker, id);
      const bool alive = table.membership().Alive(acker, id, now);
      // On stop, a member that has left (LEAVING, or silent: the best-effort
      // LEAVING heartbeats can all be lost) has done what was asked.
      const bool left_on_stop = cmd == ControlCommand::kStop && m != nullptr &&
                                (m->state == bus::MemberState::kLeaving || !alive);
      if (m != nullptr && (m->control_seq == c.seq || left_on_stop)) {
        *report.add_acks() = ToStatus(*m, alive, table.membership().SilentMs(acker, id, now));
        if (m->control_seq == c.seq && !m->control_ok) {
          failed = true;
          failures += " " + RoleName(acker) + " " + std::to_string(id) + ": " + m->control_note;
        }
      } else if (!alive && !(cmd == ControlCommand::kStop && m && m->state == bus::MemberState::kLeaving)) {
        return Finish(false, RoleName(acker) + " " + std::to_string(id) +
                                 " went away before acknowledging");
      } else {
        waiting.push_back(RoleName(acker) + " " + std::to_string(id));
      }
    }
    if (failed) return Finish(false, "refused:" + failures);
    bool done = waiting.empty();
    if (done && cmd == ControlCommand::kStop) {
      // A clean end: every member it heard has left (or is gone).
      table.membership().ForEach(now, [&](const bus::MemberMsg& m, bool alive, int64_t) {
        if (alive) {
          done = false;
          waiting.push_back(RoleName(m.role) + " " + std::to_string(m.id) + " (still running)");
        }
      });
    }
    if (done) return Finish(true, "");
    if (bus.woken()) return Finish(false, "interrupted");
    if (now >= deadline) {
      std::string who;
      for (const std::string& w : waiting) who += " " + w;
      return Finish(false, "no acknowledgement within " + std::to_string(timeout_s) +
                               " s from" + who + " (a member busy in a long evaluation or "
                               "update answers later; see its log)");
    }
    bus.WaitAny({table.reader()}, std::chrono::milliseconds(200));
  }
}

}  // namespace uavloc::cli
