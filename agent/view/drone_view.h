// The agent side of one drone in one env: its map replica, its observation and
// its reward, computed only from its SensorReadings and the replica (DESIGN §2).
// Order within a step (so all agents agree, in-process and over DDS):
//   1. OnStep(reading)     reward from the replica state *before* this move,
//                          then the own visit and sensing are recorded;
//   2. peers' MapDeltas merged into replica();
//   3. Observe(reading)    the next observation.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "agent/search/baselines.h"
#include "agent/search/move_scores.h"
#include "common/config.h"
#include "common/map/map_replica.h"
#include "common/proto/config.pb.h"
#include "common/sensing/sensor.h"

namespace uavloc {

inline constexpr int kBaseObsDim = 17;       // 8 obstacle flags, 8 neighbour states / 4, signal
inline constexpr int kNeighbourObsDim = 21;  // + 4 quadrant flags (NE, NW, SW, SE)
inline constexpr int kCoverageObsDim = 8;    // env.coverage_inputs: one per move direction
inline constexpr int kBeliefObsDim = 8;      // env.belief_inputs: one per move direction
inline constexpr int kJointObsDim = 8;       // env.joint_belief_inputs: one per move direction
// env.score_inputs: kScoreObsDim (16) = 2 per move direction (agent/search/move_scores.h)
// env.crop_inputs: the replica in a window of (2 kCropRadius + 1)^2 cells
// centred on the drone, north up, kCropChannels numbers per cell.
inline constexpr int kCropRadius = 7;
inline constexpr int kCropSide = 2 * kCropRadius + 1;
inline constexpr int kCropChannels = 3;  // known obstacle, candidate, another drone
inline constexpr int kCropObsDim = kCropChannels * kCropSide * kCropSide;  // 675

// The optional input groups of an observation (DESIGN §2 has only the first).
struct InputGroups {
  bool neighbour = false;  // 4 quadrant flags (forced on with several drones)
  bool coverage = false;   // env.coverage_inputs
  bool belief = false;     // env.belief_inputs (only together with coverage)
  bool joint = false;      // env.joint_belief_inputs (only together with belief)
  bool scores = false;     // env.score_inputs (only together with belief)
  bool crop = false;       // env.crop_inputs (only together with coverage)
  friend bool operator==(const InputGroups&, const InputGroups&) = default;
};
inline int ObsDim(InputGroups g) {
  return (g.neighbour ? kNeighbourObsDim : kBaseObsDim) + (g.coverage ? kCoverageObsDim : 0) +
         (g.belief ? kBeliefObsDim : 0) + (g.joint ? kJointObsDim : 0) +
         (g.scores ? kScoreObsDim : 0) + (g.crop ? kCropObsDim : 0);
}
// First column of the 8 belief inputs in an observation of groups `g` (see
// DroneView::Observe's layout), -1 without them: what the imitation loss
// reads its teacher's move from (nn::PpoHyper::teacher_obs_col).
inline int BeliefObsOffset(InputGroups g) {
  return g.belief ? kBaseObsDim + (g.coverage ? kCoverageObsDim : 0) : -1;
}
// The input groups an env config's fields ask for, with the neighbour flags
// as given (they also follow the swarm size).
inline InputGroups InputGroupsOf(const proto::EnvConfig& env, bool neighbour) {
  return {neighbour, env.coverage_inputs(), env.belief_inputs(),
          env.joint_belief_inputs(), env.score_inputs(), env.crop_inputs()};
}
// The input groups a training config implies, and their width.
inline InputGroups InputGroupsOf(const proto::Config& config) {
  return InputGroupsOf(config.env(), NeighbourInputs(config));
}
inline int ObsDim(const proto::Config& config) { return ObsDim(InputGroupsOf(config)); }
// The input groups of a policy taking `dim` inputs: 17, 21 (neighbour), 25, 29
// (+ coverage), 33, 37 (+ belief), 41, 45 (+ joint), then 16 more for each of
// those with belief (+ scores: 49, 53, 57, 61), then 675 more for each of
// those with coverage (+ crop: 700 ... 736). Throws std::invalid_argument
// for any other width.
InputGroups InputGroupsOfWidth(int dim);
// Where each column of an observation of groups `from` sits in one of groups
// `to` (a policy trained with fewer groups, widened by learner.init_policy:
// the new columns start with zero weights). Throws std::invalid_argument
// naming the group when `from` has one `to` lacks.
std::vector<int> InputColumnsIn(InputGroups from, InputGroups to);

class DroneView {
 public:
  // Coverage and belief inputs as env.coverage_inputs() / env.belief_inputs(), or
  // as `inputs` says (evaluation passes the groups a policy was trained with).
  DroneView(const proto::EnvConfig& env, bool neighbour_inputs);
  DroneView(const proto::EnvConfig& env, InputGroups inputs);

