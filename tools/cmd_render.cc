// `uavloc render`: runs one episode of a policy on one scenario and draws it
// (common/report/render.h: replica states like the paper's Figure 1, paths, starts,
// target and signal radii; with env.links the links up at the last step) as PNG or SVG.
//   uavloc render --maps M... --scenario NAME|INDEX --policy P [--drones N]
//                 --out FILE.png|FILE.svg [--config F] [--set k=v]...
//                 [--placements K] [--seed S] [--cells FILE [--cells-step S]]
//                 [--force-config]   (a model without --config: its training env)
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "common/config.h"
#include "common/report/render.h"
#include "tools/commands.h"
#include "tools/model_shelf.h"
#include "trainer/evaluate.h"
#include "world/suites.h"
#include "world/world.h"

namespace uavloc::cli {

// Shared with `uavloc eval` (defined in tools/cmd_eval.cc).
std::unique_ptr<Policy> MakeCliPolicy(const std::string& spec, const proto::EnvConfig& env,
                                      uint64_t seed, bool deterministic = true);
std::vector<Scenario> LoadCliMaps(const std::vector<std::string>& maps, int drones, int placements,
                                  uint64_t seed);
std::vector<std::string> PolicyFiles(const std::vector<std::string>& specs);

namespace {

// --scenario: an exact scenario name, else a 0-based index.
size_t PickScenario(const std::vector<Scenario>& scenarios, const std::string& which) {
  for (size_t i = 0; i < scenarios.size(); ++i) {
    if (scenarios[i].name == which) return i;
  }
  size_t pos = 0;
  long index = -1;
  try {
    index = std::stol(which, &pos);
  } catch (const std::exception&) {
    pos = 0;
  }
  if (pos != which.size() || index < 0 || size_t(index) >= scenarios.size()) {
    throw std::invalid_argument("--scenario '" + which + "': expected a scenario name (e.g. '" +
                                scenarios.front().name + "') or an index 0.." +
                                std::to_string(scenarios.size() - 1));
  }
  return size_t(index);
}

bool HasPictureExtension(const std::string& path) {
  auto ends = [&](const char* ext) {
    const std::string e(ext);
    if (path.size() < e.size()) return false;
    std::string tail = path.substr(path.size() - e.size());
    for (char& c : tail) c = char(std::tolower(static_cast<unsigned char>(c)));
    return tail == e;
  };
  return ends(".png") || ends(".svg");
}

// The in-process counterpart of `uavloc watch --cells`: the replica a fully
// sharing swarm holds after `step` (paths are start + one cell per active
// step, so the first step + 1 entries; -1 = all), same format.
void WriteCellStates(const std::string& path, const Grid& grid,
                     std::vector<std::vector<Cell>> paths, int step) {
  if (step >= 0)
    for (auto& p : paths)
      if (p.size() > size_t(step) + 1) p.resize(size_t(step) + 1);
  const std::vector<uint8_t> states = StatesFromPaths(grid, paths);
  std::ofstream o(path);
  o << "step " << step << " rows " << grid.rows() << " cols " << grid.cols() << "\n";
  for (int r = 0; r < grid.rows(); ++r) {
    for (int c = 0; c < grid.cols(); ++c) o << int(states[size_t(grid.Index({r, c}))]);
    o << "\n";
  }
  if (!o) throw std::invalid_argument("--cells '" + path + "': cannot write");
}

// ", crashed: drone 3 at step 41, ..." for the drones whose path ends
// before the episode does (a drone that crashes during step s has s cells).
std::string CrashedDrones(const EpisodeResult& r) {
  std::string out;
  for (size_t d = 0; d < r.paths.size(); ++d) {
    if (r.paths[d].size() >= size_t(r.steps) + 1) continue;
    out += (out.empty() ? ", crashed: drone " : ", drone ") + std::to_string(d) + " at step " +
           std::to_string(r.paths[d].size());
  }
  return out;
}

}  // namespace

int RunRender(int argc, char** argv) {
  CLI::App app("Draw one episode of a policy on one scenario (PNG or SVG).", "uavloc render");
  std::string policy_spec = "belief", scenario = "0", out, config_path;
  std::vector<std::string> maps, sets;
  int drones = 0, placements = 10;
  int64_t seed = -1;
  bool force_config = false;
  app.add_option("--maps", maps,
                 "suite name (" + SuiteNames() + "), directory or map files")
      ->required();
  app.add_option("--scenario", scenario, "scenario name or 0-based index (default 0)");
  app.add_option("--policy", policy_spec,
                 std::string("baseline (") + kBaselineNames + ") or checkpoint / policy file");
  app.add_option("--drones", drones, "drones (default: config topology.drones_per_world)")
      ->check(CLI::Range(1, kMaxDronesPerWorld));
  app.add_option("--out", out, "output picture, .png or .svg")->required();
  app.add_option("--config", config_path, "experiment config (text-format proto)");
  app.add_option("--set", sets, "override a config field, a.b=value (repeatable)");
  app.add_flag("--force-config", force_config,
               "run a model with --config even where it makes it another drone than trained");
  app.add_option("--placements", placements, "placements per bare .map file")
      ->check(CLI::Range(1, 1000));
  app.add_option("--seed", seed, "seed of the policy and of placements (default: config seed)")
      ->check(CLI::NonNegativeNumber);
  bool field = false;
  app.add_flag("--field", field,
               "colour free cells by the received strength at the start (env.radio: through "
               "walls, with shadowing) instead of the replica states");
  std::string cells;
  int cells_step = -1;
  app.add_option("--cells", cells,
                 "also write the merged replica's cell states (0-4, the format of uavloc watch "
                 "--cells) here");
  app.add_option("--cells-step", cells_step,
                 "... as they were after this step (default: the episode's end)")
      ->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (!HasPictureExtension(out)) {
    throw std::invalid_argument("--out '" + out + "': expected a file ending in .png or .svg");
  }
  const proto::Config config =
      ResolveEvalConfig(config_path, sets, PolicyFiles({policy_spec}), force_config);
  if (drones == 0) drones = std::max(1, config.topology().drones_per_world());
  const uint64_t s = seed >= 0 ? uint64_t(seed) : config.seed();
  const std::vector<Scenario> all = LoadCliMaps(maps, drones, placements, s);
  const std::vector<Scenario> one = {all[PickScenario(all, scenario)]};
  auto policy = MakeCliPolicy(policy_spec, config.env(), s);
  const EvalReport report = Evaluate(*policy, one, drones, config.env(), /*record_paths=*/true);
  const EpisodeResult& r = report.episodes.front();

  EpisodeDrawing d;
  d.scenario = &one.front();
  d.paths = r.paths;
  d.links = LinkPairs(r.final_heard);  // env.links; none when off (heard is 0)
  World start(config.env());  // the targets (env.targets) and the field at the start
  start.Reset(one.front(), drones, 0);
  d.targets = start.target_cells();
  if (field) {
    const Grid& g = one.front().grid;
    d.field.resize(size_t(g.size()));
    for (int i = 0; i < g.size(); ++i) d.field[size_t(i)] = start.MeanSignalAt(g.CellAt(i));
  }
  d.radii = {config.env().signal().strong_radius(), config.env().signal().moderate_radius(),
             config.env().signal().weak_radius()};
  d.title = r.scenario + ": " + report.policy + ", " + std::to_string(drones) + " drone" +
            (drones > 1 ? "s" : "") + ", " + (r.success ? "localized" : "not localized") +
            (r.targets > 1 ? " (" + std::to_string(r.found_steps.size()) + " of " +
                                 std::to_string(r.targets) + " targets)"
                           : std::string()) +
            " in " + std::to_string(r.steps) + " steps (oracle " + std::to_string(r.oracle) + ")" +
            CrashedDrones(r);
  RenderEpisode(out, d);
  std::cout << d.title << " -> " << out << "\n";
  if (!cells.empty()) WriteCellStates(cells, one.front().grid, r.paths, cells_step);
  return 0;
}

}  // namespace uavloc::cli
