// Episode pictures, raster and SVG (contract in common/report/render.h): the replica
// states as cells, the drones' paths and starts, the target and its signal
// radii. The raster one draws on an Image (common/report/image.cc); the SVG one is
// plain text with a legend.
#include "common/report/render.h"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <stdexcept>

#include "common/map/map_replica.h"
#include "common/report/svg_text.h"

namespace uavloc {

// Short names for the helpers render.cc shares with the other picture files.
using svg::Hex;
using svg::Num;
using svg::StarVertices;
using svg::WriteText;
using svg::XmlEscape;

std::vector<uint8_t> StatesFromPaths(const Grid& grid,
                                     const std::vector<std::vector<Cell>>& paths) {
  std::vector<int> visits(size_t(grid.size()), 0);
  std::vector<uint8_t> states(size_t(grid.size()), kUnknown);
  for (const auto& path : paths) {
    for (Cell c : path) {
      if (!grid.InBounds(c)) continue;
      ++visits[size_t(grid.Index(c))];
      for (int a = 0; a < kNumActions; ++a) {
        const Cell n = Moved(c, a);
        if (grid.InBounds(n) && grid.IsObstacle(n)) states[size_t(grid.Index(n))] = kObstacle;
      }
    }
  }
  for (int i = 0; i < grid.size(); ++i) {
    if (states[size_t(i)] == kObstacle || visits[size_t(i)] == 0) continue;
    states[size_t(i)] = uint8_t(std::min(visits[size_t(i)], 3) + 1);
  }
  return states;
}

namespace {
// Ground-truth walls no drone has sensed: drawn a shade darker than unknown
// free cells, so the floor plan stays readable while the replica is not.
constexpr Rgb kHiddenWall{168, 168, 168};
}  // namespace

Rgb StateColour(uint8_t state) {
  // Unknown light grey, obstacle black, visited 1 / 2 / >= 3 times yellow /
  // green / pink (the paper's Figure 1).
  static constexpr Rgb kColours[] = {
      {222, 222, 222}, {25, 25, 25}, {255, 226, 102}, {126, 200, 110}, {236, 138, 184}};
  return kColours[state < std::size(kColours) ? state : 0];
}

Rgb HiddenWallColour() { return kHiddenWall; }

std::vector<std::pair<int, int>> LinkPairs(const std::vector<uint32_t>& heard) {
  std::vector<std::pair<int, int>> pairs;
  const int n = int(std::min<size_t>(heard.size(), 32));
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      if ((heard[size_t(b)] >> a & 1u) || (heard[size_t(a)] >> b & 1u)) pairs.emplace_back(a, b);
  return pairs;
}

Rgb DroneColour(int drone) {
  static constexpr Rgb kColours[] = {{30, 90, 220}, {150, 40, 200}, {0, 150, 160},
                                     {200, 100, 0}, {90, 60, 30},   {60, 60, 60}};
  return kColours[size_t(drone) % std::size(kColours)];
}

Rgb FieldColour(float s) {
  if (!(s > 0.f)) return {235, 235, 235};  // nothing heard (also NaN)
  // Light blue -> yellow -> dark red, linear in the normalised strength (dB).
  const float t = std::min(s, 1.f);
  auto mix = [](Rgb a, Rgb b, float u) {
    return Rgb{uint8_t(a.r + (b.r - a.r) * u), uint8_t(a.g + (b.g - a.g) * u),
               uint8_t(a.b + (b.b - a.b) * u)};
  };
  constexpr Rgb kLow{160, 200, 245}, kMid{250, 215, 90}, kHigh{175, 20, 25};
  return t < 0.5f ? mix(kLow, kMid, t * 2.f) : mix(kMid, kHigh, (t - 0.5f) * 2.f);
}

namespace {

// Signal radii colours, strong to weak.
constexpr Rgb kTargetRed{215, 20, 30};
constexpr Rgb kLinkDark{20, 20, 20};  // env.links: a link that is up (SVG)
Rgb RadiusColour(size_t i) {
  static constexpr Rgb kColours[] = {{215, 20, 30}, {235, 90, 20}, {240, 150, 30}};
  return kColours[std::min(i, std::size(kColours) - 1)];
}

Rgb CellColour(const EpisodeDrawing& d, const std::vector<uint8_t>& states, int i) {
  const Grid& g = d.scenario->grid;
  const uint8_t st = states[size_t(i)];
  if (!d.field.empty()) return g.IsObstacle(g.CellAt(i)) ? StateColour(kObstacle) : FieldColour(d.field[size_t(i)]);
  return st == kUnknown && g.IsObstacle(g.CellAt(i)) ? kHiddenWall : StateColour(st);
}

std::vector<Cell> Targets(const EpisodeDrawing& d) {
  return d.targets.empty() ? std::vector<Cell>{d.scenario->target} : d.targets;
}

int CellPx(const EpisodeDrawing& d) {
  if (d.cell_px > 0) return d.cell_px;
  const Grid& g = d.scenario->grid;
  return std::clamp(960 / std::max({1, g.rows(), g.cols()}), 4, 32);
}

const std::vector<uint8_t>& States(const EpisodeDrawing& d, std::vector<uint8_t>* storage) {
  if (!d.states.empty()) return d.states;
  *storage = StatesFromPaths(d.scenario->grid, d.paths);
  return *storage;
}

// (drone, start cell): the first cell of each path, else the scenario's starts.
std::vector<std::pair<int, Cell>> Starts(const EpisodeDrawing& d) {
  std::vector<std::pair<int, Cell>> out;
  for (size_t k = 0; k < d.paths.size(); ++k) {
    if (!d.paths[k].empty()) out.emplace_back(int(k), d.paths[k].front());
  }
  if (d.paths.empty()) {
    for (size_t k = 0; k < d.scenario->starts.size(); ++k)
      out.emplace_back(int(k), d.scenario->starts[k]);
  }
  return out;
}

void CheckDrawing(const EpisodeDrawing& d) {
  if (d.scenario == nullptr) throw std::invalid_argument("RenderEpisode: no scenario");
  if (!d.states.empty() && int(d.states.size()) != d.scenario->grid.size()) {
    throw std::invalid_argument("RenderEpisode: states has " + std::to_string(d.states.size()) +
                                " cells, the grid " + std::to_string(d.scenario->grid.size()));
  }
  for (const auto& [a, b] : d.links) {
    if (a < 0 || b < 0 || size_t(a) >= d.paths.size() || size_t(b) >= d.paths.size() ||
        d.paths[size_t(a)].empty() || d.paths[size_t(b)].empty())
      throw std::invalid_argument("RenderEpisode: link " + std::to_string(a) + "-" +
                                  std::to_string(b) + " names a drone without a path");
  }
  if (!d.field.empty() && int(d.field.size()) != d.scenario->grid.size()) {
    throw std::invalid_argument("RenderEpisode: field has " + std::to_string(d.field.size()) +
                                " cells, the grid " + std::to_string(d.scenario->grid.size()));
  }
}

}  // namespace

Image RenderEpisodeImage(const EpisodeDrawing& d) {
  CheckDrawing(d);
  const Grid& g = d.scenario->grid;
  const int px = CellPx(d), margin = px;
  Image img(g.cols() * px + 2 * margin, g.rows() * px + 2 * margin, {255, 255, 255});
  std::vector<uint8_t> storage;
  const std::vector<uint8_t>& states = States(d, &storage);
  for (int i = 0; i < g.size(); ++i) {
    const Cell c = g.CellAt(i);
    const int x = margin + c.col * px, y = margin + c.row * px;
    img.FillRect(x, y, x + px, y + px, CellColour(d, states, i));
  }
  if (px >= 8) {  // thin cell borders
    for (int r = 0; r <= g.rows(); ++r)
      img.FillRect(margin, margin + r * px, margin + g.cols() * px, margin + r * px + 1,
                   {170, 170, 170});
    for (int c = 0; c <= g.cols(); ++c)
      img.FillRect(margin + c * px, margin, margin + c * px + 1, margin + g.rows() * px,
                   {170, 170, 170});
  }
  auto cx = [&](Cell c) { return margin + (c.col + 0.5) * px; };
  auto cy = [&](Cell c) { return margin + (c.row + 0.5) * px; };
  const std::vector<Cell> targets = Targets(d);
  img.SetClip(margin, margin, margin + g.cols() * px, margin + g.rows() * px);
  for (size_t i = 0; i < d.radii.size() && d.show_target; ++i) {
    for (Cell t : targets)
      img.Circle(cx(t), cy(t), d.radii[i] * px, std::max(1.0, px / 8.0), RadiusColour(i));
  }
  for (size_t k = 0; k < d.paths.size(); ++k) {
    const auto& p = d.paths[k];
    for (size_t i = 1; i < p.size(); ++i) {
      img.Line(cx(p[i - 1]), cy(p[i - 1]), cx(p[i]), cy(p[i]), std::max(1.5, px / 5.0),
               DroneColour(int(k)));
    }
  }
  for (const auto& [a, b] : d.links) {  // env.links: who heard whom at the last step
    const Cell ca = d.paths[size_t(a)].back(), cb = d.paths[size_t(b)].back();
    // A white line in a dark casing: unlike any path's colour.
    const double w = std::max(1.0, px / 8.0);
    img.Line(cx(ca), cy(ca), cx(cb), cy(cb), w + 2.0, kLinkDark);
    img.Line(cx(ca), cy(ca), cx(cb), cy(cb), w, {255, 255, 255});
  }
  for (const auto& [k, s] : Starts(d)) {
    img.Disc(cx(s), cy(s), px * 0.38, {255, 255, 255});
    img.Disc(cx(s), cy(s), px * 0.30, DroneColour(k));
  }
  for (Cell t : targets) {
    if (!d.show_target) break;
    img.Star(cx(t), cy(t), px * 0.75, {255, 255, 255});
    img.Star(cx(t), cy(t), px * 0.6, kTargetRed);
  }
  return img;
}

namespace {

bool EndsWithNoCase(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i])
      return false;
  }
  return true;
}

}  // namespace

