// One round of DD-PPO style gradient aggregation (Wijmans et al. 2020,
// "DD-PPO: Learning Near-Perfect PointGoal Navigators from 2.5 Billion
// Frames"): the trainer opens a round for its current policy version, agents
// send the gradient of one minibatch each, and the round's gradient is the
// average weighted by each agent's sample count,
//   g = sum_a (n_a / N) g_a,   N = sum_a n_a,
// summed in ascending agent id (in double) so the result does not depend on
// arrival order. With one agent the weight is exactly 1.0 and g equals g_a
// bit for bit (what makes a 1-drone DDS run equal the in-process trainer).
// Gradients of the wrong size (checked first), of another version, round or
// trainer incarnation (stale: a resumed trainer repeats version numbers, so
// the version alone cannot tell its rounds from a dead trainer's), or a second one from the same agent are refused and counted; the bus has already
// dropped non-finite ones. Bus-free; not thread-safe. Gradient buffers are
// pooled: a steady stream of rounds allocates nothing.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/bus/messages.h"

namespace uavloc {

enum class OfferResult { kAccepted, kStale, kWrongSize, kDuplicate };
const char* OfferResultName(OfferResult r);

class RoundAggregator {
 public:
  explicit RoundAggregator(int64_t num_params);

  // Starts collecting gradients of `version` / `round` computed with the
  // weights of trainer `incarnation` (drops what was held).
  void Begin(int64_t version, int64_t round, int64_t incarnation = 0);
  OfferResult Offer(const bus::GradientMsg& msg);
  // The same, but an accepted gradient's values are moved in, not copied
  // (msg.grad is left holding a spare buffer): the trainer's path, 1.3 MB a
  // round not copied.
  OfferResult Offer(bus::GradientMsg&& msg);

  int count() const { return int(accepted_.size()); }
  int64_t version() const { return version_; }
  int64_t round() const { return round_; }
  int64_t total_samples() const;
  // Agent ids accepted this round, ascending.
  std::vector<int32_t> agents() const;
  // Distinct worlds among the accepted gradients.
  int worlds() const;
  bool Has(int32_t agent_id) const;

  // Writes the weighted average into out (num_params floats). Returns the
  // total sample count; 0 (out untouched) when nothing was accepted.
  int64_t Average(std::span<float> out) const;
  // Sample-weighted means of the accepted agents' RolloutStats (episodes and
  // labelled: sums; the imitation loss and teacher agreement: label-weighted).
  bus::RolloutStats MeanStats() const;

  // Refusals since construction, by kind.
  int64_t stale() const { return stale_; }
  int64_t wrong_size() const { return wrong_size_; }
  int64_t duplicates() const { return duplicates_; }

 private:
  OfferResult OfferImpl(const bus::GradientMsg& msg, std::vector<float>* take);
  struct Slot {
    int32_t agent_id = 0, world_id = 0;
    int64_t samples = 0;
    bus::RolloutStats stats;
    std::vector<float> grad;
  };
  int64_t num_params_;
  int64_t version_ = -1, round_ = -1, incarnation_ = 0;
  std::vector<Slot> pool_;        // recycled buffers
  std::vector<size_t> accepted_;  // indices into pool_, ascending agent id
  int64_t stale_ = 0, wrong_size_ = 0, duplicates_ = 0;
};

}  // namespace uavloc
