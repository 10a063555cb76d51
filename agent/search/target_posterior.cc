// The grid posterior of the `bayes` baseline (contract in target_posterior.h).
#include "agent/search/target_posterior.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "agent/search/baselines.h"
#include "common/sensing/signal.h"

namespace uavloc {
namespace {

// Cells this far below the maximum can never come back with a fixed target
// (the ideal model's levels: ~28 violations; radio: ~34 sigma).
constexpr double kPrune = 1e-250;

// log Phi(z), finite for every z (the tail asymptote where erfc underflows).
double LogPhi(double z) {
  if (z > -30) return std::log(0.5 * std::erfc(-z / std::sqrt(2.0)));
  return -0.5 * z * z - std::log(-z) - 0.5 * std::log(2 * std::numbers::pi);
}

}  // namespace

void TargetPosterior::Reset(int rows, int cols, const proto::EnvConfig& env) {
  rows_ = rows;
  cols_ = cols;
  env_ = env;
  radio_on_ = env.radio().enabled();
  one_sided_ = env.targets() > 1;
  moving_ = env.target_speed() > 0.f;
  ring_ = false;
  radio_ = RadioModel(env.radio());
  const double q = env.radio().quantum_db();
  sigma_db_ = std::sqrt(std::pow(double(env.radio().shadowing_std_db()), 2) +
                        std::pow(double(env.radio().noise_std_db()), 2) + q * q / 12.0);
  sigma_db_ = std::max(sigma_db_, 1e-3);
  // Levels count the ideal model's violations; where those do not add up
  // (radio, or mass spread by motion) they are halvings, rounded: level 0 is
  // within sqrt 2 of the top.
  level_nats_ = radio_on_ || moving_ ? std::log(2.0) : kViolationNats;
  const int n = rows * cols;
  p_.assign(n, 1.0 / n);
  next_.assign(n, 0.0);
  reads_.assign(n, 0);
  live_.resize(n);
  for (int i = 0; i < n; ++i) live_[i] = i;
  if (walls_.rows() != rows || walls_.cols() != cols) {  // else reuse: no allocation
    walls_ = Grid(rows, cols);
    unseen_ = Grid(rows, cols);
  }
  for (int i = 0; i < n; ++i) {
    walls_.SetObstacle(walls_.CellAt(i), false);
    unseen_.SetObstacle(unseen_.CellAt(i), true);
  }
  Normalise();
}

void TargetPosterior::SyncMap(const MapReplica& map) {
  if (map.rows() != rows_ || map.cols() != cols_) return;
  bool zeroed = false;
  for (int i = 0; i < rows_ * cols_; ++i) {
    const CellState st = map.StateAt(i);
    const Cell c{i / cols_, i % cols_};
    if (st == kObstacle && !walls_.IsObstacle(c)) {
      walls_.SetObstacle(c, true);
      zeroed |= p_[i] > 0;
      p_[i] = 0;
    } else if (st >= kVisited1) {
      unseen_.SetObstacle(c, false);
    }
  }
  if (zeroed) Normalise();
}

void TargetPosterior::Predict() {
  if (!moving_) return;
  const double v = env_.target_speed();
  std::fill(next_.begin(), next_.end(), 0.0);
  for (int i = 0; i < rows_ * cols_; ++i) {
    if (p_[i] <= 0) continue;
    const Cell c{i / cols_, i % cols_};
    int moves = 0;
    for (int a = 0; a < kNumActions; ++a) moves += !walls_.MoveCrashes(c, a);
    if (moves == 0) {  // boxed in: the World leaves it where it is
      next_[i] += p_[i];
      continue;
    }
    next_[i] += (1 - v) * p_[i];
    const double share = v * p_[i] / moves;
    for (int a = 0; a < kNumActions; ++a) {
      if (!walls_.MoveCrashes(c, a)) next_[walls_.Index(Moved(c, a))] += share;
    }
  }
  p_.swap(next_);
  live_.clear();
  for (int i = 0; i < rows_ * cols_; ++i) {
    if (p_[i] > 0) live_.push_back(i);
  }
  Normalise();
}

double TargetPosterior::LogLikelihood(Cell p, double s, const DistanceBand& band, int i) const {
  const Cell c{i / cols_, i % cols_};
  if (!radio_on_) {
    const double d = Distance(p, c);
    const bool ok = one_sided_ ? d >= band.lo : (d >= band.lo && d <= band.hi);
    return ok ? 0.0 : -kViolationNats;
  }
  const int known_walls = WallsBetween(walls_, p, c);
  double mu = radio_.MeanRssiWithoutShadowing(p, c, known_walls);
  double sigma_db = sigma_db_;
  // Each unknown cell on the way is a wall with probability kUnknownWallRate:
  // the wall loss they add has mean L u w and variance L^2 u w (1 - w).
  const int unknown = WallsBetween(unseen_, p, c) - known_walls;
  if (unknown > 0) {
    const double loss = env_.radio().wall_loss_db(), w = kUnknownWallRate;
    mu -= loss * w * unknown;
    sigma_db = std::sqrt(sigma_db * sigma_db + loss * loss * w * (1 - w) * unknown);
  }
  const double rssi = radio_.Denormalise(float(s));
  const double sens = env_.radio().sensitivity_dbm();
  if (s <= 0) return LogPhi((sens - mu) / sigma_db);
  if (one_sided_) return LogPhi((rssi + 0.5 * env_.radio().quantum_db() - mu) / sigma_db);
  if (s >= 1) return LogPhi((mu - rssi) / sigma_db);  // clamped at the top: at least rssi
  const double z = (rssi - mu) / sigma_db;
  return -0.5 * z * z - std::log(sigma_db);  // sigma differs per cell
}

void TargetPosterior::RuleOutDetected(Cell p) {
  const proto::DetectionConfig& det = env_.detection();
  const double near = det.near_range(), los = det.los_range();
  const int k = int(std::ceil(std::max(near, los)));
  for (int row = std::max(0, p.row - k); row <= std::min(rows_ - 1, p.row + k); ++row) {
    for (int col = std::max(0, p.col - k); col <= std::min(cols_ - 1, p.col + k); ++col) {
      const Cell c{row, col};
      const double d = Distance(p, c);
      bool seen = d <= near + 1e-9;
      if (!seen && d <= los && unseen_.IsObstacle(c)) {
        // Line of sight only through cells known free; the target's own cell
        // is free if it holds one.
        unseen_.SetObstacle(c, false);
        seen = LineOfSight(unseen_, p, c);
        unseen_.SetObstacle(c, true);
      } else if (!seen && d <= los) {
        seen = LineOfSight(unseen_, p, c);
      }
      if (seen) p_[row * cols_ + col] = 0;
    }
  }
}

void TargetPosterior::Add(const SensorReading& r) {
  const Cell p = r.position;
  if (p.row < 0 || p.row >= rows_ || p.col < 0 || p.col >= cols_) return;
  for (int a = 0; a < kNumActions; ++a) {
    const Cell c = Moved(p, a);
    if (r.obstacle[a] && c.row >= 0 && c.row < rows_ && c.col >= 0 && c.col < cols_) {
      p_[c.row * cols_ + c.col] = 0;
    }
  }
  if (!r.success) RuleOutDetected(p);
  uint8_t& reads = reads_[p.row * cols_ + p.col];
  // Radio: a cell's repeated readings share its shadowing (see the header).
  const bool use_signal = !radio_on_ || moving_ || reads == 0;
  reads = uint8_t(std::min(255, reads + 1));
  if (use_signal) {
    const double s = r.signal;
    const DistanceBand band = SignalDistanceBand(s, env_.signal());
    const bool bounded = radio_on_ ? s > 0 : band.hi < std::numeric_limits<double>::infinity();
    ring_ |= bounded && !one_sided_;
    double best = -std::numeric_limits<double>::infinity();
    for (int32_t i : live_) {
      if (p_[i] <= 0) continue;
      next_[i] = LogLikelihood(p, s, band, i);
      best = std::max(best, next_[i]);
    }
    // Relative to the best cell, so the most likely live cell keeps its mass.
    for (int32_t i : live_) {
      if (p_[i] > 0) p_[i] *= std::exp(next_[i] - best);
    }
  }
  Normalise();
}

void TargetPosterior::Normalise() {
  double sum = 0;
  for (int32_t i : live_) sum += p_[i];
  if (!(sum > 0)) {
    // Every cell contradicted (a wrongly ruled-out target, or contradictory
    // readings): start over from the prior on cells not known as obstacles.
    live_.clear();
    for (int i = 0; i < rows_ * cols_; ++i) {
      const bool free = !walls_.IsObstacle(walls_.CellAt(i));
      p_[i] = free ? 1.0 : 0.0;
      if (free) live_.push_back(i);
    }
    sum = double(live_.size());
  }
  max_p_ = 0;
  for (int32_t i : live_) max_p_ = std::max(max_p_, p_[i] /= sum);
  const double floor = moving_ ? 0.0 : max_p_ * kPrune;
  size_t kept = 0;
  for (int32_t i : live_) {
    if (p_[i] > floor) {
      live_[kept++] = i;
    } else {
      p_[i] = 0;
    }
  }
  live_.resize(kept);
  // Level 0 reaches half a level below the maximum.
  top_ = max_p_ * std::exp(-0.5 * level_nats_);
  top_count_ = 0;
  for (int32_t i : live_) top_count_ += p_[i] >= top_;
}

int TargetPosterior::Level(int index) const {
  if (p_[index] <= 0 || max_p_ <= 0) return -1;
  return int(std::floor(std::log(max_p_ / p_[index]) / level_nats_ + 0.5));
}

void ObserveEnvStep(std::span<const DroneContext> env_ctx, const proto::EnvConfig& env,
                    TargetPosterior* post) {
  const SensorReading& first = *env_ctx[0].reading;
  if (env_ctx[0].episode_start) {
    post->Reset(first.map_rows, first.map_cols, env);
  } else {
    post->Predict();  // the targets moved before this step's readings
  }
  for (const DroneContext& c : env_ctx) {
    // (a plan_only peer's replica is the planning drone's: synced once)
    if (Decides(c) && !c.plan_only) post->SyncMap(*c.replica);
  }
  for (const DroneContext& c : env_ctx) {
    if (!Decides(c)) continue;
    for (const SensorReading& p : c.peer_readings) post->Add(p);
    if (!c.plan_only) post->Add(*c.reading);
  }
}

}  // namespace uavloc
