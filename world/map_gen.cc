// Floor-plan generator and scenario placement; see map_gen.h for the contract.
#include "world/map_gen.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "common/sensing/signal.h"

namespace uavloc {

int UniformInt(std::mt19937_64& rng, int lo, int hi) {
  const uint64_t n = uint64_t(int64_t(hi) - lo) + 1;
  // Reject the lowest 2^64 mod n values so that x % n is exactly uniform.
  const uint64_t threshold = (0 - n) % n;
  uint64_t x;
  do x = rng();
  while (x < threshold);
  return int(int64_t(lo) + int64_t(x % n));
}

double Uniform01(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

uint64_t StreamSeed(uint64_t stream, uint64_t base, uint64_t index) {
  return SplitMix64(SplitMix64(stream ^ SplitMix64(base)) + index);
}

LayoutSpec MakeLayoutSpec(uint64_t stream, uint64_t base, int index, int min_rows, int max_rows,
                          int min_cols, int max_cols) {
  std::mt19937_64 rng(StreamSeed(stream, base, uint64_t(index)));
  LayoutSpec spec;
  spec.rows = UniformInt(rng, min_rows, max_rows);
  spec.cols = UniformInt(rng, min_cols, max_cols);
  spec.seed = rng();
  return spec;
}

LayoutSpec TrainLayoutSpec(const proto::EnvConfig& env, uint64_t seed, int index) {
  return MakeLayoutSpec(kTrainStream, seed, index, env.train_min_rows(), env.train_max_rows(),
                        env.train_min_cols(), env.train_max_cols());
}

namespace {

bool Chance(std::mt19937_64& rng, double p) { return Uniform01(rng) < p; }

// Euclidean distance > r, compared squared (std::hypot is slow in a per-cell scan).
bool FartherThan(Cell a, Cell b, double r) {
  const double dr = a.row - b.row, dc = a.col - b.col;
  return dr * dr + dc * dc > r * r;
}

// Free interior rectangle [r0, r1) x [c0, c1), bounded by walls.
struct Rect {
  int r0, c0, r1, c1;
};

// One generation attempt. Cells are addressed by Grid::Index.
class PlanBuilder {
 public:
  PlanBuilder(int rows, int cols, const FloorPlanOptions& o, std::mt19937_64& rng)
      : g_(rows, cols),
        o_(o),
        rng_(rng),
        corridor_(size_t(g_.size()), 0),
        protected_(size_t(g_.size()), 0) {}

  // Returns false if the doors did not connect every room (never expected:
  // the BSP room graph is connected, but the caller retries to be safe).
  bool Build(Grid* out) {
    Wall(true, 0, 0, g_.cols());  // the outer wall
    Wall(true, g_.rows() - 1, 0, g_.cols());
    Wall(false, 0, 0, g_.rows());
    Wall(false, g_.cols() - 1, 0, g_.rows());
    Split({1, 1, g_.rows() - 1, g_.cols() - 1});
    LabelRooms();
    CutDoors();
    if (!IsConnected(g_, &scratch_)) return false;
    AddClutter();
    *out = std::move(g_);
    return true;
  }

 private:
  // A wall along row `at` (horizontal) or column `at`, over [from, to) of the other axis.
  void Wall(bool horizontal, int at, int from, int to) {
    for (int x = from; x < to; ++x) g_.SetObstacle(horizontal ? Cell{at, x} : Cell{x, at}, true);
  }

  // Recursive binary space partitioning: cut the longer side, by a 1-cell wall
  // or by a corridor between two walls; both parts keep at least min_room cells.
  void Split(Rect r) {
    const int h = r.r1 - r.r0, w = r.c1 - r.c0;
    const bool horizontal = h > w || (h == w && Chance(rng_, 0.5));
    const int lo = horizontal ? r.r0 : r.c0, span = horizontal ? h : w;
    const int from = horizontal ? r.c0 : r.r0, to = horizontal ? r.c1 : r.r1;
    if (span < 2 * o_.min_room + 1) return;
    if (span <= o_.max_room && !Chance(rng_, o_.split_prob)) return;
    auto part = [&](int a, int b) {  // the sub-rectangle [a, b) along the cut axis
      return horizontal ? Rect{a, r.c0, b, r.c1} : Rect{r.r0, a, r.r1, b};
    };
    if (to - from >= o_.corridor_min_span && Chance(rng_, o_.corridor_prob)) {
      const int width = UniformInt(rng_, 2, 3);
      const int k_max = lo + span - width - 2 - o_.min_room;
      if (k_max >= lo + o_.min_room) {
        const int k = UniformInt(rng_, lo + o_.min_room, k_max);
        Wall(horizontal, k, from, to);
        Wall(horizontal, k + width + 1, from, to);
        for (int a = k + 1; a <= k + width; ++a) {
          for (int x = from; x < to; ++x) {
            corridor_[g_.Index(horizontal ? Cell{a, x} : Cell{x, a})] = 1;
          }
        }
        Split(part(lo, k));
        Split(part(k + width + 2, lo + span));
        return;
      }
    }
    const int k = UniformInt(rng_, lo + o_.min_room, lo + span - 1 - o_.min_room);
    Wall(horizontal, k, from, to);
    Split(part(lo, k));
    Split(part(k + 1, lo + span));
  }

  // Rooms = 4-connected free components (the BSP leaves).
  void LabelRooms() {
    room_.assign(size_t(g_.size()), -1);
    std::vector<int> stack;
    for (int i = 0; i < g_.size(); ++i) {
      if (g_.raw()[i] || room_[i] >= 0) continue;
      room_corridor_.push_back(corridor_[i]);
      room_[i] = rooms_;
      stack.push_back(i);
      while (!stack.empty()) {
        const Cell c = g_.CellAt(stack.back());
        stack.pop_back();
        for (int a = 0; a < kNumActions; a += 2) {
          const Cell n = Moved(c, a);
          if (g_.IsObstacle(n) || room_[g_.Index(n)] >= 0) continue;
          room_[g_.Index(n)] = rooms_;
          stack.push_back(g_.Index(n));
        }
      }
      ++rooms_;
    }
  }

  // The room on side `a` (an orthogonal action) of wall cell c, or -1.
  int RoomAt(Cell c, int a) const {
    const Cell n = Moved(c, a);
    return g_.IsObstacle(n) ? -1 : room_[g_.Index(n)];
  }

  void CutDoors() {
    // Door candidates: straight interior wall cells with different rooms on two
    // opposite sides, grouped by room pair (std::map: deterministic order).
    std::map<std::pair<int, int>, std::vector<int>> pairs;
    pair_of_.assign(size_t(g_.size()), -1);
    for (int r = 1; r + 1 < g_.rows(); ++r) {
      for (int c = 1; c + 1 < g_.cols(); ++c) {
        const Cell w{r, c};
        if (g_.IsFree(w)) continue;
        for (int a : {2, 0}) {  // E-W passage through a vertical wall, then N-S
          const int x = RoomAt(w, a), y = RoomAt(w, a + 4);
          if (x < 0 || y < 0 || x == y) continue;
          if (g_.IsFree(Moved(w, a + 2)) || g_.IsFree(Moved(w, (a + 6) % 8))) continue;
          pairs[{std::min(x, y), std::max(x, y)}].push_back(g_.Index(w));
        }
      }
    }
    std::vector<std::pair<int, int>> keys;
    for (auto& [key, cells] : pairs) {
      for (int i : cells) pair_of_[i] = int(keys.size());
      keys.push_back(key);
    }
    // Random order; a door is cut wherever it joins two unconnected parts
    // (Kruskal: a random spanning tree), and sometimes elsewhere (loops).
    std::vector<int> order(keys.size());
    std::iota(order.begin(), order.end(), 0);
    for (int i = int(order.size()) - 1; i > 0; --i)
      std::swap(order[i], order[UniformInt(rng_, 0, i)]);
    std::vector<int> parent(static_cast<size_t>(rooms_));
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (int e : order) {
      const auto [x, y] = keys[e];
      const bool corridor = room_corridor_[x] || room_corridor_[y];
      bool cut = find(x) != find(y);
      if (cut) parent[find(x)] = find(y);
      if (!cut) cut = Chance(rng_, corridor ? o_.corridor_door_prob : o_.extra_door_prob);
      if (cut) OpenDoor(pairs[keys[e]], e);
    }
  }

  // Opens 1–2 consecutive candidate cells of one pair (an open-plan gap: 3–6;
  // a merge: all of them, the candidates of a pair being one straight run).
  void OpenDoor(const std::vector<int>& cells, int pair) {
    int start = cells[UniformInt(rng_, 0, int(cells.size()) - 1)];
    int width = Chance(rng_, o_.wide_door_prob) ? 2 : 1;
    if (Chance(rng_, o_.open_wall_prob)) width = UniformInt(rng_, 3, 6);
    if (Chance(rng_, o_.merge_prob)) {  // open plan: the whole shared wall goes
      start = cells.front();
      width = int(cells.size());
    }
    const Cell c0 = g_.CellAt(start);
    // Along the wall: a vertical wall (free E and W) runs N-S.
    const bool runs_ns = g_.IsFree(Moved(c0, 2)) && g_.IsFree(Moved(c0, 6));
    const int step = runs_ns ? g_.cols() : 1;
    for (int k = 0, i = start; k < width; ++k, i += step) {
      if (i >= g_.size() || pair_of_[i] != pair || g_.raw()[i] == 0) break;
      g_.SetObstacle(g_.CellAt(i), false);
      const Cell d = g_.CellAt(i);
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const Cell n{d.row + dr, d.col + dc};
          if (g_.InBounds(n)) protected_[g_.Index(n)] = 1;
        }
      }
    }
  }

  // Furniture: 1x1 .. 2x3 blocks inside one (non-corridor) room, away from
  // doorways; a block that would disconnect the free region is taken back.
  void AddClutter() {
    const auto& raw = g_.raw();
    const int free_cells = int(std::count(raw.begin(), raw.end(), uint8_t{0}));
    const int goal = int(o_.clutter_fraction * free_cells);
    int placed = 0;
    for (int attempt = 0; placed < goal && attempt < 20 * goal; ++attempt) {
      int bh = UniformInt(rng_, 1, 2), bw = UniformInt(rng_, 1, 3);
      if (Chance(rng_, 0.5)) std::swap(bh, bw);
      const int r0 = UniformInt(rng_, 1, g_.rows() - 1 - bh);
      const int c0 = UniformInt(rng_, 1, g_.cols() - 1 - bw);
      const int room = room_[g_.Index({r0, c0})];
      bool ok = room >= 0 && !room_corridor_[room];
      for (int r = r0; ok && r < r0 + bh; ++r) {
        for (int c = c0; ok && c < c0 + bw; ++c) {
          const int i = g_.Index({r, c});
          ok = raw[i] == 0 && room_[i] == room && !protected_[i];
        }
      }
      if (!ok) continue;
      for (int r = r0; r < r0 + bh; ++r) Wall(true, r, c0, c0 + bw);
      if (IsConnected(g_, &scratch_)) {
        placed += bh * bw;
        continue;
      }
      for (int r = r0; r < r0 + bh; ++r) {
        for (int c = c0; c < c0 + bw; ++c) g_.SetObstacle({r, c}, false);
      }
    }
  }

  Grid g_;
  const FloorPlanOptions& o_;
  std::mt19937_64& rng_;
  std::vector<uint8_t> corridor_;       // per cell: inside a corridor
  std::vector<uint8_t> protected_;      // per cell: a doorway or next to one (no clutter)
  std::vector<int> room_;               // per cell: room id, -1 for obstacles
  std::vector<uint8_t> room_corridor_;  // per room: is a corridor
  std::vector<int> pair_of_;            // per wall cell: door-candidate pair id, -1 none
  int rooms_ = 0;
  BfsScratch scratch_;
};

}  // namespace

