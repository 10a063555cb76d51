// Loading experiment configs: a text-format proto::Config file plus
// `--set a.b=value` overrides, then range validation. Every error names the
// file, line and field and the allowed values (std::invalid_argument).
#pragma once

#include <string>
#include <vector>

#include "common/proto/config.pb.h"

namespace uavloc {

// Largest topology.drones_per_world ValidateConfig accepts. The replica and the
// wire allow 255 (MapReplica::kMaxDrones); 32 is as far as the swarm has been
// evaluated (docs/swarm-scaling.md). Every per-drone buffer is sized at run time.
inline constexpr int kMaxDronesPerWorld = 32;
inline constexpr int kMaxTargets = 8;  // env.targets

// Parses `path` (empty = all defaults), applies `overrides` ("a.b=value", in
// order), validates. Throws std::invalid_argument.
proto::Config LoadConfig(const std::string& path, const std::vector<std::string>& overrides = {});
// Applies one "a.b=value" override (no validation).
void ApplyOverride(proto::Config* config, const std::string& assignment);
// Throws std::invalid_argument naming `source` and the field when out of range.
void ValidateConfig(const proto::Config& config, const std::string& source);
// Same, pointing at the line of `text` (the file's contents) that sets the field.
void ValidateConfigText(const proto::Config& config, const std::string& source,
                        const std::string& text);
// Text format of the fully resolved config (defaults made explicit).
std::string ResolvedConfigText(const proto::Config& config);
// Helpers for the derived values.
bool NeighbourInputs(const proto::Config& config);  // drones > 1 or env.neighbour_inputs
// An imitation teacher that plans in the true building (learner.imitation_teacher
// with env.rollout.diagnostic_true_walls): in-process training only.
bool PrivilegedTeacher(const proto::Config& config);

}  // namespace uavloc
