// The world process (contract in world_node.h).
#include "world/world_node.h"

#include <algorithm>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "agent/membership.h"
#include "common/shortest_path.h"
#include "trainer/evaluate.h"
#include "trainer/report.h"
#include "world/suites.h"
#include "world/vec_world.h"

namespace uavloc::node {
namespace {

using bus::MemberRole;
using bus::MemberState;

// trainer/evaluate.cc seeds env e's generator kEvalSeed + e; VecWorld seeds
// env e seed + e, so passing this seed gives evaluation the same streams.
constexpr uint64_t kEvalSeed = 0x5eed0e7a1ULL;

// Env e replays scenario e (evaluation: one env per scenario).
class FixedSource final : public ScenarioSource {
 public:
  explicit FixedSource(const std::vector<Scenario>* scenarios) : scenarios_(scenarios) {}
  const Scenario& Next(int env, int, std::mt19937_64&) override {
    return (*scenarios_)[size_t(env)];
  }

 private:
  const std::vector<Scenario>* scenarios_;
};

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

class WorldNode {
 public:
  WorldNode(const NodeOptions& opt, StopSignal* stop)
      : opt_(opt),
        cfg_(opt.config),
        name_(opt.name),
        world_id_(opt.world_id),
        drones_(cfg_.topology().drones_per_world()),
        eval_(!opt.eval_suite.empty()),
        members_(std::chrono::milliseconds(cfg_.topology().member_timeout_ms())),
        stop_(stop) {
    if (eval_) LoadEvalScenarios();
    envs_ = eval_ ? int(scenarios_.size()) : cfg_.topology().envs_per_world();
    if (eval_) {
      world_ = std::make_unique<VecWorld>(cfg_.env(), envs_, drones_, kEvalSeed,
                                          std::make_unique<FixedSource>(&scenarios_));
    } else {
      // PpoTrainer::StartSegment, segment 0; further worlds get their own stream.
      const uint64_t seed =
          cfg_.seed() * 1000003ULL + 17 + uint64_t(world_id_) * 0x9E3779B97F4A7C15ULL;
      world_ = std::make_unique<VecWorld>(cfg_.env(), envs_, drones_, seed,
                                          MakeTrainSource(cfg_.env(), seed));
    }
    bus_ = bus::MakeBus(cfg_.topology().vendor(), cfg_.topology().domain_id(), name_);
    stop_->Attach(bus_.get());
    obs_w_ = bus_->Writer<bus::ObservationMsg>(bus::Topic::kObservation);
    stats_w_ = bus_->Writer<bus::EpisodeStatsMsg>(bus::Topic::kEpisodeStats);
    act_r_ = bus_->Reader<bus::ActionMsg>(bus::Topic::kAction);
    member_r_ = bus_->Reader<bus::MemberMsg>(bus::Topic::kMember);
    control_ = std::make_unique<ControlWatch>(*bus_);
    if (eval_) control_w_ = bus_->Writer<bus::ControlMsg>(bus::Topic::kControl);
    bus::MemberMsg self;
    self.role = MemberRole::kWorld;
    self.id = world_id_;
    self.world_id = world_id_;
    heartbeat_ = std::make_unique<Heartbeat>(
        *bus_, self, std::chrono::milliseconds(cfg_.topology().heartbeat_ms()));
    obs_.resize(size_t(drones_));
    for (int d = 0; d < drones_; ++d) {
      obs_[size_t(d)].world_id = world_id_;
      obs_[size_t(d)].drone_id = d;
      obs_[size_t(d)].incarnation = Incarnation();
      obs_[size_t(d)].reading.resize(size_t(envs_));
    }
    actions_.assign(size_t(envs_) * drones_, 0);
    answered_.assign(size_t(drones_), 0);
    gone_.assign(size_t(drones_), 0);
  }
  ~WorldNode() { stop_->Detach(); }

  int Run();

 private:
  void LoadEvalScenarios();
  void Log(const std::string& m) const { node::Log(m); }
  bool Drain();  // false on STOP
  bool WaitForAgents();
  bool CollectActions();
  void Publish(bool only_missing);
  void FillObservations();
  void RecordEval();
  void Report();

