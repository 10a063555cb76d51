// Invalid-action masking (common/nn/action_mask.h): the mask forbids exactly the
// moves the world would crash, and a masked move gets probability 0.
#include "common/nn/action_mask.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/grid.h"
#include "common/nn/network.h"

namespace uavloc::nn {
namespace {

TEST(ActionMask, BlocksExactlyTheMovesThatCrashForEveryNeighbourhood) {
  // GIVEN every one of the 256 obstacle patterns around a free centre cell
  for (int pattern = 0; pattern < 256; ++pattern) {
    Grid grid(3, 3);
    const Cell centre{1, 1};
    for (int k = 0; k < kNumActions; ++k)
      grid.SetObstacle(Moved(centre, k), ((pattern >> k) & 1) != 0);
    // WHEN the mask reads the obstacle flags the sensor reports
    const auto blocked = BlockedMoves([&](int k) { return grid.IsObstacle(Moved(centre, k)) ? 1.0 : 0.0; });
    // THEN a move is masked exactly when the world would crash it
    for (int k = 0; k < kNumActions; ++k)
      EXPECT_EQ(blocked[k], grid.MoveCrashes(centre, k)) << "pattern " << pattern << " move " << kMoveName[k];
  }
}

TEST(ActionMask, MaskedMovesGetZeroProbabilityInTheNetwork) {
  // GIVEN a masking network and one observation with N and E blocked (so NE too)
  NetConfig config{.obs_dim = 17, .lstm_hidden = 8, .head_hidden = 6, .mask_blocked_actions = true};
  Network net(config);
  std::mt19937_64 rng(3);
  net.Init(&rng);
  MatX<float> obs = MatX<float>::Zero(2, 17);
  obs(0, 0) = obs(0, 2) = 1;
  obs.row(1).head(8).setOnes();  // row 1: every move blocked (cannot happen on a connected map)
  RecurrentStateT<float> state;
  state.Resize(config, 2);
  MatX<float> logits;
  VecX<float> values;
  // WHEN the network steps
  net.Step(obs, &state, &logits, &values);
  // THEN N, NE and E have probability exactly 0 and every other move keeps some
  const float m = logits.row(0).maxCoeff();
  for (int k = 0; k < 8; ++k) {
    const double p = std::exp(double(logits(0, k) - m));
    if (k <= 2) {
      EXPECT_EQ(p, 0.0) << kMoveName[k];
    } else {
      EXPECT_GT(p, 1e-6) << kMoveName[k];
    }
  }
  // AND a row with no open move is left unmasked, so its distribution stays defined
  EXPECT_GT(logits.row(1).minCoeff(), -1e3f);
}

}  // namespace
}  // namespace uavloc::nn
