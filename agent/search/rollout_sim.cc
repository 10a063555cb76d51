// RolloutSim (agent/search/rollout_sim.h).
#include "agent/search/rollout_sim.h"

#include <algorithm>
#include <cmath>

#include "common/sensing/signal.h"
#include "world/map_gen.h"

namespace uavloc {

void RolloutSim::Begin(const proto::EnvConfig& env, const Policy& base,
                       const TargetPosterior& post, std::span<const Cell> drones, int left,
                       int targets, bool sweep, std::mt19937_64& rng,
                       std::optional<uint64_t> building_seed) {
  env_ = &env;
  base_ = &base;
  post_ = &post;
  sweep_ = sweep;
  drones_ = int(drones.size());
  scenario_.starts.assign(drones.begin(), drones.end());
  proto::EnvConfig sim = env;
  const proto::RolloutConfig& o = env.rollout();
  sim.set_max_steps(std::min(sweep ? o.sweep_horizon() : o.horizon(), left));
  sim.set_targets(targets);
  if (sweep) {  // nothing is heard, nothing localized: SweepCost listens itself
    sim.mutable_signal()->set_weak_radius(1e-3f);
    sim.mutable_signal()->set_noise_std(0);
    sim.mutable_detection()->set_near_range(-1);
    sim.mutable_detection()->set_los_range(-1);
  }
  world_.emplace(sim);
  walls_ = sweep && o.unknown_wall_rate() > 0 && !o.diagnostic_true_walls();
  if (sweep) {
    const int samples = walls_ ? o.wall_samples() : 1;
    placements_.assign(size_t(samples), {});
    weight_.assign(size_t(samples), 1.0 / samples);
    exact_ = !walls_;
  } else {
    DrawPlacements(targets, rng);
  }
  noise_seed_ = rng();
  building_seed_ = building_seed.value_or(noise_seed_);
}

void RolloutSim::DrawPlacements(int targets, std::mt19937_64& rng) {
  const TargetPosterior& post = *post_;
  const int n = post.rows() * post.cols(), samples = env_->rollout().samples();
  // Few cells left (the ideal signal's candidates): each of them once,
  // weighted by its probability — the exact expectation instead of a sample.
  if (targets == 1 && post.CountsViolations() && post.TopCount() <= samples) {
    placements_.clear();
    weight_.clear();
    double top = 0;
    for (int i = 0; i < n; ++i) {
      if (!post.IsTop(i)) continue;
      placements_.push_back({{i / post.cols(), i % post.cols()}});
      weight_.push_back(post.P(i));
      top += post.P(i);
    }
    for (double& w : weight_) w /= top;
    exact_ = true;
    return;
  }
  cumulative_.resize(size_t(n));
  double total = 0;
  for (int i = 0; i < n; ++i) cumulative_[size_t(i)] = total += post.P(i);
  placements_.assign(size_t(samples), {});
  weight_.assign(size_t(samples), 1.0 / samples);
  exact_ = false;
  for (std::vector<Cell>& place : placements_) {
    for (int t = 0; t < targets; ++t) {
      for (int tries = 0; tries < 64; ++tries) {  // distinct cells per placement
        const double u = std::uniform_real_distribution<double>(0, total)(rng);
        const int i = std::min(
            n - 1, int(std::upper_bound(cumulative_.begin(), cumulative_.end(), u) -
                       cumulative_.begin()));
        const Cell c{i / post.cols(), i % post.cols()};
        if (std::find(place.begin(), place.end(), c) != place.end()) continue;
        place.push_back(c);
        break;
      }
    }
  }
}

void RolloutSim::SetBuilding(const MapReplica& replica, const Grid* truth) {
  replica_ = &replica;
  true_walls_ = truth != nullptr;
  Grid& grid = free_grid_;
  if (truth) {
    grid = *truth;
  } else {
    grid = Grid(replica.rows(), replica.cols());
    for (int i = 0; i < grid.size(); ++i)
      if (replica.StateAt(i) == kObstacle) grid.SetObstacle(grid.CellAt(i), true);
  }
  scenario_.grid = grid;
  dist_.clear();
  if (walls_) DrawWalls();
  if (sweep_) return;
  for (const std::vector<Cell>& place : placements_) {
    for (Cell target : place) {
      LocalizingCells(grid, target, env_->detection(), &localizing_);
      sources_.clear();
      for (int i : localizing_) sources_.push_back(grid.CellAt(i));
      BfsDistances(grid, sources_, &bfs_);
      dist_.push_back(bfs_.dist);
    }
  }
}

void RolloutSim::DrawWalls() {
  const Grid& grid = free_grid_;
  const int rows = grid.rows(), cols = grid.cols();
  // Known free: a visited cell and its sensed neighbours (walls among them
  // are known already), and every drone's cell.
  std::vector<uint8_t> known(size_t(grid.size()), 0);
  for (int i = 0; i < grid.size(); ++i) {
    if (replica_->TotalVisits(grid.CellAt(i)) == 0) continue;
    const Cell c = grid.CellAt(i);
    for (int r = std::max(0, c.row - 1); r <= std::min(rows - 1, c.row + 1); ++r)
      for (int q = std::max(0, c.col - 1); q <= std::min(cols - 1, c.col + 1); ++q)
        known[size_t(r * cols + q)] = 1;
  }
  for (Cell c : scenario_.starts) known[size_t(grid.Index(c))] = 1;
  const double rate = env_->rollout().unknown_wall_rate();
  const bool plan = env_->rollout().wall_prior() == "floor_plan";
  const bool lines = env_->rollout().wall_prior() == "lines";
  wall_grids_.assign(placements_.size(), grid);
  for (size_t k = 0; k < wall_grids_.size(); ++k) {
    const uint64_t seed = building_seed_ ^ (0x51ED27ULL * (k + 1));  // the same for every move
    if (plan) {
      const Grid drawn = GenerateFloorPlan(rows, cols, seed);
      for (int i = 0; i < grid.size(); ++i)
        if (!known[size_t(i)] && drawn.raw()[size_t(i)]) wall_grids_[k].SetObstacle(grid.CellAt(i), true);
      continue;
    }
    std::mt19937_64 rng(seed);
    if (lines) ExtendWallLines(known, rng, &wall_grids_[k]);
    std::bernoulli_distribution wall(rate);
    for (int i = 0; i < grid.size(); ++i)
      if (!known[size_t(i)] && wall(rng)) wall_grids_[k].SetObstacle(grid.CellAt(i), true);
  }
}

void RolloutSim::ExtendWallLines(const std::vector<uint8_t>& known, std::mt19937_64& rng,
                                 Grid* drawn) const {
  const Grid& grid = free_grid_;  // out of the map counts as a wall
  std::bernoulli_distribution go_on(env_->rollout().line_continue());
  auto interior = [&](Cell c) {
    return c.row > 0 && c.col > 0 && c.row < grid.rows() - 1 && c.col < grid.cols() - 1;
  };
  for (int i = 0; i < grid.size(); ++i) {
    const Cell wall = grid.CellAt(i);
    if (!grid.IsObstacle(wall) || !interior(wall)) continue;
    for (int a : {2, 4, 6, 0}) {  // E, S, W, N (the draws' order)
      // A sensed wall end: the cell behind it a wall, the cells ahead unknown.
      if (!grid.IsObstacle(Moved(wall, (a + 4) % kNumActions))) continue;
      for (Cell c = Moved(wall, a); interior(c) && !known[size_t(grid.Index(c))]; c = Moved(c, a)) {
        if (!go_on(rng)) break;  // a door, or the wall's end
        drawn->SetObstacle(c, true);
      }
    }
  }
}

void RolloutSim::Costs(std::span<const int> first, std::vector<double>* cost) {
  cost->resize(placements_.size());
  for (int k = 0; k < placements(); ++k)
    (*cost)[size_t(k)] = sweep_ ? SweepCost(k, first) : Simulate(k, first);
}

template <class Stop, class AfterStep>
void RolloutSim::Fly(std::span<const int> first, Stop&& stop, AfterStep&& after_step) {
  World& world = *world_;
  world.Reset(scenario_, drones_, 0);
  sim_actions_.assign(first.begin(), first.end());
  const std::unique_ptr<Policy> base = base_->Clone();
  // With drawn walls the base must learn those it senses, as it would in the
  // building; else nothing it senses is news to the replica.
  const MapReplica* replica = replica_;
  auto sense = [&] {
    if (!walls_) return;
    for (int k = 0; k < drones_; ++k) {
      if (world.active()[size_t(k)])
        sim_replica_.RecordSensing(world.positions()[size_t(k)], world.readings()[size_t(k)].obstacle);
    }
  };
  if (walls_) sim_replica_ = *replica_, replica = &sim_replica_;
  world.Step(sim_actions_);
  sense();
  after_step();
  sim_ctx_.resize(size_t(drones_));
  while (!world.done() && !stop()) {
    for (int k = 0; k < drones_; ++k)
      sim_ctx_[size_t(k)] = {&world.readings()[size_t(k)], replica, {}, false, nullptr, {}, {}};
    base->Act(1, drones_, sim_ctx_, sim_actions_);
    world.Step(sim_actions_);
    sense();
    after_step();
  }
}

double RolloutSim::Simulate(int sample, std::span<const int> first) {
  const std::vector<Cell>& place = placements_[size_t(sample)];
  if (place.empty()) return 0;
  scenario_.target = place[0];
  scenario_.extra_targets.assign(place.begin() + 1, place.end());
  noise_.seed(noise_seed_ + uint64_t(sample));  // the same draws for every move
  World& world = *world_;
  world.SetRng(&noise_);
  Fly(first, [] { return false; }, [] {});
  const proto::RolloutConfig& o = env_->rollout();
  const double cost = world.step() + o.crash_penalty() * world.crashes();
  if (world.success()) return cost;
  double to_go = 0;
  const int targets = int(place.size());
  for (int t = 0; t < targets; ++t) {
    if (world.found_step()[size_t(t)] >= 0) continue;
    const std::vector<int>& dist = dist_[size_t(sample) * targets + t];
    const Cell now = world.target_cells()[size_t(t)];
    int nearest = -1;
    for (int k = 0; k < drones_; ++k) {
      if (!world.active()[size_t(k)]) continue;
      const Cell p = world.positions()[size_t(k)];
      // A moving target has left its placement: Chebyshev moves to where it is.
      const int moves = env_->target_speed() > 0
                            ? Chebyshev(p, now)
                            : dist[size_t(scenario_.grid.Index(p))];
      if (moves >= 0 && (nearest < 0 || moves < nearest)) nearest = moves;
    }
    if (nearest < 0) return cost + env_->max_steps();  // nobody left who can reach it
    to_go = std::max(to_go, double(nearest));
  }
  return cost + o.cost_to_go_scale() * to_go;
}

double RolloutSim::SweepCost(int sample, std::span<const int> first) {
  const TargetPosterior& post = *post_;
  if (walls_) scenario_.grid = wall_grids_[size_t(sample)];
  const Grid& grid = scenario_.grid;
  const int n = grid.size();
  // Nothing to hear (the simulated signal has a radius of 1e-3): the target
  // sits on a known wall if there is one, else under the first drone.
  scenario_.target = scenario_.starts[0];
  for (int i = 0; i < n; ++i)
    if (grid.raw()[size_t(i)]) scenario_.target = grid.CellAt(i);
  scenario_.extra_targets.clear();
  heard_.assign(size_t(n), -1);
  extra_.assign(size_t(n), 0.f);
  // Candidates on drawn walls stay in: dropping them (a target is never in a
  // wall) needed 64.5 steps on `val` against 60.1 (docs/rollout.md).
  // With the true walls (the diagnostic) a candidate inside one is no target.
  auto candidate = [&](int i) { return post.P(i) > 0 && !(true_walls_ && grid.raw()[size_t(i)]); };
  int unheard = 0;  // candidate cells not heard yet: the simulation stops at 0
  for (int i = 0; i < n; ++i) unheard += candidate(i);
  const proto::DetectionConfig& det = env_->detection();
  const proto::RolloutConfig& o = env_->rollout();
  const double weak = env_->signal().weak_radius();
  const int box = int(std::ceil(std::max<double>(weak, det.los_range())));
  World& world = *world_;
  world.SetRng(nullptr);
  // Every candidate a drone would hear (s > 0: closer than weak_radius) or
  // localize at this step, the first time.
  auto listen = [&] {
    for (int k = 0; k < drones_; ++k) {
      if (!world.active()[size_t(k)]) continue;
      const Cell p = world.positions()[size_t(k)];
      for (int r = std::max(0, p.row - box); r <= std::min(grid.rows() - 1, p.row + box); ++r) {
        for (int c = std::max(0, p.col - box); c <= std::min(grid.cols() - 1, p.col + box); ++c) {
          const int i = r * grid.cols() + c;
          if (heard_[size_t(i)] >= 0 || !candidate(i)) continue;
          const double d = Distance(p, {r, c});
          const bool found = d <= det.los_range() && Localizes(grid, p, {r, c}, det);
          if (!found && d >= weak) continue;
          heard_[size_t(i)] = world.step();
          if (!found) {
            extra_[size_t(i)] =
                std::max(0.f, o.approach_offset() + o.approach_scale() * Chebyshev(p, {r, c}));
          }
          --unheard;
        }
      }
    }
  };
  Fly(first, [&] { return unheard == 0; }, listen);
  // Cells not heard within the horizon: from where the drones ended.
  sources_.clear();
  for (int k = 0; k < drones_; ++k)
    if (world.active()[size_t(k)]) sources_.push_back(world.positions()[size_t(k)]);
  BfsDistances(free_grid_, sources_, &bfs_);  // drawn walls may wall a cell off
  double cost = 0, mass = 0;
  for (int i = 0; i < n; ++i) {
    if (!candidate(i)) continue;
    const double p = post.P(i);
    mass += p;
    if (heard_[size_t(i)] >= 0) {
      cost += p * (heard_[size_t(i)] + extra_[size_t(i)]);
    } else {
      const int dist = sources_.empty() ? -1 : bfs_.dist[size_t(i)];
      cost += p * (world.step() + (dist >= 0 ? o.cost_to_go_scale() * dist : env_->max_steps()));
    }
  }
  return (mass > 0 ? cost / mass : 0) + o.crash_penalty() * world.crashes();
}

}  // namespace uavloc
