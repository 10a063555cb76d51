// DDS runtime processes (world, agent, trainer). Implemented by the DDS runtime issue.
#include <iostream>

#include "tools/commands.h"

namespace uavloc::cli {
static int NotYet(const char* what) {
  std::cerr << "uavloc " << what << ": the DDS runtime is not part of this build yet\n";
  return 2;
}
int RunWorld(int, char**) { return NotYet("world"); }
int RunAgent(int, char**) { return NotYet("agent"); }
int RunTrainer(int, char**) { return NotYet("trainer"); }
}  // namespace uavloc::cli
