// Shortest paths under the drone move rules (DESIGN §2): 8 moves, a move into an
// obstacle / out of the map / diagonally between two obstacle cells crashes
// (Grid::MoveCrashes), every legal move costs 1. The move graph is undirected
// (a squeeze blocks both directions), so distances from a set of sources equal
// distances to it. Used for the `oracle` metric (fewest moves from the nearest
// start to a cell that localizes the target) and to validate placements.
//
// Allocation: the plain overloads allocate their result; the overloads taking
// a BfsScratch reuse its buffers, so a caller that runs many searches on maps
// of bounded size (placement, evaluation) allocates only on the first call.
// All functions are pure and thread-safe on distinct scratch objects.
#pragma once

#include <span>
#include <vector>

#include "common/grid.h"
#include "common/proto/config.pb.h"

namespace uavloc {

// Reusable buffers of one breadth-first search.
struct BfsScratch {
  std::vector<int> dist;      // per cell index: moves from the nearest source, -1 unreachable
  std::vector<int> queue;     // cell indices in visiting order
  std::vector<uint8_t> mark;  // per cell index, used by OracleSteps (localizing cells)
};

// Moves from `from` to every cell (indexed by Grid::Index); -1 for obstacles and
// unreachable cells; -1 everywhere if `from` is an obstacle.
std::vector<int> BfsDistances(const Grid& grid, Cell from);
// Multi-source: moves from the nearest of `sources` (obstacle sources are skipped).
std::vector<int> BfsDistances(const Grid& grid, std::span<const Cell> sources);
// As above into scratch->dist (resized to grid.size()); returns the number of
// reachable cells (sources included).
int BfsDistances(const Grid& grid, std::span<const Cell> sources, BfsScratch* scratch);
// Bounded: only cells at most `max_dist` moves away get a distance (the rest
// -1); returns their number. scratch->queue[0, n) lists them in BFS order.
int BfsDistancesWithin(const Grid& grid, std::span<const Cell> sources, int max_dist,
                       BfsScratch* scratch);

// Number of free cells reachable from `from` by legal moves (the size of its
// connected free region). Under the move rules this equals 4-connectivity.
int ReachableCount(const Grid& grid, Cell from, BfsScratch* scratch);
// True when the free cells form exactly one connected region (and there is one).
bool IsConnected(const Grid& grid, BfsScratch* scratch);

// Indices of the free cells from which a drone localizes `target`
// (common/sensing/signal.h Localizes), in increasing index order. Only the box of
// half-width los_range around the target is scanned.
std::vector<int> LocalizingCells(const Grid& grid, Cell target,
                                 const proto::DetectionConfig& detection);
void LocalizingCells(const Grid& grid, Cell target, const proto::DetectionConfig& detection,
                     std::vector<int>* out);

// Fewest moves from the nearest of the first `drones` starts to any cell that
// localizes the target; 0 if a start already localizes it; -1 if no localizing
// cell is reachable. Throws std::invalid_argument if the scenario has fewer
// than `drones` starts or drones < 1.
int OracleSteps(const Scenario& scenario, int drones, const proto::DetectionConfig& detection);
int OracleSteps(const Scenario& scenario, int drones, const proto::DetectionConfig& detection,
                BfsScratch* scratch);

}  // namespace uavloc
