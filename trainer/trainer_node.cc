// The trainer process (contract in trainer_node.h): setup, gradients in,
// the round loop; rounds and updates close in trainer_node_update.cc.
#include <Eigen/Core>
#include <cmath>
#include <set>

#include "common/config.h"
#include "world/suites.h"
#include "trainer/trainer_node_internal.h"

namespace uavloc::node {

void TrainerNode::Resume(const std::string& path) {
  const Learner::Counters c = learner_.Resume(path);
  env_steps_ = c.env_steps, updates_ = c.updates, episodes_ = c.episodes, next_eval_ = c.next_eval;
  resumed_ = true;
  Log("resumed from " + path + " at version " + std::to_string(learner_.version()) + ", " +
      std::to_string(env_steps_) + " env steps; agents drop work on later versions");
}

// No sampling state: the agents draw the actions and keep the reward statistics.
void TrainerNode::SaveCheckpoint(const std::string& path) const {
  learner_.WriteCheckpoint(path, {env_steps_, updates_, episodes_, next_eval_});
}

void TrainerNode::PublishWeights() {
  weights_.version = learner_.version();
  weights_.round = round_;
  weights_.env_steps = env_steps_;
  weights_.incarnation = Incarnation();
  const nn::Network& net = learner_.network();
  weights_.params.assign(net.params(), net.params() + net.num_params());
  weights_w_->Write(weights_);
  heartbeat_->SetVersion(weights_.version);
}

bool TrainerNode::Drain() {
  const auto now = Clock::now();
  while (member_r_->Take(&member_got_, 64) > 0)
    for (const bus::MemberMsg& m : member_got_) members_.Observe(m, now);
  while (stats_r_->Take(&stats_got_, 256) > 0) {
    for (const bus::EpisodeStatsMsg& s : stats_got_) {
      if (s.drone_id < 0) {  // a world's swarm summaries
        for (const bus::EpisodeRecord& e : s.episodes) {
          ++ep_;
          ep_success_ += e.success;
          ep_length_ += e.steps;
        }
      } else {  // an agent's returns
        for (const bus::EpisodeRecord& e : s.episodes) {
          ++ret_n_;
          ret_sum_ += e.episode_return;
        }
      }
    }
  }
  return !control_->Poll() && !stop_->stopped();
}

void TrainerNode::TakeGradients() {
  while (grad_r_->Take(&grads_got_, 8) > 0) {
    for (bus::GradientMsg& g : grads_got_) {
      const OfferResult r = agg_.Offer(std::move(g));  // only g.grad moves, if accepted
      // An answer to an older version means that agent missed our latest
      // weights (the topic is keyless, depth 1: another writer's sample can
      // replace ours before it is read): send them again, at most once a second.
      // An answer to weights of an earlier trainer process (we are a restart)
      // means the same: it has not seen ours yet.
      const bool behind = g.policy_version < learner_.version() ||
                          g.trainer_incarnation != Incarnation();
      if (r == OfferResult::kStale && behind &&
          Clock::now() - last_republish_ > std::chrono::milliseconds(200)) {
        last_republish_ = Clock::now();
        if (republished_++ == 0)
          Log("agent " + std::to_string(g.agent_id) + " answered version " +
              std::to_string(g.policy_version) +
              (g.trainer_incarnation != Incarnation() ? " of an earlier trainer process"
                                                      : " < " + std::to_string(learner_.version())) +
              ": re-sending the weights (further re-sends are counted)");
        PublishWeights();
      }
      if (r == OfferResult::kWrongSize && agg_.wrong_size() == 1)
        Log("dropped a gradient of agent " + std::to_string(g.agent_id) + " with " +
            std::to_string(g.grad.size()) + " values (" +
            std::to_string(learner_.network().num_params()) + " parameters; further ones counted)");
      if (r == OfferResult::kAccepted) gradient_at_[g.agent_id] = Clock::now();
      if (r == OfferResult::kAccepted && !round_open_) {
        round_open_ = true;
        round_first_ = Clock::now();
      }
    }
  }
}

// Only members this topology can have: a stray heartbeat must neither stall
// a round nor keep the trainer waiting at the end.
bool TrainerNode::Known(const bus::MemberMsg& m) const {
  const auto& t = cfg_.topology();
  if (m.role == MemberRole::kWorld) return m.id >= 0 && m.id < t.worlds();
  return m.world_id >= 0 && m.world_id < t.worlds() && m.drone_id >= 0 &&
         m.drone_id < t.drones_per_world() && m.id == AgentId(m.world_id, m.drone_id);
}

int TrainerNode::Required(Clock::time_point now) const {
  std::set<int32_t> members;
  members_.ForEachAlive(MemberRole::kAgent, now, [&](const bus::MemberMsg& m) {
    if (Known(m) && m.state == MemberState::kRunning) members.insert(m.id);
  });
  for (int32_t id : agg_.agents()) members.insert(id);
  // An agent that gave the last round a gradient but whose heartbeats we have
  // never heard (on a lossy link discovery of its Member writer can lag its
  // Gradient writer's) is expected again; one we hear follows its heartbeat.
  // Likewise one whose last heartbeat we heard is older than that gradient:
  // the gradient is the newer news (it was collecting), and heartbeats are
  // best-effort, so the one saying Running may be lost. Its next heartbeat
  // (Ready after its world restarted, say) settles it within heartbeat_ms.
  for (int32_t id : last_round_agents_) {
    const auto g = gradient_at_.find(id);
    const bool stale_heartbeat =
        g != gradient_at_.end() && !members_.HeardSince(MemberRole::kAgent, id, g->second);
    if (!members_.Seen(MemberRole::kAgent, id) ||
        (stale_heartbeat && members_.Alive(MemberRole::kAgent, id, now)))
      members.insert(id);
  }
  // The first round of a fresh run waits for every agent of the topology, as
  // its worlds wait for every drone's agent before tick 0: on a lossy link
  // discovery of an agent can finish after its first gradient was sent (it
  // re-sends), and the heartbeat count alone would close the round without it.
  size_t n = members.size();
  if (first_round_ && !resumed_)
    n = std::max(n, size_t(cfg_.topology().worlds()) * size_t(cfg_.topology().drones_per_world()));
  const double q = cfg_.topology().round_quorum() * double(n);
  return std::max(1, int(std::ceil(q - 1e-9)));
}

bool TrainerNode::HasStraggler(Clock::time_point now) const {
  bool found = false;
  members_.ForEachAlive(MemberRole::kAgent, now, [&](const bus::MemberMsg& m) {
    found |= Known(m) && m.state != MemberState::kRunning && m.state != MemberState::kLeaving &&
             m.policy_version == learner_.version() && !agg_.Has(m.id);
  });
  return found;
}

int TrainerNode::Run() {
  const int64_t total = cfg_.learner().total_env_steps();
  Log("training " + cfg_.experiment() + " -> " + log_->dir() + " (" +
      std::to_string(learner_.network().num_params()) + " parameters, " +
      std::to_string(cfg_.topology().worlds()) + " worlds x " +
      std::to_string(cfg_.topology().envs_per_world()) + " envs x " +
      std::to_string(cfg_.topology().drones_per_world()) + " drones) on " +
      bus::VendorName(bus_->vendor()) + " domain " + std::to_string(bus_->domain_id()));
  if (env_steps_ >= total) {
    Finish(false);
    heartbeat_.reset();
    LogPeakRss();
    return 0;
  }
  PublishWeights();
  heartbeat_->SetState(MemberState::kRunning);
  agg_.Begin(learner_.version(), round_, Incarnation());
  update_start_ = last_wait_log_ = Clock::now();
  const auto timeout = std::chrono::milliseconds(cfg_.topology().round_timeout_ms());
  const auto straggler_grace = std::chrono::milliseconds(5 * cfg_.topology().heartbeat_ms() / 2);
  bool done = false, interrupted = false;
  while (!done) {
    if (!Drain()) {
      interrupted = true;
      break;
    }
    TakeGradients();
    Operate();
    const auto now = Clock::now();
    if (now - last_joining_check_ > std::chrono::seconds(1)) {
      // An agent still without weights after a second (ours were replaced
      // before it read them, see TakeGradients) gets them again.
      last_joining_check_ = now;
      bool joining = false;
      members_.ForEachAlive(MemberRole::kAgent, now, [&](const bus::MemberMsg& m) {
        joining |= Known(m) && m.state == MemberState::kJoining && m.policy_version < 0;
      });
      if (joining) PublishWeights();
    }
    if (round_open_) {
      const bool quorum = agg_.count() >= Required(now);
      if (quorum && !quorum_seen_) quorum_seen_ = true, quorum_at_ = now;
      // Heartbeats are best-effort: on a lossy link the one saying an agent
      // started collecting can be lost, and the round would close without a
      // gradient that is on its way. An agent with this round's weights gets
      // a few heartbeat periods to be heard Running (it then counts in
      // Required); a late joiner (not Running before its first gradient)
      // costs the round at most that grace.
      const bool grace = quorum && now - quorum_at_ < straggler_grace && HasStraggler(now);
      if ((quorum && !grace) || now - round_first_ >= timeout) {
        if (!quorum)
          Log("round " + std::to_string(round_) + ": timed out after " +
              std::to_string(cfg_.topology().round_timeout_ms()) + " ms with " +
              std::to_string(agg_.count()) + " of " + std::to_string(Required(now)) +
              " gradients; proceeding");
        CloseRound(!quorum);
        done = env_steps_ >= total && round_in_update_ == 0;
        continue;
      }
    }
    if (now - last_wait_log_ > std::chrono::seconds(30)) {
      last_wait_log_ = now;
      Log("round " + std::to_string(round_) + ": " + std::to_string(agg_.count()) + " of " +
          std::to_string(Required(now)) + " gradients so far");
    }
    if (!bus_->WaitAny({grad_r_.get(), member_r_.get(), stats_r_.get(), control_->reader()},
                       quorum_seen_ ? std::chrono::milliseconds(10) : std::chrono::milliseconds(200)) &&
        bus_->woken()) {
      interrupted = true;
      break;
    }
  }
  Finish(interrupted);
  std::ostringstream o;
  o << "rounds " << round_ << ", stale gradients dropped " << agg_.stale() << ", wrong size "
    << agg_.wrong_size() << ", duplicates " << agg_.duplicates() << "; weights re-sent "
    << republished_;
  Log(o.str());
  heartbeat_.reset();
  LogPeakRss();
  return 0;
}

int RunTrainerNode(const NodeOptions& options, StopSignal* stop) {
  TrainerNode node(options, stop);
  return RunNodeWork("trainer", stop, [&] { return node.Run(); });
}

}  // namespace uavloc::node
