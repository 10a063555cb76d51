#include "world/starting_plans.h"

#include "common/map/wall_bits.h"

namespace uavloc {

void StartingPlans(const VecWorld& w, bool every_env, std::vector<bus::EnvPlan>* plans) {
  plans->clear();
  auto add = [&](int e) {
    bus::EnvPlan& p = plans->emplace_back();
    p.env = e;
    PackWalls(w.world(e).scenario().grid, &p.walls);
  };
  if (every_env) {
    for (int e = 0; e < w.envs(); ++e) add(e);
  } else {
    for (const EpisodeSummary& f : w.finished()) add(f.env);
  }
}

}  // namespace uavloc
