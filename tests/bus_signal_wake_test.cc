// SignalWake turns SIGINT into Bus::Wake(): a node blocked in WaitAny returns
// and shuts down cleanly. Runs in a re-executed child process (threadsafe death
// test style) so that SignalWake is created before any other thread.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <thread>

#include "common/bus/bus.h"
#include "common/bus/signal_wake.h"

namespace uavloc::bus {
namespace {

// The child: a node waits for actions that never come; SIGINT must end the wait.
[[noreturn]] void NodeInterruptedBySigint() {
  std::unique_ptr<Bus> bus = MakeBus(proto::INPROC, 1, "node");
  int code = 1;
  {
    SignalWake stop([&] { bus->Wake(); });
    auto r = bus->Reader<ActionMsg>(Topic::kAction);
    std::thread node([&] { code = r->WaitAny(Millis(20000)) ? 2 : 0; });
    std::this_thread::sleep_for(Millis(50));
    kill(getpid(), SIGINT);
    node.join();
    if (stop.signals() != 1) code = 3;
  }
  std::exit(code);
}

TEST(SignalWake, SigintWakesTheBusAndTheNodeExitsCleanly) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  // GIVEN a node blocked in WaitAny with SignalWake installed
  // WHEN the process receives SIGINT
  // THEN the wait returns false, the node exits with 0 (not killed by the signal)
  EXPECT_EXIT(NodeInterruptedBySigint(), ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace uavloc::bus
