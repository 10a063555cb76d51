// `uavloc ctl`: one Control command, acknowledged end to end.
//   uavloc ctl --config F [--set k=v]... [--vendor V] [--timeout-s S] [--json]
//              pause | resume | checkpoint | eval [--suite S] | stop
// What each command waits for: tools/control.h (shared with `uavloc serve`).
// Exit 0 when done, 1 with the reason on failure or timeout.
#include <CLI/CLI.hpp>
#include <iostream>

#include "common/report/eval_format.h"
#include "tools/commands.h"
#include "tools/control.h"
#include "tools/operating.h"

namespace uavloc::cli {

int RunCtl(int argc, char** argv) {
  CLI::App app("Send one command to a running swarm and wait for its acknowledgement.",
               "uavloc ctl");
  ToolArgs args;
  std::string command, suite;
  int timeout_s = 0;
  bool json = false;
  app.add_option("command", command, "pause, resume, checkpoint, eval or stop")
      ->required()
      ->check(CLI::IsMember({"pause", "resume", "checkpoint", "eval", "stop"}));
  args.AddTo(app);
  app.add_option("--suite", suite, "eval: suite name or map directory (default eval.suite)");
  app.add_option("--timeout-s", timeout_s,
                 "give up after this long (default 30 s; eval 300 s: it evaluates a whole suite)")
      ->check(CLI::Range(1, 86400));
  app.add_flag("--json", json, "print one ControlReport (common/proto/operating.proto) as JSON");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (!suite.empty() && command != "eval") throw std::invalid_argument("--suite: only with eval");
  if (suite.size() > bus::kMaxSuiteName) throw std::invalid_argument("--suite: over 128 characters");
  if (timeout_s == 0) timeout_s = DefaultControlTimeoutS(command);
  const proto::Config config = args.Resolve("ctl");

  ToolBus bus(config, "uavloc-ctl");
  MemberTable table(config, *bus);
  auto writer = bus->Writer<bus::ControlMsg>(bus::Topic::kControl);
  const proto::ControlReport report =
      SendControl(config, *bus, table, *writer, command, suite, timeout_s);
  if (json) {
    std::cout << ProtoJson(report) << std::endl;
  } else {
    for (const proto::MemberStatus& a : report.acks())
      std::cout << a.role() << " " << a.id() << ": " << a.control_note() << "\n";
    if (report.ok())
      std::cout << command << ": done in " << report.elapsed_ms() << " ms\n";
    else
      std::cerr << "uavloc ctl " << command << ": " << report.error() << "\n";
  }
  return report.ok() ? 0 : 1;
}

}  // namespace uavloc::cli
