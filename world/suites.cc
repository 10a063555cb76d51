// Suite lookup, loading and generation; contract in suites.h.
#include "world/suites.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "common/install_dir.h"
#include "common/map/map_io.h"
#include "common/map/shortest_path.h"
#include "common/map/suite_io.h"
#include "world/map_gen.h"

namespace uavloc {
namespace fs = std::filesystem;
namespace {

// Seed stream of the extra starts on loaded maps (bare-map placements:
// kMapPlacementStream, world/map_gen.h).
constexpr uint64_t kExtraStartStream = 0x7374617274000005ULL;    // "start"

// FNV-1a: a stable hash of a scenario name (std::hash is not portable).
uint64_t NameHash(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

std::string Lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Natural order: digit runs compare as numbers, so map2 < map10.
bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t i1 = i, j1 = j;
      while (i1 < a.size() && std::isdigit(static_cast<unsigned char>(a[i1]))) ++i1;
      while (j1 < b.size() && std::isdigit(static_cast<unsigned char>(b[j1]))) ++j1;
      const std::string x = a.substr(i, i1 - i), y = b.substr(j, j1 - j);
      const size_t zx = std::min(x.find_first_not_of('0'), x.size());
      const size_t zy = std::min(y.find_first_not_of('0'), y.size());
      if (x.size() - zx != y.size() - zy) return x.size() - zx < y.size() - zy;
      if (int c = x.compare(zx, std::string::npos, y, zy, std::string::npos)) return c < 0;
      i = i1;
      j = j1;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

bool IsSuiteFile(const std::string& ext) {
  return ext == ".textproto" || ext == ".txtpb" || ext == ".pbtxt";
}
bool IsMapFile(const std::string& ext) { return ext == ".map" || ext == ".csv"; }

// Seeded placements for a bare map; extra starts for scenarios that have too few.
void Complete(const Scenario& loaded, const std::string& source, const SuiteOptions& o,
              std::vector<Scenario>* out) {
  BfsScratch scratch;
  if (!HasPlacement(loaded)) {
    if (o.placements < 1 || o.drones < 1) {
      throw std::invalid_argument(source +
                                  ": bare map (no target); SuiteOptions.placements and "
                                  "drones must be >= 1");
    }
    std::mt19937_64 rng(StreamSeed(kMapPlacementStream, o.seed, NameHash(loaded.name)));
    for (int k = 0; k < o.placements; ++k) {
      Scenario s;
      s.layout = loaded.layout;
      s.name = loaded.name + "_p" + std::to_string(k);
      if (!PlaceScenario(loaded.grid, std::max(o.drones, o.min_starts), rng, &s, PlacementOptions{},
                         &scratch)) {
        throw std::invalid_argument(
            source + ": cannot place a target with " + std::to_string(o.drones) +
            " starts farther than 6 cells from it (map too small or too cluttered)");
      }
      out->push_back(std::move(s));
    }
    return;
  }
  out->push_back(loaded);
  Scenario& s = out->back();
  if (int(s.starts.size()) >= o.min_starts) return;
  std::mt19937_64 rng(StreamSeed(kExtraStartStream, o.seed, NameHash(s.name)));
  if (!AddStartsNear(o.min_starts, rng, &s, PlacementOptions{}, &scratch)) {
    throw std::invalid_argument(source + ": scenario '" + s.name + "' has " +
                                std::to_string(s.starts.size()) +
                                " starts and too few free "
                                "cells outside the weak radius near start 0 to make " +
                                std::to_string(o.min_starts));
  }
}

void LoadFile(const fs::path& path, const SuiteOptions& o, std::vector<Scenario>* out) {
  const std::string ext = Lower(path.extension().string());
  if (IsSuiteFile(ext)) {
    for (const Scenario& s : LoadSuiteFile(path.string())) Complete(s, path.string(), o, out);
  } else if (IsMapFile(ext)) {
    Complete(LoadMapFile(path.string()), path.string(), o, out);
  } else {
    throw std::invalid_argument(path.string() + ": unknown file type '" + ext +
                                "'; expected .map, .csv or .textproto");
  }
}

void LoadDir(const fs::path& dir, const SuiteOptions& o, std::vector<Scenario>* out) {
  std::vector<std::string> suite_files;
  bool maps = false;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = Lower(e.path().extension().string());
    if (IsSuiteFile(ext)) suite_files.push_back(e.path().filename().string());
    maps = maps || IsMapFile(ext);
  }
  if (!maps && suite_files.empty()) {
    throw std::invalid_argument(dir.string() + ": no .map, .csv or .textproto file in directory");
  }
  if (maps) {
    std::vector<Scenario> loaded = LoadMapDir(dir.string());
    std::stable_sort(loaded.begin(), loaded.end(), [](const Scenario& a, const Scenario& b) {
      return NaturalLess(a.name, b.name);
    });
    for (const Scenario& s : loaded) Complete(s, (dir / s.name).string(), o, out);
  }
  std::sort(suite_files.begin(), suite_files.end(), NaturalLess);
  for (const std::string& f : suite_files) LoadFile(dir / f, o, out);
}

void LoadOne(const std::string& item, const SuiteOptions& o, std::vector<Scenario>* out) {
  std::string key = item;
  std::replace(key.begin(), key.end(), '_', '-');
  if (const SuiteSpec* spec = FindGeneratedSuite(key)) {
    return LoadFile(fs::path(SuitesDir()) / spec->file, o, out);
  }
  if (key == "paper-train") return LoadDir(fs::path(SuitesDir()) / "paper_train", o, out);
  std::error_code ec;
  if (fs::is_directory(item, ec)) return LoadDir(item, o, out);
  if (fs::is_regular_file(item, ec)) return LoadFile(item, o, out);
  throw std::invalid_argument("'" + item + "': no such suite, directory or file; expected " +
                              SuiteNames() +
                              ", a directory, or .map/.csv/.textproto files (comma-separated)");
}

}  // namespace

std::string SuitesDir() {
  std::error_code ec;
  if (const char* env = std::getenv("UAVLOC_SUITES_DIR"); env && *env) {
    if (fs::is_directory(env, ec)) return env;
    throw std::invalid_argument(std::string("UAVLOC_SUITES_DIR=") + env + ": not a directory");
  }
  std::string tried;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path p = (exe.parent_path() / ".." / "world" / "suites").lexically_normal();
    if (fs::is_directory(p, ec)) return p.string();
    tried = p.string() + ", ";
  }
  // An installed package (common/install_dir.h).
  if (const fs::path share = InstalledDataDir(); !share.empty()) {
    const fs::path p = share / "world" / "suites";
    if (fs::is_directory(p, ec)) return p.string();
    tried += p.string() + ", ";
  }
#ifdef UAVLOC_SOURCE_DIR
  const fs::path src = fs::path(UAVLOC_SOURCE_DIR) / "world" / "suites";
  if (fs::is_directory(src, ec)) return src.string();
  tried += src.string();
#endif
  throw std::invalid_argument("no suites directory (tried " + tried +
                              "); set UAVLOC_SUITES_DIR to world/suites of the source tree");
}

