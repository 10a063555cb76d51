// Plumbing shared by the three DDS runtime processes (world/world_node.cc,
// agent/node/agent_node.cc, trainer/trainer_node.cc): their command-line options,
// the process incarnation, the Member heartbeat thread, shutdown on SIGINT /
// SIGTERM / Control STOP, log lines, latency percentiles and the peak-RSS
// report printed at exit. It talks to the bus, never to a vendor; the
// algorithms the nodes wire up live in the plain libraries.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common/bus/bus.h"
#include "common/proto/config.pb.h"

namespace uavloc::node {

using Clock = std::chrono::steady_clock;

// Everything `uavloc world|agent|trainer` accept (tools/cmd_nodes.cc).
struct NodeOptions {
  proto::Config config;    // resolved config (--config, --set, --vendor applied)
  std::string name;        // process name in logs, e.g. "agent0.1"
  int world_id = 0;        // --world-id
  int drone = 0;           // --drone (agent)
  std::string checkpoint;  // --checkpoint: agent runs it without a trainer
  std::string eval_suite;  // --eval-suite: world runs these scenarios once
  bool json = false;       // --json: world prints the eval report as JSON
  std::string eval_out;    // --eval-out: world writes the JSON report here
  std::string resume;      // --resume: trainer continues this run directory
  int64_t max_ticks = 0;   // --max-ticks: world stops after this many (0 = no limit)
  int limit = 0;           // --limit: world evaluates only the first K scenarios
};

// This process's incarnation (DESIGN §7, crash-recovery): microseconds since
// the Unix epoch when it was first asked for, the same value for the life of
// the process. A process restarted with the same role and id has a larger
// one, so peers tell "restarted" from "late" by comparing two numbers. It
// assumes the hosts' clocks differ by less than a restart takes (seconds);
// NTP-synchronised hosts do.
int64_t Incarnation();

// Shutdown request shared by the SignalWake thread and a node: Stop() sets the
// flag and wakes the attached bus (every wait on it then returns false).
class StopSignal {
 public:
  void Attach(bus::Bus* bus);
  void Detach();
  void Stop();
  bool stopped() const { return stopped_.load(); }
  // The node has finished its work and is about to destroy its DDS entities;
  // the front end may bound that teardown (TeardownDeadline).
  void OnFinished(std::function<void(int exit_code)> f) { on_finished_ = std::move(f); }
  void Finished(int exit_code) {
    if (on_finished_) on_finished_(exit_code);
  }

 private:
  std::mutex mu_;
  bus::Bus* bus_ = nullptr;
  std::atomic<bool> stopped_{false};
  std::function<void(int)> on_finished_;
};

// Runs a node's work once it is set up, then calls stop->Finished(code). An
// exception out of the work (a checkpoint on a full disk: "run/checkpoint.pb.tmp:
// write failed: No space left on device") becomes the process's one error line,
// "uavloc COMMAND: error: WHAT" like a setup error's (tools/uavloc.cc), and exit
// code 1 — and, like a normal end, a bounded DDS teardown: the process neither
// hangs nor dies by a signal.
int RunNodeWork(const char* command, StopSignal* stop, const std::function<int()>& work);

// Bounds a finished process's teardown: once armed, if the process is still
// alive `limit` later it says so and leaves with the node's exit code
// (_exit: no destructors). Fast DDS 2.9 once took more than 10 s deleting an
// agent's participant after its trainer had been killed with -9 and
// restarted (CI, integration.supervise_trainer_restart): the agent had logged
// its results and stopped, and its supervisor killed it as hung. Nothing is
// lost by skipping a teardown: results and checkpoints are written before.
// Likewise, while armed, an abort inside the teardown (Fast DDS 2.9's
// SecurityManager once asserted `receiving_list.size() > 0` deleting a secure
// agent's participant after the run: CI exit 134) leaves with the node's code,
// saying so; the abort is the vendor's, the node's work is done.
class TeardownDeadline {
 public:
  explicit TeardownDeadline(std::chrono::milliseconds limit) : limit_(limit) {}
  ~TeardownDeadline();  // disarms: the teardown ended in time
  TeardownDeadline(const TeardownDeadline&) = delete;
  TeardownDeadline& operator=(const TeardownDeadline&) = delete;
  void Arm(int exit_code);

 private:
  std::chrono::milliseconds limit_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;
};

// Publishes this process's Member heartbeat every topology.heartbeat_ms from
// its own thread (so a node busy computing a gradient or an evaluation stays
// alive), and MEMBER_LEAVING once when destroyed. It stamps Incarnation() on
// every heartbeat. Thread-safe setters.
class Heartbeat {
 public:
  Heartbeat(bus::Bus& bus, const bus::MemberMsg& self, std::chrono::milliseconds period);
  ~Heartbeat();
  Heartbeat(const Heartbeat&) = delete;
  Heartbeat& operator=(const Heartbeat&) = delete;
  void SetState(bus::MemberState s);
  void SetVersion(int64_t v);
  // What `uavloc status` shows. Progress (ticks or rounds so far) is a plain
  // atomic store, cheap enough for every tick; the heartbeat thread turns it
  // into a rate per period. dropped_other = the node's own drops (stale,
  // wrong tick or size); the bus's invalid-sample count is added here.
  void SetProgress(int64_t count) { progress_.store(count, std::memory_order_relaxed); }
  void SetDropped(int64_t dropped_other) {
    dropped_other_.store(dropped_other, std::memory_order_relaxed);
  }
  void SetPaused(bool paused);
  // Acknowledges Control `seq` (published at once, then in every heartbeat).
  void Ack(int64_t seq, bool ok, const std::string& note);

