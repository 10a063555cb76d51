// The belief inputs of a drone's observation (contract in drone_view.h): the
// searcher that plans for this drone alone, and with env.input_searcher_joint
// or env.joint_belief_inputs its plan for the whole swarm.
#include <algorithm>
#include <stdexcept>

#include "agent/view/drone_view.h"

namespace uavloc {

// The searcher behind the belief inputs (env.input_searcher: validated by the
// config loader to "belief" or "bayes").
std::unique_ptr<Policy> DroneView::MakeSearcher(const proto::EnvConfig& env) {
  return env.input_searcher() == "bayes" ? MakeBayesPolicy(env, 0) : MakeBeliefPolicy(env, 0);
}

std::unique_ptr<Policy> DroneView::Searcher::MakeTeacher() const {
  if (teacher_name.empty()) return nullptr;
  std::unique_ptr<Policy> p = MakeBaselinePolicy(teacher_name, env, env.rollout().seed());
  if (!p)
    throw std::invalid_argument("DroneView: imitation teacher '" + teacher_name +
                                "' unknown (allowed: a searcher name, e.g. rollout)");
  return p;
}

namespace {
// A searcher with the same memory (belief and bayes, the input searchers, can
// be cloned).
std::unique_ptr<Policy> CloneSearcher(const std::unique_ptr<Policy>& p) {
  if (!p) return nullptr;
  std::unique_ptr<Policy> copy = p->Clone();
  if (!copy) throw std::logic_error("DroneView: the input searcher " + p->name() + " cannot be copied");
  return copy;
}
}  // namespace

DroneView::Searcher::Searcher(const Searcher& o)
    : env(o.env),
      policy(CloneSearcher(o.policy)),
      joint_policy(CloneSearcher(o.joint_policy)),
      teacher_name(o.teacher_name),
      teacher(MakeTeacher()),
      teacher_building(o.teacher_building),
      episode_start(o.episode_start),
      peers_taken(o.peers_taken),
      peers(o.peers) {}

void DroneView::SetTeacher(const std::string& name) {
  if (!name.empty() && !inputs_.belief)
    throw std::invalid_argument("DroneView: the imitation teacher '" + name +
                                "' needs belief inputs (env.belief_inputs: true)");
  searcher_.teacher_name = name;
  searcher_.teacher = searcher_.MakeTeacher();
  searcher_.teacher_move = -1;
  searcher_.teacher_priced = false;
}

void DroneView::SetTeacherBuilding(const Grid& walls) {
  searcher_.teacher_building.emplace();
  searcher_.teacher_building->grid = walls;
}

// Called once per reading (Observe's contract): the searcher adds the reading
// to its signal belief and plans on the replica as it is after the merge.
void DroneView::WriteBelief(const SensorReading& r, std::span<float> solo,
                            std::span<float> joint, std::span<float> scores) const {
  std::fill(solo.begin(), solo.end(), 0.f);
  std::fill(joint.begin(), joint.end(), 0.f);
  std::fill(scores.begin(), scores.end(), 0.f);
  searcher_.teacher_move = -1;
  searcher_.teacher_priced = false;
  DroneContext ctx;
  ctx.reading = &r;
  ctx.replica = &replica_;
  ctx.episode_start = searcher_.episode_start;
  searcher_.episode_start = false;
  // Peers' readings merged since the last decision (env.share_readings), as
  // readings at their cells: one per visit, exact detection ruled out there.
  searcher_.peers.clear();
  const auto log = replica_.peer_readings();
  for (const PeerReading& p : log.subspan(std::min(searcher_.peers_taken, log.size()))) {
    SensorReading s;
    s.map_rows = r.map_rows, s.map_cols = r.map_cols, s.episode = r.episode;
    s.position = {p.cell / r.map_cols, p.cell % r.map_cols};
    s.signal = std::clamp(p.mean, 0.f, 1.f);
    for (int k = 0; k < p.count; ++k) searcher_.peers.push_back(s);
  }
  searcher_.peers_taken = log.size();
  ctx.peer_readings = searcher_.peers;
  if (!Decides(ctx)) return;
  const auto mark = [](std::span<float> out, int action) {
    if (action >= 0 && size_t(action) < out.size()) out[size_t(action)] = 1.f;
  };
  const bool swarm = replica_.drones() > 1;
  if (searcher_.teacher) {
    DroneContext taught = ctx;
    if (searcher_.teacher_building) taught.privileged = &*searcher_.teacher_building;
    if (swarm) {
      searcher_.teacher_move = JointMove(taught, *searcher_.teacher);
    } else {
      searcher_.teacher->Act(1, 1, std::span(&taught, 1), std::span(&searcher_.teacher_move, 1));
    }
    searcher_.teacher_priced =
        searcher_.teacher->MoveCosts(0, swarm ? replica_.self() : 0, searcher_.teacher_costs);
  }
  if (searcher_.env.input_searcher_joint() && swarm) {
    mark(solo, JointMove(ctx, *searcher_.policy));
    return;
  }
  int action = 0;
  searcher_.policy->Act(1, 1, std::span(&ctx, 1), std::span(&action, 1));
  mark(solo, action);
  if (!scores.empty()) searcher_.policy->MoveScores(ctx, scores);
  // Alone, the joint plan is the solo one: no second search. (The joint
  // searcher, left out of such an episode, resets at the next one's start.)
  if (searcher_.joint_policy) mark(joint, swarm ? JointMove(ctx, *searcher_.joint_policy) : action);
}

// env.input_searcher_joint or the joint belief inputs: `searcher` decides for
// the whole swarm, as the central `belief` does, and this drone takes its own
// move. A peer is placed at the cell its MapDelta named for this very step (a
// peer whose delta is late, or that is out, is left out of the plan: it
// records no position); its obstacle flags are the replica's walls around
// that cell (unknown cells optimistic, as the BFS takes them). With every
// delta in, all drones plan alike, so the goals they head for are distinct,
// as the central searcher's.
int DroneView::JointMove(const DroneContext& own, Policy& searcher) const {
  const int n = replica_.drones(), self = replica_.self();
  const SensorReading& r = *own.reading;
  Searcher& s = searcher_;
  s.placed.assign(size_t(n), SensorReading{});
  s.swarm.assign(size_t(n), DroneContext{});
  s.moves.assign(size_t(n), 0);
  for (int d = 0; d < n; ++d) {
    DroneContext& c = s.swarm[size_t(d)];
    if (d == self) {
      c = own;
      continue;
    }
    SensorReading& p = s.placed[size_t(d)];
    p.map_rows = r.map_rows, p.map_cols = r.map_cols, p.episode = r.episode, p.step = r.step;
    p.active = replica_.PositionAt(d, r.step, &p.position);
    for (int k = 0; k < kNumActions && p.active; ++k)
      p.obstacle[size_t(k)] = replica_.State(Moved(p.position, k)) == kObstacle;
    c.reading = &p;
    c.replica = &replica_;
    c.episode_start = own.episode_start;
    c.privileged = own.privileged;  // the teacher's building, if it has one
    c.plan_only = true;
  }
  searcher.Act(1, n, s.swarm, s.moves);
  return s.moves[size_t(self)];
}

}  // namespace uavloc
