// Subcommands of the one front end, build/uavloc. Each returns the exit code;
// setup errors are thrown and turned into one clear line by main().
#pragma once

namespace uavloc::cli {

// The names MakeBaselinePolicy knows (agent/search/policy.h), for help and errors.
inline constexpr const char* kBaselineNames = "random, frontier, belief, oracle, bayes, rollout";

int RunEval(int argc, char** argv);     // tools/cmd_eval.cc
int RunCompare(int argc, char** argv);  // tools/cmd_compare.cc: the best models against the searchers
int RunRender(int argc, char** argv);   // tools/cmd_render.cc
int RunTrain(int argc, char** argv);    // tools/cmd_train.cc
int RunWorld(int argc, char** argv);    // tools/cmd_nodes.cc
int RunAgent(int argc, char** argv);    // tools/cmd_nodes.cc
int RunTrainer(int argc, char** argv);  // tools/cmd_nodes.cc
int RunConfig(int argc, char** argv);   // tools/cmd_nodes.cc: print resolved config fields
int RunGenSuites(int argc, char** argv);  // tools/cmd_gensuites.cc: regenerate world/suites
int RunStatus(int argc, char** argv);   // tools/cmd_status.cc: who is in a running swarm
int RunCtl(int argc, char** argv);      // tools/cmd_ctl.cc: pause, resume, checkpoint, eval, stop
int RunServe(int argc, char** argv);   // tools/cmd_serve.cc: the live web page
int RunWatch(int argc, char** argv);    // tools/cmd_watch.cc: the shared map from the wire

}  // namespace uavloc::cli