  const NodeOptions& opt_;
  proto::Config cfg_;
  std::string name_;
  int world_id_, drones_, envs_ = 0;
  bool eval_;
  std::vector<Scenario> scenarios_;
  std::unique_ptr<VecWorld> world_;
  std::unique_ptr<bus::Bus> bus_;
  std::unique_ptr<bus::TopicWriter<bus::ObservationMsg>> obs_w_;
  std::unique_ptr<bus::TopicWriter<bus::EpisodeStatsMsg>> stats_w_;
  std::unique_ptr<bus::TopicReader<bus::ActionMsg>> act_r_;
  std::unique_ptr<bus::TopicReader<bus::MemberMsg>> member_r_;
  std::unique_ptr<ControlWatch> control_;
  std::unique_ptr<bus::TopicWriter<bus::ControlMsg>> control_w_;  // evaluation: STOP at the end
  std::unique_ptr<Heartbeat> heartbeat_;
  Membership members_;
  StopSignal* stop_;

  int64_t tick_ = 0;
  bool rejoined_ = false;  // the agents were running when we started: we are a restart
  std::vector<bus::ObservationMsg> obs_;
  std::vector<bus::ActionMsg> act_got_;
  std::vector<bus::MemberMsg> member_got_;
  std::vector<int> actions_;
  std::vector<uint8_t> answered_, gone_;
  int64_t unknown_drone_ = 0, bad_shape_ = 0, stale_actions_ = 0, wrong_tick_ = 0;
  Latency step_rtt_, update_rtt_;
  // Evaluation: each env's first episode.
  std::vector<EpisodeResult> results_;
  std::vector<uint8_t> recorded_;
  std::vector<std::vector<uint8_t>> visited_;
  std::vector<int64_t> revisits_, moves_;
  int n_recorded_ = 0;
};

void WorldNode::LoadEvalScenarios() {
  // The scenarios `uavloc eval --maps S` runs (tools/cmd_eval.cc LoadCliMaps).
  SuiteOptions o;
  o.drones = std::max(drones_, kSuiteStarts);
  o.min_starts = drones_;
  o.seed = cfg_.seed();
  scenarios_ = LoadSuite(opt_.eval_suite, o);
  if (opt_.limit > 0 && size_t(opt_.limit) < scenarios_.size())
    scenarios_.resize(size_t(opt_.limit));
  if (scenarios_.empty())
    throw std::invalid_argument("--eval-suite " + opt_.eval_suite + ": no scenario");
  if (int(scenarios_.size()) > bus::kMaxEnvs)
    throw std::invalid_argument("--eval-suite " + opt_.eval_suite + ": more than 4096 scenarios");
  for (const Scenario& s : scenarios_)
    if (int(s.starts.size()) < drones_)
      throw std::invalid_argument("--eval-suite: scenario '" + s.name + "' has only " +
                                  std::to_string(s.starts.size()) + " starts for " +
                                  std::to_string(drones_) + " drones");
}

bool WorldNode::Drain() {
  const auto now = Clock::now();
  while (member_r_->Take(&member_got_, 64) > 0)
    for (const bus::MemberMsg& m : member_got_) members_.Observe(m, now);
  return !control_->Poll();
}

bool WorldNode::WaitForAgents() {
  const auto t0 = Clock::now();
  auto last_log = t0;
  for (;;) {
    if (!Drain() || stop_->stopped()) return false;
    const auto now = Clock::now();
    std::string missing;
    rejoined_ = false;
    for (int d = 0; d < drones_; ++d) {
      const bus::MemberMsg* m = members_.Last(MemberRole::kAgent, AgentId(world_id_, d));
      const bool ready = m && members_.Alive(MemberRole::kAgent, AgentId(world_id_, d), now) &&
                         (m->state == MemberState::kReady || m->state == MemberState::kRunning);
      if (!ready) missing += " " + std::to_string(d);
      // An agent that is already running was stepping an earlier world with our id.
      rejoined_ |= ready && m->state == MemberState::kRunning;
    }
    const bool matched = obs_w_->Matched() >= drones_ && act_r_->Matched() >= drones_;
    if (missing.empty() && matched) {
      Log("all " + std::to_string(drones_) + " agents ready after " +
          std::to_string(int(Ms(now - t0))) + " ms; " + std::to_string(envs_) + " envs");
      return true;
    }
    if (now - last_log > std::chrono::seconds(5)) {
      last_log = now;
      Log("waiting for agents of drones" +
          (missing.empty() ? std::string(" (matching)") : missing));
    }
    bus_->WaitAny({member_r_.get(), control_->reader()}, std::chrono::milliseconds(100));
  }
}

void WorldNode::FillObservations() {
  const auto& finished = world_->finished();
  for (int d = 0; d < drones_; ++d) {
    bus::ObservationMsg& m = obs_[size_t(d)];
    m.tick = tick_;
    for (int e = 0; e < envs_; ++e) m.reading[size_t(e)] = world_->Final(e, d);
    m.reset.resize(finished.size());
    for (size_t i = 0; i < finished.size(); ++i) {
      m.reset[i].env = finished[i].env;
      m.reset[i].reading = world_->Current(finished[i].env, d);
    }
  }
}

void WorldNode::Publish(bool only_missing) {
  for (int d = 0; d < drones_; ++d)
    if (!only_missing || !answered_[size_t(d)]) obs_w_->Write(obs_[size_t(d)]);
}

// Waits for this tick's action of every live drone. False on stop.
bool WorldNode::CollectActions() {
  std::fill(answered_.begin(), answered_.end(), 0);
  const auto t0 = Clock::now();
  auto last_send = t0, last_log = t0;
  for (;;) {
    while (act_r_->Take(&act_got_, 64) > 0) {
      for (const bus::ActionMsg& a : act_got_) {
        if (a.world_id != world_id_) continue;  // another world's agent
        if (a.drone_id >= drones_) {
          if (unknown_drone_++ == 0)
            Log("dropped an action of unknown drone " + std::to_string(a.drone_id) +
                " (further ones are counted)");
          continue;
        }
        if (a.tick < tick_) {
          ++stale_actions_;  // a re-sent answer to an earlier tick
          continue;
        }
        if (a.tick > tick_) {
          if (wrong_tick_++ == 0)
            Log("dropped an action of drone " + std::to_string(a.drone_id) + " for tick " +
                std::to_string(a.tick) + " (now " + std::to_string(tick_) +
                "; further ones are counted)");
          continue;
        }
        if (int(a.actions.size()) != envs_) {
          if (bad_shape_++ == 0)
            Log("dropped an action with " + std::to_string(a.actions.size()) +
                " entries (B = " + std::to_string(envs_) + "; further ones are counted)");
          continue;
        }
        for (int e = 0; e < envs_; ++e)
          actions_[size_t(e) * drones_ + a.drone_id] = a.actions[size_t(e)];
        answered_[size_t(a.drone_id)] = 1;
      }
    }
    if (!Drain() || stop_->stopped()) return false;
    const auto now = Clock::now();
    bool all = true;
    std::string waiting;
    for (int d = 0; d < drones_; ++d) {
      if (answered_[size_t(d)]) continue;
      const int32_t id = AgentId(world_id_, d);
      const bool alive = members_.Alive(MemberRole::kAgent, id, now);
      if (gone_[size_t(d)] && alive) {
        gone_[size_t(d)] = 0;
        Log("drone " + std::to_string(d) + ": its agent is back; waiting for its actions again");
        obs_w_->Write(obs_[size_t(d)]);
      } else if (!gone_[size_t(d)] && !alive) {
        gone_[size_t(d)] = 1;
        const bus::MemberMsg* m = members_.Last(MemberRole::kAgent, id);
        const std::string why =
            m != nullptr && m->state == MemberState::kLeaving
                ? " left"
                : " silent for " + std::to_string(members_.SilentMs(MemberRole::kAgent, id, now)) +
                      " ms (topology.member_timeout_ms " +
                      std::to_string(cfg_.topology().member_timeout_ms()) + ")";
        Log("drone " + std::to_string(d) + ": agent " + std::to_string(id) + why +
            ": its actions count as invalid, the drone crashes");
      }
      if (!gone_[size_t(d)]) {
        all = false;
        waiting += " " + std::to_string(d);
      }
    }
    if (all) {
      const int answered = int(std::count(answered_.begin(), answered_.end(), 1));
      if (answered > 0) break;
      // Nobody is left to act: stop if all our agents left cleanly (the
      // runtime is shutting down, even if its STOP did not reach us);
      // otherwise wait for one to come back instead of stepping crashes.
      bool all_left = true;
      for (int d = 0; d < drones_; ++d) {
        const bus::MemberMsg* m = members_.Last(MemberRole::kAgent, AgentId(world_id_, d));
        all_left &= m != nullptr && m->state == MemberState::kLeaving;
      }
      if (all_left) {
        Log("all agents of world " + std::to_string(world_id_) + " left; stopping");
        return false;
      }
    }
    if (now - last_send > std::chrono::seconds(2)) {
      last_send = now;
      Publish(/*only_missing=*/true);  // a volatile sample may be lost before matching
    }
    if (now - last_log > std::chrono::seconds(15)) {
      last_log = now;
      Log("tick " + std::to_string(tick_) + ": waiting " + std::to_string(int(Ms(now - t0))) +
          " ms " +
          (waiting.empty() ? std::string("for an agent to come back (all are gone)")
                           : "for drones" + waiting + " (alive, e.g. in a PPO update)") +
          "; observations matched by " + std::to_string(obs_w_->Matched()) +
          " readers, actions by " + std::to_string(act_r_->Matched()) + " writers");
    }
    bus_->WaitAny({act_r_.get(), member_r_.get(), control_->reader()},
                  std::chrono::milliseconds(100));
  }
  const double ms = Ms(Clock::now() - t0);
  const int T = cfg_.learner().rollout_steps();
  (tick_ > 0 && tick_ % T == 0 && !eval_ ? update_rtt_ : step_rtt_).Add(ms);
  for (int d = 0; d < drones_; ++d)
    if (!answered_[size_t(d)])
      for (int e = 0; e < envs_; ++e) actions_[size_t(e) * drones_ + d] = -1;  // invalid: crash
  return true;
}

void WorldNode::RecordEval() {
  for (int e = 0; e < envs_; ++e) {
    if (recorded_[size_t(e)]) continue;
    const Grid& g = scenarios_[size_t(e)].grid;
    for (int d = 0; d < drones_; ++d) {
      const SensorReading& r = world_->Final(e, d);
      if (!r.active) continue;  // crashed now or earlier: no move made (trainer/evaluate.cc)
      uint8_t& v = visited_[size_t(e)][size_t(g.Index(r.position))];
      revisits_[size_t(e)] += v;
      v = 1;
      ++moves_[size_t(e)];
    }
  }
  for (const EpisodeSummary& s : world_->finished()) {
    if (recorded_[size_t(s.env)]) continue;
    EpisodeResult& r = results_[size_t(s.env)];
    r.success = s.success;
    r.steps = s.steps;
    r.crashes = s.crashes;
    r.redundancy = moves_[size_t(s.env)] > 0
                       ? double(revisits_[size_t(s.env)]) / double(moves_[size_t(s.env)])
                       : 0.0;
    recorded_[size_t(s.env)] = 1;
    ++n_recorded_;
  }
}

void WorldNode::Report() {
  EvalReport report;
  report.policy = opt_.checkpoint.empty() ? "dds" : opt_.checkpoint;
  report.drones = drones_;
  report.episodes = results_;
  report.overall = Summarize(report.episodes);
  std::map<std::string, std::vector<EpisodeResult>> by_layout;
  for (const EpisodeResult& r : report.episodes) by_layout[r.layout].push_back(r);
  for (auto& [layout, list] : by_layout) report.per_layout.emplace_back(layout, Summarize(list));
  const std::string json = EvalReportJson(report, opt_.eval_suite);
  if (opt_.json) {
    std::cout << json << std::endl;
  } else {
    std::cout << "maps: " << opt_.eval_suite << " (decentralized: world + " << drones_
              << " agent processes)\n"
              << FormatEvalTable({report}) << "\nper layout:\n"
              << FormatLayoutTable(report) << std::flush;
  }
  if (!opt_.eval_out.empty()) {
    std::ofstream out(opt_.eval_out);
    out << json << "\n";
    if (!out) throw std::runtime_error(opt_.eval_out + ": cannot write the eval report");
  }
}

int WorldNode::Run() {
  Log(std::string(eval_ ? "evaluation of " + opt_.eval_suite : "training") + " world " +
      std::to_string(world_id_) + ": " + std::to_string(envs_) + " envs x " +
      std::to_string(drones_) + " drones on " + bus::VendorName(bus_->vendor()) + " domain " +
      std::to_string(bus_->domain_id()));
  if (!WaitForAgents()) return 0;
  heartbeat_->SetState(MemberState::kRunning);
  world_->ResetAll();
  if (eval_) {
    results_.resize(size_t(envs_));
    recorded_.assign(size_t(envs_), 0);
    visited_.resize(size_t(envs_));
    revisits_.assign(size_t(envs_), 0);
    moves_.assign(size_t(envs_), 0);
    for (int e = 0; e < envs_; ++e) {
      const Scenario& s = scenarios_[size_t(e)];
      EpisodeResult& r = results_[size_t(e)];
      r.scenario = s.name;
      r.layout = s.layout;
      r.oracle = OracleSteps(s, drones_, cfg_.env().detection());
      visited_[size_t(e)].assign(size_t(s.grid.size()), 0);
      for (int d = 0; d < drones_; ++d)
        visited_[size_t(e)][size_t(s.grid.Index(world_->Current(e, d).position))] = 1;
    }
  }
  const auto t0 = Clock::now();
  FillObservations();
  Publish(false);
  bus::EpisodeStatsMsg st;
  st.world_id = world_id_;
  bool finished = false;
  while (!finished && CollectActions()) {
    if (tick_ == 0)
      Log(std::string(rejoined_ ? "recovered: " : "") + "first tick answered " +
          std::to_string(MsSinceStart()) + " ms after start" +
          (rejoined_ ? " (the running agents reset their envs and follow this world)" : ""));
    world_->Step(actions_);
    ++tick_;
    for (const EpisodeSummary& s : world_->finished()) {
      st.env = s.env;
      st.episode = s.episode;
      st.success = s.success;
      st.steps = s.steps;
      st.crashes = s.crashes;
      stats_w_->Write(st);
    }
    if (eval_) {
      RecordEval();
      if (n_recorded_ == envs_) finished = true;
    }
    if (opt_.max_ticks > 0 && tick_ >= opt_.max_ticks) finished = true;
    FillObservations();
    if (!finished) Publish(false);
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  std::ostringstream o;
  o.precision(4);
  o << "stopped after " << tick_ << " ticks, " << tick_ * envs_ << " env steps in " << seconds
    << " s (" << (seconds > 0 ? double(tick_ * envs_) / seconds : 0.0)
    << " env steps/s); step round trip p50 " << step_rtt_.Percentile(0.5) << " ms p99 "
    << step_rtt_.Percentile(0.99) << " ms over " << step_rtt_.count() << " ticks";
  if (update_rtt_.count() > 0)
    o << "; update ticks p50 " << update_rtt_.Percentile(0.5) << " ms p99 "
      << update_rtt_.Percentile(0.99) << " ms";
  if (unknown_drone_ + bad_shape_ + wrong_tick_ > 0)
    o << "; dropped actions: " << unknown_drone_ << " unknown drone, " << bad_shape_
      << " bad size, " << wrong_tick_ << " future tick";
  Log(o.str());
  if (eval_ && n_recorded_ == envs_) {
    Report();
    WriteStop(*control_w_, 1);
    // Linger so the agents receive the order before our writer disappears.
    const auto until = Clock::now() + std::chrono::seconds(5);
    auto last_stop = Clock::now();
    while (Clock::now() < until) {
      Drain();
      if (Clock::now() - last_stop > std::chrono::milliseconds(500)) {
        last_stop = Clock::now();
        WriteStop(*control_w_, 1);  // keyless, depth 1: repeat in case it was replaced
      }
      bool any = false;
      for (int d = 0; d < drones_; ++d)
        any |= members_.Alive(MemberRole::kAgent, AgentId(world_id_, d), Clock::now());
      if (!any) break;
      bus_->WaitAny({member_r_.get()}, std::chrono::milliseconds(100));
    }
  }
  heartbeat_.reset();
  LogPeakRss();
  return 0;
}

}  // namespace

int RunWorldNode(const NodeOptions& options, StopSignal* stop) {
  WorldNode node(options, stop);
  return node.Run();
}

}  // namespace uavloc::node
