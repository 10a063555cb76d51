// Gradient aggregation of one round (contract in round_aggregator.h).
#include "trainer/round_aggregator.h"

#include <algorithm>
#include <set>
#include <stdexcept>
#include <string>

namespace uavloc {

const char* OfferResultName(OfferResult r) {
  switch (r) {
    case OfferResult::kAccepted:
      return "accepted";
    case OfferResult::kStale:
      return "stale (another policy version or round)";
    case OfferResult::kWrongSize:
      return "wrong parameter count";
    case OfferResult::kDuplicate:
      return "second gradient of this agent in the round";
  }
  return "?";
}

RoundAggregator::RoundAggregator(int64_t num_params) : num_params_(num_params) {
  if (num_params < 1)
    throw std::invalid_argument("RoundAggregator: num_params " + std::to_string(num_params) +
                                " must be >= 1");
}

void RoundAggregator::Begin(int64_t version, int64_t round, int64_t incarnation) {
  version_ = version;
  round_ = round;
  incarnation_ = incarnation;
  accepted_.clear();
}

OfferResult RoundAggregator::Offer(const bus::GradientMsg& msg) { return OfferImpl(msg, nullptr); }

OfferResult RoundAggregator::Offer(bus::GradientMsg&& msg) { return OfferImpl(msg, &msg.grad); }

OfferResult RoundAggregator::OfferImpl(const bus::GradientMsg& msg, std::vector<float>* take) {
  // A gradient of the wrong size is wrong in any round: reported as such first.
  if (int64_t(msg.grad.size()) != num_params_) {
    ++wrong_size_;
    return OfferResult::kWrongSize;
  }
  if (msg.policy_version != version_ || msg.round != round_ ||
      msg.trainer_incarnation != incarnation_) {
    ++stale_;
    return OfferResult::kStale;
  }
  if (Has(msg.agent_id)) {
    ++duplicates_;
    return OfferResult::kDuplicate;
  }
  // A free pool slot: any not among the accepted ones.
  size_t slot = pool_.size();
  for (size_t i = 0; i < pool_.size(); ++i) {
    if (std::find(accepted_.begin(), accepted_.end(), i) == accepted_.end()) {
      slot = i;
      break;
    }
  }
  if (slot == pool_.size()) pool_.emplace_back();
  Slot& s = pool_[slot];
  s.agent_id = msg.agent_id;
  s.world_id = msg.world_id;
  s.samples = msg.samples;
  s.stats = msg.stats;
  if (take != nullptr)
    s.grad.swap(*take);
  else
    s.grad.assign(msg.grad.begin(), msg.grad.end());  // capacity reused
  // Keep accepted_ sorted by agent id.
  auto at = std::lower_bound(accepted_.begin(), accepted_.end(), msg.agent_id,
                             [&](size_t i, int32_t id) { return pool_[i].agent_id < id; });
  accepted_.insert(at, slot);
  return OfferResult::kAccepted;
}

bool RoundAggregator::Has(int32_t agent_id) const {
  for (size_t i : accepted_)
    if (pool_[i].agent_id == agent_id) return true;
  return false;
}

int64_t RoundAggregator::total_samples() const {
  int64_t n = 0;
  for (size_t i : accepted_) n += pool_[i].samples;
  return n;
}

std::vector<int32_t> RoundAggregator::agents() const {
  std::vector<int32_t> ids;
  for (size_t i : accepted_) ids.push_back(pool_[i].agent_id);
  return ids;
}

int RoundAggregator::worlds() const {
  std::set<int32_t> w;
  for (size_t i : accepted_) w.insert(pool_[i].world_id);
  return int(w.size());
}

int64_t RoundAggregator::Average(std::span<float> out) const {
  const int64_t total = total_samples();
  if (total <= 0 || int64_t(out.size()) != num_params_) return 0;
  const size_t n = size_t(num_params_);
  if (accepted_.size() == 1) {
    // Weight exactly 1: the gradient itself, bit for bit.
    const std::vector<float>& g = pool_[accepted_[0]].grad;
    std::copy(g.begin(), g.end(), out.begin());
    return total;
  }
  // In ascending agent id, per element in double: deterministic and exact to
  // within one float rounding at the end.
  std::vector<double> weights;
  for (size_t i : accepted_) weights.push_back(double(pool_[i].samples) / double(total));
  for (size_t k = 0; k < n; ++k) {
    double sum = 0;
    for (size_t a = 0; a < accepted_.size(); ++a) sum += weights[a] * pool_[accepted_[a]].grad[k];
    out[k] = float(sum);
  }
  return total;
}

bus::RolloutStats RoundAggregator::MeanStats() const {
  bus::RolloutStats m;
  const double total = double(total_samples());
  if (total <= 0) return m;
  double pl = 0, vl = 0, en = 0, kl = 0, cf = 0, ev = 0, gn = 0, mr = 0, il = 0, ta = 0;
  for (size_t i : accepted_) {
    const Slot& s = pool_[i];
    const double w = double(s.samples) / total;
    pl += w * s.stats.policy_loss, vl += w * s.stats.value_loss, en += w * s.stats.entropy;
    kl += w * s.stats.approx_kl, cf += w * s.stats.clip_fraction;
    ev += w * s.stats.explained_variance, gn += w * s.stats.grad_norm;
    mr += w * s.stats.mean_reward;
    m.episodes += s.stats.episodes;
    // The imitation terms by labels, as the in-process trainer's: an agent
    // with none must not pull the mean to 0.
    il += double(s.stats.labelled) * s.stats.imitation_loss;
    ta += double(s.stats.labelled) * s.stats.teacher_agreement;
    m.labelled += s.stats.labelled;
  }
  m.policy_loss = float(pl), m.value_loss = float(vl), m.entropy = float(en);
  m.approx_kl = float(kl), m.clip_fraction = float(cf), m.explained_variance = float(ev);
  m.grad_norm = float(gn), m.mean_reward = float(mr);
  if (m.labelled > 0) {
    m.imitation_loss = float(il / m.labelled);
    m.teacher_agreement = float(ta / m.labelled);
  }
  return m;
}

}  // namespace uavloc
