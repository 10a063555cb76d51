// TeardownDeadline (common/node/node_runtime.h): a finished process whose
// teardown hangs leaves with the node's exit code and says why; one whose
// teardown ends in time is untouched.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "common/node/node_runtime.h"

namespace uavloc::node {
namespace {

using std::chrono::milliseconds;

TEST(TeardownDeadlineDeathTest, AHangingTeardownExitsWithTheNodesCodeAndSaysSo) {
  EXPECT_EXIT(
      {
        TeardownDeadline deadline(milliseconds(50));
        deadline.Arm(7);
        std::this_thread::sleep_for(std::chrono::seconds(10));  // the "hang"
      },
      testing::ExitedWithCode(7),
      "DDS teardown still running 50 ms after the node finished: exiting with status 7");
}

TEST(TeardownDeadlineDeathTest, AnAbortInTheTeardownExitsWithTheNodesCodeAndSaysSo) {
  EXPECT_EXIT(
      {
        TeardownDeadline deadline(std::chrono::seconds(10));
        deadline.Arm(0);
        std::abort();  // what a vendor's failed assert does
      },
      testing::ExitedWithCode(0), "the DDS vendor aborted while tearing down after the node finished");
}

TEST(TeardownDeadlineDeathTest, ATeardownThatEndsInTimeLeavesTheProcessAlone) {
  EXPECT_EXIT(
      {
        {
          TeardownDeadline deadline(milliseconds(200));
          deadline.Arm(7);
          std::this_thread::sleep_for(milliseconds(20));  // teardown done in time
        }
        std::this_thread::sleep_for(milliseconds(400));  // past the old deadline
        std::exit(0);
      },
      testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace uavloc::node
