// The drone-cell mask of a learned drone (env.mask_drone_cells, env.
// mask_peer_moves; a deviation from DESIGN §2, off by default): which of its 8
// moves could end in another drone's cell this step, and the move it makes
// instead. One function for both runtimes: DroneSteps::Act (in-process
// training, the DDS agents) and LearnedPolicy (uavloc eval, the trainers'
// evaluations) call ShieldMove on MoveRisks of the same reading and replica,
// so decentralized and in-process execution move alike.
//
// What a drone knows for certain at decision time (docs/swarm-scaling.md):
// its obstacle sensor's drone flags (SensorReading::drone: a drone holds that
// adjacent cell now), its own id, and — with env.mask_peer_moves — where each
// peer was after this very step, from the position register of the peers'
// MapDeltas (MapReplica::PositionAt; both runtimes merge every peer's delta of
// a step before the drones decide). The World resolves moves in ascending id
// (DESIGN §2) and a drone that crashes is out at once, so for drone j:
//   - a cell a higher-id drone holds is a certain crash (it has not moved yet);
//   - a lower-id drone's cell is free by j's turn (it moved, or crashed out);
//   - a cell a lower-id drone may move into first is a possible crash. Every
//     drone runs this same shield on what the swarm shares, so j works out,
//     in ascending id, which moves each lower id's shield leaves it: only
//     those, each taken as equally likely (its logits are private). One that
//     is left a single safe move surely makes it: a certain crash for j;
//   - a sensed drone whose id the replica does not name (its delta was lost
//     or late) may be either: its cell and its reach are possible.
// Two rules make more of it certain (drone_mask.cc): a drone with several
// equally safe moves commits to one when a higher id near it would otherwise
// have to gamble, and following a lower id into the cell it leaves is scored
// like a possible crash when that seals it in a dead end.
// The certainty holds while every drone has all peers' deltas of the step;
// an unnamed peer farther than one cell is not seen at all.
// This is a shield after the policy (Alshiekh et al. 2018, "Safe Reinforcement
// Learning via Shielding"): the rollout keeps the policy's own pick and its
// log-probability, so the PPO loss needs no extra input.
#pragma once

#include <array>
#include <cstdint>

#include "common/map/map_replica.h"
#include "common/proto/config.pb.h"
#include "common/sensing/sensor.h"

namespace uavloc {

enum class DroneMask : uint8_t {
  kOff,        // DESIGN §2 and the paper mode: the policy's pick stands
  kSensed,     // env.mask_drone_cells: no move into a cell a sensed drone holds
  kPeerMoves,  // + env.mask_peer_moves: the certain / possible rule above
  kPeerMovesCorridors,  // + env.mask_seal_corridors: seals of corridors that may end
};
DroneMask DroneMaskOf(const proto::EnvConfig& env);

// Per move: 0 safe, 1..254 possible (the summed chance, in percent, that a
// lower id is there first), kCertainCrash for an obstacle flag, a diagonal
// between two obstacles or a drone known to be there (kSensed: every sensed
// drone).
inline constexpr uint8_t kCertainCrash = 255;
using MoveRisk = std::array<uint8_t, kNumActions>;

// The risks of the 8 moves of the replica's owner at reading.position after
// episode step reading.step. kOff: only obstacles.
MoveRisk MoveRisks(const SensorReading& reading, const MapReplica& replica, DroneMask mode);

// The move a drone makes: `picked` when it is among the least risky moves,
// otherwise the highest-logit least risky move (first index on ties; for an
// argmax policy that equals masking the riskier logits). When every move is a
// certain crash (boxed in by obstacles and higher-id drones; there is no
// "stay" action) `picked` stands: any move loses the drone, and the policy's
// own pick keeps the rollout's action and the move equal.
int ShieldMove(const float* logits, const MoveRisk& risk, int picked);

}  // namespace uavloc
