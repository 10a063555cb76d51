// Scenes shared by the DroneView tests (drone_view_test.cc,
// joint_belief_inputs_test.cc).
#pragma once

#include "common/map/map_io.h"
#include "common/proto/config.pb.h"
#include "world/world.h"

namespace uavloc {

// A 12 x 16 floor with two walls, the target in the far corner.
inline Scenario TwoRooms() {
  Scenario s;
  s.name = s.layout = "two_rooms";
  s.grid = ParseLayoutRows({"................",
                            "................",
                            "......#.........",
                            "......#.........",
                            "......#.........",
                            "......#.........",
                            "......#...######",
                            "......#.........",
                            "................",
                            "................",
                            "................",
                            "................"},
                           "two_rooms");
  s.target = {10, 14};
  s.starts = {{1, 1}};
  return s;
}

inline proto::EnvConfig BeliefInputsEnv() {
  proto::EnvConfig env;
  env.set_coverage_inputs(true);
  env.set_belief_inputs(true);
  return env;
}

}  // namespace uavloc
