// What `uavloc serve` shows, gathered from the run's DDS domain as the other
// operator tools gather it (read-only: Member, Observation, MapDelta and
// EpisodeStats readers): the members table of `uavloc status`, the shared map
// of each world's env 0 as `uavloc watch` rebuilds it (tools/map_watch.h),
// training curves from the worlds' and agents' episode statistics, and the
// running totals of a decentralized evaluation. SnapshotJson() renders it as
// docs/serve-api.md describes. Not thread-safe: the serve loop owns it.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "common/bus/bus.h"
#include "common/proto/config.pb.h"
#include "tools/map_watch.h"
#include "tools/operating.h"

namespace uavloc::cli {

class LiveState {
 public:
  LiveState(const proto::Config& config, bus::Bus& bus, bool control);

  // Takes every pending sample; adds a curve point every 2 s while episodes
  // arrive.
  void Drain();
  // Waits up to `timeout` for a sample on any reader (false on timeout or Wake()).
  bool Wait(bus::Bus& bus, std::chrono::milliseconds timeout) const;
  std::string SnapshotJson() const;
  const MemberTable& members() const { return members_; }

 private:
  struct Curves {
    std::vector<double> t_s, episodes, success, steps, ret, env_steps_per_s;
  };
  // eval: no trainer heard, so the worlds run a decentralized evaluation.
  void OnStats(const bus::EpisodeStatsMsg& s, bool eval);
  void MaybeAddPoint();
  double EnvStepsPerSecond() const;
  bool TrainerHeard() const;

  proto::Config config_;
  bool control_;
  std::chrono::steady_clock::time_point start_, last_point_;
  MemberTable members_;
  std::unique_ptr<bus::TopicReader<bus::ObservationMsg>> obs_r_;
  std::unique_ptr<bus::TopicReader<bus::MapDeltaMsg>> delta_r_;
  std::unique_ptr<bus::TopicReader<bus::EpisodeStatsMsg>> stats_r_;
  std::vector<MapWatch> watches_;  // one per world (env 0)
  Curves curves_;
  // Since the last curve point: swarm episodes (world records) and returns (agent records).
  int64_t episodes_ = 0, point_episodes_ = 0, point_successes_ = 0, point_returns_ = 0;
  double point_steps_ = 0, point_return_sum_ = 0;
  // A decentralized evaluation's running totals (worlds' records, no trainer).
  int64_t eval_episodes_ = 0, eval_successes_ = 0;
  double eval_steps_ = 0;
};

}  // namespace uavloc::cli
