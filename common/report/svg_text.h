// Helpers shared by image.cc, render.cc and line_chart.cc, kept out of the public render.h.
#pragma once

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "common/report/render.h"

namespace uavloc::svg {

inline std::string Hex(Rgb c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

inline std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

inline std::string XmlEscape(const std::string& s) {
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

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
  f.flush();
  if (!f) throw std::invalid_argument(path + ": cannot write file");
}

// The ten vertices of a five-pointed star (outer radius r, inner 0.4 r), point up;
// the raster Image::Star and the SVG target polygon share them so both look alike.
inline std::array<std::pair<double, double>, 10> StarVertices(double cx, double cy, double r) {
  std::array<std::pair<double, double>, 10> v;
  for (int i = 0; i < 10; ++i) {
    const double a = -std::numbers::pi / 2 + i * std::numbers::pi / 5;
    const double rr = i % 2 == 0 ? r : 0.4 * r;
    v[size_t(i)] = {cx + rr * std::cos(a), cy + rr * std::sin(a)};
  }
  return v;
}

}  // namespace uavloc::svg
