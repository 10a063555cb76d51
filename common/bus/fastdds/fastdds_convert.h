// Fast DDS backend: the one place where project messages (messages.h) and the
// fastddsgen types of idl/uavloc.idl (namespace uavloc::wire) are converted.
// Traits<T> names the generated type and its PubSubType and converts both ways.
// Conversions reuse the destination's vectors (no allocation once warmed up)
// and copy values verbatim: range checks are Validate()'s job, after FromWire.
// Included only by fastdds_bus.cc.
#pragma once

#include "common/bus/messages.h"
#include "uavlocPubSubTypes.h"

namespace uavloc::bus::fastdds_backend {

namespace w = ::uavloc::wire;

inline void ToWire(const SensorReading& r, w::SensorReading* o) {
  o->row(r.position.row);
  o->col(r.position.col);
  for (int i = 0; i < kNumActions; ++i) o->obstacle()[size_t(i)] = r.obstacle[size_t(i)];
  o->signal(r.signal);
  for (int i = 0; i < kNumQuadrants; ++i) o->neighbour()[size_t(i)] = r.neighbour[size_t(i)];
  o->active(r.active);
  o->crashed(r.crashed);
  o->localized(r.localized);
  o->success(r.success);
  o->truncated(r.truncated);
  o->done(r.done);
  o->step(r.step);
  o->episode(r.episode);
  o->map_rows(r.map_rows);
  o->map_cols(r.map_cols);
  for (int i = 0; i < kNumActions; ++i) o->drone()[size_t(i)] = r.drone[size_t(i)];
  o->heard(r.heard);
}

inline void FromWire(const w::SensorReading& i, SensorReading* r) {
  r->position = {i.row(), i.col()};
  for (int k = 0; k < kNumActions; ++k) r->obstacle[size_t(k)] = i.obstacle()[size_t(k)];
  r->signal = i.signal();
  for (int k = 0; k < kNumQuadrants; ++k) r->neighbour[size_t(k)] = i.neighbour()[size_t(k)];
  r->active = i.active();
  r->crashed = i.crashed();
  r->localized = i.localized();
  r->success = i.success();
  r->truncated = i.truncated();
  r->done = i.done();
  r->step = i.step();
  r->episode = i.episode();
  r->map_rows = i.map_rows();
  r->map_cols = i.map_cols();
  for (int k = 0; k < kNumActions; ++k) r->drone[size_t(k)] = i.drone()[size_t(k)];
  r->heard = i.heard();
}

template <class T>
struct Traits;

template <>
struct Traits<ObservationMsg> {
  using Wire = w::Observation;
  using PubSub = w::ObservationPubSubType;
  static void ToWire(const ObservationMsg& m, Wire* o) {
    o->world_id(m.world_id);
    o->drone_id(m.drone_id);
    o->tick(m.tick);
    o->incarnation(m.incarnation);
    o->reading().resize(m.reading.size());
    for (size_t e = 0; e < m.reading.size(); ++e)
      fastdds_backend::ToWire(m.reading[e], &o->reading()[e]);
    o->reset().resize(m.reset.size());
    for (size_t k = 0; k < m.reset.size(); ++k) {
      o->reset()[k].env(m.reset[k].env);
      fastdds_backend::ToWire(m.reset[k].reading, &o->reset()[k].reading());
    }
    o->plan().resize(m.plan.size());
    for (size_t k = 0; k < m.plan.size(); ++k) {
      o->plan()[k].env(m.plan[k].env);
      o->plan()[k].walls() = m.plan[k].walls;
    }
  }
  static void FromWire(const Wire& i, ObservationMsg* m) {
    m->world_id = i.world_id();
    m->drone_id = i.drone_id();
    m->tick = i.tick();
    m->incarnation = i.incarnation();
    m->reading.resize(i.reading().size());
    for (size_t e = 0; e < m->reading.size(); ++e)
      fastdds_backend::FromWire(i.reading()[e], &m->reading[e]);
    m->reset.resize(i.reset().size());
    for (size_t k = 0; k < m->reset.size(); ++k) {
      m->reset[k].env = i.reset()[k].env();
      fastdds_backend::FromWire(i.reset()[k].reading(), &m->reset[k].reading);
    }
    m->plan.resize(i.plan().size());
    for (size_t k = 0; k < m->plan.size(); ++k) {
      m->plan[k].env = i.plan()[k].env();
      m->plan[k].walls = i.plan()[k].walls();
    }
  }
};

template <>
struct Traits<ActionMsg> {
  using Wire = w::Action;
  using PubSub = w::ActionPubSubType;
  static void ToWire(const ActionMsg& m, Wire* o) {
    o->world_id(m.world_id);
    o->drone_id(m.drone_id);
    o->tick(m.tick);
    o->actions() = m.actions;
  }
  static void FromWire(const Wire& i, ActionMsg* m) {
    m->world_id = i.world_id();
    m->drone_id = i.drone_id();
    m->tick = i.tick();
    m->actions = i.actions();
  }
};

template <>
struct Traits<MapDeltaMsg> {
  using Wire = w::MapDelta;
  using PubSub = w::MapDeltaPubSubType;
  static void ToWire(const MapDeltaMsg& m, Wire* o) {
    o->world_id(m.world_id);
    o->drone_id(m.drone_id);
    o->tick(m.tick);
    o->incarnation(m.incarnation);
    o->env().resize(m.env.size());
    for (size_t k = 0; k < m.env.size(); ++k) {
      w::EnvMapDelta& d = o->env()[k];
      d.env(m.env[k].env);
      d.episode(m.env[k].delta.episode);
      d.cell() = m.env[k].delta.cell;
      d.visits() = m.env[k].delta.visits;
      d.obstacle() = m.env[k].delta.obstacle;
      d.position(m.env[k].delta.position);
      d.step(m.env[k].delta.step);
      d.signal_sum() = m.env[k].delta.signal_sum;
      d.relay().resize(m.env[k].delta.relay.size());
      for (size_t r = 0; r < d.relay().size(); ++r) {
        const RelaySegment& from = m.env[k].delta.relay[r];
        w::RelaySegment& to = d.relay()[r];
        to.origin(from.origin);
        to.cells(from.cells);
        to.obstacles(from.obstacles);
        to.position(from.position);
        to.step(from.step);
      }
    }
  }
  static void FromWire(const Wire& i, MapDeltaMsg* m) {
    m->world_id = i.world_id();
    m->drone_id = i.drone_id();
    m->tick = i.tick();
    m->incarnation = i.incarnation();
    m->env.resize(i.env().size());
    for (size_t k = 0; k < m->env.size(); ++k) {
      const w::EnvMapDelta& d = i.env()[k];
      m->env[k].env = d.env();
      m->env[k].delta.drone = i.drone_id();
      m->env[k].delta.episode = d.episode();
      m->env[k].delta.cell = d.cell();
      m->env[k].delta.visits = d.visits();
      m->env[k].delta.obstacle = d.obstacle();
      m->env[k].delta.position = d.position();
      m->env[k].delta.step = d.step();
      m->env[k].delta.signal_sum = d.signal_sum();
      m->env[k].delta.relay.resize(d.relay().size());
      for (size_t r = 0; r < d.relay().size(); ++r) {
        const w::RelaySegment& from = d.relay()[r];
        m->env[k].delta.relay[r] = {from.origin(), from.cells(), from.obstacles(),
                                    from.position(), from.step()};
      }
    }
  }
};

template <>
struct Traits<GradientMsg> {
  using Wire = w::Gradient;
  using PubSub = w::GradientPubSubType;
  static void ToWire(const GradientMsg& m, Wire* o) {
    o->agent_id(m.agent_id);
    o->world_id(m.world_id);
    o->drone_id(m.drone_id);
    o->policy_version(m.policy_version);
    o->trainer_incarnation(m.trainer_incarnation);
    o->round(m.round);
    o->samples(m.samples);
    o->grad() = m.grad;
    w::RolloutStats& s = o->stats();
    s.policy_loss(m.stats.policy_loss);
    s.value_loss(m.stats.value_loss);
    s.entropy(m.stats.entropy);
    s.approx_kl(m.stats.approx_kl);
    s.clip_fraction(m.stats.clip_fraction);
    s.explained_variance(m.stats.explained_variance);
    s.grad_norm(m.stats.grad_norm);
    s.mean_reward(m.stats.mean_reward);
    s.episodes(m.stats.episodes);
    s.imitation_loss(m.stats.imitation_loss);
    s.teacher_agreement(m.stats.teacher_agreement);
    s.labelled(m.stats.labelled);
  }
  // The gradient is swapped out of the (reused) wire sample, not copied: the
  // message's old buffer becomes the next sample's (1.3 MB a round saved).
  static void FromWire(Wire& i, GradientMsg* m) {
    m->agent_id = i.agent_id();
    m->world_id = i.world_id();
    m->drone_id = i.drone_id();
    m->policy_version = i.policy_version();
    m->trainer_incarnation = i.trainer_incarnation();
    m->round = i.round();
    m->samples = i.samples();
    m->grad.swap(i.grad());
    const w::RolloutStats& s = i.stats();
    m->stats = {s.policy_loss(),   s.value_loss(),         s.entropy(),           s.approx_kl(),
                s.clip_fraction(), s.explained_variance(), s.grad_norm(),         s.mean_reward(),
                s.episodes(),      s.imitation_loss(),     s.teacher_agreement(), s.labelled()};
  }
};

template <>
struct Traits<PolicyWeightsMsg> {
  using Wire = w::PolicyWeights;
  using PubSub = w::PolicyWeightsPubSubType;
  static void ToWire(const PolicyWeightsMsg& m, Wire* o) {
    o->version(m.version);
    o->round(m.round);
    o->env_steps(m.env_steps);
    o->incarnation(m.incarnation);
    o->params() = m.params;
  }
  static void FromWire(Wire& i, PolicyWeightsMsg* m) {  // swapped, as the gradient
    m->version = i.version();
    m->round = i.round();
    m->env_steps = i.env_steps();
    m->incarnation = i.incarnation();
    m->params.swap(i.params());
  }
};

template <>
struct Traits<EpisodeStatsMsg> {
  using Wire = w::EpisodeStats;
  using PubSub = w::EpisodeStatsPubSubType;
  static void ToWire(const EpisodeStatsMsg& m, Wire* o) {
    o->world_id(m.world_id);
    o->drone_id(m.drone_id);
    o->episodes().resize(m.episodes.size());
    for (size_t k = 0; k < m.episodes.size(); ++k) {
      const EpisodeRecord& e = m.episodes[k];
      w::EpisodeRecord& r = o->episodes()[k];
      r.env(e.env), r.episode(e.episode), r.success(e.success);
      r.steps(e.steps), r.crashes(e.crashes), r.episode_return(e.episode_return);
    }
  }
  static void FromWire(const Wire& i, EpisodeStatsMsg* m) {
    m->world_id = i.world_id();
    m->drone_id = i.drone_id();
    m->episodes.resize(i.episodes().size());
    for (size_t k = 0; k < m->episodes.size(); ++k) {
      const w::EpisodeRecord& r = i.episodes()[k];
      m->episodes[k] = {r.env(),   r.episode(), r.success(),
                        r.steps(), r.crashes(), r.episode_return()};
    }
  }
};

template <>
struct Traits<MemberMsg> {
  using Wire = w::Member;
  using PubSub = w::MemberPubSubType;
  static void ToWire(const MemberMsg& m, Wire* o) {
    o->role(static_cast<w::MemberRole>(m.role));
    o->id(m.id);
    o->world_id(m.world_id);
    o->drone_id(m.drone_id);
    o->heartbeat(m.heartbeat);
    o->state(static_cast<w::MemberState>(m.state));
    o->policy_version(m.policy_version);
    o->incarnation(m.incarnation);
    o->host(m.host);
    o->pid(m.pid);
    o->progress(m.progress);
    o->rate(m.rate);
    o->dropped_invalid(m.dropped_invalid);
    o->dropped_other(m.dropped_other);
    o->paused(m.paused);
    o->control_seq(m.control_seq);
    o->control_ok(m.control_ok);
    o->control_note(m.control_note);
    o->cert_expiry(m.cert_expiry);
  }
  static void FromWire(const Wire& i, MemberMsg* m) {
    // Out-of-range enum values survive the cast (fixed underlying type) and
    // are rejected by Validate().
    m->role = static_cast<MemberRole>(int32_t(i.role()));
    m->id = i.id();
    m->world_id = i.world_id();
    m->drone_id = i.drone_id();
    m->heartbeat = i.heartbeat();
    m->state = static_cast<MemberState>(int32_t(i.state()));
    m->policy_version = i.policy_version();
    m->incarnation = i.incarnation();
    m->host = i.host();
    m->pid = i.pid();
    m->progress = i.progress();
    m->rate = i.rate();
    m->dropped_invalid = i.dropped_invalid();
    m->dropped_other = i.dropped_other();
    m->paused = i.paused();
    m->control_seq = i.control_seq();
    m->control_ok = i.control_ok();
    m->control_note = i.control_note();
    m->cert_expiry = i.cert_expiry();
  }
};

template <>
struct Traits<ControlMsg> {
  using Wire = w::Control;
  using PubSub = w::ControlPubSubType;
  static void ToWire(const ControlMsg& m, Wire* o) {
    o->seq(m.seq);
    o->command(static_cast<w::ControlCommand>(m.command));
    o->argument(m.argument);
    o->suite(m.suite);
  }
  static void FromWire(const Wire& i, ControlMsg* m) {
    *m = {i.seq(), static_cast<ControlCommand>(int32_t(i.command())), i.argument(), i.suite()};
  }
};

}  // namespace uavloc::bus::fastdds_backend
