#include "tools/model_shelf.h"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "agent/learned/learned_policy.h"
#include "agent/learned/trained_config.h"
#include "common/config.h"
#include "common/install_dir.h"

namespace uavloc::cli {
namespace fs = std::filesystem;

namespace {

constexpr const char* kIndexHeader = "task\tdrones\tconfig\tmodel";
constexpr const char* kIndexPath = "deploy/models/index.tsv";

std::vector<std::string> SplitTabs(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, '\t');) out.push_back(cell);
  return out;
}

// The config a model file was trained with; nullopt for a file without one.
std::optional<proto::Config> TrainedConfigOf(const std::string& path) {
  proto::PolicyPb meta;
  LoadPolicyNetwork(path, &meta);
  if (!meta.has_config()) return std::nullopt;
  return meta.config();
}

proto::Config TrainedConfig(const std::string& path) {
  std::optional<proto::Config> config = TrainedConfigOf(path);
  if (!config)
    throw std::invalid_argument(path +
                                ": carries no training config (PolicyPb.config); give "
                                "--config with the settings it was trained with");
  return *config;
}

}  // namespace

std::string DataRoot() {
  std::error_code ec;
  if (const char* env = std::getenv("UAVLOC_DATA_DIR"); env && *env) {
    if (fs::is_regular_file(fs::path(env) / kIndexPath, ec)) return env;
    throw std::invalid_argument(std::string("UAVLOC_DATA_DIR=") + env + ": has no " + kIndexPath);
  }
  std::string tried;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path root = (exe.parent_path() / "..").lexically_normal();
    if (fs::is_regular_file(root / kIndexPath, ec)) return root.string();
    tried = root.string() + ", ";
  }
  // An installed package (common/install_dir.h).
  if (const fs::path share = InstalledDataDir(); !share.empty()) {
    if (fs::is_regular_file(share / kIndexPath, ec)) return share.string();
    tried += share.string() + ", ";
  }
#ifdef UAVLOC_SOURCE_DIR
  if (fs::is_regular_file(fs::path(UAVLOC_SOURCE_DIR) / kIndexPath, ec)) return UAVLOC_SOURCE_DIR;
  tried += UAVLOC_SOURCE_DIR;
#endif
  throw std::invalid_argument("no " + std::string(kIndexPath) + " under " + tried +
                              "; set UAVLOC_DATA_DIR to the repository root");
}

std::vector<IndexRow> ReadModelIndex(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot read the model index");
  std::vector<IndexRow> rows;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // an index saved with CRLF
    const std::string where = path + ":" + std::to_string(n) + ": ";
    if (n == 1) {
      if (line != kIndexHeader)
        throw std::invalid_argument(where +
                                    "expected the header 'task<TAB>drones<TAB>config<TAB>model'");
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> cells = SplitTabs(line);
    if (cells.size() != 4)
      throw std::invalid_argument(where +
                                  "expected 4 tab-separated columns (task, drones, "
                                  "config, model), got " +
                                  std::to_string(cells.size()));
    IndexRow row{cells[0], 0, cells[2], cells[3]};
    try {
      size_t used = 0;
      row.drones = std::stoi(cells[1], &used);
      if (used != cells[1].size() || row.drones < 1 || row.drones > kMaxDronesPerWorld)
        throw std::out_of_range("drones");
    } catch (const std::exception&) {
      throw std::invalid_argument(where + "drones '" + cells[1] + "': expected 1.." +
                                  std::to_string(kMaxDronesPerWorld));
    }
    for (const IndexRow& r : rows)
      if (r.task == row.task && r.drones == row.drones)
        throw std::invalid_argument(where + "a second row for task " + row.task + ", " + cells[1] +
                                    " drones");
    rows.push_back(row);
  }
  if (rows.empty()) throw std::invalid_argument(path + ": no rows");
  return rows;
}

IndexRow FindBestModel(const std::string& task, int drones) {
  const fs::path root = DataRoot();
  const std::string path = (root / kIndexPath).string();
  std::string have;
  for (IndexRow row : ReadModelIndex(path)) {
    have += (have.empty() ? "" : ", ") + row.task + " " + std::to_string(row.drones);
    if (row.task != task || row.drones != drones) continue;
    row.config = (root / row.config).string();
    row.model = (root / row.model).string();
    return row;
  }
  throw std::invalid_argument("--policy best: " + path + " has no model for task " + task + " at " +
                              std::to_string(drones) + " drones; it has (task drones): " + have);
}

// Refuses (unless `force`) a config that makes any of `files` another drone
// than it was trained as; notes every other difference on stderr.
static void CheckTrainedAgainst(const proto::Config& config, const std::string& here,
                                const std::vector<std::string>& files, bool force) {
  for (const std::string& file : files) {
    const std::optional<proto::Config> trained = TrainedConfigOf(file);
    if (!trained) {  // nothing to check against: the given config is all there is
      std::cerr << "note: " << file << " carries no training config; running it with " << here
                << " unchecked\n";
      continue;
    }
    const TrainedEnvDiff d = CompareTrainedEnv(trained->env(), config.env());
    if (!d.drone.empty() && !force)
      throw std::invalid_argument(
          "--policy " + file + " was trained as another drone than " + here + " describes (" +
          DescribeDifferences(d.drone, "trained", "here") +
          (here == "--set" ? "); drop those --set" : "); omit --config") +
          " to run it as trained, or pass --force-config to run it so anyway");
    if (!d.drone.empty())
      std::cerr << "note: --force-config: " << file << " runs as another drone than trained: "
                << DescribeDifferences(d.drone, "trained", "here") << "\n";
    if (!d.world.empty())
      std::cerr << "note: " << file << " runs in another world than trained: "
                << DescribeDifferences(d.world, "trained", "here") << "\n";
  }
}

proto::Config ResolveEvalConfig(const std::string& config_path,
                                const std::vector<std::string>& sets,
                                const std::vector<std::string>& policy_files, bool force) {
  if (policy_files.empty() || !config_path.empty()) {
    const proto::Config config = LoadConfig(config_path, sets);
    CheckTrainedAgainst(config, config_path.empty() ? "the defaults" : config_path, policy_files,
                        force);
    return config;
  }
  // No --config: the first model's training env and swarm size are the defaults.
  const proto::Config trained = TrainedConfig(policy_files[0]);
  proto::Config config = LoadConfig("");
  *config.mutable_env() = trained.env();
  config.mutable_topology()->set_drones_per_world(trained.topology().drones_per_world());
  for (size_t i = 1; i < policy_files.size(); ++i) {
    const TrainedEnvDiff d = CompareTrainedEnv(trained.env(), TrainedConfig(policy_files[i]).env());
    std::vector<FieldDifference> all = d.drone;
    all.insert(all.end(), d.world.begin(), d.world.end());
    if (all.empty()) continue;
    throw std::invalid_argument("--policy " + policy_files[0] + " and " + policy_files[i] +
                                " were trained with other settings (" +
                                DescribeDifferences(all, policy_files[0], policy_files[i]) +
                                "); evaluate them apart, or give one --config for both");
  }
  for (const std::string& s : sets) ApplyOverride(&config, s);
  ValidateConfig(config, policy_files[0] + " (its training config)");
  if (!sets.empty()) CheckTrainedAgainst(config, "--set", policy_files, force);
  return config;
}

}  // namespace uavloc::cli
