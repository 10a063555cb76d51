// Breadth-first search over the 8 moves with Grid::MoveCrashes as the edge rule.
#include "common/map/shortest_path.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "common/sensing/signal.h"

namespace uavloc {
namespace {

// Seeds the queue with the free sources, then expands cells closer than
// `max_dist`. When `goal` is given, stops at the first dequeued cell with
// goal[index] != 0 and returns its distance (-1 if none is reached); otherwise
// returns the number of reached cells.
int Search(const Grid& grid, std::span<const Cell> sources, BfsScratch* s,
           const std::vector<uint8_t>* goal, int max_dist = std::numeric_limits<int>::max()) {
  s->dist.assign(size_t(grid.size()), -1);
  s->queue.resize(size_t(grid.size()));
  size_t head = 0, tail = 0;
  for (Cell c : sources) {
    if (grid.IsObstacle(c)) continue;
    const int i = grid.Index(c);
    if (s->dist[i] >= 0) continue;
    s->dist[i] = 0;
    s->queue[tail++] = i;
  }
  const uint8_t* obstacle = grid.raw().data();
  const int rows = grid.rows(), cols = grid.cols();
  while (head < tail) {
    const int i = s->queue[head++];
    if (goal && (*goal)[i]) return s->dist[i];
    if (s->dist[i] >= max_dist) continue;
    const int r = i / cols, c = i % cols;
    // Obstacle flags of the 8 neighbours in action order (off the map = obstacle);
    // then the Grid::MoveCrashes rule: a diagonal a is blocked by its own cell or
    // by both orthogonal cells a - 1 and a + 1 (NE: N and E, ...).
    bool blocked[kNumActions];
    for (int a = 0; a < kNumActions; ++a) {
      const int nr = r + kMoveRow[a], nc = c + kMoveCol[a];
      blocked[a] = nr < 0 || nr >= rows || nc < 0 || nc >= cols || obstacle[nr * cols + nc];
    }
    for (int a = 0; a < kNumActions; ++a) {
      if (blocked[a]) continue;
      if (IsDiagonal(a) && blocked[a - 1] && blocked[(a + 1) % kNumActions]) continue;
      const int j = i + kMoveRow[a] * cols + kMoveCol[a];
      if (s->dist[j] >= 0) continue;
      s->dist[j] = s->dist[i] + 1;
      s->queue[tail++] = j;
    }
  }
  return goal ? -1 : int(tail);
}

// Calls fn(index) for each free cell that localizes `target`, in index order.
// Only the box of half-width max(near_range, los_range) can contain such cells.
template <typename Fn>
void ForEachLocalizing(const Grid& grid, Cell target, const proto::DetectionConfig& det, Fn fn) {
  const int reach = int(std::ceil(std::max(det.near_range(), det.los_range())));
  const int r1 = std::min(grid.rows() - 1, target.row + reach);
  const int c1 = std::min(grid.cols() - 1, target.col + reach);
  for (int r = std::max(0, target.row - reach); r <= r1; ++r) {
    for (int c = std::max(0, target.col - reach); c <= c1; ++c) {
      const Cell cell{r, c};
      if (grid.IsFree(cell) && Localizes(grid, cell, target, det)) fn(grid.Index(cell));
    }
  }
}

}  // namespace

std::vector<int> BfsDistances(const Grid& grid, Cell from) {
  return BfsDistances(grid, std::span<const Cell>(&from, 1));
}

std::vector<int> BfsDistances(const Grid& grid, std::span<const Cell> sources) {
  BfsScratch s;
  BfsDistances(grid, sources, &s);
  return std::move(s.dist);
}

int BfsDistances(const Grid& grid, std::span<const Cell> sources, BfsScratch* scratch) {
  return Search(grid, sources, scratch, nullptr);
}

int BfsDistancesWithin(const Grid& grid, std::span<const Cell> sources, int max_dist,
                       BfsScratch* scratch) {
  return Search(grid, sources, scratch, nullptr, max_dist);
}

int ReachableCount(const Grid& grid, Cell from, BfsScratch* scratch) {
  return Search(grid, std::span<const Cell>(&from, 1), scratch, nullptr);
}

bool IsConnected(const Grid& grid, BfsScratch* scratch) {
  const auto& raw = grid.raw();
  const int free_cells = int(std::count(raw.begin(), raw.end(), uint8_t{0}));
  if (free_cells == 0) return false;
  const int first = int(std::find(raw.begin(), raw.end(), uint8_t{0}) - raw.begin());
  return ReachableCount(grid, grid.CellAt(first), scratch) == free_cells;
}

void LocalizingCells(const Grid& grid, Cell target, const proto::DetectionConfig& detection,
                     std::vector<int>* out) {
  out->clear();
  ForEachLocalizing(grid, target, detection, [out](int i) { out->push_back(i); });
}

std::vector<int> LocalizingCells(const Grid& grid, Cell target,
                                 const proto::DetectionConfig& detection) {
  std::vector<int> out;
  LocalizingCells(grid, target, detection, &out);
  return out;
}

int OracleSteps(const Scenario& scenario, int drones, const proto::DetectionConfig& detection) {
  BfsScratch s;
  return OracleSteps(scenario, drones, detection, &s);
}

int OracleSteps(const Scenario& scenario, int drones, const proto::DetectionConfig& detection,
                BfsScratch* scratch) {
  if (drones < 1 || size_t(drones) > scenario.starts.size()) {
    throw std::invalid_argument("OracleSteps: scenario '" + scenario.name + "' has " +
                                std::to_string(scenario.starts.size()) + " starts, " +
                                std::to_string(drones) + " drones requested (allowed 1.." +
                                std::to_string(scenario.starts.size()) + ")");
  }
  const Grid& grid = scenario.grid;
  // The goal set is marked in a per-cell mask so the search stops at the first
  // localizing cell it dequeues (BFS order = fewest moves).
  scratch->mark.assign(size_t(grid.size()), 0);
  ForEachLocalizing(grid, scenario.target, detection, [scratch](int i) { scratch->mark[i] = 1; });
  return Search(grid, std::span<const Cell>(scenario.starts.data(), size_t(drones)), scratch,
                &scratch->mark);
}

}  // namespace uavloc
