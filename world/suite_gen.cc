// The generator of the checked-in map suites (world/suites.h "generation"):
// their specs, the scenarios of a spec, the header of a generated file, and
// the names the suites go by.
#include <algorithm>
#include <random>
#include <set>
#include <stdexcept>

#include "common/map/shortest_path.h"
#include "common/map/suite_io.h"
#include "world/map_gen.h"
#include "world/suites.h"

namespace uavloc {

const SuiteSpec& TestSuiteSpec() {
  static const SuiteSpec spec{"test", "test.textproto", kTestStream, 1, 10, 10, 22, 40, 32, 40};
  return spec;
}

const SuiteSpec& TestLargeSuiteSpec() {
  static const SuiteSpec spec{
      "test_large", "test_large.textproto", kTestLargeStream, 1, 10, 10, 64, 96, 64, 96};
  return spec;
}

const std::vector<const SuiteSpec*>& GeneratedSuiteSpecs() {
  static const SuiteSpec radio{"test_radio", "test_radio.textproto", kTestRadioStream, 1, 10, 10,
                               22, 40, 32, 40, 1, "env.radio (the signal through walls, noisy)"};
  static const SuiteSpec multi{"test_multi", "test_multi.textproto", kTestMultiStream, 1, 10, 10,
                               22, 40, 32, 40, 3, "env.targets 2 or 3 (3 targets per placement)"};
  static const SuiteSpec moving{"test_moving", "test_moving.textproto", kTestMovingStream, 1, 10,
                                10, 22, 40, 32, 40, 1, "env.target_speed (a moving target)"};
  // Sized like test from its own stream: a training run's eval.suite for
  // choosing among checkpoints, so that test stays unseen until the choice.
  static const SuiteSpec val{"val", "val.textproto", kValStream, 1, 10, 10, 22, 40, 32, 40, 1,
                             "choosing checkpoints (eval.suite VAL); report on test, not here"};
  // Like val with six times the layouts, fewer placements each: what a choice
  // between policies within a step of each other needs (the layout, not the
  // placement, moves a suite's mean most: docs/swarm-imitation.md).
  static const SuiteSpec val_wide{"val_wide", "val_wide.textproto", kValWideStream, 1, 60, 5,
                                  22, 40, 32, 40, 1,
                                  "choosing between close policies; report on test, not here"};
  // Sized like test-large from its own stream: the same choice on large maps.
  static const SuiteSpec val_large{"val_large", "val_large.textproto", kValLargeStream, 1, 30, 4,
                                   64, 96, 64, 96, 1,
                                   "choosing policies for large maps; report on test-large, not here"};
  // The validation suites of the three options: like their test suites on
  // their own layouts, for choosing what ships for tasks radio, multi, moving.
  static const SuiteSpec val_radio{"val_radio", "val_radio.textproto", kValRadioStream, 1, 10, 10,
                                   22, 40, 32, 40, 1, "choosing for env.radio; report on test-radio"};
  static const SuiteSpec val_multi{"val_multi", "val_multi.textproto", kValMultiStream, 1, 10, 10,
                                   22, 40, 32, 40, 3, "choosing for env.targets; report on test-multi"};
  static const SuiteSpec val_moving{"val_moving", "val_moving.textproto", kValMovingStream, 1, 10,
                                    10, 22, 40, 32, 40, 1,
                                    "choosing for env.target_speed; report on test-moving"};
  static const std::vector<const SuiteSpec*> all = {
      &TestSuiteSpec(), &TestLargeSuiteSpec(), &radio,     &multi,     &moving,    &val,
      &val_wide,        &val_large,            &val_radio, &val_multi, &val_moving};
  return all;
}

const SuiteSpec* FindGeneratedSuite(const std::string& key) {
  std::string k = key;
  std::replace(k.begin(), k.end(), '-', '_');
  for (const SuiteSpec* spec : GeneratedSuiteSpecs())
    if (k == spec->name) return spec;
  return nullptr;
}

std::string SuiteNames() {
  std::string out;
  for (const SuiteSpec* spec : GeneratedSuiteSpecs()) {
    std::string name = spec->name;
    std::replace(name.begin(), name.end(), '_', '-');
    out += name + ", ";
  }
  return out + "paper-train";
}

std::vector<Scenario> GenerateSuite(const SuiteSpec& spec) {
  std::vector<Scenario> out;
  BfsScratch scratch;
  for (int i = 0; i < spec.layouts; ++i) {
    const LayoutSpec ls = MakeLayoutSpec(spec.stream, spec.base_seed, i, spec.min_rows,
                                         spec.max_rows, spec.min_cols, spec.max_cols);
    const Grid grid = GenerateFloorPlan(ls.rows, ls.cols, ls.seed);
    const std::string layout = std::string(spec.name) + "_L" + std::to_string(i);
    std::mt19937_64 rng(SplitMix64(ls.seed ^ kMapPlacementStream));
    std::set<int> targets;
    for (int k = 0; k < spec.placements; ++k) {
      Scenario s;
      for (int tries = 0;; ++tries) {
        if (tries == 100 || !PlaceScenario(grid, kSuiteStarts, rng, &s, {}, &scratch)) {
          throw std::logic_error("GenerateSuite: no placement on " + layout);
        }
        if (targets.insert(grid.Index(s.target)).second) break;  // distinct targets
      }
      // Drawn after the placement, so one-target suites are exactly as before.
      if (!AddExtraTargets(spec.targets - 1, rng, &s, {}, &scratch)) {
        throw std::logic_error("GenerateSuite: no room for " + std::to_string(spec.targets) +
                               " targets on " + layout);
      }
      s.layout = layout;
      s.name = layout + "_p" + std::to_string(k);
      out.push_back(std::move(s));
    }
  }
  return out;
}

proto::SuitePb GenerateSuitePb(const SuiteSpec& spec) {
  return MakeSuitePb(spec.name, spec.base_seed, GenerateSuite(spec));
}

std::string SuiteHeader(const SuiteSpec& spec) {
  return std::string("Suite '") + spec.name + "': " + std::to_string(spec.layouts) +
         " generated layouts x " + std::to_string(spec.placements) + " placements, " +
         std::to_string(spec.min_rows) + ".." + std::to_string(spec.max_rows) + " rows x " +
         std::to_string(spec.min_cols) + ".." + std::to_string(spec.max_cols) + " cols, " +
         std::to_string(kSuiteStarts) +
         " starts each (the first N are used for N drones).\n"
         "Generated by `uavloc gen-suites --out world/suites` (world/suite_gen.cc GenerateSuite,\n"
         "world/map_gen.cc); do not edit by hand. Never trained on: the layouts come from\n"
         "their own seed stream, disjoint from the train layouts." +
         (*spec.meant_for ? std::string("\nMeant for ") + spec.meant_for + "." : std::string()) +
         (spec.targets > 1 ? "\nEach placement has " + std::to_string(spec.targets) +
                                 " targets (target + extra_target); env.targets K uses the first K."
                           : std::string());
}

}  // namespace uavloc
