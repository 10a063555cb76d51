// Which model, with which config: the front end's side of the model shelf
// (deploy/models/README.md). Two things live here, shared by `uavloc eval`
// and `uavloc render`:
//  - deploy/models/index.tsv, the one list of what to use: per task (`paper`
//    = DESIGN's signal, `radio`, `multi`, `moving`, ...) and swarm size, the
//    recommended config and model; `--policy best [--task T]` reads it, and so
//    do deploy/run.sh and the README's tables;
//  - the config a run of learned policies gets: without --config the model's
//    own training env (PolicyPb.config), with --config a check that it keeps
//    what the drone is (agent/learned/trained_config.h).
#pragma once

#include <string>
#include <vector>

#include "common/proto/config.pb.h"

namespace uavloc::cli {

struct IndexRow {
  std::string task;
  int drones = 0;
  std::string config, model;  // paths relative to the repository root
};

// The repository root the index's paths are relative to: UAVLOC_DATA_DIR if
// set, else the folder above the running binary's (build/uavloc), else the
// source tree the binary was built from. Throws naming what it tried.
std::string DataRoot();
// Parses an index file (header `task drones config model`, tab-separated).
// Throws std::invalid_argument naming file:line and the expected columns.
std::vector<IndexRow> ReadModelIndex(const std::string& path);
// The row for (task, drones), paths made absolute under DataRoot(). Throws
// listing the tasks and sizes the index has.
IndexRow FindBestModel(const std::string& task, int drones);

// The config `uavloc eval` runs with. `policy_files`: the learned policies
// among --policy (files, not baseline names). Without --config
// (`config_path` empty) the first model's training env and swarm size are the
// defaults, every other model must have been trained for the same env, and
// `sets` apply on top. With --config, a model trained with other drone
// settings (the searcher behind its belief inputs, masks, shared readings) is refused
// unless `force`; every difference of the world is noted on stderr.
proto::Config ResolveEvalConfig(const std::string& config_path,
                                const std::vector<std::string>& sets,
                                const std::vector<std::string>& policy_files, bool force);

}  // namespace uavloc::cli