Grid GenerateFloorPlan(int rows, int cols, uint64_t seed) {
  return GenerateFloorPlan(rows, cols, seed, FloorPlanOptions{});
}

Grid GenerateFloorPlan(int rows, int cols, uint64_t seed, const FloorPlanOptions& options) {
  if (rows < 8 || cols < 8 || rows > 1024 || cols > 1024) {
    throw std::invalid_argument("GenerateFloorPlan: size " + std::to_string(rows) + "x" +
                                std::to_string(cols) + " out of range (8..1024 each)");
  }
  if (options.min_room < 2 || options.max_room < 2 * options.min_room) {
    throw std::invalid_argument("GenerateFloorPlan: min_room " + std::to_string(options.min_room) +
                                ", max_room " + std::to_string(options.max_room) +
                                " (need min_room >= 2 and max_room >= 2 * min_room)");
  }
  std::mt19937_64 rng(seed);
  Grid grid;
  for (int attempt = 0; attempt < 16; ++attempt) {
    if (PlanBuilder(rows, cols, options, rng).Build(&grid)) return grid;
  }
  throw std::logic_error("GenerateFloorPlan: no connected plan for seed " + std::to_string(seed));
}

// ---------------------------------------------------------------- placements

bool AddStartsNear(int drones, std::mt19937_64& rng, Scenario* s, const PlacementOptions& options,
                   BfsScratch* scratch) {
  const int need = drones - int(s->starts.size());
  if (need <= 0) return true;
  if (s->starts.empty()) return false;
  const Grid& g = s->grid;
  // Valid cells in BFS order (nondecreasing moves from drone 0), compacted to
  // the front of the queue buffer; the radius is the smallest >= cluster_radius
  // that has enough. The search is bounded and widened only when needed.
  auto& q = scratch->queue;
  int valid = 0;
  for (int depth = std::max(1, options.cluster_radius) + 2, last = -1;; depth *= 2) {
    const int reached =
        BfsDistancesWithin(g, std::span<const Cell>(s->starts.data(), 1), depth, scratch);
    valid = 0;
    int radius = options.cluster_radius;
    for (int k = 0; k < reached; ++k) {
      const int i = q[k], d = scratch->dist[i];
      if (valid >= need && d > radius) break;
      const Cell c = g.CellAt(i);
      if (d < 1 || !FartherThan(c, s->target, options.min_start_distance)) continue;
      if (std::find(s->starts.begin(), s->starts.end(), c) != s->starts.end()) continue;
      q[valid++] = i;
      if (valid == need) radius = std::max(radius, d);
    }
    if (valid >= need || reached == last) break;  // enough, or the region is exhausted
    last = reached;
  }
  if (valid < need) return false;
  for (int k = 0; k < need; ++k) {  // partial Fisher–Yates over the candidates
    std::swap(q[k], q[UniformInt(rng, k, valid - 1)]);
    s->starts.push_back(g.CellAt(q[k]));
  }
  return true;
}

