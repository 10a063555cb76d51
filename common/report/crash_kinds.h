// Why the drones of an episode crashed, one count per kind (docs/swarm-
// scaling.md, "Why drones still crash"). The World classifies every crash as
// exactly one kind when it resolves the moves in ascending drone id
// (DESIGN §2), so the kinds sum to World::crashes().
#pragma once

#include <cstdint>

namespace uavloc {

struct CrashKinds {
  // Into an obstacle, off the map, diagonally between two obstacles, or an
  // invalid action value.
  int64_t obstacle = 0;
  // Into a cell a lower-id drone entered earlier in the same step.
  int64_t entered = 0;
  // Of `entered`: that drone was not adjacent before the step, so the
  // crashing drone's obstacle sensor had not seen it (SensorReading::drone).
  int64_t entered_unseen = 0;
  // Into the cell of a drone that had not moved yet (a higher id): the
  // obstacle sensor showed it there before the step.
  int64_t held = 0;

  int64_t drone() const { return entered + held; }  // drone-drone crashes
  int64_t total() const { return obstacle + drone(); }
  CrashKinds& operator+=(const CrashKinds& o) {
    obstacle += o.obstacle;
    entered += o.entered;
    entered_unseen += o.entered_unseen;
    held += o.held;
    return *this;
  }
};

}  // namespace uavloc
