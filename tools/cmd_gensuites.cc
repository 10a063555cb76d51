// `uavloc gen-suites [--out DIR] [--check]`: regenerates the checked-in test
// suites (world/suites/*.textproto, GeneratedSuiteSpecs) from their seeds,
// deterministically; --check only compares and fails if a file differs.
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "common/map/shortest_path.h"
#include "common/map/suite_io.h"
#include "tools/commands.h"
#include "world/suites.h"

namespace uavloc::cli {
namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

int RunGenSuites(int argc, char** argv) {
  std::string out_dir;
  bool check = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      out_dir = argv[++i];
    } else if (a == "--check") {
      check = true;
    } else if (a == "--help" || a == "-h") {
      std::cout << "usage: uavloc gen-suites [--out DIR] [--check]\n"
                   "  writes DIR/test.textproto, test_large, test_radio, test_multi,\n"
                   "  test_moving, val, val_wide, val_large, val_radio, val_multi and val_moving .textproto\n"
                   "  (default DIR: the suites directory, see\n"
                   "  world/suites.h SuitesDir); --check compares only\n";
      return 0;
    } else {
      throw std::invalid_argument("gen-suites: unknown argument '" + a +
                                  "'; expected --out DIR, --check or --help");
    }
  }
  if (out_dir.empty()) out_dir = SuitesDir();
  int differ = 0;
  for (const SuiteSpec* spec : GeneratedSuiteSpecs()) {
    const std::vector<Scenario> scenarios = GenerateSuite(*spec);
    const proto::SuitePb suite = MakeSuitePb(spec->name, spec->base_seed, scenarios);
    const std::string path = out_dir + "/" + spec->file;
    double oracle = 0;
    proto::DetectionConfig det;
    BfsScratch scratch;
    for (const Scenario& s : scenarios) oracle += OracleSteps(s, 1, det, &scratch);
    std::cout << spec->name << ": " << scenarios.size() << " scenarios on " << suite.layout_size()
              << " layouts, mean oracle (1 drone) " << oracle / double(scenarios.size())
              << " moves -> " << path;
    if (check) {
      const bool same = ReadAll(path) == FormatSuite(suite, SuiteHeader(*spec));
      differ += !same;
      std::cout << (same ? " (up to date)\n" : " (DIFFERS)\n");
    } else {
      SaveSuiteFile(path, suite, SuiteHeader(*spec));
      std::cout << " (written)\n";
    }
  }
  return differ ? 1 : 0;
}

}  // namespace uavloc::cli