  // First reading of an episode: clears the replica (drones, self), records the
  // start cell as one visit and the sensed obstacles around it.
  void OnReset(const SensorReading& first, int drones, int self);
  // Reward of the step that produced `r` (DESIGN §2 table), then records the visit.
  // Finder (r.localized: found a target this step): exactly reward.success;
  // other active drones on a success step (every target found): their step
  // reward + reward.success. A crash pays
  // reward.crash only (nothing recorded); a drone already out pays 0.
  float OnStep(const SensorReading& r);
  // Writes obs_dim() floats to out[0..obs_dim()) (nothing if out is shorter).
  // Layout: [0,8) obstacle flags, [8,16) replica state of each neighbour / 4
  // (off map = obstacle = 0.25), [16] signal; with coverage inputs [17,25)
  // coverage per move direction (below); with belief inputs [25,33) belief flag per
  // move (below); then, with neighbour inputs, 4 quadrant flags NE NW SW SE
  // ([17,21) without the optional groups, [25,29) with coverage, [33,37) with
  // coverage and belief); with joint belief inputs the quadrant flags move 8
  // on, after the joint inputs at [33,41).
  //
  // Coverage input k (a deviation from DESIGN §2, env.coverage_inputs): over
  // the map cells c whose direction from the drone is nearest to move k (45°
  // sectors), with weight w(c) = 1 / Chebyshev distance (moves, ignoring walls),
  //   sum of w over cells not yet ruled out / sum of w over all cells,
  // where a cell is ruled out once any drone visited a cell within
  // signal.weak_radius of it (a zero signal there excludes the target; a
  // non-zero one is the signal input's business) or it is a sensed obstacle.
  // That is the one fact the `belief` searcher reasons with, summarised from
  // the replica alone; 0 where a sector has no cell.
  //
  // Belief input k (env.belief_inputs, also a deviation): 1 for the move the
  // `belief` searcher (agent/search/baselines.h) would make for this drone alone,
  // fed with nothing but this drone's own readings and its replica (merged
  // peer visits included; with env.input_searcher_joint, its own move of the
  // searcher's plan for the whole swarm, JointMove); all 0 when the drone does
  // not decide. The policy learns when to follow the planner and when not (a
  // residual-policy design; README, "Design notes").
  //
  // Joint belief input k (env.joint_belief_inputs): 1 for this drone's move of
  // a second searcher's plan for the whole swarm (JointMove), beside the solo
  // move of the belief inputs; all 0 when the drone does not decide.
  //
  // Score inputs (env.score_inputs, after the joint ones): the solo searcher's
  // Policy::MoveScores for that decision (agent/search/move_scores.h); all 0
  // when the drone does not decide.
  //
  // Crop inputs (env.crop_inputs, after the score ones): the replica in the
  // kCropSide x kCropSide window centred on the drone, row by row from the
  // north-west corner, kCropChannels per cell: 1 for a known obstacle (a
  // sensed wall, or off the map); 1 for a candidate (the coverage inputs'
  // open cell: not ruled out, not an obstacle); 1 where this replica's newest
  // position of another drone is. What the `rollout` teacher decides on near
  // the drone, which the per-direction summaries leave out.
  //
  // Not thread-safe (the ruled-out grid is updated lazily here, also from
  // merged peer visits, and the searchers keep state).
  void Observe(const SensorReading& r, std::span<float> out) const;

