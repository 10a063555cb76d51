// Line charts of learning curves as SVG (contract in common/report/render.h): axes with
// "nice" ticks (1, 2 or 5 times a power of ten), one polyline per series in the
// drone colours, a legend to the right.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "common/report/render.h"
#include "common/report/svg_text.h"

namespace uavloc {

// Short names for the helpers line_chart.cc shares with render.cc.
using svg::Hex;
using svg::Num;
using svg::WriteText;
using svg::XmlEscape;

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
