// A grid posterior over where a not-yet-found target can be (the `bayes`
// baseline, exposed for tests like SignalBelief). Probabilities in linear
// space (double), normalised after every update; the prior is uniform over the
// cells not known as obstacles.
// Likelihood of a reading (position p, normalised signal s) for a target at c:
//   * radio (env.radio.enabled): RSSI = RadioModel::Denormalise(s); the mean
//     mu_c is MeanRssiWithoutShadowing on the walls the replicas know — the
//     per-cell shadowing is unknowable, so it goes into sigma^2 =
//     shadowing^2 + noise^2 + quantum^2 / 12. s = 0 (nothing heard):
//     Phi((sensitivity - mu_c) / sigma); else Gaussian in dB.
//     A cell the replicas have not seen (neither visited nor a known wall) on
//     the line is a wall with probability kUnknownWallRate: mu_c drops by the
//     expected loss and sigma^2 grows by its variance. Counting unseen cells
//     as free, a first reading through unseen walls looked like a far target
//     for good (test-large, 1 drone: 82 % success and 322.9 steps instead of
//     100 % and 165.2).
//     The shadowing belongs to the receiving cell, so a second reading at a
//     cell repeats the first one's error: with a fixed target only a cell's
//     first reading counts. That is also cheaper; counting repeats instead
//     cost slightly more steps (test, 1 / 2 drones: 46.0 / 29.4 instead of
//     45.4 / 29.1; test-large, 1 drone: 167.6 instead of 165.2).
//   * ideal (DESIGN, common/sensing/signal.h): SignalBelief's distance band
//     (SignalDistanceBand): log-likelihood 0 inside, -kViolationNats outside,
//     so the most probable cells are exactly SignalBelief's candidates.
// Negative detection: after every step no unfound target lies where an active
// drone Localizes — one there would have been found that step, with or
// without `localized` (the finder's region included) — so the cells within
// near_range, or within los_range with a line of sight through cells the
// replicas know are free, are zeroed. Sensed obstacles are zeroed too.
// Several targets (env.targets > 1): a reading is the strongest unfound
// target, so it only bounds each unfound target from above; the posterior is
// "where an unfound target can be" with a one-sided likelihood: cells
// predicting a stronger signal than read are unlikely (radio: Phi((rssi +
// quantum / 2 - mu_c) / sigma); ideal: violation when d < the band's lo),
// weaker ones are not penalised. A find needs no special case (see above).
// Moving target (env.target_speed v > 0): Predict() is the Bayes filter's
// motion step — with probability v the target moves to a uniformly drawn
// neighbour it can enter under Grid::MoveCrashes on the known walls.
// Cost per reading O(live cells) (radio: times two WallsBetween walks); cells
// below 1e-250 of the maximum are dropped for good with a fixed target.
// Not thread-safe.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "agent/search/baselines.h"
#include "common/grid.h"
#include "common/map/map_replica.h"
#include "common/proto/config.pb.h"
#include "common/sensing/radio.h"
#include "common/sensing/sensor.h"

namespace uavloc {

class TargetPosterior {
 public:
  // Log-likelihood of one ideal-model violation; levels of the ideal
  // posterior are this far apart, far beyond any radio-driven ratio.
  static constexpr double kViolationNats = 20.0;
  // Radio: the chance that a cell not yet seen is a wall. Tuned on test and
  // test-large (1 and 2 drones): 0.15, 0.2, 0.25 and 0.3 within noise of each
  // other, 0.1 clearly worse, 0 (unseen = free) much worse.
  static constexpr double kUnknownWallRate = 0.2;

  TargetPosterior() : radio_(proto::RadioConfig{}) {}
  // New episode on a rows x cols map (uniform prior, nothing known). Reuses
  // its buffers: allocates only when the map grows.
  void Reset(int rows, int cols, const proto::EnvConfig& env);
  // Learns the obstacles and visited cells of a replica of this episode's
  // map (call for each replica; knowledge only grows). Zeroes new obstacles.
  void SyncMap(const MapReplica& map);
  // One step of target motion (no-op unless env.target_speed > 0). Call once
  // per env step, before that step's readings.
  void Predict();
  // One reading (own or a peer's): negative detection, obstacle flags and
  // the signal likelihood, then renormalises. Off-map positions are ignored.
  void Add(const SensorReading& r);

  double P(int index) const { return p_[index]; }
  double MaxP() const { return max_p_; }
  // Log-ratio level of a cell below the most probable one: 0 for the most
  // probable cells (CountsViolations: SignalBelief's candidates, level =
  // violations above the minimum; else within a factor sqrt 2 of the
  // maximum), -1 for a cell of probability 0.
  int Level(int index) const;
  bool IsTop(int index) const { return p_[index] > 0 && p_[index] >= top_; }
  int TopCount() const { return top_count_; }
  // True once a two-sided reading put the target on a band (ideal: s > 0 with
  // one target; radio: a heard reading with one target): the target is then
  // near known cells rather than anywhere unexplored.
  bool HasRing() const { return ring_; }
  // True when levels count SignalBelief's violations (ideal signal, fixed
  // target); else they are halvings of probability.
  bool CountsViolations() const { return level_nats_ == kViolationNats; }
  int rows() const { return rows_; }
  int cols() const { return cols_; }

 private:
  // Log-likelihood of signal s read at p for a target at cell i (`band`: s's
  // SignalDistanceBand, for the ideal model).
  double LogLikelihood(Cell p, double s, const DistanceBand& band, int i) const;
  void RuleOutDetected(Cell p);
  void Normalise();
  int rows_ = 0, cols_ = 0;
  proto::EnvConfig env_;
  bool radio_on_ = false, one_sided_ = false, moving_ = false, ring_ = false;
  RadioModel radio_;  // env.radio
  double sigma_db_ = 1, level_nats_ = kViolationNats;
  std::vector<double> p_, next_;
  std::vector<int32_t> live_;   // cells with p > 0
  std::vector<uint8_t> reads_;  // readings taken per cell (saturating)
  Grid walls_;                  // known obstacles (unknown = free)
  Grid unseen_;                 // not known free (unknown = obstacle), for line of sight
  double max_p_ = 0, top_ = 0;
  int top_count_ = 0;
};

// One env step of the swarm's evidence, as `bayes` and `rollout` take it:
// Reset at the episode's start (else Predict), the replicas' walls of the
// drones deciding for themselves, then every deciding drone's peer readings
// and own reading (a plan_only peer's reading is no evidence).
void ObserveEnvStep(std::span<const DroneContext> env_ctx, const proto::EnvConfig& env,
                    TargetPosterior* post);

}  // namespace uavloc
