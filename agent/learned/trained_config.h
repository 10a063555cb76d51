// What a learned policy file says about the settings it was trained with
// (PolicyPb.config, written by every trainer) against the settings it is run
// with. A network is only right with the inputs it learned from: run
// swarm_both.pb without its joint plan inputs, or radio.pb with `belief`
// instead of `bayes` behind its belief inputs, and it still acts — wrongly,
// and silently. So `uavloc eval` / `render` take a model's own env when no
// --config is given, and refuse a config that changes what the drone is.
#pragma once

#include <string>
#include <vector>

#include "common/config_diff.h"
#include "common/proto/config.pb.h"

namespace uavloc {

struct TrainedEnvDiff {
  // What the drone is: the searcher behind its belief inputs, its masks,
  // whether it shares readings. A difference changes what the network sees
  // or how its moves are shielded. (Its input groups follow from the model's
  // input width, so the config's never differ from them.)
  std::vector<FieldDifference> drone;
  // The world it flies in: signal or radio model, targets, their speed, the
  // links, the time limit. A difference is an experiment (how does it fare
  // out of its training distribution?), not a mistake.
  std::vector<FieldDifference> world;
};

// Compares the env a model was trained with (first) with the one it is run
// with (second). Training-only fields (train_*, paper_switch_every, reward)
// are ignored: they shape learning, not acting; so are the input groups.
TrainedEnvDiff CompareTrainedEnv(const proto::EnvConfig& trained, const proto::EnvConfig& run);

}  // namespace uavloc
