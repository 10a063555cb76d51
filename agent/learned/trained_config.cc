#include "agent/learned/trained_config.h"

#include <set>

namespace uavloc {
namespace {

// env fields that decide what the drone is (see TrainedEnvDiff::drone). A new
// mask option or belief-input searcher setting belongs here.
const std::set<std::string>& DroneFields() {
  static const std::set<std::string> fields = {
      "env.input_searcher",  "env.input_searcher_joint", "env.mask_drone_cells",
      "env.mask_peer_moves", "env.mask_seal_corridors",  "env.share_readings",
  };
  return fields;
}

// Fields that do not change how a loaded model acts.
const std::set<std::string>& IgnoredFields() {
  static const std::set<std::string> fields = {
      "env.train_suite",
      "env.paper_switch_every",
      "env.train_min_rows",
      "env.train_max_rows",
      "env.train_min_cols",
      "env.train_max_cols",
      "env.train_layout_pool",
      "env.reward",
      // A loaded model's input groups follow from its input width
      // (InputGroupsOfWidth), whatever the config says: not a difference.
      "env.neighbour_inputs",
      "env.coverage_inputs",
      "env.belief_inputs",
      "env.joint_belief_inputs",
      "env.score_inputs",
      "env.crop_inputs",
  };
  return fields;
}

}  // namespace

TrainedEnvDiff CompareTrainedEnv(const proto::EnvConfig& trained, const proto::EnvConfig& run) {
  TrainedEnvDiff out;
  for (FieldDifference& d : DifferingFields(trained, run, "env", IgnoredFields())) {
    (DroneFields().count(d.path) ? out.drone : out.world).push_back(std::move(d));
  }
  return out;
}

}  // namespace uavloc
