// Raster and vector pictures of episodes (contract in common/render.h). The
// raster primitives are coverage-based: a pixel's alpha is how far its centre
// lies inside the shape's edge (clamped to [0, 1]), which anti-aliases lines
// and circles without supersampling. SVG output is plain text (episodes with a
// legend, and line charts).
#include "common/render.h"

#include <png.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "common/map_replica.h"

namespace uavloc {

Image::Image(int width, int height, Rgb background)
    : width_(std::max(1, width)), height_(std::max(1, height)), clip_{0, 0, width_, height_} {
  rgb_.resize(size_t(width_) * height_ * 3);
  for (size_t i = 0; i < rgb_.size(); i += 3) {
    rgb_[i] = background.r;
    rgb_[i + 1] = background.g;
    rgb_[i + 2] = background.b;
  }
}

Rgb Image::At(int x, int y) const {
  const size_t i = (size_t(y) * width_ + x) * 3;
  return {rgb_[i], rgb_[i + 1], rgb_[i + 2]};
}

void Image::SetClip(int x0, int y0, int x1, int y1) {
  clip_ = {std::max(0, x0), std::max(0, y0), std::min(width_, x1), std::min(height_, y1)};
}

void Image::Blend(int x, int y, Rgb c, double alpha) {
  if (x < clip_[0] || y < clip_[1] || x >= clip_[2] || y >= clip_[3] || alpha <= 0) return;
  alpha = std::min(1.0, alpha);
  uint8_t* p = &rgb_[(size_t(y) * width_ + x) * 3];
  const uint8_t src[3] = {c.r, c.g, c.b};
  for (int k = 0; k < 3; ++k) p[k] = uint8_t(std::lround(p[k] + alpha * (src[k] - p[k])));
}

void Image::FillRect(int x0, int y0, int x1, int y1, Rgb c) {
  for (int y = std::max(0, y0); y < std::min(height_, y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(width_, x1); ++x) Blend(x, y, c, 1);
  }
}

void Image::Line(double x0, double y0, double x1, double y1, double width, Rgb c) {
  const double h = width / 2;
  const double dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
  const int xa = int(std::floor(std::min(x0, x1) - h - 1)),
            xb = int(std::ceil(std::max(x0, x1) + h + 1));
  const int ya = int(std::floor(std::min(y0, y1) - h - 1)),
            yb = int(std::ceil(std::max(y0, y1) + h + 1));
  for (int y = std::max(0, ya); y <= std::min(height_ - 1, yb); ++y) {
    for (int x = std::max(0, xa); x <= std::min(width_ - 1, xb); ++x) {
      const double px = x + 0.5, py = y + 0.5;
      const double t =
          len2 > 0 ? std::clamp(((px - x0) * dx + (py - y0) * dy) / len2, 0.0, 1.0) : 0;
      const double d = std::hypot(px - (x0 + t * dx), py - (y0 + t * dy));
      Blend(x, y, c, h + 0.5 - d);
    }
  }
}

void Image::Circle(double cx, double cy, double radius, double width, Rgb c) {
  const double h = width / 2, r = radius + h + 1;
  for (int y = std::max(0, int(cy - r)); y <= std::min(height_ - 1, int(cy + r)); ++y) {
    for (int x = std::max(0, int(cx - r)); x <= std::min(width_ - 1, int(cx + r)); ++x) {
      const double d = std::abs(std::hypot(x + 0.5 - cx, y + 0.5 - cy) - radius);
      Blend(x, y, c, h + 0.5 - d);
    }
  }
}

void Image::Disc(double cx, double cy, double radius, Rgb c) {
  const double r = radius + 1;
  for (int y = std::max(0, int(cy - r)); y <= std::min(height_ - 1, int(cy + r)); ++y) {
    for (int x = std::max(0, int(cx - r)); x <= std::min(width_ - 1, int(cx + r)); ++x) {
      Blend(x, y, c, radius + 0.5 - std::hypot(x + 0.5 - cx, y + 0.5 - cy));
    }
  }
}

namespace {

// The ten vertices of a five-pointed star (outer radius r, inner 0.4 r), point up.
std::array<std::pair<double, double>, 10> StarVertices(double cx, double cy, double r) {
  std::array<std::pair<double, double>, 10> v;
  for (int i = 0; i < 10; ++i) {
    const double a = -std::numbers::pi / 2 + i * std::numbers::pi / 5;
    const double rr = i % 2 == 0 ? r : 0.4 * r;
    v[size_t(i)] = {cx + rr * std::cos(a), cy + rr * std::sin(a)};
  }
  return v;
}

bool InsidePolygon(const std::array<std::pair<double, double>, 10>& v, double x, double y) {
  bool in = false;
  for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    const auto [xi, yi] = v[i];
    const auto [xj, yj] = v[j];
    if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi) in = !in;
  }
  return in;
}

}  // namespace