bool PlaceScenario(const Grid& grid, int drones, std::mt19937_64& rng, Scenario* scenario) {
  BfsScratch scratch;
  return PlaceScenario(grid, drones, rng, scenario, PlacementOptions{}, &scratch);
}

bool PlaceScenario(const Grid& grid, int drones, std::mt19937_64& rng, Scenario* s,
                   const PlacementOptions& options, BfsScratch* scratch) {
  if (drones < 1) return false;
  if (&s->grid != &grid) s->grid = grid;
  const Grid& g = s->grid;
  const auto& raw = g.raw();
  if (std::count(raw.begin(), raw.end(), uint8_t{0}) == 0) return false;
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    Cell target;
    do target = {UniformInt(rng, 0, g.rows() - 1), UniformInt(rng, 0, g.cols() - 1)};
    while (g.IsObstacle(target));  // rejection sampling: uniform over free cells
    BfsDistances(g, std::span<const Cell>(&target, 1), scratch);
    auto ok = [&](int i) {
      return scratch->dist[i] > 0 && FartherThan(g.CellAt(i), target, options.min_start_distance);
    };
    int count = 0;
    for (int i = 0; i < g.size(); ++i) count += ok(i);
    if (count == 0) continue;
    int pick = UniformInt(rng, 0, count - 1);
    int first = 0;
    while (!ok(first) || pick-- > 0) ++first;
    s->target = target;
    s->starts.assign(1, g.CellAt(first));
    if (AddStartsNear(drones, rng, s, options, scratch)) return true;
  }
  return false;
}

bool AddExtraTargets(int count, std::mt19937_64& rng, Scenario* s, const PlacementOptions& options,
                     BfsScratch* scratch) {
  const Grid& g = s->grid;
  while (int(s->extra_targets.size()) < count) {
    BfsDistances(g, std::span<const Cell>(&s->target, 1), scratch);
    auto ok = [&](int i) {
      const Cell c = g.CellAt(i);
      if (scratch->dist[i] <= 0 || !FartherThan(c, s->target, options.min_start_distance))
        return false;
      for (Cell t : s->extra_targets)
        if (!FartherThan(c, t, options.min_start_distance)) return false;
      for (Cell st : s->starts)
        if (!FartherThan(c, st, options.min_start_distance)) return false;
      return true;
    };
    int valid = 0;
    for (int i = 0; i < g.size(); ++i) valid += ok(i);
    if (valid == 0) return false;
    int pick = UniformInt(rng, 0, valid - 1), cell = 0;
    while (!ok(cell) || pick-- > 0) ++cell;
    s->extra_targets.push_back(g.CellAt(cell));
  }
  return true;
}

}  // namespace uavloc
