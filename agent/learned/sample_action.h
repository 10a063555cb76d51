// Drawing an action from categorical logits — one implementation shared by the
// in-process collector and the DDS agent, so both make the same draws from the
// same engine (the DDS runtime's bit-equivalence depends on it).
#pragma once

#include <algorithm>
#include <cmath>
#include <random>

#include "common/grid.h"

namespace uavloc {

// Samples from softmax(logits[0..kNumActions)) with one 53-bit uniform from
// `rng` (independent of the standard library's distributions); writes the
// action and returns its log-probability.
inline float SampleCategorical(const float* logits, std::mt19937_64& rng, int* action) {
  float m = logits[0];
  for (int k = 1; k < kNumActions; ++k) m = std::max(m, logits[k]);
  double p[kNumActions], total = 0;
  for (int k = 0; k < kNumActions; ++k) total += p[k] = std::exp(double(logits[k] - m));
  double u = double(rng() >> 11) * 0x1.0p-53 * total;
  int a = kNumActions - 1;
  for (int k = 0; k < kNumActions; ++k) {
    if ((u -= p[k]) < 0) {
      a = k;
      break;
    }
  }
  *action = a;
  return float(double(logits[a] - m) - std::log(total));
}

}  // namespace uavloc