void Image::Star(double cx, double cy, double radius, Rgb c) {
  const auto v = StarVertices(cx, cy, radius);
  for (int y = std::max(0, int(cy - radius - 1)); y <= std::min(height_ - 1, int(cy + radius + 1));
       ++y) {
    for (int x = std::max(0, int(cx - radius - 1)); x <= std::min(width_ - 1, int(cx + radius + 1));
         ++x) {
      int hits = 0;  // 4 x 4 supersampling: a star has sharp corners
      for (int sy = 0; sy < 4; ++sy) {
        for (int sx = 0; sx < 4; ++sx)
          hits += InsidePolygon(v, x + (sx + 0.5) / 4, y + (sy + 0.5) / 4);
      }
      Blend(x, y, c, hits / 16.0);
    }
  }
}

void Image::WritePng(const std::string& path) const {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  img.width = png_uint_32(width_);
  img.height = png_uint_32(height_);
  img.format = PNG_FORMAT_RGB;
  if (!png_image_write_to_file(&img, path.c_str(), 0, rgb_.data(), width_ * 3, nullptr)) {
    const std::string why = img.message[0] ? img.message : "unknown libpng error";
    png_image_free(&img);
    throw std::invalid_argument(path + ": cannot write PNG (" + why + ")");
  }
}

// ------------------------------------------------------------ episode pictures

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

Rgb DroneColour(int drone) {
  static constexpr Rgb kColours[] = {{30, 90, 220}, {150, 40, 200}, {0, 150, 160},
                                     {200, 100, 0}, {90, 60, 30},   {60, 60, 60}};
  return kColours[size_t(drone) % std::size(kColours)];
}