 private:
  void Publish(bus::MemberState s);
  void Stamp(bus::MemberMsg* m);  // progress, rate, drops; holds mu_
  std::unique_ptr<bus::TopicWriter<bus::MemberMsg>> writer_;
  std::chrono::milliseconds period_;
  std::mutex mu_;
  std::condition_variable cv_;
  bus::MemberMsg msg_;
  bool quit_ = false;
  std::atomic<int64_t> progress_{0}, dropped_other_{0};
  int64_t rate_progress_ = 0;  // progress at rate_time_
  std::chrono::steady_clock::time_point rate_time_;
  std::thread thread_;
};

// Reads uavloc/control. Poll() is true once a COMMAND_STOP (any seq) has been
// seen; every other command is queued once per seq (repeats of the latched
// sample are ignored) for the node to carry out and acknowledge (Heartbeat::Ack).
class ControlWatch {
 public:
  explicit ControlWatch(bus::Bus& bus);
  bool Poll();
  // The next command to carry out, oldest first; false when none is pending.
  bool Next(bus::ControlMsg* out);
  // The seq of the first STOP seen (-1: none) — an operator's (uavloc ctl stop)
  // unless it equals the runtime's own end-of-run STOP seq 1.
  int64_t stop_seq() const { return stop_seq_; }
  const bus::ReaderBase* reader() const { return reader_.get(); }

 private:
  std::unique_ptr<bus::TopicReader<bus::ControlMsg>> reader_;
  std::vector<bus::ControlMsg> got_;
  std::vector<bus::ControlMsg> pending_;
  std::vector<int64_t> seen_;  // seqs already queued (a few per run)
  int64_t stop_seq_ = -1;
  bool stop_ = false;
};

// Publishes COMMAND_STOP on uavloc/control. The writer is TRANSIENT_LOCAL, so
// keep `w` alive for a while after writing: late joiners then still see it.
void WriteStop(bus::TopicWriter<bus::ControlMsg>& w, int64_t seq);

// Ends a run from the process that owns it (the trainer, or the world of a
// decentralized evaluation): publishes COMMAND_STOP, then lingers — our
// TRANSIENT_LOCAL order lives with its writer — repeating it every 500 ms (the
// topic is keyless with depth 1: another writer's sample could replace it)
// until gone() says the others have left or `limit` has passed. drain() runs
// each turn (it takes the Member heartbeats gone() looks at); `members` is the
// reader whose data wakes the wait.
void StopAndLinger(bus::Bus& bus, bus::TopicWriter<bus::ControlMsg>& w,
                   const bus::ReaderBase* members, std::chrono::seconds limit,
                   const std::function<void()>& drain, const std::function<bool()>& gone);

// "+12.345s message" on stderr (seconds since the first line), one write per
// line; deploy/launch prefixes each line with the process name.
void Log(const std::string& message);
// Milliseconds since the process started (the clock of those log lines):
// what the "recovered: ..." lines report.
int64_t MsSinceStart();

// Percentiles of the most recent samples (a fixed ring: no allocation after construction).
class Latency {
 public:
  explicit Latency(size_t capacity = 1 << 18) : ring_(capacity) {}
  void Add(double value);
  double Percentile(double q) const;  // q in [0, 1]; 0 without samples
  int64_t count() const { return count_; }

 private:
  std::vector<double> ring_;
  int64_t count_ = 0;
};

// The finished episodes a world (swarm summaries, drone_id -1) or an agent
// (its returns) reports to the trainer, sent as one EpisodeStats sample per
// batch: a sample per episode cost a one-drone Fast DDS run 8-9 % of its speed
// early in training, when several episodes end every tick, the writes falling
// between an observation and its answer (docs/performance.md). Training nodes
// send at each rollout's end — the agents' update follows, the wire is quiet,
// and the trainer still counts the episodes in that update's metrics row — an
// evaluating world after every tick. Not thread-safe.
class EpisodeBatch {
 public:
  EpisodeBatch(int world_id, int drone_id) {
    msg_.world_id = world_id;
    msg_.drone_id = drone_id;
  }
  void Add(const bus::EpisodeRecord& e) { msg_.episodes.push_back(e); }
  // Writes what is held (nothing if empty) when `due`, or regardless once it
  // holds bus::kMaxEnvs records (a tick adds fewer, so a sample stays within
  // bus::kMaxEpisodeRecords).
  void SendIf(bool due, bus::TopicWriter<bus::EpisodeStatsMsg>& w);

 private:
  bus::EpisodeStatsMsg msg_;
};

// VmHWM of /proc/self/status in kB (-1 if unavailable), and the one exit line
// every node prints: "peak RSS (VmHWM) <kB> kB".
int64_t PeakRssKb();
void LogPeakRss();

// Vendor of a --vendor value ("fastdds", "cyclonedds", "inproc"); throws
// std::invalid_argument naming the allowed values.
proto::Vendor ParseVendor(const std::string& s);

}  // namespace uavloc::node
