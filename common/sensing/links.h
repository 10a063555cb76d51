// Who hears whom (env.links, common/proto/config.proto LinksConfig): the
// world's emulation of the drones' own radios, which decides each step which
// MapDeltas reach which peer. A link is up when the receiver is within range
// and, with path loss on, the sender's power after env.radio's log-distance
// loss and its loss per wall crossed (RadioModel, WallsBetween: the walls the
// target's signal crosses) is at least the receiver's sensitivity; it is
// then lost with a probability that rises towards the edge of range.
// Every draw is a hash of (scenario, episode, step, sender, receiver), so the
// in-process exchange and the DDS world see the same links, and a link's draw
// does not depend on which other links were drawn. Thread-safe (no state).
#pragma once

#include <cstdint>
#include <span>

#include "common/grid.h"
#include "common/proto/config.pb.h"
#include "common/sensing/radio.h"

namespace uavloc {

// Receivers' link masks are 32-bit (SensorReading::heard): a world's drones
// (kMaxDronesPerWorld in common/config.h) fit.
inline constexpr int kMaxLinkedDrones = 32;

class LinkModel {
 public:
  explicit LinkModel(const proto::EnvConfig& env);
  bool enabled() const { return links_.enabled(); }

  // The received power in dBm of a drone at `to` from one at `from`: the
  // links' transmit power less env.radio's path loss and walls.
  double ReceivedDbm(const Grid& g, Cell from, Cell to) const;
  // Probability that a delta sent at `from` is heard at `to`: 0 beyond range
  // or below the sensitivity, else 1 - edge_loss x x^2 (x in [0, 1], how near
  // the edge; see LinksConfig).
  double HearProbability(const Grid& g, Cell from, Cell to) const;
  // The seed of a scenario's draws (its shadowing seed, salted).
  static uint64_t Seed(const Scenario& s);
  // For every receiver r, bit s of heard[r] = r hears s at this step (never
  // its own bit; 0 for inactive drones and from them). positions.size() ==
  // active.size() == heard.size() <= kMaxLinkedDrones.
  void Decide(const Grid& g, std::span<const Cell> positions, std::span<const uint8_t> active,
              uint64_t seed, int64_t episode, int step, std::span<uint32_t> heard) const;

 private:
  proto::LinksConfig links_;
  RadioModel radio_;
  double radio_tx_dbm_;  // env.radio's transmit power, to turn its RSSI into a path loss
};

}  // namespace uavloc
