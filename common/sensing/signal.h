// The signal model and the detection rule (DESIGN §2, the authors' code).
//   strength s = max(0, 1 - d / weak_radius), d = Euclidean distance in cells;
//   sections: strong d <= 1, moderate d <= 3, weak d <= 6, none beyond;
//   localized: d <= near_range, or d <= los_range with a clear line of sight.
#pragma once

#include <algorithm>
#include <cmath>

#include "common/grid.h"
#include "common/proto/config.pb.h"

namespace uavloc {

inline double Distance(Cell a, Cell b) {
  return std::hypot(double(a.row - b.row), double(a.col - b.col));
}

inline float SignalStrength(double d, const proto::SignalConfig& s) {
  return float(std::max(0.0, 1.0 - d / s.weak_radius()));
}

enum class Section { kNone = 0, kWeak = 1, kModerate = 2, kStrong = 3 };
inline Section SignalSection(double d, const proto::SignalConfig& s) {
  if (d <= s.strong_radius()) return Section::kStrong;
  if (d <= s.moderate_radius()) return Section::kModerate;
  if (d <= s.weak_radius()) return Section::kWeak;
  return Section::kNone;
}
// Quantised strength reported when SignalConfig.quantize: strong 1, moderate 2/3, weak 1/3.
inline float QuantizedStrength(Section sec) { return float(int(sec)) / 3.f; }

// True when the segment between the centres of a and b enters the interior of
// no obstacle cell (touching an edge or corner is not entering). Cells outside
// the grid count as obstacles. Exact: coordinates are integers / half-integers.
inline bool LineOfSight(const Grid& g, Cell a, Cell b) {
  const double r0 = a.row, c0 = a.col, dr = b.row - a.row, dc = b.col - a.col;
  const int rlo = std::min(a.row, b.row), rhi = std::max(a.row, b.row);
  const int clo = std::min(a.col, b.col), chi = std::max(a.col, b.col);
  // Open interval of t in which x0 + t*dx lies strictly inside (lo, hi).
  auto open_range = [](double x0, double dx, double lo, double hi, double* t0, double* t1) {
    if (dx == 0) return lo < x0 && x0 < hi;
    double ta = (lo - x0) / dx, tb = (hi - x0) / dx;
    if (ta > tb) std::swap(ta, tb);
    *t0 = std::max(*t0, ta);
    *t1 = std::min(*t1, tb);
    return true;
  };
  for (int r = rlo; r <= rhi; ++r) {
    for (int c = clo; c <= chi; ++c) {
      if (!g.IsObstacle({r, c})) continue;
      double t0 = 0, t1 = 1;
      if (!open_range(r0, dr, r - 0.5, r + 0.5, &t0, &t1)) continue;
      if (!open_range(c0, dc, c - 0.5, c + 0.5, &t0, &t1)) continue;
      if (t0 < t1) return false;
    }
  }
  return true;
}

inline bool Localizes(const Grid& g, Cell drone, Cell target, const proto::DetectionConfig& det) {
  const double d = Distance(drone, target);
  if (d <= det.near_range()) return true;
  return d <= det.los_range() && LineOfSight(g, drone, target);
}

}  // namespace uavloc
