// Occupancy grids, cells, the 8 moves and scenarios — the vocabulary every part
// of uavloc shares. Plain data; no I/O here (see map_io.h).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

namespace uavloc {

// A grid cell. row grows south, col grows east (N = row - 1).
struct Cell {
  int row = 0;
  int col = 0;
  friend bool operator==(const Cell&, const Cell&) = default;
};

// The 8 moves in action-index order: N, NE, E, SE, S, SW, W, NW.
inline constexpr int kNumActions = 8;
inline constexpr std::array<int, kNumActions> kMoveRow = {-1, -1, 0, 1, 1, 1, 0, -1};
inline constexpr std::array<int, kNumActions> kMoveCol = {0, 1, 1, 1, 0, -1, -1, -1};
inline constexpr std::array<const char*, kNumActions> kMoveName = {"N", "NE", "E", "SE",
                                                                   "S", "SW", "W", "NW"};
inline bool IsDiagonal(int action) { return action % 2 == 1; }
inline Cell Moved(Cell c, int action) { return {c.row + kMoveRow[action], c.col + kMoveCol[action]}; }
// Moves between two cells with nothing in the way (the 8 moves): Chebyshev.
inline int Chebyshev(Cell a, Cell b) { return std::max(std::abs(a.row - b.row), std::abs(a.col - b.col)); }

// Free/obstacle occupancy. Out of bounds counts as obstacle.
class Grid {
 public:
  Grid() = default;
  Grid(int rows, int cols) : rows_(rows), cols_(cols), obstacle_(size_t(rows) * cols, 0) {}

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int size() const { return rows_ * cols_; }
  bool InBounds(Cell c) const { return c.row >= 0 && c.row < rows_ && c.col >= 0 && c.col < cols_; }
  int Index(Cell c) const { return c.row * cols_ + c.col; }
  Cell CellAt(int index) const { return {index / cols_, index % cols_}; }
  bool IsObstacle(Cell c) const { return !InBounds(c) || obstacle_[Index(c)] != 0; }
  bool IsFree(Cell c) const { return !IsObstacle(c); }
  void SetObstacle(Cell c, bool v) { obstacle_[Index(c)] = v ? 1 : 0; }
  const std::vector<uint8_t>& raw() const { return obstacle_; }

  // True when moving from `from` by `action` crashes: the destination is an
  // obstacle / out of bounds, or the move is diagonal between two obstacle cells.
  bool MoveCrashes(Cell from, int action) const {
    Cell to = Moved(from, action);
    if (IsObstacle(to)) return true;
    if (!IsDiagonal(action)) return false;
    return IsObstacle({from.row + kMoveRow[action], from.col}) &&
           IsObstacle({from.row, from.col + kMoveCol[action]});
  }

 private:
  int rows_ = 0;
  int cols_ = 0;
  std::vector<uint8_t> obstacle_;  // row-major, 1 = obstacle
};

// A map plus a target cell and one start per drone. `layout` names the floor
// plan it was placed on (for per-layout breakdowns); `name` is unique in a suite.
struct Scenario {
  std::string name;
  std::string layout;
  Grid grid;
  Cell target;
  std::vector<Cell> starts;
  // More emitters on free cells, distinct from `target` and each other
  // (env.targets K uses target and the first K - 1; suite test-multi).
  std::vector<Cell> extra_targets;
};

}  // namespace uavloc
