// Order-free pseudo-random draws: a value that is a function of its inputs
// only, so it does not depend on which draws came before it (the map
// generator's layouts, env.radio's shadowing per cell, env.links' losses per
// step and pair). SplitMix64's finaliser (Steele et al. 2014, "Fast
// splittable pseudorandom number generators"): a bijection on 64-bit values.
#pragma once

#include <cstdint>

namespace uavloc {

inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// A hash as a uniform double in (0, 1) (its top 53 bits, centred).
inline double UnitOf(uint64_t x) { return (double(x >> 11) + 0.5) * 0x1.0p-53; }

}  // namespace uavloc
