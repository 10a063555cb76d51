// Orthogonal weight initialisation (Saxe et al. 2014, "Exact solutions to the
// nonlinear dynamics of learning in deep linear networks"), as torch's
// nn.init.orthogonal_ and stable-baselines3's ortho_init use it.
#pragma once

#include <random>

#include "common/nn/types.h"

namespace uavloc::nn {

// Fills `w` (rows x cols) with a random matrix whose columns (rows >= cols) or
// rows (rows < cols) are orthonormal, times `gain`. Draws from a standard normal
// with `rng` and orthonormalises them (QR with a positive diagonal of R, as
// torch), so the result is uniformly distributed over orthogonal matrices.
// Deterministic for a given rng state (libstdc++'s normal_distribution).
template <typename S>
void OrthogonalInit(MutRef<S> w, double gain, std::mt19937_64* rng);

}  // namespace uavloc::nn
