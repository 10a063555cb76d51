// Map files -> Scenarios (DESIGN §2), and the checks every scenario must pass.
//
// Two formats, chosen by file extension:
//   .map  MovingAI benchmark format (Sturtevant 2012, "Benchmarks for Grid-Based
//         Pathfinding"): "type octile", "height N", "width M", "map", then N rows
//         of M chars; '.', 'G', 'S' free, any other printable char an obstacle.
//         A bare .map has no target and no starts: the Scenario comes back with
//         target {-1, -1} and empty starts (HasPlacement() is false) and is
//         checked with ValidateGrid only; whoever places a target validates then.
//   .csv  The authors' format (leonfdo/Single_Multi_drone, maps_multi/):
//         comma-separated rows, LF or CRLF; '0' free, '1' obstacle, '*' the
//         target, '+' a drone start (both on free cells). '.' is accepted as
//         a mistyped ',' (train_map23.csv line 6 has "0.0" for "0,0"; every
//         row must still have the first row's field count). Starts are taken
//         in row-major order (DESIGN §5: the first N for N drones).
// Scenario.name is the file stem. Scenario.layout is the stem for .map files and
// "<rows>x<cols>" for CSV files: the authors' 8 layouts differ by size, and their
// ~10 placements per layout are separate files (world/suites/paper_train/PROVENANCE.md).
//
// Every error is one std::invalid_argument whose message starts
// "<file>:<line>:<column>: " (1-based; column counts characters) or "<file>: "
// when no position applies, then says what was expected. No input crashes.
#pragma once

#include <string>
#include <vector>

#include "common/grid.h"

namespace uavloc {

// Side limits of any map, in cells (inclusive).
inline constexpr int kMinMapSide = 3;
inline constexpr int kMaxMapSide = 1024;
// Files larger than this are rejected before parsing (a 1024 x 1024 CSV is ~2 MiB).
inline constexpr size_t kMaxMapFileBytes = size_t(8) << 20;

// Loads one .map or .csv file (extension is case-insensitive). Throws
// std::invalid_argument for unreadable files, unknown extensions and any format
// or validity error. CSV scenarios pass ValidateScenario; .map grids ValidateGrid.
Scenario LoadMapFile(const std::string& path);

// Every .map and .csv file directly in `dir`, sorted by file name (byte order).
// Throws std::invalid_argument if `dir` is not a directory, has no map file, or
// any file fails to load.
std::vector<Scenario> LoadMapDir(const std::string& dir);

// Parsers on file contents; `source` names the input in error messages and
// `name` becomes Scenario.name.
Scenario ParseMovingAiMap(const std::string& text, const std::string& source,
                          const std::string& name);
Scenario ParseCsvMap(const std::string& text, const std::string& source, const std::string& name);

// True when the scenario has a target (bare MovingAI maps have none).
inline bool HasPlacement(const Scenario& s) { return s.target.row >= 0 && s.target.col >= 0; }

// Throws std::invalid_argument naming `source` unless both sides are in
// [kMinMapSide, kMaxMapSide] and the obstacle vector matches the size.
void ValidateGrid(const Grid& grid, const std::string& source);

// Throws std::invalid_argument naming `source` and the offending start / target
// unless: the grid passes ValidateGrid; the target is in bounds and free; there
// is at least one start; every start is in bounds, free and distinct from the
// others; and the target is reachable from every start under the move rules
// (8-connected, a diagonal move is blocked when both orthogonal cells it passes
// are obstacles — Grid::MoveCrashes; BFS of common/map/shortest_path.h).
void ValidateScenario(const Scenario& scenario, const std::string& source);

// Suite layout rows (common/proto/scenario.proto LayoutPb): '.' free, '#'
// obstacle, nothing else. ParseLayoutRows throws naming `source`, the row
// (1-based, as "row R") and column; the grid must pass ValidateGrid.
Grid ParseLayoutRows(const std::vector<std::string>& rows, const std::string& source);
std::vector<std::string> FormatLayoutRows(const Grid& grid);

// Writers (inverse of the parsers; used by tools and round-trip tests).
std::string FormatMovingAiMap(const Grid& grid);
// Requires HasPlacement; marks the target '*' and the starts '+', LF line ends.
std::string FormatCsvMap(const Scenario& scenario);

}  // namespace uavloc
