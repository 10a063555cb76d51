// The layers point one way (front end -> nodes -> libraries -> common), and
// each folder's README.md says so in one line, `May include: common/ ...`.
// This test reads those lines and checks every `#include "..."` of the sources
// against them, so a back-include fails here instead of in a review.
//
// Rule semantics (the READMEs' own wording):
//  - A README folder is a "room"; the most specific one governs a file (and
//    also decides which room an included file belongs to).
//  - An entry ending in / allows that room and its subfolders that have no
//    README of their own: `common/` is the top-level files + common/proto, not
//    common/map (a room). An entry without / allows exactly one file (the one
//    use: agent/learned -> world/vec_world.h).
//  - A file may always include its own room; common/proto/*.pb.h and includes
//    that name no project folder (<...>, generated IDL headers, "dds/dds.h")
//    are outside the layering.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// Folders never read for rules: not sources, or test-only code that may reach
// into any layer on purpose.
const std::set<std::string> kSkipTop = {"build", "runs", "tests", "bench", "docs", "deploy"};
const std::vector<std::string> kSourceTops = {"agent", "common", "world", "trainer", "tools"};
const std::string kRulePrefix = "May include:";

std::string Rel(const fs::path& p, const fs::path& root) {
  return p.lexically_normal().lexically_relative(root).generic_string();
}
bool StartsWith(const std::string& s, const std::string& p) {
  return s.compare(0, p.size(), p) == 0;
}

struct Rules {
  std::map<std::string, std::vector<std::string>> by_room;  // "agent/search/" -> entries
  // The most specific room whose folder contains `path` ("" if none governs it).
  std::string RoomOf(const std::string& path) const {
    std::string best;
    for (const auto& [room, entries] : by_room)
      if (StartsWith(path, room) && room.size() > best.size()) best = room;
    return best;
  }
};

// Reads every README.md's rule line; a README inside the source folders that
// has none is a problem, since its folder would silently fall to the parent's rule.
Rules ReadRules(const fs::path& root, std::vector<std::string>& problems) {
  Rules rules;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    const std::string name = it->path().filename().string();
    if (it->is_directory()) {
      if (name.starts_with(".") || (it.depth() == 0 && kSkipTop.count(name)))
        it.disable_recursion_pending();
      continue;
    }
    if (name != "README.md" || it.depth() == 0) continue;  // the root README is prose only
    const std::string room = Rel(it->path().parent_path(), root) + "/";
    std::ifstream in(it->path());
    std::string line;
    bool found = false;
    while (std::getline(in, line)) {
      if (!StartsWith(line, kRulePrefix)) continue;
      std::string rest = line.substr(kRulePrefix.size());
      for (char& c : rest)
        if (c == ',' || c == '`') c = ' ';
      std::istringstream words(rest);
      std::vector<std::string> entries;
      for (std::string w; words >> w;) entries.push_back(w);
      rules.by_room[room] = entries;
      found = true;
      break;
    }
    const std::string top = room.substr(0, room.find('/'));
    if (!found && std::count(kSourceTops.begin(), kSourceTops.end(), top))
      problems.push_back(room + "README.md: no '" + kRulePrefix + "' line");
  }
  return rules;
}

bool Allowed(const Rules& rules, const std::string& own_room, const std::string& target) {
  if (StartsWith(target, "common/proto/") && target.ends_with(".pb.h")) return true;
  const std::string target_room = rules.RoomOf(target);
  if (!target_room.empty() && target_room == own_room) return true;
  for (const std::string& e : rules.by_room.at(own_room)) {
    if (e.ends_with("/") ? StartsWith(target, e) && target_room.size() <= e.size() : target == e)
      return true;
  }
  return false;
}

}  // namespace

