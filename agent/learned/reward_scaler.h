// Reward scaling by a running standard deviation of discounted returns, as
// stable-baselines3's VecNormalize(norm_obs=False) does: per row the
// discounted return G = gamma * G + r is tracked, its variance estimated over
// all rows and steps (Chan et al. parallel update), and each reward divided by
// sqrt(var + eps). G restarts when the row's episode ends.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

namespace uavloc {

struct RunningMeanStd {
  double mean = 0, var = 1, count = 1e-4;
  // Merges a batch with the given mean, variance and size.
  void Update(double batch_mean, double batch_var, double n) {
    if (n <= 0) return;
    const double delta = batch_mean - mean, total = count + n;
    mean += delta * n / total;
    var = (var * count + batch_var * n + delta * delta * count * n / total) / total;
    count = total;
  }
};

class RewardScaler {
 public:
  RewardScaler(int rows, float gamma) : gamma_(gamma), ret_(rows, 0.0) {}
  // Updates G for the rows with valid != 0 and the statistics with them.
  void Observe(const float* reward, const uint8_t* valid) {
    double s = 0, s2 = 0, n = 0;
    for (size_t r = 0; r < ret_.size(); ++r) {
      if (!valid[r]) continue;
      ret_[r] = ret_[r] * gamma_ + reward[r];
      s += ret_[r];
      s2 += ret_[r] * ret_[r];
      ++n;
    }
    if (n > 0) stats_.Update(s / n, std::max(0.0, s2 / n - (s / n) * (s / n)), n);
  }
  float Scale(float reward) const { return float(reward / std::sqrt(stats_.var + 1e-8)); }
  void EndEpisode(int row) { ret_[row] = 0.0; }
  void ResetReturns() { std::fill(ret_.begin(), ret_.end(), 0.0); }
  RunningMeanStd& stats() { return stats_; }

 private:
  float gamma_;
  std::vector<double> ret_;
  RunningMeanStd stats_;
};

}  // namespace uavloc
