// build/uavloc — one front end, one subcommand per job or process.
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include "agent/learned/viewing_policy.h"
#include "tools/commands.h"
#include "tools/version.h"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* help;
};

const Command kCommands[] = {
    {"train", uavloc::cli::RunTrain, "in-process training (no DDS)"},
    {"eval", uavloc::cli::RunEval, "evaluate a policy on a map suite"},
    {"compare", uavloc::cli::RunCompare, "the best shipped model per swarm size against the searchers"},
    {"render", uavloc::cli::RunRender, "draw a scenario and an episode to PNG/SVG"},
    {"world", uavloc::cli::RunWorld, "DDS runtime: the world process"},
    {"agent", uavloc::cli::RunAgent, "DDS runtime: one drone's agent process"},
    {"trainer", uavloc::cli::RunTrainer, "DDS runtime: the learner process"},
    {"config", uavloc::cli::RunConfig, "print the resolved config or one field (--get a.b)"},
    {"gen-suites", uavloc::cli::RunGenSuites, "regenerate the checked-in map suites"},
    {"status", uavloc::cli::RunStatus, "members of a running swarm (read-only)"},
    {"ctl", uavloc::cli::RunCtl, "pause, resume, checkpoint, eval or stop a running swarm"},
    {"serve", uavloc::cli::RunServe, "a live web page of a running swarm (map, members, curves)"},
    {"watch", uavloc::cli::RunWatch, "draw a running world's shared map every second"},
};

void Usage() {
  std::cerr << "usage: uavloc <command> [options]   (uavloc <command> --help; uavloc --version)\n";
  for (const auto& c : kCommands) std::cerr << "  " << c.name << "\t" << c.help << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    Usage();
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) return uavloc::cli::PrintVersion();
  uavloc::EnableLearnedRolloutBase();  // env.rollout.base_policy, in every subcommand
  for (const auto& c : kCommands) {
    if (std::string(argv[1]) != c.name) continue;
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const std::exception& e) {
      std::cerr << "uavloc " << c.name << ": error: " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "uavloc: unknown command '" << argv[1] << "'\n";
  Usage();
  return 2;
}
