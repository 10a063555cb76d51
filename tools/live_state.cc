#include "tools/live_state.h"

#include <cmath>
#include <cstdio>

#include "common/report/eval_format.h"


namespace uavloc::cli {
namespace {

constexpr size_t kMaxCurvePoints = 600;
constexpr auto kPointEvery = std::chrono::seconds(2);

// Numbers as JSON allows them (no NaN or infinity).
std::string Num(double v) {
  if (!std::isfinite(v)) return "0";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string NumArray(const std::vector<double>& v) {
  std::string out = "[";
  for (size_t i = 0; i < v.size(); ++i) out += (i ? "," : "") + Num(v[i]);
  return out + "]";
}

std::string CellJson(Cell c) {
  return "[" + std::to_string(c.row) + "," + std::to_string(c.col) + "]";
}

// The cell states of docs/serve-api.md: the replica's 0-4, and 5 for a cell
// the obstacle sensor saw free (beside a visited cell, not an obstacle) but no
// drone entered. The sensor sees all 8 neighbours, so those cells are known free.
std::string CellString(const MapReplica& r) {
  std::string s(size_t(r.rows()) * size_t(r.cols()), '0');
  for (int i = 0; i < r.rows() * r.cols(); ++i) s[size_t(i)] = char('0' + r.StateAt(i));
  for (int row = 0; row < r.rows(); ++row) {
    for (int col = 0; col < r.cols(); ++col) {
      // The replica's own state, not `s`: a '5' just written must not spread.
      if (r.StateAt(row * r.cols() + col) < kVisited1) continue;
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = row + dr, cc = col + dc;
          if (rr < 0 || cc < 0 || rr >= r.rows() || cc >= r.cols()) continue;
          char& n = s[size_t(rr * r.cols() + cc)];
          if (n == '0') n = '5';
        }
      }
    }
  }
  return s;
}

// One members-table row with numbers as numbers (protobuf's JSON printer
// writes 64-bit integers as strings, which a page would have to parse).
std::string MemberJson(const proto::MemberStatus& m) {
  return "{\"role\":" + JsonQuote(m.role()) + ",\"id\":" + std::to_string(m.id()) +
         ",\"world_id\":" + std::to_string(m.world_id()) +
         ",\"drone_id\":" + std::to_string(m.drone_id()) + ",\"host\":" + JsonQuote(m.host()) +
         ",\"pid\":" + std::to_string(m.pid()) + ",\"state\":" + JsonQuote(m.state()) +
         ",\"policy_version\":" + std::to_string(m.policy_version()) +
         ",\"heartbeat_age_ms\":" + std::to_string(m.heartbeat_age_ms()) +
         ",\"progress\":" + std::to_string(m.progress()) + ",\"rate\":" + Num(m.rate()) +
         ",\"dropped_invalid\":" + std::to_string(m.dropped_invalid()) +
         ",\"dropped_other\":" + std::to_string(m.dropped_other()) +
         ",\"gone\":" + (m.gone() ? "true" : "false") + "}";
}

std::string WorldJson(const MapWatch& w) {
  int64_t episode = 0;
  const WatchedEpisode* ep = w.Current(&episode);
  std::string out = "{\"world_id\":" + std::to_string(w.world_id()) +
                    ",\"env\":" + std::to_string(w.env()) + ",\"tick\":" + std::to_string(w.tick());
  if (ep == nullptr) return out + ",\"episode\":-1,\"step\":0,\"rows\":0,\"cols\":0,\"cells\":\"\","
                                  "\"drones\":[],\"status\":\"waiting\",\"found_by\":-1,"
                                  "\"found_at\":null}";
  out += ",\"episode\":" + std::to_string(episode) + ",\"step\":" + std::to_string(ep->step) +
         ",\"rows\":" + std::to_string(w.rows()) + ",\"cols\":" + std::to_string(w.cols()) +
         ",\"cells\":\"" + CellString(ep->replica) + "\",\"drones\":[";
  for (size_t d = 0; d < ep->paths.size(); ++d) {
    out += (d ? "," : "") + std::string("{\"id\":") + std::to_string(d) + ",\"trail\":[";
    for (size_t i = 0; i < ep->paths[d].size(); ++i) out += (i ? "," : "") + CellJson(ep->paths[d][i]);
    out += "],\"active\":" + std::string(ep->active[d] ? "true" : "false") + "}";
  }
  const char* status = !ep->done ? "searching" : ep->success ? "found" : "ended";
  out += "],\"status\":\"" + std::string(status) + "\",\"found_by\":" + std::to_string(ep->found_by);
  const bool at = ep->found_by >= 0 && !ep->paths[size_t(ep->found_by)].empty();
  out += ",\"found_at\":" + (at ? CellJson(ep->paths[size_t(ep->found_by)].back()) : "null") + "}";
  return out;
}

}  // namespace

LiveState::LiveState(const proto::Config& config, bus::Bus& bus, bool control)
    : config_(config),
      control_(control),
      start_(std::chrono::steady_clock::now()),
      last_point_(start_),
      members_(config, bus),
      obs_r_(bus.Reader<bus::ObservationMsg>(bus::Topic::kObservation)),
      delta_r_(bus.Reader<bus::MapDeltaMsg>(bus::Topic::kMapDelta)),
      stats_r_(bus.Reader<bus::EpisodeStatsMsg>(bus::Topic::kEpisodeStats)) {
  const auto& t = config.topology();
  for (int w = 0; w < std::max(1, t.worlds()); ++w)
    watches_.emplace_back(w, /*env=*/0, std::max(1, t.drones_per_world()));
}

