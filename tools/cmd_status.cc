// `uavloc status`: who is in the run, from the Member heartbeats alone
// (read-only: one Member reader, no writer, so nothing in the run waits for it).
//   uavloc status --config F [--set k=v]... [--vendor V] [--watch | --json]
//                 [--listen-ms MS]
// Members that stopped heartbeating stay in the table as "gone" (or "left"
// after a clean exit); a new incarnation of the same role and id replaces its
// predecessor.
#include <CLI/CLI.hpp>
#include <iostream>

#include "common/node/node_runtime.h"
#include "common/report/eval_format.h"
#include "tools/commands.h"
#include "tools/operating.h"

namespace uavloc::cli {

int RunStatus(int argc, char** argv) {
  CLI::App app("List the members of a running swarm (read-only).", "uavloc status");
  ToolArgs args;
  bool watch = false, json = false;
  int listen_ms = 0;
  args.AddTo(app);
  app.add_flag("--watch", watch, "refresh the table in place every second until Ctrl-C");
  app.add_flag("--json", json, "print one StatusReport (common/proto/operating.proto) as JSON");
  app.add_option("--listen-ms", listen_ms,
                 "listen exactly this long before the first report (default: at least 3 "
                 "heartbeat periods and 3000 ms, then on until the config's trainer, worlds "
                 "and agents are heard or nobody new was for 3 s, 15 s at most: under load, "
                 "discovery of busy peers can take seconds)")
      ->check(CLI::Range(0, 600000));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (watch && json) throw std::invalid_argument("--watch and --json: pick one");
  const proto::Config config = args.Resolve("monitor");
  const int heartbeat_ms = config.topology().heartbeat_ms();

  ToolBus bus(config, "uavloc-status");
  MemberTable table(config, *bus);
  const auto t0 = node::Clock::now();
  if (listen_ms > 0) {
    table.Listen(std::chrono::milliseconds(listen_ms));
  } else {
    using ms = std::chrono::milliseconds;
    // Everyone of a training run: the trainer, the worlds and their agents (a
    // decentralized evaluation has no trainer: it settles after `quiet`).
    const auto& t = config.topology();
    const size_t expected = size_t(1 + t.worlds() * (1 + t.drones_per_world()));
    table.ListenSettled(ms(std::max(3000, 3 * heartbeat_ms)), ms(std::max(3000, 2 * heartbeat_ms)),
                        ms(std::max(15000, 6 * heartbeat_ms)), expected);
  }
  auto report = [&] {
    proto::StatusReport r;
    r.set_vendor(bus::VendorName(config.topology().vendor()));
    r.set_domain_id(config.topology().domain_id());
    r.set_listened_ms(std::chrono::duration_cast<std::chrono::milliseconds>(node::Clock::now() - t0)
                          .count());
    for (proto::MemberStatus& m : table.Rows()) *r.add_members() = std::move(m);
    return r;
  };
  if (json) {
    std::cout << ProtoJson(report()) << std::endl;
    return 0;
  }
  if (!watch) {
    const proto::StatusReport r = report();
    std::cout << FormatStatusTable(r) << std::flush;
    return r.members_size() > 0 ? 0 : 3;  // 3: nobody heard (wrong domain or vendor?)
  }
  while (!bus->woken()) {
    // Home + clear: the table is redrawn in place, like top.
    std::cout << "\x1b[H\x1b[2J" << FormatStatusTable(report())
              << "(uavloc status --watch: every second; Ctrl-C ends)\n"
              << std::flush;
    table.Listen(std::chrono::milliseconds(1000));
  }
  return 0;
}

}  // namespace uavloc::cli