std::vector<Scenario> LoadSuite(const std::string& name_or_path, const SuiteOptions& options) {
  std::vector<std::string> items;
  size_t start = 0;
  for (size_t comma; (comma = name_or_path.find(',', start)) != std::string::npos;
       start = comma + 1) {
    items.push_back(name_or_path.substr(start, comma - start));
  }
  items.push_back(name_or_path.substr(start));
  return LoadSuite(items, options);
}

std::vector<Scenario> LoadSuite(const std::vector<std::string>& names_or_paths,
                                const SuiteOptions& options) {
  std::vector<Scenario> out;
  for (const std::string& item : names_or_paths) {
    if (item.empty()) throw std::invalid_argument("empty suite name or path in the map list");
    LoadOne(item, options, &out);
  }
  return out;
}

std::string SuiteName(proto::MapSuite suite) {
  std::string name = proto::MapSuite_Name(suite);
  for (char& c : name) c = c == '_' ? '-' : char(std::tolower(static_cast<unsigned char>(c)));
  return name;
}

std::vector<Scenario> LoadSuite(proto::MapSuite suite, const SuiteOptions& options) {
  switch (suite) {
    case proto::TEST:
    case proto::TEST_LARGE:
    case proto::PAPER_TRAIN:
    case proto::TEST_RADIO:
    case proto::TEST_MULTI:
    case proto::TEST_MOVING:
    case proto::VAL:
      return LoadSuite(SuiteName(suite), options);
    default:
      throw std::invalid_argument("suite " + proto::MapSuite_Name(suite) +
                                  " is not a fixed list; expected TEST, TEST_LARGE, TEST_RADIO, "
                                  "TEST_MULTI, TEST_MOVING, VAL or PAPER_TRAIN");
  }
}

SuiteOptions SuiteOptionsFor(int drones, uint64_t seed) {
  SuiteOptions o;
  o.drones = std::max(drones, kSuiteStarts);
  o.min_starts = drones;
  o.seed = seed;
  return o;
}

}  // namespace uavloc