std::string RenderEpisodeSvg(const EpisodeDrawing& d) {
  CheckDrawing(d);
  const Grid& g = d.scenario->grid;
  const int px = CellPx(d), margin = px, top = margin + 24, legend = 64;
  const int w = std::max(g.cols() * px + 2 * margin, 560),
            h = top + g.rows() * px + margin + legend;
  std::vector<uint8_t> storage;
  const std::vector<uint8_t>& states = States(d, &storage);
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
    << "\" viewBox=\"0 0 " << w << ' ' << h << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  const std::string title = d.title.empty() ? d.scenario->name : d.title;
  o << "<text x=\"" << margin << "\" y=\"" << margin + 12 << "\" font-size=\"15\">"
    << XmlEscape(title) << "</text>\n<g stroke=\"#aaaaaa\" stroke-width=\"" << (px >= 8 ? 0.5 : 0)
    << "\">\n";
  for (int i = 0; i < g.size(); ++i) {
    const Cell c = g.CellAt(i);
    o << "<rect x=\"" << margin + c.col * px << "\" y=\"" << top + c.row * px << "\" width=\"" << px
      << "\" height=\"" << px << "\" fill=\"" << Hex(CellColour(d, states, i)) << "\"/>\n";
  }
  o << "</g>\n";
  auto cx = [&](Cell c) { return Num(margin + (c.col + 0.5) * px); };
  auto cy = [&](Cell c) { return Num(top + (c.row + 0.5) * px); };
  const std::vector<Cell> targets = Targets(d);
  // The radii are clipped to the grid, like the raster picture.
  o << "<clipPath id=\"grid\"><rect x=\"" << margin << "\" y=\"" << top << "\" width=\""
    << g.cols() * px << "\" height=\"" << g.rows() * px
    << "\"/></clipPath>\n<g clip-path=\"url(#grid)\">\n";
  for (size_t i = 0; i < d.radii.size() && d.show_target; ++i) {
    for (Cell t : targets)
      o << "<circle cx=\"" << cx(t) << "\" cy=\"" << cy(t) << "\" r=\"" << Num(d.radii[i] * px)
        << "\" fill=\"none\" stroke=\"" << Hex(RadiusColour(i))
        << "\" stroke-width=\"1.5\" stroke-dasharray=\"5 3\"/>\n";
  }
  o << "</g>\n";
  for (size_t k = 0; k < d.paths.size(); ++k) {
    o << "<polyline fill=\"none\" stroke=\"" << Hex(DroneColour(int(k))) << "\" stroke-width=\""
      << Num(std::max(1.5, px / 5.0)) << "\" stroke-linejoin=\"round\" points=\"";
    for (Cell c : d.paths[k]) o << cx(c) << ',' << cy(c) << ' ';
    o << "\"/>\n";
  }
  for (const auto& [a, b] : d.links) {  // env.links: who heard whom at the last step
    const Cell ca = d.paths[size_t(a)].back(), cb = d.paths[size_t(b)].back();
    o << "<line x1=\"" << cx(ca) << "\" y1=\"" << cy(ca) << "\" x2=\"" << cx(cb) << "\" y2=\""
      << cy(cb) << "\" stroke=\"" << Hex(kLinkDark) << "\" stroke-width=\"1\" stroke-dasharray=\"4 2\"/>\n";
  }
  for (const auto& [k, s] : Starts(d)) {
    o << "<circle cx=\"" << cx(s) << "\" cy=\"" << cy(s) << "\" r=\"" << Num(px * 0.3)
      << "\" fill=\"" << Hex(DroneColour(k)) << "\" stroke=\"#ffffff\" stroke-width=\"1.5\"/>\n";
  }
  for (Cell t : targets) {
    if (!d.show_target) break;
    o << "<polygon fill=\"" << Hex(kTargetRed)
      << "\" stroke=\"#ffffff\" stroke-width=\"1\" points=\"";
    for (auto [x, y] :
         StarVertices(margin + (t.col + 0.5) * px, top + (t.row + 0.5) * px, px * 0.6)) {
      o << Num(x) << ',' << Num(y) << ' ';
    }
    o << "\"/>\n";
  }
  // Legend: states, drones, target and radii.
  int lx = margin, ly = top + g.rows() * px + margin + 6;
  auto key = [&](Rgb c, const std::string& label) {
    o << "<rect x=\"" << lx << "\" y=\"" << ly << "\" width=\"12\" height=\"12\" fill=\"" << Hex(c)
      << "\" stroke=\"#888888\"/><text x=\"" << lx + 16 << "\" y=\"" << ly + 11 << "\">" << label
      << "</text>\n";
    lx += 30 + 7 * int(label.size());
  };
  if (!d.field.empty()) {
    key(StateColour(kObstacle), "wall");
    key(FieldColour(0.f), "nothing heard");
    key(FieldColour(0.1f), "weak");
    key(FieldColour(0.5f), "received strength");
    key(FieldColour(1.f), "strong");
  } else {
    key(StateColour(kUnknown), "unknown");
    key(StateColour(kObstacle), "obstacle");
    key(kHiddenWall, "wall (not sensed)");
    key(StateColour(kVisited1), "visited 1");
    key(StateColour(kVisited2), "visited 2");
    key(StateColour(kVisited3), "visited 3+");
  }
  lx = margin;
  ly += 22;
  for (size_t k = 0; k < d.paths.size(); ++k)
    key(DroneColour(int(k)), "drone " + std::to_string(k));
  if (d.show_target) key(kTargetRed, "target (circles r = 1, 3, 6)");
  o << "</svg>\n";
  return o.str();
}

void RenderEpisode(const std::string& path, const EpisodeDrawing& drawing) {
  if (EndsWithNoCase(path, ".png")) {
    RenderEpisodeImage(drawing).WritePng(path);
  } else if (EndsWithNoCase(path, ".svg")) {
    WriteText(path, RenderEpisodeSvg(drawing));
  } else {
    throw std::invalid_argument(path + ": unknown picture format (allowed: .png, .svg)");
  }
}

}  // namespace uavloc
