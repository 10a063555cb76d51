// uavloc_policy_diff A B [--tol X]: compares the weights of two policy or
// checkpoint files (what `uavloc train` and `uavloc trainer` write). Prints
// "identical (N parameters)" or the largest absolute difference and where it
// is; exits 0 when every |a - b| <= X (default 0: bit-identical), 1 if not,
// 2 on bad input. Used by the loopback equivalence test.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "agent/learned/learned_policy.h"

int main(int argc, char** argv) {
  if (argc != 3 && !(argc == 5 && std::strcmp(argv[3], "--tol") == 0)) {
    std::fprintf(stderr, "usage: uavloc_policy_diff A B [--tol X]\n");
    return 2;
  }
  const double tol = argc == 5 ? std::atof(argv[4]) : 0.0;
  try {
    const uavloc::nn::Network a = uavloc::LoadPolicyNetwork(argv[1]);
    const uavloc::nn::Network b = uavloc::LoadPolicyNetwork(argv[2]);
    if (a.num_params() != b.num_params()) {
      std::printf("different architectures: %lld vs %lld parameters\n", (long long)a.num_params(),
                  (long long)b.num_params());
      return 1;
    }
    double worst = 0;
    int64_t at = -1, differ = 0;
    for (int64_t i = 0; i < a.num_params(); ++i) {
      const float x = a.params()[i], y = b.params()[i];
      if (std::memcmp(&x, &y, sizeof x) == 0) continue;
      ++differ;
      const double d = std::fabs(double(x) - double(y));
      if (at < 0 || d > worst) worst = d, at = i;
    }
    if (differ == 0) {
      std::printf("identical (%lld parameters)\n", (long long)a.num_params());
      return 0;
    }
    std::string tensor = "?";
    for (const auto& s : a.Parameters())
      if (at >= s.offset && at < s.offset + s.size())
        tensor = s.name + "[" + std::to_string(at - s.offset) + "]";
    std::printf("%lld of %lld parameters differ; max |a - b| = %.9g at %s\n", (long long)differ,
                (long long)a.num_params(), worst, tensor.c_str());
    return worst <= tol ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uavloc_policy_diff: %s\n", e.what());
    return 2;
  }
}
