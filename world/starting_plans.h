// env.floor_plan: the walls the world sends with an episode's first reading
// (ObservationMsg::plan, idl/uavloc.idl), for the world node and the tests
// that play it.
#pragma once

#include <vector>

#include "common/bus/messages.h"
#include "world/vec_world.h"

namespace uavloc {

// The walls of each env of `w` starting an episode: every env when
// `every_env` (tick 0), else those w.finished() reset. Ascending env.
void StartingPlans(const VecWorld& w, bool every_env, std::vector<bus::EnvPlan>* plans);

}  // namespace uavloc
