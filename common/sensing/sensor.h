// What the world tells one drone after each step: its sensor readings and events.
// This is everything an agent learns about the ground truth (DESIGN §1); the
// agent builds observations and rewards from it plus its map replica.
#pragma once

#include <array>
#include <cstdint>

#include "common/grid.h"

namespace uavloc {

// Quadrant order of the neighbour flags: NE, NW, SW, SE (DESIGN §2).
inline constexpr int kNumQuadrants = 4;

struct SensorReading {
  Cell position;                           // drone's cell after the step (odometry)
  std::array<uint8_t, kNumActions> obstacle{};  // 1 = obstacle/border in that direction
  float signal = 0.f;                      // strength in [0, 1]
  std::array<uint8_t, kNumQuadrants> neighbour{};  // another active drone within 4 cells
  // 1 = another active drone holds the adjacent cell in that direction (action
  // order), as the obstacle sensor sees it after the step. Not an observation
  // input; env.mask_drone_cells masks with it.
  std::array<uint8_t, kNumActions> drone{};
  bool active = true;      // still flying after this step
  bool crashed = false;    // crashed during this step (active is then false)
  bool localized = false;  // this drone has the target in detection range
  bool success = false;    // the swarm localized the target this step (episode ends)
  bool truncated = false;  // time limit reached this step (episode ends, not terminal)
  bool done = false;       // episode over: success, no drone flying, or truncated
  int32_t step = 0;        // steps taken in this episode (0 right after reset)
  int64_t episode = 0;     // episode id within its env, increments on reset
  int32_t map_rows = 0;    // size of the building plan (known a priori; sizes the replica)
  int32_t map_cols = 0;
  // env.links: bit p = this drone hears drone p's MapDelta of this step (the
  // world emulates the radios; common/sensing/links.h). 0 with env.links off,
  // when every delta reaches every peer. Never this drone's own bit.
  uint32_t heard = 0;
};

}  // namespace uavloc
