// The link model (contract in links.h; defaults and sources in docs/links.md).
#include "common/sensing/links.h"

#include <algorithm>
#include <cmath>

#include "common/hash.h"

namespace uavloc {

LinkModel::LinkModel(const proto::EnvConfig& env)
    : links_(env.links()), radio_(env.radio()), radio_tx_dbm_(env.radio().tx_power_dbm()) {}

double LinkModel::ReceivedDbm(const Grid& g, Cell from, Cell to) const {
  // RadioModel holds the one path-loss formula; its RSSI for the beacon's
  // power minus that power is the loss, which our radios' power then pays.
  const double rssi = radio_.MeanRssiWithoutShadowing(to, from, WallsBetween(g, from, to));
  return double(links_.tx_power_dbm()) + (rssi - radio_tx_dbm_);
}

double LinkModel::HearProbability(const Grid& g, Cell from, Cell to) const {
  const double d = std::hypot(double(from.row - to.row), double(from.col - to.col));
  const double range = double(links_.range_cells());
  if (d > range) return 0.0;
  double x = d / range;
  if (links_.path_loss()) {
    const double margin = ReceivedDbm(g, from, to) - double(links_.sensitivity_dbm());
    if (margin < 0) return 0.0;
    x = std::max(x, 1.0 - margin / double(links_.fade_margin_db()));
  }
  x = std::clamp(x, 0.0, 1.0);
  return 1.0 - double(links_.edge_loss()) * x * x;
}

uint64_t LinkModel::Seed(const Scenario& s) { return SplitMix64(ShadowSeed(s) ^ 0x11D55EEDULL); }

void LinkModel::Decide(const Grid& g, std::span<const Cell> positions,
                       std::span<const uint8_t> active, uint64_t seed, int64_t episode, int step,
                       std::span<uint32_t> heard) const {
  const int n = int(std::min({positions.size(), active.size(), heard.size(),
                              size_t(kMaxLinkedDrones)}));
  std::fill(heard.begin(), heard.end(), 0u);
  const uint64_t base = SplitMix64(SplitMix64(seed ^ uint64_t(episode)) + uint64_t(step));
  for (int s = 0; s < n; ++s) {
    if (!active[size_t(s)]) continue;
    for (int r = s + 1; r < n; ++r) {
      if (!active[size_t(r)]) continue;
      // Path loss is symmetric: one probability per pair, one draw per direction.
      const double p = HearProbability(g, positions[size_t(s)], positions[size_t(r)]);
      if (p <= 0) continue;
      const uint64_t pair = SplitMix64(base + uint64_t(s * kMaxLinkedDrones + r));
      if (UnitOf(SplitMix64(pair ^ 1)) < p) heard[size_t(r)] |= 1u << s;
      if (UnitOf(SplitMix64(pair ^ 2)) < p) heard[size_t(s)] |= 1u << r;
    }
  }
}

}  // namespace uavloc