namespace uavloc {

// Returns one line per problem, empty when the tree at `root` keeps its rules.
std::vector<std::string> CheckLayering(const fs::path& root_in) {
  const fs::path root = fs::absolute(root_in).lexically_normal();
  std::vector<std::string> problems;
  const Rules rules = ReadRules(root, problems);
  std::set<std::string> unruled;  // folders reported once, not once per file
  static const std::regex kInclude(R"(^\s*#\s*include\s*"([^"]+)\")");
  for (const std::string& top : kSourceTops) {
    if (!fs::is_directory(root / top)) continue;
    std::vector<fs::path> sources;  // sorted: directory order is unspecified, reports should not be
    for (const auto& entry : fs::recursive_directory_iterator(root / top)) {
      const std::string ext = entry.path().extension().string();
      if (entry.is_regular_file() && (ext == ".h" || ext == ".cc")) sources.push_back(entry.path());
    }
    std::sort(sources.begin(), sources.end());
    for (const fs::path& path : sources) {
      const std::string file = Rel(path, root);
      const std::string room = rules.RoomOf(file);
      if (room.empty()) {
        const std::string folder = Rel(path.parent_path(), root) + "/";
        if (unruled.insert(folder).second)
          problems.push_back(folder + " has sources but no README.md with a '" + kRulePrefix +
                             "' line governs it");
        continue;
      }
      std::ifstream in(path);
      std::string line;
      for (int n = 1; std::getline(in, line); ++n) {
        std::smatch m;
        if (!std::regex_search(line, m, kInclude)) continue;
        std::string target = m[1].str();
        // Quoted includes look beside the includer first, as the compiler does.
        const fs::path beside = path.parent_path() / target;
        if (fs::exists(beside)) {
          target = Rel(beside, root);
          if (StartsWith(target, "..")) continue;
        } else if (const auto slash = target.find('/');
                   slash == std::string::npos ||
                   !fs::is_directory(root / target.substr(0, slash))) {
          continue;  // not a project path: generated or third-party header
        }
        if (Allowed(rules, room, target)) continue;
        std::string allowed;
        for (const std::string& e : rules.by_room.at(room))
          allowed += (allowed.empty() ? "" : " ") + e;
        problems.push_back(file + ":" + std::to_string(n) + ": includes " + target + ", but " +
                           room + "README.md allows only " +
                           (allowed.empty() ? "its own folder" : allowed));
      }
    }
  }
  return problems;
}

}  // namespace uavloc

namespace {

using uavloc::CheckLayering;

std::string Joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

// A throwaway source tree, removed when the test ends.
class TempTree {
 public:
  TempTree() {
    std::string tmpl = (fs::temp_directory_path() / "uavloc_layering_XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    root_ = tmpl;
  }
  ~TempTree() { fs::remove_all(root_); }
  void Write(const std::string& rel, const std::string& text) const {
    fs::create_directories((root_ / rel).parent_path());
    std::ofstream(root_ / rel) << text;
  }
  const fs::path& root() const { return root_; }

 private:
  fs::path root_;
};

// The skeleton of a layered tree: common at the bottom, agent on it, trainer on both.
void WriteCleanTree(const TempTree& t) {
  t.Write("README.md", "Prose only; the root has no rule.\n");
  t.Write("common/README.md", "Basics.\nMay include: common/\n");
  t.Write("common/map/README.md", "Maps.\nMay include: common/\n");
  t.Write("agent/README.md", "Agents.\nMay include: `common/, common/map/`\n");
  t.Write("trainer/README.md", "Trainer.\nMay include: agent/ common/ common/map/\n");
  t.Write("world/README.md", "World.\nMay include: common/\n");
  t.Write("common/grid.h", "#include <vector>\n#include \"common/proto/config.pb.h\"\n");
  t.Write("common/bus/fastdds/conv.h",
          "#include \"uavlocPubSubTypes.h\"\n#include \"dds/dds.h\"\n");
  t.Write("common/map/map.h",
          "#include \"common/grid.h\"\n#include \"common/bus/fastdds/conv.h\"\n");
  t.Write("agent/policy.h", "#include \"common/map/map.h\"\n#include \"common/grid.h\"\n");
  t.Write("agent/policy.cc", "#include \"policy.h\"\n");  // beside the includer
  t.Write("trainer/learner.cc", "#include \"agent/policy.h\"\n#include \"trainer/learner.h\"\n");
  t.Write("world/world.h", "#include \"common/grid.h\"\n");
  t.Write("tests/x_test.cc", "#include \"trainer/learner.cc\"\n");  // tests/ is not checked
}

}  // namespace

TEST(Layering, RealTreePasses) {
  const std::vector<std::string> problems = CheckLayering(UAVLOC_SOURCE_DIR);
  EXPECT_TRUE(problems.empty()) << Joined(problems);
}

TEST(Layering, CleanTemporaryTreePasses) {
  TempTree t;
  WriteCleanTree(t);
  const std::vector<std::string> problems = CheckLayering(t.root());
  EXPECT_TRUE(problems.empty()) << Joined(problems);
}

TEST(Layering, PlantedBackIncludesAreReported) {
  TempTree t;
  WriteCleanTree(t);
  t.Write("common/bad.cc", "#include \"common/grid.h\"\n#include \"agent/policy.h\"\n");
  t.Write("agent/bad.h", "// a comment\n  #  include \"trainer/learner.h\"\n");
  const std::vector<std::string> problems = CheckLayering(t.root());
  ASSERT_EQ(problems.size(), 2u) << Joined(problems);
  EXPECT_EQ(problems[0],
            "agent/bad.h:2: includes trainer/learner.h, but agent/README.md allows only common/ "
            "common/map/");
  EXPECT_EQ(problems[1],
            "common/bad.cc:2: includes agent/policy.h, but common/README.md allows only common/");
}

TEST(Layering, PrefixStopsAtRoomsWithTheirOwnReadme) {
  TempTree t;
  WriteCleanTree(t);
  // common/ means the top-level room: common/map/ has its own README, so it is not included.
  t.Write("common/config.h", "#include \"common/map/map.h\"\n");
  // An entry without a trailing / allows that one file only.
  t.Write("world/sim/README.md", "May include: common/ world/vec_world.h\n");
  t.Write("world/sim/ok.h", "#include \"world/vec_world.h\"\n");
  t.Write("world/sim/bad.h", "#include \"world/world.h\"\n");
  const std::vector<std::string> problems = CheckLayering(t.root());
  ASSERT_EQ(problems.size(), 2u) << Joined(problems);
  EXPECT_EQ(problems[0].rfind("common/config.h:1: includes common/map/map.h", 0), 0u)
      << problems[0];
  EXPECT_EQ(problems[1].rfind("world/sim/bad.h:1: includes world/world.h", 0), 0u) << problems[1];
}

TEST(Layering, FolderWithoutRuleIsReported) {
  TempTree t;
  WriteCleanTree(t);
  t.Write("tools/main.cc", "#include \"trainer/learner.h\"\n");  // no tools/README.md
  t.Write("world/sub/README.md", "World helpers, but the rule line is missing.\n");
  const std::vector<std::string> problems = CheckLayering(t.root());
  ASSERT_EQ(problems.size(), 2u) << Joined(problems);
  EXPECT_EQ(problems[0], "world/sub/README.md: no 'May include:' line");
  EXPECT_EQ(problems[1],
            "tools/ has sources but no README.md with a 'May include:' line governs it");
}
