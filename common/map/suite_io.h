// Scenario suites as text-format proto::SuitePb files (common/proto/scenario.proto,
// world/suites/*.textproto): named layouts (rows of '.' free / '#' obstacle)
// and placements (target + starts) on them.
//
// Loading checks everything a hand-edited file can get wrong and throws one
// std::invalid_argument whose message starts "<file>:<line>:<column>: " (1-based)
// and names the field, e.g.
//   test.textproto:812:3: placement 12 start 1 (row 5, col 7) is on an obstacle
//   of layout 'test_L3'; expected a free cell
// Each scenario then passes ValidateScenario (common/map/map_io.h): distinct starts,
// target reachable from every start.
//
// Scenario naming: layout L's k-th placement (0-based, file order) is named
// "<L>_p<k>"; Scenario.layout = L. Placements keep their file order.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/grid.h"
#include "common/proto/scenario.pb.h"

namespace uavloc {

// Parses and checks `text`; `source` (usually the file path) prefixes errors.
std::vector<Scenario> ParseSuite(const std::string& text, const std::string& source);
// Reads `path` and parses it (unreadable files throw naming the path).
std::vector<Scenario> LoadSuiteFile(const std::string& path);

// Builds the message for `scenarios`: one LayoutPb per distinct Scenario.layout
// (in first-use order; scenarios of one layout must share the same grid, else
// std::invalid_argument) and one PlacementPb per scenario.
proto::SuitePb MakeSuitePb(const std::string& name, uint64_t generator_seed,
                           const std::vector<Scenario>& scenarios);
// Text form: `header` lines as '#' comments, then the message with one line per
// layout row and one line per placement (diff-friendly, stable across runs).
std::string FormatSuite(const proto::SuitePb& suite, const std::string& header);
// Writes FormatSuite atomically (temp file + rename). Throws std::runtime_error.
void SaveSuiteFile(const std::string& path, const proto::SuitePb& suite, const std::string& header);

}  // namespace uavloc