  int obs_dim() const { return ObsDim(inputs_); }
  bool coverage_inputs() const { return inputs_.coverage; }
  bool belief_inputs() const { return inputs_.belief; }
  // The imitation teacher (learner.imitation_teacher; "" = none): a searcher
  // made by MakeBaselinePolicy(name, env, env.rollout.seed) that decides, at
  // every Observe with belief inputs, from this view's replica and readings
  // exactly as the belief inputs' searcher does (for a swarm: this drone's
  // move of its plan for all, JointMove). Its move is teacher_move(), a label
  // beside the observation and never an input. Throws std::invalid_argument
  // for an unknown name, or without belief inputs.
  void SetTeacher(const std::string& name);
  // The teacher's move for the last Observe's reading, -1 without a teacher
  // or when the drone did not decide.
  int teacher_move() const { return searcher_.teacher_move; }
  // What the teacher's moves cost for that reading (Policy::MoveCosts,
  // kNumActions floats), empty when there is no move or the teacher does not
  // price them.
  std::span<const float> teacher_costs() const {
    return searcher_.teacher_priced ? std::span<const float>(searcher_.teacher_costs)
                                    : std::span<const float>();
  }
  // The true building, for a teacher that plans on it (a privileged teacher,
  // "learning by cheating": env.rollout.diagnostic_true_walls). Only the
  // teacher's contexts get it, as DroneContext::privileged (walls only: the
  // target stays unknown); the inputs never see it, so the student learns to
  // act on what it can sense. Copied; call at each episode start.
  void SetTeacherBuilding(const Grid& walls);
  // Whether this drone hears `peer`'s MapDelta of the step of its last
  // reading (OnReset / OnStep): always with env.links off, else that
  // reading's SensorReading::heard bit — the one rule of the in-process
  // exchange and the DDS agent alike.
  bool Hears(int peer) const {
    return !links_ || (peer >= 0 && peer < 32 && ((heard_ >> peer) & 1u));
  }
  MapReplica& replica() { return replica_; }
  const MapReplica& replica() const { return replica_; }

 private:
  void CatchUpRuledOut() const;
  void WriteCoverage(Cell at, std::span<float> out) const;
  void WriteCrop(Cell at, std::span<float> out) const;
  void WriteBelief(const SensorReading& r, std::span<float> solo, std::span<float> joint,
                   std::span<float> scores) const;
  int JointMove(const DroneContext& own, Policy& searcher) const;
  static std::unique_ptr<Policy> MakeSearcher(const proto::EnvConfig& env);
  bool Open(int index) const;  // not ruled out and not a sensed obstacle

  proto::RewardConfig reward_;
  InputGroups inputs_;
  bool links_ = false;   // env.links.enabled
  uint32_t heard_ = 0;   // SensorReading::heard of the last reading
  std::vector<Cell> cover_disk_;  // offsets within signal.weak_radius
  MapReplica replica_;
  // Coverage cache (mutable: Observe is logically const; it only catches up
  // with visits the replica already holds).
  mutable std::vector<uint8_t> ruled_out_;  // [cell]
  mutable size_t stamped_ = 0;              // replica().first_visits() already in ruled_out_
  // The belief inputs' searcher: one env, one drone. A copy keeps its memory
  // (Policy::Clone), so a view copied mid-episode observes from there as the
  // original would (the `rollout` searcher's learned base copies its view into
  // every simulation, agent/learned/viewing_policy.h). The teacher cannot be
  // cloned: a copy makes a fresh one (views with a teacher are copied before
  // their first episode).
  struct Searcher {
    proto::EnvConfig env;
    std::unique_ptr<Policy> policy;  // null without belief inputs
    // The joint plan's searcher beside the solo one (env.joint_belief_inputs;
    // null otherwise): its own instance, as a searcher keeps per-episode state.
    std::unique_ptr<Policy> joint_policy;
    // The imitation teacher (SetTeacher; null without one) and its last move.
    std::string teacher_name;
    std::unique_ptr<Policy> teacher;
    int teacher_move = -1;
    std::array<float, kNumActions> teacher_costs{};
    bool teacher_priced = false;  // teacher_costs holds the last move's
    std::optional<Scenario> teacher_building;  // SetTeacherBuilding's walls
    bool episode_start = true;       // the next Observe resets the searcher (OnReset sets it)
    size_t peers_taken = 0;                // replica().peer_readings() already added
    std::vector<SensorReading> peers;      // their readings, handed to the searcher
    // JointMove's scratch: a reading and a context per drone of the swarm.
    std::vector<SensorReading> placed;
    std::vector<DroneContext> swarm;
    std::vector<int> moves;
    std::unique_ptr<Policy> MakeTeacher() const;
    Searcher() = default;
    Searcher(const Searcher& o);
    Searcher& operator=(const Searcher& o) { return *this = Searcher(o); }
    Searcher(Searcher&&) = default;
    Searcher& operator=(Searcher&&) = default;
  };
  mutable Searcher searcher_;
};

}  // namespace uavloc
