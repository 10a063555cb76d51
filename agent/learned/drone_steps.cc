// The per-drone step of recurrent PPO (contract in drone_steps.h). Every
// floating-point operation here is on the path the equivalence test compares
// bit for bit between the in-process and the DDS runtime: change the order of
// a loop or a sum only knowing that both runtimes change with it.
#include "agent/learned/drone_steps.h"

#include <algorithm>
#include <cmath>

#include "agent/learned/sample_action.h"

namespace uavloc {

DroneSteps::DroneSteps(const proto::LearnerConfig& learner, int rows, int obs_dim, DroneMask mask,
                       ThreadPool* pool)
    : rows_(rows),
      obs_dim_(obs_dim),
      gamma_(learner.gamma()),
      lambda_(learner.gae_lambda()),
      scale_(learner.scale_reward()),
      scaler_(rows, learner.gamma()),
      mask_(mask),
      pool_(pool),
      parts_(size_t(std::clamp(learner.parallel_parts(), 1, std::max(1, rows)))) {
  risk_.assign(size_t(rows), MoveRisk{});
  obs_.assign(size_t(rows) * obs_dim, 0.f);
  final_obs_.assign(size_t(rows) * obs_dim, 0.f);
  reward_.assign(size_t(rows), 0.f);
  raw_return_.assign(size_t(rows), 0.f);
  start_.assign(size_t(rows), 1);
  valid_.assign(size_t(rows), 1);
  terminal_.assign(size_t(rows), 0);
  truncated_.assign(size_t(rows), 0);
  actions_.assign(size_t(rows), 0);
  teacher_.assign(size_t(rows), -1);
  temperature_ = learner.imitation_temperature();
  if (temperature_ > 0) teacher_target_.assign(size_t(rows) * kNumActions, 0.f);
}

void SoftTeacherTarget(std::span<const float> costs, float temperature, std::span<float> out) {
  std::fill(out.begin(), out.end(), 0.f);
  if (costs.size() < size_t(kNumActions) || out.size() < size_t(kNumActions) || !(temperature > 0))
    return;
  const float low = *std::min_element(costs.begin(), costs.begin() + kNumActions);
  if (!std::isfinite(low)) return;
  double sum = 0;
  double w[kNumActions];
  for (int k = 0; k < kNumActions; ++k) {
    w[k] = std::isfinite(costs[size_t(k)])
               ? std::exp(-double(costs[size_t(k)] - low) / double(temperature))
               : 0.0;
    sum += w[k];
  }
  for (int k = 0; k < kNumActions; ++k) out[size_t(k)] = float(w[k] / sum);
}

void DroneSteps::StoreTeacherLabel(int r, const DroneView& view) {
  teacher_[size_t(r)] = view.teacher_move();
  if (temperature_ <= 0) return;
  const auto row = std::span(teacher_target_).subspan(size_t(r) * kNumActions, kNumActions);
  if (view.teacher_move() < 0) {
    std::fill(row.begin(), row.end(), 0.f);
    return;
  }
  SoftTeacherTarget(view.teacher_costs(), temperature_, row);
}

void DroneSteps::ResetState(const nn::NetConfig& net) {
  state_.Resize(net, rows_);
  state_.SetZero();
  ForgetPrepared();
}

void DroneSteps::PrepareAct(const nn::Network& net) {
  const int parts = int(parts_.size());
  ParallelFor(pool_, parts, [&](int p) {
    const auto [first, last] = PartRange(rows_, parts, p);
    net.PrepareRows(first, last - first, state_, &parts_[size_t(p)].ws);
  });
}

void DroneSteps::ForgetPrepared() {
  for (Part& part : parts_) part.ws.recurrent_ready = false;
}

void DroneSteps::Act(const nn::Network& net, std::mt19937_64* rng, Rollout* rollout, int t) {
  state_.ResetRows(start_);
  const bool record = rollout != nullptr && t >= 0;
  if (record) rollout->StoreInputs(t, state_, obs_, start_, valid_);
  nn::EnsureShape(&logits_, rows_, net.config().actions);
  nn::EnsureShape(&values_, rows_, 1);
  const int parts = int(parts_.size());
  ParallelFor(pool_, parts, [&](int p) {
    const auto [first, last] = PartRange(rows_, parts, p);
    Part& part = parts_[size_t(p)];
    if (part.ws.recurrent_ready)  // PrepareAct's products of rows reset since: h = 0
      for (int r = first; r < last; ++r)
        if (start_[size_t(r)]) {
          part.ws.recurrent.row(r - first).setZero();
          if (net.config().separate_critic_lstm) part.ws.critic_recurrent.row(r - first).setZero();
        }
    net.StepRows(obs_.data() + size_t(first) * obs_dim_, first, last - first, &state_, &part.logits,
                 &part.values, &part.ws);
    logits_.middleRows(first, last - first) = part.logits;
    values_.segment(first, last - first) = part.values;
  });
  for (int r = 0; r < rows_; ++r) {
    // logits_ is column-major rows x 8: gather the row.
    float l[kNumActions];
    for (int k = 0; k < kNumActions; ++k) l[k] = logits_(r, k);
    int a = 0;
    float logp = 0.f;
    if (!valid_[r]) {
      // padding (a crashed drone, an env not followed): action 0, no draw
    } else if (rng != nullptr) {
      logp = SampleCategorical(l, *rng, &a);
    } else {
      a = int(std::max_element(l, l + kNumActions) - l);  // first maximum, as Eigen's maxCoeff
    }
    actions_[size_t(r)] = a;
    if (mask_ != DroneMask::kOff && valid_[r]) actions_[size_t(r)] = ShieldMove(l, risk_[r], a);
    if (record) {
      rollout->StoreAction(t, r, a, logp, values_[r]);
      rollout->StoreTeacher(t, r, valid_[r] ? teacher_[size_t(r)] : -1);
      if (temperature_ > 0 && valid_[r])
        rollout->StoreTeacherTarget(
            t, r, std::span(teacher_target_).subspan(size_t(r) * kNumActions, kNumActions));
    }
  }
}

void DroneSteps::ClearStep() {
  std::fill(reward_.begin(), reward_.end(), 0.f);
  std::fill(terminal_.begin(), terminal_.end(), 0);
  std::fill(truncated_.begin(), truncated_.end(), 0);
}

void DroneSteps::Reward(int r, DroneView& view, const SensorReading& f) {
  if (!valid_[r]) return;
  reward_[r] = view.OnStep(f);
  raw_return_[r] += reward_[r];
  terminal_[r] = f.crashed || (f.done && !f.truncated);
  truncated_[r] = !terminal_[r] && f.truncated;
}

void DroneSteps::Continue(int r, DroneView& view, const SensorReading& f) {
  view.Observe(f, Row(obs_, r));
  StoreTeacherLabel(r, view);
  if (mask_ != DroneMask::kOff) risk_[r] = MoveRisks(f, view.replica(), mask_);
  start_[r] = 0;
  valid_[r] = f.active;
}

void DroneSteps::Final(int r, DroneView& view, const SensorReading& f) {
  view.Observe(f, Row(final_obs_, r));
}

void DroneSteps::Start(int r, DroneView& view, const SensorReading& first) {
  view.Observe(first, Row(obs_, r));
  StoreTeacherLabel(r, view);
  if (mask_ != DroneMask::kOff) risk_[r] = MoveRisks(first, view.replica(), mask_);
  start_[r] = 1;
  valid_[r] = 1;
  raw_return_[r] = 0.f;
  scaler_.EndEpisode(r);
}

void DroneSteps::CloseStep(const nn::Network& net, Rollout* rollout, int t) {
  if (scale_) scaler_.Observe(reward_.data(), rollout->valid(t));
  float* reward = rollout->reward(t);
  uint8_t* terminal = rollout->terminal(t);
  uint8_t* truncated = rollout->truncated(t);
  for (int r = 0; r < rows_; ++r) {
    reward[r] = scale_ ? scaler_.Scale(reward_[r]) : reward_[r];
    if (terminal_[r] || truncated_[r]) scaler_.EndEpisode(r);
    terminal[r] = terminal_[r];
    truncated[r] = truncated_[r];
  }
  Bootstrap(net, rollout, t);
}

// V(final observation) of time-limited rows, with the post-step hidden state.
void DroneSteps::Bootstrap(const nn::Network& net, Rollout* rollout, int t) {
  int n_boot = 0;
  for (int r = 0; r < rows_; ++r) n_boot += truncated_[r];
  if (n_boot == 0) return;
  const nn::NetConfig& nc = net.config();
  boot_obs_.resize(n_boot, obs_dim_);
  boot_state_.Resize(nc, n_boot);
  for (int r = 0, i = 0; r < rows_; ++r) {
    if (!truncated_[r]) continue;
    for (int k = 0; k < obs_dim_; ++k) boot_obs_(i, k) = final_obs_[size_t(r) * obs_dim_ + k];
    if (nc.recurrent) {
      boot_state_.h.row(i) = state_.h.row(r);
      boot_state_.c.row(i) = state_.c.row(r);
      if (nc.separate_critic_lstm) {
        boot_state_.critic_h.row(i) = state_.critic_h.row(r);
        boot_state_.critic_c.row(i) = state_.critic_c.row(r);
      }
    }
    ++i;
  }
  net.Step(boot_obs_, &boot_state_, &boot_logits_, &boot_values_, &boot_ws_);
  float* out = rollout->bootstrap_value(t);
  for (int r = 0, i = 0; r < rows_; ++r)
    if (truncated_[r]) out[r] = boot_values_[i++];
}

void DroneSteps::FinishRollout(const nn::Network& net, Rollout* rollout) {
  boot_state_ = state_;
  boot_state_.ResetRows(start_);
  boot_obs_ = Eigen::Map<const nn::RowMajorMatX<float>>(obs_.data(), rows_, obs_dim_);
  net.Step(boot_obs_, &boot_state_, &boot_logits_, &boot_values_, &boot_ws_);
  rollout->ComputeAdvantages(boot_values_.data(), gamma_, lambda_);
}

nn::PpoHyper UpdateHyper(const proto::Config& config, int64_t env_steps) {
  const proto::LearnerConfig& l = config.learner();
  nn::PpoHyper h = nn::PpoHyperFromProto(l);
  if (l.imitation_coef() <= 0) return h;  // the option is off: no labels read
  h.teacher_obs_col = BeliefObsOffset(InputGroupsOf(config));
  h.teacher_labels = !l.imitation_teacher().empty();  // the views' teacher, not the inputs
  h.soft_teacher_targets = h.teacher_labels && l.imitation_temperature() > 0;
  if (l.imitate_joint_plan()) h.teacher_obs_col += kBeliefObsDim;  // the joint belief inputs
  if (l.imitation_env_steps() > 0 && env_steps < l.imitation_env_steps()) {
    const double left =
        1.0 - double(std::max<int64_t>(0, env_steps)) / double(l.imitation_env_steps());
    h.imitation_coef = float(l.imitation_coef() * left);
  }
  return h;
}

nn::LossStats MinibatchGradient(const nn::Network& net, const Rollout& rollout,
                                const proto::LearnerConfig& learner, const nn::PpoHyper& hyper,
                                int k, std::mt19937_64& rng, GradientScratch* s, float* grad,
                                ThreadPool* pool) {
  const int mb = learner.minibatches(), m = k % mb;
  if (m == 0) rollout.Shuffle(rng, &s->order);
  const auto [begin, end] = PartRange(rollout.sequences(), mb, m);
  const int parts = std::clamp(learner.parallel_parts(), 1, std::max(1, end - begin));
  if (parts == 1) {
    rollout.Gather(s->order, begin, end, &s->batch);
    return nn::ComputePpoGradient(net, s->batch, hyper, &s->ws, grad);
  }
  if (int(s->parts.size()) < parts) s->parts.resize(size_t(parts));
  s->part_batches.resize(size_t(parts));
  ParallelFor(pool, parts, [&](int p) {
    const auto [first, last] = PartRange(end - begin, parts, p);
    rollout.Gather(s->order, begin + first, begin + last, &s->parts[size_t(p)].batch);
    s->part_batches[size_t(p)] = &s->parts[size_t(p)].batch;
  });
  const nn::MinibatchNorm norm = nn::MinibatchNormOf<float>(s->part_batches, hyper);
  const size_t n_params = size_t(net.num_params());
  ParallelFor(pool, parts, [&](int p) {
    GradientScratch::Part& part = s->parts[size_t(p)];
    part.grad.resize(n_params);  // allocates on the first call only
    part.stats = nn::ComputePpoGradient(net, part.batch, hyper, &part.ws, part.grad.data(), &norm);
  });
  // The sum in part order, element by element: slicing the parameters across
  // threads does not change a single addition.
  const int slices = pool ? pool->threads() : 1;
  ParallelFor(pool, slices, [&](int q) {
    const auto [first, last] = PartRange(int(n_params), slices, q);
    Eigen::Map<Eigen::VectorXf> out(grad + first, last - first);
    out = Eigen::Map<const Eigen::VectorXf>(s->parts[0].grad.data() + first, last - first);
    for (int p = 1; p < parts; ++p)
      out +=
          Eigen::Map<const Eigen::VectorXf>(s->parts[size_t(p)].grad.data() + first, last - first);
  });
  nn::LossStats st;
  for (int p = 0; p < parts; ++p) {
    const nn::LossStats& x = s->parts[size_t(p)].stats;
    st.loss += x.loss, st.policy_loss += x.policy_loss, st.value_loss += x.value_loss;
    st.entropy += x.entropy, st.approx_kl += x.approx_kl, st.clip_fraction += x.clip_fraction;
    st.n_valid += x.n_valid;
    st.imitation_loss += x.imitation_loss, st.teacher_agreement += x.teacher_agreement;
    st.n_labelled += x.n_labelled;
  }
  return st;
}

}  // namespace uavloc
