// The Image canvas (contract in common/report/render.h). The primitives are
// coverage-based: a pixel's alpha is how far its centre lies inside the shape's
// edge (clamped to [0, 1]), which anti-aliases lines and circles without
// supersampling; only the star, with its sharp corners, is supersampled.
#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "common/report/render.h"
#include "common/report/svg_text.h"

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
  const auto v = svg::StarVertices(cx, cy, radius);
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

}  // namespace uavloc
