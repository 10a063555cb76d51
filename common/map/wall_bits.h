// A building's walls as bits, for the wire (EnvPlan.walls in idl/uavloc.idl):
// bit i of octet i / 8, least significant first, is cell i in row-major order.
// A 96 x 96 plan is 1,152 octets.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/grid.h"

namespace uavloc {

inline size_t WallBytes(int rows, int cols) { return (size_t(rows) * size_t(cols) + 7) / 8; }

inline void PackWalls(const Grid& g, std::vector<uint8_t>* bits) {
  bits->assign(WallBytes(g.rows(), g.cols()), 0);
  for (int i = 0; i < g.size(); ++i)
    if (g.raw()[size_t(i)]) (*bits)[size_t(i) / 8] |= uint8_t(1u << (i % 8));
}

// False (and `g` untouched) when `bits` has not the size of a rows x cols plan.
inline bool UnpackWalls(int rows, int cols, std::span<const uint8_t> bits, Grid* g) {
  if (rows < 1 || cols < 1 || bits.size() != WallBytes(rows, cols)) return false;
  *g = Grid(rows, cols);
  for (int i = 0; i < g->size(); ++i)
    if (bits[size_t(i) / 8] >> (i % 8) & 1u) g->SetObstacle(g->CellAt(i), true);
  return true;
}

}  // namespace uavloc
