// `uavloc serve`: one live page of a running swarm (docs/serve-api.md,
// docs/operating.md): the shared map of each world, the members, the training
// curves and a running evaluation, pushed a few times a second as
// Server-Sent Events; with --control, buttons for pause / resume / checkpoint
// / eval / stop through the acknowledged path of `uavloc ctl`, behind a random
// token printed at start.
//   uavloc serve --config F [--set k=v]... [--vendor V] [--port 8080]
//                [--bind 127.0.0.1] [--control] [--every-ms 250]
// Read-only on the bus unless --control; like status and watch, nothing in
// the run waits for it (tools/operating.h).
#include <CLI/CLI.hpp>
#include <iostream>
#include <random>

#include "common/node/node_runtime.h"
#include "tools/commands.h"
#include "tools/control.h"
#include "tools/live_state.h"
#include "tools/operating.h"
#include "tools/web_server.h"

namespace uavloc::cli {
namespace {

std::string RandomToken() {
  std::random_device dev;  // the OS's entropy: the token guards control
  std::string hex;
  for (int i = 0; i < 4; ++i) {
    char buf[9];
    std::snprintf(buf, sizeof buf, "%08x", unsigned(dev()));
    hex += buf;
  }
  return hex;
}

}  // namespace

int RunServe(int argc, char** argv) {
  CLI::App app("Serve a live page of a running swarm: map, members, curves (and control).",
               "uavloc serve");
  ToolArgs args;
  WebOptions web;
  int every_ms = 250;
  args.AddTo(app);
  app.add_option("--port", web.port, "TCP port (default 8080)")->check(CLI::Range(1, 65535));
  app.add_option("--bind", web.bind,
                 "address to listen on (default 127.0.0.1: this machine only; 0.0.0.0: every "
                 "interface, anyone who can reach it sees the run)");
  app.add_flag("--control", web.control,
               "enable the pause / resume / checkpoint / eval / stop buttons, behind a random "
               "token printed at start");
  app.add_option("--every-ms", every_ms, "update period (default 250)")->check(CLI::Range(50, 10000));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  const proto::Config config = args.Resolve("monitor");
  if (web.control && config.security().enabled())
    throw std::invalid_argument(
        "--control under DDS Security: the monitor identity serve reads with may not write "
        "Control, and ctl's may not read the map (deploy/security/make_pki.sh); steer a secure "
        "run with uavloc ctl");
  if (web.control) web.token = RandomToken();

  ToolBus bus(config, "uavloc-serve");
  LiveState state(config, *bus, web.control);
  // Control's own member reader and writer, made once here: the serve loop
  // keeps drawing while a command waits for its acknowledgements (on the web
  // thread that received it; WebServer runs one command at a time).
  std::unique_ptr<MemberTable> control_table;
  std::unique_ptr<bus::TopicWriter<bus::ControlMsg>> control_writer;
  if (web.control) {
    control_table = std::make_unique<MemberTable>(config, *bus);
    control_writer = bus->Writer<bus::ControlMsg>(bus::Topic::kControl);
  }
  WebServer server(web, [&](const std::string& command) {
    return SendControl(config, *bus, *control_table, *control_writer, command, "",
                       DefaultControlTimeoutS(command));
  });
  server.Publish(state.SnapshotJson());
  server.Start();
  const std::string url = "http://" + web.bind + ":" + std::to_string(web.port) + "/";
  if (web.control)
    std::cout << "uavloc serve: " << url << "?token=" << web.token
              << " (control on: pause, resume, checkpoint, eval, stop)" << std::endl;
  else
    std::cout << "uavloc serve: " << url << " (control off)" << std::endl;
  if (web.bind != "127.0.0.1" && web.bind != "localhost" && web.bind != "::1")
    std::cerr << "uavloc serve: listening on " << web.bind
              << ", not only this machine: whoever reaches it sees the run\n";
  std::cerr << "uavloc serve: " << bus::VendorName(config.topology().vendor()) << " domain "
            << config.topology().domain_id() << ", " << config.topology().worlds() << " world(s) x "
            << config.topology().drones_per_world() << " drone(s); Ctrl-C ends\n";

  auto next = node::Clock::now();
  while (!bus->woken()) {
    state.Drain();
    const auto now = node::Clock::now();
    if (now >= next) {
      next = now + std::chrono::milliseconds(every_ms);
      server.Publish(state.SnapshotJson());
    }
    state.Wait(*bus, std::chrono::milliseconds(std::min(every_ms, 100)));
  }
  server.Stop();
  std::cout << "uavloc serve: stopped" << std::endl;
  return 0;
}

}  // namespace uavloc::cli
