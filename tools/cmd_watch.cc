// `uavloc watch`: the swarm's shared map as the wire carries it, redrawn
// every second (read-only: MapDelta, Observation and Member readers).
//   uavloc watch --config F [--set k=v]... [--vendor V] --world-id W --out live.png|live.svg
//                [--env E] [--every-ms MS] [--cells FILE]
// The map is rebuilt from the wire as tools/map_watch.h says. The picture is
// drawn like `uavloc render` (cell states, paths, starts) but without the
// target: no message names its cell — the title says when it was found.
// Each frame is written to a temporary file and renamed, so an image viewer
// that reloads on change (eog, feh --reload 1, a browser tab for .svg) never
// shows half a picture. It ends on Ctrl-C or when world W and its agents
// have left (or been silent for topology.member_timeout_ms);
// --cells then writes the last episode's cell states (a test compares them
// with `uavloc render --cells` of the same episode in-process).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include "common/node/node_runtime.h"
#include "common/report/render.h"
#include "tools/commands.h"
#include "tools/map_watch.h"
#include "tools/operating.h"

namespace uavloc::cli {
namespace {

void WriteFrame(const MapWatch& w, int world_id, int env, const std::string& out) {
  int64_t id = 0;
  const WatchedEpisode* ep = w.Current(&id);
  if (ep == nullptr) return;
  Scenario s;  // only what the wire tells: the plan's size and the starts
  s.name = "world " + std::to_string(world_id);
  s.grid = Grid(w.rows(), w.cols());
  EpisodeDrawing d;
  d.scenario = &s;
  d.paths = ep->paths;
  for (const auto& [a, b] : LinkPairs(ep->heard))  // env.links: the links up, drones seen
    if (!d.paths[size_t(a)].empty() && !d.paths[size_t(b)].empty()) d.links.emplace_back(a, b);
  d.states.resize(size_t(w.rows()) * w.cols());
  for (size_t i = 0; i < d.states.size(); ++i) d.states[i] = ep->replica.StateAt(int(i));
  d.radii = {};
  d.show_target = false;
  d.title = "world " + std::to_string(world_id) + " env " + std::to_string(env) + " episode " +
            std::to_string(id) + ", step " + std::to_string(ep->step) + " (tick " +
            std::to_string(w.tick()) + "): " +
            (ep->done ? (ep->success ? "target localized" : "ended, not localized")
                      : "searching");
  // Same extension, so RenderEpisode picks the format; rename is atomic.
  const size_t slash = out.find_last_of('/');
  const std::string tmp = out.substr(0, slash + 1) + ".watch-tmp-" + out.substr(slash + 1);
  RenderEpisode(tmp, d);
  if (std::rename(tmp.c_str(), out.c_str()) != 0)
    throw std::runtime_error(out + ": cannot rename " + tmp + " onto it");
}

void WriteCells(const MapWatch& w, const std::string& path) {
  int64_t id = 0;
  const WatchedEpisode* ep = w.Current(&id);
  std::ofstream o(path);
  if (ep == nullptr) throw std::runtime_error("--cells: no episode of this env was seen");
  o << "episode " << id << " step " << ep->step << " rows " << w.rows() << " cols " << w.cols()
    << "\n";
  for (int r = 0; r < w.rows(); ++r) {
    for (int c = 0; c < w.cols(); ++c) o << int(ep->replica.State({r, c}));
    o << "\n";
  }
  if (!o) throw std::runtime_error(path + ": cannot write");
}

}  // namespace

int RunWatch(int argc, char** argv) {
  CLI::App app("Draw the swarm's shared map from the wire, every second (read-only).",
               "uavloc watch");
  ToolArgs args;
  std::string out, cells;
  int world_id = 0, env = 0, every_ms = 1000;
  args.AddTo(app);
  app.add_option("--world-id", world_id, "the world to watch")->check(CLI::Range(0, 1023));
  app.add_option("--env", env, "env of a vectorised world (default 0)")->check(CLI::Range(0, 4095));
  app.add_option("--out", out, "picture, .png or .svg, rewritten every frame")->required();
  app.add_option("--every-ms", every_ms, "frame period (default 1000)")->check(CLI::Range(100, 60000));
  app.add_option("--cells", cells, "at the end, write the episode's cell states (0-4) here");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  const proto::Config config = args.Resolve("monitor");
  const int drones = config.topology().drones_per_world();

  ToolBus bus(config, "uavloc-watch");
  auto obs_r = bus->Reader<bus::ObservationMsg>(bus::Topic::kObservation);
  auto delta_r = bus->Reader<bus::MapDeltaMsg>(bus::Topic::kMapDelta);
  MemberTable members(config, *bus);
  MapWatch w(world_id, env, drones);
  std::vector<bus::ObservationMsg> obs;
  std::vector<bus::MapDeltaMsg> deltas;
  auto drain = [&] {
    // Observations first: they create the episode a delta belongs to.
    while (obs_r->Take(&obs, 64) > 0)
      for (const auto& m : obs) w.OnObservation(m);
    while (delta_r->Take(&deltas, 64) > 0)
      for (const auto& m : deltas) w.OnDelta(m);
    members.Drain();
  };
  auto next_frame = node::Clock::now();
  int64_t frames = 0;
  std::optional<node::Clock::time_point> left;
  bool said_heard = false;
  auto last_wait_note = node::Clock::now();
  for (;;) {
    drain();
    const auto now = node::Clock::now();
    // Say what we wait for (stderr: stdout carries the final summary only).
    if (members.membership().Seen(bus::MemberRole::kWorld, world_id)) {
      if (!said_heard) std::cerr << "uavloc watch: world " << world_id << " heard\n" << std::flush;
      said_heard = true;
    } else if (now - last_wait_note > std::chrono::seconds(5)) {
      last_wait_note = now;
      std::cerr << "uavloc watch: waiting for world " << world_id << " on "
                << bus::VendorName(config.topology().vendor()) << " domain "
                << config.topology().domain_id() << "\n" << std::flush;
    }
    // The world has left (LEAVING, or silent for member_timeout_ms: LEAVING is
    // best-effort and may be lost), and so has every agent of it we heard: an
    // agent sends its last delta (of the final readings) before it leaves, and
    // under load that can be seconds after the world's end. Then linger half
    // a second for deltas still in flight.
    const Membership& m = members.membership();
    const bool world_seen = m.Seen(bus::MemberRole::kWorld, world_id);
    bool agents_left = true;
    for (int d = 0; d < drones; ++d)
      agents_left = agents_left && !m.Alive(bus::MemberRole::kAgent, AgentId(world_id, d), now);
    if (!left && world_seen && w.tick() >= 0 && agents_left &&
        !m.Alive(bus::MemberRole::kWorld, world_id, now))
      left = now;
    const bool end = bus->woken() || (left && now - *left > std::chrono::milliseconds(500));
    if (now >= next_frame || end) {
      next_frame = now + std::chrono::milliseconds(every_ms);
      WriteFrame(w, world_id, env, out);
      frames += w.tick() >= 0;
    }
    if (end) break;
    bus->WaitAny({obs_r.get(), delta_r.get(), members.reader()}, std::chrono::milliseconds(100));
  }
  if (!cells.empty()) WriteCells(w, cells);
  std::cout << "uavloc watch: " << frames << " frames of world " << world_id << " env " << env
            << " written to " << out << "\n";
  return 0;
}

}  // namespace uavloc::cli
