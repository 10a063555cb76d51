// The training scenario sources (world/scenario_source.h).
//
// TRAIN: a pool of env.train_layout_pool() generated floor plans. Layout i is
// TrainLayoutSpec(env, seed, i) — the train seed stream, disjoint from the test
// suites' — and is generated on first use, so start-up costs nothing and a
// reset costs one placement (two BFS passes) plus, the first time a layout is
// drawn, one generation (~1–5 ms at 64x64). Each reset draws a layout and a
// fresh placement from the env's rng.
//
// PAPER_TRAIN: the authors' 72 maps, in natural file order. Env e starts at map
// e (mod 72), so a batch of envs covers many maps at once, and moves to the
// next map every env.paper_switch_every resets, as the authors' trainer does
// for its single env. A map's own '+' starts are used (row-major, first N); a
// map with fewer starts than drones gets extra starts near its first one
// (PlaceScenario's rule: the swarm is launched from one entry point).
//
// Not thread-safe: one source serves one VecWorld.
#include "world/scenario_source.h"

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/map/shortest_path.h"
#include "world/map_gen.h"
#include "world/suites.h"

namespace uavloc {
namespace {

// Two scenario slots per env, taken in turn by Next (the contract's "until
// the second-next call"); unique_ptr keeps references stable as envs are added.
class EnvSlots {
 public:
  Scenario& Next(int env_id) {
    if (env_id < 0) throw std::invalid_argument("ScenarioSource: env_id " + std::to_string(env_id));
    while (int(turn_.size()) <= env_id) {
      slots_.push_back(std::make_unique<Scenario>());
      slots_.push_back(std::make_unique<Scenario>());
      turn_.push_back(0);
    }
    uint8_t& turn = turn_[size_t(env_id)];
    turn ^= 1;
    return *slots_[2 * size_t(env_id) + turn];
  }

 private:
  std::vector<std::unique_ptr<Scenario>> slots_;
  std::vector<uint8_t> turn_;
};

class GeneratedSource : public ScenarioSource {
 public:
  GeneratedSource(const proto::EnvConfig& env, uint64_t seed)
      : env_(env), seed_(seed), pool_(size_t(std::max(1, env.train_layout_pool()))) {
    names_.reserve(pool_.size());
    for (size_t i = 0; i < pool_.size(); ++i) names_.push_back("train_L" + std::to_string(i));
  }

  const Scenario& Next(int env_id, int drones, std::mt19937_64& rng) override {
    Scenario& s = slots_.Next(env_id);
    for (int attempt = 0; attempt < 16; ++attempt) {
      const int i = UniformInt(rng, 0, int(pool_.size()) - 1);
      if (!pool_[size_t(i)]) {
        const LayoutSpec spec = TrainLayoutSpec(env_, seed_, i);
        pool_[size_t(i)] =
            std::make_unique<Grid>(GenerateFloorPlan(spec.rows, spec.cols, spec.seed));
      }
      s.extra_targets.clear();
      if (PlaceScenario(*pool_[size_t(i)], drones, rng, &s, PlacementOptions{}, &scratch_) &&
          AddExtraTargets(env_.targets() - 1, rng, &s, PlacementOptions{}, &scratch_)) {
        s.layout = names_[size_t(i)];
        s.name = names_[size_t(i)];
        return s;
      }
    }
    throw std::runtime_error("train source: no placement for " + std::to_string(drones) +
                             " drones on 16 layouts (train maps too small?)");
  }

 private:
  proto::EnvConfig env_;
  uint64_t seed_;
  std::vector<std::unique_ptr<Grid>> pool_;  // null until first drawn
  std::vector<std::string> names_;
  EnvSlots slots_;
  BfsScratch scratch_;
};

class PaperSource : public ScenarioSource {
 public:
  explicit PaperSource(const proto::EnvConfig& env)
      : switch_every_(std::max(1, env.paper_switch_every())),
        targets_(env.targets()),
        maps_(LoadSuite("paper-train")) {}

  const Scenario& Next(int env_id, int drones, std::mt19937_64& rng) override {
    Scenario& slot = slots_.Next(env_id);
    if (int(resets_.size()) <= env_id) resets_.resize(size_t(env_id) + 1, 0);
    const int64_t r = resets_[size_t(env_id)]++;
    const Scenario& map = maps_[size_t((env_id + r / switch_every_) % int64_t(maps_.size()))];
    if (int(map.starts.size()) >= drones && int(map.extra_targets.size()) >= targets_ - 1) {
      return map;
    }
    slot = map;  // copy-assignment reuses the slot's buffers
    if (!AddStartsNear(drones, rng, &slot, PlacementOptions{}, &scratch_)) {
      throw std::runtime_error("paper-train map '" + map.name + "': cannot add starts for " +
                               std::to_string(drones) + " drones near its first start");
    }
    if (!AddExtraTargets(targets_ - 1, rng, &slot, PlacementOptions{}, &scratch_)) {
      throw std::runtime_error("paper-train map '" + map.name + "': no room for " +
                               std::to_string(targets_) + " targets (env.targets) " +
                               "apart from each other and the starts");
    }
    return slot;
  }

 private:
  int64_t switch_every_;
  int targets_;
  std::vector<Scenario> maps_;
  std::vector<int64_t> resets_;
  EnvSlots slots_;
  BfsScratch scratch_;
};

}  // namespace

std::unique_ptr<ScenarioSource> MakeTrainSource(const proto::EnvConfig& env, uint64_t seed) {
  switch (env.train_suite()) {
    case proto::TRAIN:
      return std::make_unique<GeneratedSource>(env, seed);
    case proto::PAPER_TRAIN:
      return std::make_unique<PaperSource>(env);
    default:
      throw std::invalid_argument("env.train_suite: " + proto::MapSuite_Name(env.train_suite()) +
                                  " cannot be trained on; expected TRAIN or PAPER_TRAIN");
  }
}

}  // namespace uavloc