bool LiveState::Wait(bus::Bus& bus, std::chrono::milliseconds timeout) const {
  return bus.WaitAny({obs_r_.get(), delta_r_.get(), stats_r_.get(), members_.reader()}, timeout);
}

void LiveState::Drain() {
  std::vector<bus::ObservationMsg> obs;
  std::vector<bus::MapDeltaMsg> deltas;
  std::vector<bus::EpisodeStatsMsg> stats;
  // Observations first: they create the episode a delta belongs to.
  while (obs_r_->Take(&obs, 64) > 0)
    for (const auto& m : obs)
      if (m.world_id >= 0 && size_t(m.world_id) < watches_.size())
        watches_[size_t(m.world_id)].OnObservation(m);
  while (delta_r_->Take(&deltas, 64) > 0)
    for (const auto& m : deltas)
      if (m.world_id >= 0 && size_t(m.world_id) < watches_.size())
        watches_[size_t(m.world_id)].OnDelta(m);
  members_.Drain();
  const bool eval = !TrainerHeard();  // once per drain: Rows() builds every member's row
  while (stats_r_->Take(&stats, 64) > 0)
    for (const auto& s : stats) OnStats(s, eval);
  MaybeAddPoint();
}

void LiveState::OnStats(const bus::EpisodeStatsMsg& s, bool eval) {
  for (const bus::EpisodeRecord& e : s.episodes) {
    if (s.drone_id >= 0) {  // an agent's return
      ++point_returns_;
      point_return_sum_ += e.episode_return;
      continue;
    }
    ++episodes_, ++point_episodes_;  // a world's swarm summary
    if (e.success) ++point_successes_, point_steps_ += e.steps;
    if (eval) {
      ++eval_episodes_;
      if (e.success) ++eval_successes_, eval_steps_ += e.steps;
    }
  }
}

void LiveState::MaybeAddPoint() {
  const auto now = std::chrono::steady_clock::now();
  if (now - last_point_ < kPointEvery || (point_episodes_ == 0 && point_returns_ == 0)) return;
  last_point_ = now;
  Curves& c = curves_;
  c.t_s.push_back(std::chrono::duration<double>(now - start_).count());
  c.episodes.push_back(double(episodes_));
  c.success.push_back(point_episodes_ ? double(point_successes_) / double(point_episodes_) : 0);
  c.steps.push_back(point_successes_ ? point_steps_ / double(point_successes_) : 0);
  c.ret.push_back(point_returns_ ? point_return_sum_ / double(point_returns_) : 0);
  c.env_steps_per_s.push_back(EnvStepsPerSecond());
  point_episodes_ = point_successes_ = point_returns_ = 0;
  point_steps_ = point_return_sum_ = 0;
  for (auto* v : {&c.t_s, &c.episodes, &c.success, &c.steps, &c.ret, &c.env_steps_per_s})
    if (v->size() > kMaxCurvePoints) v->erase(v->begin());
}

double LiveState::EnvStepsPerSecond() const {
  double sum = 0;
  for (const proto::MemberStatus& m : members_.Rows())
    if (m.role() == "world" && !m.gone()) sum += m.rate() * config_.topology().envs_per_world();
  return sum;
}

bool LiveState::TrainerHeard() const {
  for (const proto::MemberStatus& m : members_.Rows())
    if (m.role() == "trainer" && !m.gone()) return true;
  return false;
}

std::string LiveState::SnapshotJson() const {
  const auto& t = config_.topology();
  const auto up = std::chrono::steady_clock::now() - start_;
  std::string out = "{\"vendor\":\"" + std::string(bus::VendorName(t.vendor())) +
                    "\",\"domain\":" + std::to_string(t.domain_id()) +
                    ",\"control\":" + (control_ ? "true" : "false") + ",\"uptime_ms\":" +
                    std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(up).count()) +
                    ",\"members\":[";
  const std::vector<proto::MemberStatus> rows = members_.Rows();
  for (size_t i = 0; i < rows.size(); ++i) out += (i ? "," : "") + MemberJson(rows[i]);
  out += "],\"worlds\":[";
  for (size_t i = 0; i < watches_.size(); ++i) out += (i ? "," : "") + WorldJson(watches_[i]);
  const Curves& c = curves_;
  out += "],\"curves\":{\"t_s\":" + NumArray(c.t_s) + ",\"episodes\":" + NumArray(c.episodes) +
         ",\"success\":" + NumArray(c.success) + ",\"steps\":" + NumArray(c.steps) +
         ",\"return\":" + NumArray(c.ret) + ",\"env_steps_per_s\":" + NumArray(c.env_steps_per_s) +
         "},\"eval\":{\"active\":" + (eval_episodes_ > 0 && !TrainerHeard() ? "true" : "false") +
         ",\"episodes\":" + std::to_string(eval_episodes_) +
         ",\"successes\":" + std::to_string(eval_successes_) + ",\"success_rate\":" +
         Num(eval_episodes_ ? double(eval_successes_) / double(eval_episodes_) : 0) +
         ",\"avg_steps\":" + Num(eval_successes_ ? eval_steps_ / double(eval_successes_) : 0) + "}}";
  return out;
}

}  // namespace uavloc::cli
