// Scenario validation and the layout-row / map writers
// (contracts in map_io.h; the parsers are in map_io.cc).
#include <stdexcept>

#include "common/map/map_io.h"
#include "common/map/shortest_path.h"

namespace uavloc {
namespace {

[[noreturn]] void Fail(const std::string& source, const std::string& what) {
  throw std::invalid_argument(source + ": " + what);
}
std::string Where(Cell c) {
  return "(row " + std::to_string(c.row) + ", col " + std::to_string(c.col) + ")";
}

}  // namespace

void ValidateGrid(const Grid& grid, const std::string& source) {
  for (const auto& [n, what] : {std::pair{grid.rows(), "rows"}, std::pair{grid.cols(), "cols"}}) {
    if (n < kMinMapSide || n > kMaxMapSide) {
      Fail(source, "map has " + std::to_string(n) + " " + what + "; expected " +
                       std::to_string(kMinMapSide) + ".." + std::to_string(kMaxMapSide));
    }
  }
  if (grid.raw().size() != size_t(grid.size())) {
    Fail(source, "grid data holds " + std::to_string(grid.raw().size()) + " cells; expected " +
                     std::to_string(grid.size()));
  }
}

void ValidateScenario(const Scenario& scenario, const std::string& source) {
  const Grid& g = scenario.grid;
  ValidateGrid(g, source);
  const std::string size = std::to_string(g.rows()) + "x" + std::to_string(g.cols());
  if (!g.InBounds(scenario.target)) {
    Fail(source, "target " + Where(scenario.target) + " is outside the " + size + " map");
  }
  if (g.IsObstacle(scenario.target)) {
    Fail(source, "target " + Where(scenario.target) + " is on an obstacle; expected a free cell");
  }
  for (size_t k = 0; k < scenario.extra_targets.size(); ++k) {
    const Cell t = scenario.extra_targets[k];
    const std::string which = "extra target " + std::to_string(k) + " " + Where(t);
    if (!g.InBounds(t)) Fail(source, which + " is outside the " + size + " map");
    if (g.IsObstacle(t)) Fail(source, which + " is on an obstacle; expected a free cell");
    if (t == scenario.target) Fail(source, which + " is the cell of the target");
    for (size_t j = 0; j < k; ++j) {
      if (scenario.extra_targets[j] == t)
        Fail(source, which + " is the cell of extra target " + std::to_string(j));
    }
  }
  if (scenario.starts.empty()) Fail(source, "no drone start; expected at least one");
  std::vector<int> first_start(size_t(g.size()), -1);
  for (size_t i = 0; i < scenario.starts.size(); ++i) {
    const Cell c = scenario.starts[i];
    const std::string which = "start " + std::to_string(i) + " " + Where(c);
    if (!g.InBounds(c)) Fail(source, which + " is outside the " + size + " map");
    if (g.IsObstacle(c)) Fail(source, which + " is on an obstacle; expected a free cell");
    int& seen = first_start[size_t(g.Index(c))];
    if (seen >= 0) Fail(source, which + " is the cell of start " + std::to_string(seen));
    seen = int(i);
  }
  const std::vector<int> dist = BfsDistances(g, scenario.target);
  for (size_t i = 0; i < scenario.starts.size(); ++i) {
    const Cell c = scenario.starts[i];
    if (dist[size_t(g.Index(c))] < 0) {
      Fail(source, "start " + std::to_string(i) + " " + Where(c) + " cannot reach the target " +
                       Where(scenario.target) + " (8-connected, no diagonal squeeze)");
    }
  }
  // Reachable from the target, hence from every start.
  for (size_t k = 0; k < scenario.extra_targets.size(); ++k) {
    const Cell t = scenario.extra_targets[k];
    if (dist[size_t(g.Index(t))] < 0) {
      Fail(source, "extra target " + std::to_string(k) + " " + Where(t) +
                       " cannot be reached from the starts (8-connected, no diagonal squeeze)");
    }
  }
}

Grid ParseLayoutRows(const std::vector<std::string>& rows, const std::string& source) {
  if (rows.empty())
    Fail(source, "layout has no rows; expected rows of '.' (free) and '#' (obstacle)");
  if (rows.size() > size_t(kMaxMapSide) || rows[0].size() > size_t(kMaxMapSide)) {
    Fail(source, "layout is larger than " + std::to_string(kMaxMapSide) + " cells per side");
  }
  Grid g(int(rows.size()), int(rows[0].size()));
  for (int r = 0; r < g.rows(); ++r) {
    const std::string& row = rows[size_t(r)];
    const std::string at = "row " + std::to_string(r + 1);
    if (row.size() != size_t(g.cols())) {
      Fail(source, at + ": has " + std::to_string(row.size()) + " chars; expected " +
                       std::to_string(g.cols()) + " (as row 1)");
    }
    for (int c = 0; c < g.cols(); ++c) {
      const char ch = row[size_t(c)];
      if (ch != '.' && ch != '#') {
        Fail(source, at + ", column " + std::to_string(c + 1) +
                         ": expected '.' (free) or '#' (obstacle), got byte " +
                         std::to_string(static_cast<unsigned char>(ch)));
      }
      g.SetObstacle({r, c}, ch == '#');
    }
  }
  ValidateGrid(g, source);
  return g;
}

std::vector<std::string> FormatLayoutRows(const Grid& grid) {
  std::vector<std::string> rows(size_t(grid.rows()), std::string(size_t(grid.cols()), '.'));
  for (int r = 0; r < grid.rows(); ++r) {
    for (int c = 0; c < grid.cols(); ++c) {
      if (grid.IsObstacle({r, c})) rows[size_t(r)][size_t(c)] = '#';
    }
  }
  return rows;
}

std::string FormatMovingAiMap(const Grid& grid) {
  std::string out = "type octile\nheight " + std::to_string(grid.rows()) + "\nwidth " +
                    std::to_string(grid.cols()) + "\nmap\n";
  for (int r = 0; r < grid.rows(); ++r) {
    for (int c = 0; c < grid.cols(); ++c) out += grid.IsObstacle({r, c}) ? '@' : '.';
    out += '\n';
  }
  return out;
}

std::string FormatCsvMap(const Scenario& scenario) {
  const Grid& g = scenario.grid;
  std::vector<char> mark(size_t(g.size()), 0);
  for (int i = 0; i < g.size(); ++i) mark[size_t(i)] = g.raw()[size_t(i)] ? '1' : '0';
  for (const Cell c : scenario.starts) {
    if (g.InBounds(c)) mark[size_t(g.Index(c))] = '+';
  }
  if (g.InBounds(scenario.target)) mark[size_t(g.Index(scenario.target))] = '*';
  std::string out;
  for (int r = 0; r < g.rows(); ++r) {
    for (int c = 0; c < g.cols(); ++c) {
      if (c > 0) out += ',';
      out += mark[size_t(g.Index({r, c}))];
    }
    out += '\n';
  }
  return out;
}

}  // namespace uavloc