namespace {

// Signal radii colours, strong to weak.
constexpr Rgb kTargetRed{215, 20, 30};
Rgb RadiusColour(size_t i) {
  static constexpr Rgb kColours[] = {{215, 20, 30}, {235, 90, 20}, {240, 150, 30}};
  return kColours[std::min(i, std::size(kColours) - 1)];
}

Rgb CellColour(const Grid& g, const std::vector<uint8_t>& states, int i) {
  const uint8_t st = states[size_t(i)];
  return st == kUnknown && g.IsObstacle(g.CellAt(i)) ? kHiddenWall : StateColour(st);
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
    img.FillRect(x, y, x + px, y + px, CellColour(g, states, i));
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
  const Cell t = d.scenario->target;
  img.SetClip(margin, margin, margin + g.cols() * px, margin + g.rows() * px);
  for (size_t i = 0; i < d.radii.size(); ++i) {
    img.Circle(cx(t), cy(t), d.radii[i] * px, std::max(1.0, px / 8.0), RadiusColour(i));
  }
  for (size_t k = 0; k < d.paths.size(); ++k) {
    const auto& p = d.paths[k];
    for (size_t i = 1; i < p.size(); ++i) {
      img.Line(cx(p[i - 1]), cy(p[i - 1]), cx(p[i]), cy(p[i]), std::max(1.5, px / 5.0),
               DroneColour(int(k)));
    }
  }
  for (const auto& [k, s] : Starts(d)) {
    img.Disc(cx(s), cy(s), px * 0.38, {255, 255, 255});
    img.Disc(cx(s), cy(s), px * 0.30, DroneColour(k));
  }
  img.Star(cx(t), cy(t), px * 0.75, {255, 255, 255});
  img.Star(cx(t), cy(t), px * 0.6, kTargetRed);
  return img;
}

namespace {

std::string Hex(Rgb c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '<')
      out += "&lt;";
    else if (ch == '>')
      out += "&gt;";
    else if (ch == '&')
      out += "&amp;";
    else if (ch == '"')
      out += "&quot;";
    else
      out += ch;
  }
  return out;
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
  f.flush();
  if (!f) throw std::invalid_argument(path + ": cannot write file");
}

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
      << "\" height=\"" << px << "\" fill=\"" << Hex(CellColour(g, states, i)) << "\"/>\n";
  }
  o << "</g>\n";
  auto cx = [&](Cell c) { return Num(margin + (c.col + 0.5) * px); };
  auto cy = [&](Cell c) { return Num(top + (c.row + 0.5) * px); };
  const Cell t = d.scenario->target;
  // The radii are clipped to the grid, like the raster picture.
  o << "<clipPath id=\"grid\"><rect x=\"" << margin << "\" y=\"" << top << "\" width=\""
    << g.cols() * px << "\" height=\"" << g.rows() * px
    << "\"/></clipPath>\n<g clip-path=\"url(#grid)\">\n";
  for (size_t i = 0; i < d.radii.size(); ++i) {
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
  for (const auto& [k, s] : Starts(d)) {
    o << "<circle cx=\"" << cx(s) << "\" cy=\"" << cy(s) << "\" r=\"" << Num(px * 0.3)
      << "\" fill=\"" << Hex(DroneColour(k)) << "\" stroke=\"#ffffff\" stroke-width=\"1.5\"/>\n";
  }
  o << "<polygon fill=\"" << Hex(kTargetRed)
    << "\" stroke=\"#ffffff\" stroke-width=\"1\" points=\"";
  for (auto [x, y] :
       StarVertices(margin + (t.col + 0.5) * px, top + (t.row + 0.5) * px, px * 0.6)) {
    o << Num(x) << ',' << Num(y) << ' ';
  }
  o << "\"/>\n";
  // Legend: states, drones, target and radii.
  int lx = margin, ly = top + g.rows() * px + margin + 6;
  auto key = [&](Rgb c, const std::string& label) {
    o << "<rect x=\"" << lx << "\" y=\"" << ly << "\" width=\"12\" height=\"12\" fill=\"" << Hex(c)
      << "\" stroke=\"#888888\"/><text x=\"" << lx + 16 << "\" y=\"" << ly + 11 << "\">" << label
      << "</text>\n";
    lx += 30 + 7 * int(label.size());
  };
  key(StateColour(kUnknown), "unknown");
  key(StateColour(kObstacle), "obstacle");
  key(kHiddenWall, "wall (not sensed)");
  key(StateColour(kVisited1), "visited 1");
  key(StateColour(kVisited2), "visited 2");
  key(StateColour(kVisited3), "visited 3+");
  lx = margin;
  ly += 22;
  for (size_t k = 0; k < d.paths.size(); ++k)
    key(DroneColour(int(k)), "drone " + std::to_string(k));
  key(kTargetRed, "target (circles r = 1, 3, 6)");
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

// ------------------------------------------------------------ line charts

namespace {

// A "nice" tick step (1, 2 or 5 times a power of ten) for about `n` ticks.
double NiceStep(double range, int n) {
  const double raw = range / n, mag = std::pow(10, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * mag;
}

std::string Tick(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

}  // namespace

std::string LineChartSvg(const std::string& title, const std::string& x_label,
                         const std::vector<ChartSeries>& series, const std::string& y_label) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const ChartSeries& s : series) {
    if (s.x.size() != s.y.size()) {
      throw std::invalid_argument("line chart: series '" + s.name + "' has " +
                                  std::to_string(s.x.size()) + " x values and " +
                                  std::to_string(s.y.size()) + " y values");
    }
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
    }
  }
  if (!(x0 <= x1)) throw std::invalid_argument("line chart '" + title + "': no finite point");
  if (x1 - x0 < 1e-12) x0 -= 1, x1 += 1;
  if (y1 - y0 < 1e-12) y0 -= 1, y1 += 1;
  const double xs = NiceStep(x1 - x0, 6), ys = NiceStep(y1 - y0, 5);
  x0 = std::floor(x0 / xs) * xs, x1 = std::ceil(x1 / xs) * xs;
  y0 = std::floor(y0 / ys) * ys, y1 = std::ceil(y1 / ys) * ys;
  const int w = 760, h = 440, left = 70, right = 170, top = 40, bottom = 50;
  const double pw = w - left - right, ph = h - top - bottom;
  auto X = [&](double v) { return Num(left + (v - x0) / (x1 - x0) * pw); };
  auto Y = [&](double v) { return Num(top + (1 - (v - y0) / (y1 - y0)) * ph); };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
       "fill=\"#ffffff\"/>\n"
    << "<text x=\"" << w / 2 << "\" y=\"24\" font-size=\"15\" text-anchor=\"middle\">"
    << XmlEscape(title) << "</text>\n";
  for (double v = x0; v <= x1 + xs * 1e-6; v += xs) {
    o << "<line x1=\"" << X(v) << "\" x2=\"" << X(v) << "\" y1=\"" << top << "\" y2=\"" << top + ph
      << "\" stroke=\"#e4e4e4\"/><text x=\"" << X(v) << "\" y=\"" << top + ph + 16
      << "\" text-anchor=\"middle\">" << Tick(v) << "</text>\n";
  }
  for (double v = y0; v <= y1 + ys * 1e-6; v += ys) {
    o << "<line x1=\"" << left << "\" x2=\"" << left + pw << "\" y1=\"" << Y(v) << "\" y2=\""
      << Y(v) << "\" stroke=\"#e4e4e4\"/><text x=\"" << left - 6 << "\" y=\"" << Y(v)
      << "\" dy=\"4\" text-anchor=\"end\">" << Tick(v) << "</text>\n";
  }
  o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"#444444\"/>\n<text x=\"" << left + pw / 2 << "\" y=\"" << h - 10
    << "\" text-anchor=\"middle\">" << XmlEscape(x_label) << "</text>\n";
  if (!y_label.empty()) {
    o << "<text transform=\"translate(16," << top + ph / 2
      << ") rotate(-90)\" text-anchor=\"middle\">" << XmlEscape(y_label) << "</text>\n";
  }
  for (size_t k = 0; k < series.size(); ++k) {
    const ChartSeries& s = series[k];
    const std::string colour = Hex(DroneColour(int(k)));
    o << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\" points=\"";
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) o << X(s.x[i]) << ',' << Y(s.y[i]) << ' ';
    }
    const int ly = top + 10 + 20 * int(k);
    o << "\"/>\n<line x1=\"" << left + pw + 12 << "\" x2=\"" << left + pw + 36 << "\" y1=\"" << ly
      << "\" y2=\"" << ly << "\" stroke=\"" << colour << "\" stroke-width=\"2\"/><text x=\""
      << left + pw + 42 << "\" y=\"" << ly + 4 << "\">" << XmlEscape(s.name) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

void WriteLineChartSvg(const std::string& path, const std::string& title,
                       const std::string& x_label, const std::vector<ChartSeries>& series,
                       const std::string& y_label) {
  WriteText(path, LineChartSvg(title, x_label, series, y_label));
}

}  // namespace uavloc
