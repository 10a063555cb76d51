// The drone-cell mask (contract and rule in drone_mask.h).
#include "agent/drone_mask.h"

#include <algorithm>
#include <cstdlib>

#include "common/nn/action_mask.h"

namespace uavloc {
namespace {

int Chebyshev(Cell a, Cell b) { return std::max(std::abs(a.row - b.row), std::abs(a.col - b.col)); }

// risk[k] += 1 for each move of `self` that lands within one move of `other`
// (or on it), saturating below kCertainCrash.
void AddReach(Cell self, Cell other, MoveRisk* risk) {
  for (int k = 0; k < kNumActions; ++k) {
    uint8_t& r = (*risk)[size_t(k)];
    if (r < kCertainCrash - 1 && Chebyshev(Moved(self, k), other) <= 1) ++r;
  }
}

}  // namespace

DroneMask DroneMaskOf(const proto::EnvConfig& env) {
  if (!env.mask_drone_cells()) return DroneMask::kOff;
  return env.mask_peer_moves() ? DroneMask::kPeerMoves : DroneMask::kSensed;
}

MoveRisk MoveRisks(const SensorReading& r, const MapReplica& replica, DroneMask mode) {
  MoveRisk risk{};
  const Cell p = r.position;
  if (mode == DroneMask::kPeerMoves) {
    const int self = replica.self();
    // Lower-id peers whose cell after this step the replica knows, up to two
    // cells away (farther ones cannot reach a cell next to us in one move).
    for (int e = 0; e < self; ++e) {
      Cell q;
      if (replica.PositionAt(e, r.step, &q) && Chebyshev(p, q) <= 2) AddReach(p, q, &risk);
    }
    // Sensed drones: a known higher id stays put this step (certain); one the
    // replica does not name may be a lower id (its reach, its cell possible).
    for (int k = 0; k < kNumActions; ++k) {
      if (!r.drone[size_t(k)]) continue;
      const Cell c = Moved(p, k);
      int id = -1;
      Cell q;
      for (int e = 0; e < replica.drones() && id < 0; ++e)
        if (e != self && replica.PositionAt(e, r.step, &q) && q == c) id = e;
      if (id > self) risk[size_t(k)] = kCertainCrash;
      if (id < 0) AddReach(p, c, &risk);
    }
  } else if (mode == DroneMask::kSensed) {
    for (int k = 0; k < kNumActions; ++k)
      if (r.drone[size_t(k)]) risk[size_t(k)] = kCertainCrash;
  }
  const auto blocked = nn::BlockedMoves([&](int k) { return double(r.obstacle[size_t(k)]); });
  for (int k = 0; k < kNumActions; ++k)
    if (blocked[size_t(k)]) risk[size_t(k)] = kCertainCrash;
  return risk;
}

int ShieldMove(const float* logits, const MoveRisk& risk, int picked) {
  const uint8_t least = *std::min_element(risk.begin(), risk.end());
  if (risk[size_t(picked)] == least || least == kCertainCrash) return picked;
  int best = -1;
  for (int k = 0; k < kNumActions; ++k) {
    if (risk[size_t(k)] != least) continue;
    if (best < 0 || logits[k] > logits[best]) best = k;
  }
  return best;
}

}  // namespace uavloc
