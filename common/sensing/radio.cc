// Radio model (contract in radio.h).
#include "common/sensing/radio.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "common/hash.h"

namespace uavloc {


int WallsBetween(const Grid& g, Cell a, Cell b) {
  const int dr = std::abs(b.row - a.row), dc = std::abs(b.col - a.col);
  const int sr = b.row > a.row ? 1 : -1, sc = b.col > a.col ? 1 : -1;
  // The segment leaves the current cell through a row boundary at t =
  // (2 nr + 1) / (2 dr) and through a column boundary at (2 nc + 1) / (2 dc);
  // comparing the cross products keeps it exact.
  int nr = 0, nc = 0, walls = 0;
  Cell c = a;
  while (nr < dr || nc < dc) {
    const int64_t row_t = nr < dr ? int64_t(2 * nr + 1) * dc : INT64_MAX;
    const int64_t col_t = nc < dc ? int64_t(2 * nc + 1) * dr : INT64_MAX;
    if (row_t <= col_t) c.row += sr, ++nr;
    if (col_t <= row_t) c.col += sc, ++nc;
    if (!(c == b) && g.IsObstacle(c)) ++walls;
  }
  return walls;
}

uint64_t ShadowSeed(const Scenario& s) {
  uint64_t h = SplitMix64(uint64_t(s.grid.rows()) << 32 | uint32_t(s.grid.cols()));
  h = SplitMix64(h ^ (uint64_t(uint32_t(s.target.row)) << 32 | uint32_t(s.target.col)));
  for (const char ch : s.name) h = SplitMix64(h ^ uint8_t(ch));
  return h;
}

double Shadowing(uint64_t seed, int index, double std_db) {
  if (std_db <= 0) return 0.0;
  const uint64_t k = SplitMix64(seed ^ (uint64_t(uint32_t(index)) * 0xD6E8FEB86659FD93ULL));
  // Box-Muller on two independent uniforms of the cell's own stream.
  const double u1 = UnitOf(k), u2 = UnitOf(SplitMix64(k));
  return std_db * std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

double RadioModel::MeanRssiWithoutShadowing(Cell at, Cell target, int walls) const {
  const double cells = std::hypot(double(at.row - target.row), double(at.col - target.col));
  const double meters = std::max(1.0, cells * double(cfg_.meters_per_cell()));
  return double(cfg_.tx_power_dbm()) - double(cfg_.path_loss_1m_db()) -
         10.0 * double(cfg_.path_loss_exponent()) * std::log10(meters) -
         double(cfg_.wall_loss_db()) * walls;
}

double RadioModel::MeanRssi(const Grid& g, Cell at, Cell target, uint64_t shadow_seed) const {
  return MeanRssiWithoutShadowing(at, target, WallsBetween(g, at, target)) +
         Shadowing(shadow_seed, at.row * g.cols() + at.col, double(cfg_.shadowing_std_db()));
}

double RadioModel::ReportedRssi(const Grid& g, Cell at, Cell target, uint64_t shadow_seed,
                                std::mt19937_64* rng) const {
  double rssi = MeanRssi(g, at, target, shadow_seed);
  if (rng != nullptr && cfg_.noise_std_db() > 0) {
    std::normal_distribution<double> noise(0.0, double(cfg_.noise_std_db()));
    rssi += noise(*rng);
  }
  const double q = cfg_.quantum_db();
  return q > 0 ? std::round(rssi / q) * q : rssi;
}

float RadioModel::Normalise(double rssi_dbm) const {
  const double top = double(cfg_.tx_power_dbm()) - double(cfg_.path_loss_1m_db());
  const double floor = cfg_.sensitivity_dbm();
  if (rssi_dbm <= floor) return 0.f;
  return float(std::clamp((rssi_dbm - floor) / (top - floor), 0.0, 1.0));
}

double RadioModel::Denormalise(float s) const {
  const double top = double(cfg_.tx_power_dbm()) - double(cfg_.path_loss_1m_db());
  return double(cfg_.sensitivity_dbm()) + double(s) * (top - double(cfg_.sensitivity_dbm()));
}

}  // namespace uavloc
