// The drone-cell mask (contract and rule in drone_mask.h).
#include "agent/mask/drone_mask.h"

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <span>

#include "common/nn/action_mask.h"

namespace uavloc {
namespace {

// A possible crash is scored by its chance in 1/kUnit: a lower-id drone is
// taken to pick each of its least risky moves alike (its logits are private).
constexpr int kUnit = 100;
constexpr int kCertain = kCertainCrash;  // as int, for the sums below

struct Peer {
  Cell at;
  bool known = false;  // at is its cell after this step (MapReplica::PositionAt)
  uint8_t dest = 0;    // lower ids: bit k = it may make move k (ShieldMove's choices)
  bool sure = false;   // dest is one move that cannot crash: it will be there
};

// What the seal rule reads besides the peers: this drone's replica, and
// whether env.mask_seal_corridors is on.
struct Board {
  const MapReplica& replica;
  bool corridors = false;
};

// The chance, in 1/kUnit, that lower-id drone d holds cell c once it has
// moved; kCertainCrash when it surely does. Its own cell is free either way: a
// drone that crashes is out at once (World::Step).
int Chance(const Peer& d, Cell c) {
  if (Chebyshev(d.at, c) != 1) return 0;
  for (int k = 0; k < kNumActions; ++k)
    if ((d.dest >> k & 1) && Moved(d.at, k) == c)
      return d.sure ? kCertain : kUnit / std::popcount(d.dest);
  return 0;
}

// env.mask_seal_corridors: cell t, entered from `from` by an orthogonal move,
// is a corridor that may end just ahead — every exit of t but c lies in the
// row of three cells ahead of the move, and none of those is sensed yet. If
// they turn out to be walls, t is a dead end whose one exit is c.
bool CorridorMayEnd(Cell from, Cell t, Cell c, const std::array<bool, 8>& blocked,
                    const MapReplica& replica) {
  const int dr = t.row - from.row, dc = t.col - from.col;
  int ahead = 0;
  for (int k = 0; k < kNumActions; ++k) {
    const Cell x = Moved(t, k);
    if (blocked[size_t(k)] || x == c) continue;
    const bool is_ahead = (x.row - t.row) * dr + (x.col - t.col) * dc == 1;
    if (!is_ahead || replica.State(x) != kUnknown) return false;
    ++ahead;
  }
  return ahead > 0;
}

// Moving into c seals lower-id drone d if d may move into a dead end whose
// one exit is c: next step d can only move into this drone's cell, which it
// still holds (a higher id moves later), a certain crash then. The chance, in
// 1/kUnit, that d is sealed; unsensed cells count as free (no false seals).
// With board.corridors (env.mask_seal_corridors) a corridor that may end right
// behind the cell d enters (CorridorMayEnd) counts too, at a quarter of that
// chance: a guess, below the chance that a lower id enters a cell first, so
// it only steers a follower to an equally safe move (test-large with 8
// drones: 6 crashes in 100 episodes become 2; docs/swarm-imitation.md).
int SealChance(const Peer& d, Cell c, const Board& board) {
  if (Chebyshev(d.at, c) > 2) return 0;
  int chance = 0;
  for (int b = 0; b < kNumActions; ++b) {
    if (!(d.dest >> b & 1)) continue;
    const Cell t = Moved(d.at, b);
    if (Chebyshev(t, c) != 1) continue;
    const auto blocked = nn::BlockedMoves(
        [&](int k) { return board.replica.State(Moved(t, k)) == kObstacle ? 1.0 : 0.0; });
    int exits = 0;
    bool only_c = true;
    for (int k = 0; k < kNumActions; ++k)
      if (!blocked[size_t(k)]) ++exits, only_c = only_c && Moved(t, k) == c;
    const int sealed = d.sure ? kUnit : kUnit / std::popcount(d.dest);  // if t is a dead end
    if (exits == 1 && only_c) {
      chance += sealed;
    } else if (board.corridors && !IsDiagonal(b) &&
               CorridorMayEnd(d.at, t, c, blocked, board.replica)) {
      chance += sealed / 4;
    }
  }
  return chance;
}

// The rule of drone_mask.h for drone `id` at `p`: blocked moves and cells a
// higher id holds are certain; the chances of the lower ids add up.
MoveRisk RiskOf(int id, Cell p, const std::array<bool, 8>& blocked, std::span<const Peer> peers,
                const Board& board) {
  MoveRisk risk{};
  for (int k = 0; k < kNumActions; ++k) {
    bool certain = blocked[size_t(k)];
    int chance = 0;  // a sum of chances stays below certain: only a sure drone is certain
    const Cell c = Moved(p, k);
    for (int e = 0; e < int(peers.size()) && !certain; ++e) {
      const Peer& q = peers[size_t(e)];
      if (e == id || !q.known) continue;
      if (e > id) certain = q.at == c;
      const int x = e < id ? Chance(q, c) : 0;
      certain = certain || x == kCertain;
      chance += x + (e < id && !certain ? SealChance(q, c, board) : 0);
    }
    risk[size_t(k)] = certain ? kCertainCrash : uint8_t(std::min(chance, kCertain - 1));
  }
  return risk;
}

// Where a drone with these risks may move: ShieldMove takes one of its least
// risky moves; none when every move crashes.
void Destinations(const MoveRisk& risk, Peer* q) {
  const uint8_t least = *std::min_element(risk.begin(), risk.end());
  q->dest = 0;
  if (least == kCertainCrash) return;
  for (int k = 0; k < kNumActions; ++k)
    if (risk[size_t(k)] == least) q->dest |= uint8_t(1u << k);
  q->sure = least == 0 && std::popcount(q->dest) == 1;
}

// Whether drone `id` (at peers[id].at, its choices peers[id].dest) leaves
// higher id h a safe move, as far as the drones up to `id` decide it.
bool LeavesSafeMove(int h, const std::array<bool, 8>& blocked, std::span<const Peer> peers,
                    const Board& board) {
  const MoveRisk r = RiskOf(h, peers[size_t(h)].at, blocked, peers, board);
  return std::find(r.begin(), r.end(), 0) != r.end();
}

// A drone with several least risky moves, near a higher id that none of them
// leaves a safe move (it would have to gamble), commits to the one that leaves
// the most such higher ids a safe move (first index on ties), overriding its
// policy: its risks then single that move out. Every drone computes this alike
// from what the swarm shares, so the higher ids know that move for sure. Only
// the drones up to this one are counted (later ones are not decided yet).
template <typename BlockedAt>
void Commit(int id, MoveRisk* risk, std::span<Peer> peers, const BlockedAt& blocked_at,
            const Board& board) {
  Peer& me = peers[size_t(id)];
  Destinations(*risk, &me);
  if (std::popcount(me.dest) < 2) return;
  const uint8_t choices = me.dest;
  const bool safe = *std::min_element(risk->begin(), risk->end()) == 0;
  std::array<int, kNumActions> helped{};
  bool pressed_any = false;
  for (int h = id + 1; h < int(peers.size()); ++h) {
    const Peer& q = peers[size_t(h)];
    if (!q.known || Chebyshev(q.at, me.at) > 2) continue;
    const auto blocked = blocked_at(q.at);
    me.dest = choices;
    me.sure = false;
    if (LeavesSafeMove(h, blocked, peers, board)) continue;
    pressed_any = true;
    for (int m = 0; m < kNumActions; ++m) {
      if (!(choices >> m & 1)) continue;
      me.dest = uint8_t(1u << m);
      me.sure = safe;
      helped[size_t(m)] += LeavesSafeMove(h, blocked, peers, board);
    }
  }
  me.dest = choices;  // the caller's Destinations sets the final choices
  me.sure = false;
  if (!pressed_any) return;
  int best = -1;
  for (int m = 0; m < kNumActions; ++m)
    if ((choices >> m & 1) && (best < 0 || helped[size_t(m)] > helped[size_t(best)])) best = m;
  if (helped[size_t(best)] == 0) return;
  for (int m = 0; m < kNumActions; ++m)
    if ((choices >> m & 1) && m != best) (*risk)[size_t(m)] = uint8_t((*risk)[size_t(m)] + 1);
}

// The peer-move rule of drone_mask.h: the lower ids' choices in ascending id,
// then this drone's risks, then the sensed drones the replica does not name.
MoveRisk PeerMoveRisks(const SensorReading& r, const MapReplica& replica, bool corridors) {
  const Board board{replica, corridors};
  const int self = replica.self(), n = replica.drones();
  std::array<Peer, MapReplica::kMaxDrones> peers;
  for (int e = 0; e < n; ++e) {
    Peer& q = peers[size_t(e)];
    q.known = e == self ? true : replica.PositionAt(e, r.step, &q.at);
    if (e == self) q.at = r.position;
  }
  const auto span = std::span<Peer>(peers.data(), size_t(n));
  auto blocked_at = [&](Cell c) {
    return nn::BlockedMoves([&](int k) { return replica.State(Moved(c, k)) == kObstacle ? 1.0 : 0.0; });
  };
  for (int e = 0; e < self; ++e) {
    Peer& q = peers[size_t(e)];
    // A lower id's choices depend on drones within 4 cells of it (its own
    // risks, and those of the higher ids it may commit for).
    if (!q.known || Chebyshev(q.at, r.position) > 4 * (self - e)) continue;
    MoveRisk risk = RiskOf(e, q.at, blocked_at(q.at), span, board);
    Commit(e, &risk, span, blocked_at, board);
    Destinations(risk, &q);
  }
  const auto blocked = nn::BlockedMoves([&](int k) { return double(r.obstacle[size_t(k)]); });
  MoveRisk risk = RiskOf(self, r.position, blocked, span, board);
  Commit(self, &risk, span, blocked_at, board);
  for (int k = 0; k < kNumActions; ++k) {
    const Cell u = Moved(r.position, k);
    bool named = false;
    for (int e = 0; e < n && !named; ++e) named = e != self && peers[size_t(e)].known && peers[size_t(e)].at == u;
    if (!r.drone[size_t(k)] || named) continue;
    // Unnamed: a higher id staying or a lower id moving; its cell and reach are possible.
    for (int m = 0; m < kNumActions; ++m) {
      uint8_t& x = risk[size_t(m)];
      if (x != kCertainCrash && Chebyshev(Moved(r.position, m), u) <= 1)
        x = uint8_t(std::min(kCertain - 1, x + kUnit));
    }
  }
  return risk;
}

}  // namespace

DroneMask DroneMaskOf(const proto::EnvConfig& env) {
  if (!env.mask_drone_cells()) return DroneMask::kOff;
  if (!env.mask_peer_moves()) return DroneMask::kSensed;
  return env.mask_seal_corridors() ? DroneMask::kPeerMovesCorridors : DroneMask::kPeerMoves;
}

MoveRisk MoveRisks(const SensorReading& r, const MapReplica& replica, DroneMask mode) {
  if (mode == DroneMask::kPeerMoves || mode == DroneMask::kPeerMovesCorridors)
    return PeerMoveRisks(r, replica, mode == DroneMask::kPeerMovesCorridors);
  MoveRisk risk{};
  const auto blocked = nn::BlockedMoves([&](int k) { return double(r.obstacle[size_t(k)]); });
  for (int k = 0; k < kNumActions; ++k) {
    const bool sensed = mode == DroneMask::kSensed && r.drone[size_t(k)];
    if (blocked[size_t(k)] || sensed) risk[size_t(k)] = kCertainCrash;
  }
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
