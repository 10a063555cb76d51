// The radio model of env.radio (common/proto/config.proto RadioConfig): a
// beacon's received strength with log-distance path loss, a fixed loss per
// wall crossed (multi-wall model), log-normal shadowing fixed per scenario
// and cell, noise per reading, whole-dBm reports and a receiver sensitivity.
// DESIGN's ideal signal (common/sensing/signal.h) stays the default; detection (range
// and line of sight) is the same under both. Thread-safe (no state).
#pragma once

#include <cstdint>
#include <random>

#include "common/grid.h"
#include "common/proto/config.pb.h"

namespace uavloc {

// Obstacle cells the segment between the centres of a and b enters (a and b
// themselves not counted). Exact, in integers: a grid traversal (Amanatides
// & Woo 1987) that steps diagonally where the segment passes exactly through
// a corner, so touching a corner is not entering — as LineOfSight decides.
// O(|a - b|_1). Cells outside the grid count as obstacles.
int WallsBetween(const Grid& g, Cell a, Cell b);

// A seed for the shadowing of one scenario (map size, target, name), so a
// cell reads the same mean in every episode on that scenario.
uint64_t ShadowSeed(const Scenario& s);
// Shadowing of cell `index` in dB: N(0, std_db), a function of (seed, index)
// only — independent of the order in which cells are read.
double Shadowing(uint64_t seed, int index, double std_db);

class RadioModel {
 public:
  explicit RadioModel(const proto::RadioConfig& cfg) : cfg_(cfg) {}

  // Mean RSSI in dBm at `at` from a target at `target` (path loss, walls,
  // shadowing; no noise, not quantised). Closer than 1 m reads as 1 m.
  double MeanRssi(const Grid& g, Cell at, Cell target, uint64_t shadow_seed) const;
  // The same mean without the shadowing, for `walls` walls crossed: what a
  // searcher that knows walls but not the shadowing predicts.
  double MeanRssiWithoutShadowing(Cell at, Cell target, int walls) const;
  // One report: mean + N(0, noise_std_db) (no noise when rng is null),
  // rounded to quantum_db.
  double ReportedRssi(const Grid& g, Cell at, Cell target, uint64_t shadow_seed,
                      std::mt19937_64* rng) const;
  // The network's input: 0 at or below the sensitivity (nothing heard), 1 at
  // the 1 m line-of-sight level, linear in dB between.
  float Normalise(double rssi_dbm) const;
  // RSSI (dBm) that Normalise maps to s (inverse, for a likelihood model).
  double Denormalise(float s) const;

 private:
  proto::RadioConfig cfg_;
};

}  // namespace uavloc
