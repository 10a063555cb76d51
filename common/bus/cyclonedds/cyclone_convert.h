// Cyclone DDS backend: the one place where project messages (messages.h) and
// the idlc C types of idl/uavloc.idl (uavloc_wire_*) are converted.
// Traits<T> names the C type and its topic descriptor and converts both ways.
// ToWire never copies bulk data: C sequences borrow the message's vectors
// (_release = false) for the duration of dds_write; nested structs that differ
// in layout go through a per-writer Scratch that keeps its capacity. FromWire
// reads a loaned sample. Values are copied verbatim; range checks are
// Validate()'s job. Included only by cyclone_bus.cc.
#pragma once

#include <vector>

#include "common/bus/messages.h"
#include "dds/dds.h"
#include "uavloc.h"

namespace uavloc::bus::cyclone_backend {

// Points a C sequence at `n` elements owned by someone else.
template <class Seq, class E>
void Borrow(Seq* seq, const E* data, size_t n) {
  seq->_maximum = seq->_length = uint32_t(n);
  seq->_buffer = const_cast<E*>(data);
  seq->_release = false;
}

template <class Seq, class E>
void CopySeq(const Seq& seq, std::vector<E>* out) {
  out->assign(seq._buffer, seq._buffer + seq._length);
}

inline void ToWire(const SensorReading& r, uavloc_wire_SensorReading* o) {
  o->row = r.position.row;
  o->col = r.position.col;
  for (int i = 0; i < kNumActions; ++i) o->obstacle[i] = r.obstacle[size_t(i)];
  o->signal = r.signal;
  for (int i = 0; i < kNumQuadrants; ++i) o->neighbour[i] = r.neighbour[size_t(i)];
  o->active = r.active;
  o->crashed = r.crashed;
  o->localized = r.localized;
  o->success = r.success;
  o->truncated = r.truncated;
  o->done = r.done;
  o->step = r.step;
  o->episode = r.episode;
  o->map_rows = r.map_rows;
  o->map_cols = r.map_cols;
  for (int i = 0; i < kNumActions; ++i) o->drone[i] = r.drone[size_t(i)];
  o->heard = r.heard;
}

inline void FromWire(const uavloc_wire_SensorReading& i, SensorReading* r) {
  r->position = {i.row, i.col};
  for (int k = 0; k < kNumActions; ++k) r->obstacle[size_t(k)] = i.obstacle[k];
  r->signal = i.signal;
  for (int k = 0; k < kNumQuadrants; ++k) r->neighbour[size_t(k)] = i.neighbour[k];
  r->active = i.active;
  r->crashed = i.crashed;
  r->localized = i.localized;
  r->success = i.success;
  r->truncated = i.truncated;
  r->done = i.done;
  r->step = i.step;
  r->episode = i.episode;
  r->map_rows = i.map_rows;
  r->map_cols = i.map_cols;
  for (int k = 0; k < kNumActions; ++k) r->drone[size_t(k)] = i.drone[k];
  r->heard = i.heard;
}

struct NoScratch {};

template <class T>
struct Traits;

template <>
struct Traits<ObservationMsg> {
  using Wire = uavloc_wire_Observation;
  static const dds_topic_descriptor_t* Desc() { return &uavloc_wire_Observation_desc; }
  struct Scratch {
    std::vector<uavloc_wire_SensorReading> reading;
    std::vector<uavloc_wire_EnvReset> reset;
    std::vector<uavloc_wire_EnvPlan> plan;
  };
  static void ToWire(const ObservationMsg& m, Scratch* s, Wire* o) {
    o->world_id = m.world_id;
    o->drone_id = m.drone_id;
    o->tick = m.tick;
    o->incarnation = m.incarnation;
    s->reading.resize(m.reading.size());
    for (size_t e = 0; e < m.reading.size(); ++e)
      cyclone_backend::ToWire(m.reading[e], &s->reading[e]);
    s->reset.resize(m.reset.size());
    for (size_t k = 0; k < m.reset.size(); ++k) {
      s->reset[k].env = m.reset[k].env;
      cyclone_backend::ToWire(m.reset[k].reading, &s->reset[k].reading);
    }
    s->plan.resize(m.plan.size());
    for (size_t k = 0; k < m.plan.size(); ++k) {
      s->plan[k].env = m.plan[k].env;
      Borrow(&s->plan[k].walls, m.plan[k].walls.data(), m.plan[k].walls.size());
    }
    Borrow(&o->reading, s->reading.data(), s->reading.size());
    Borrow(&o->reset, s->reset.data(), s->reset.size());
    Borrow(&o->plan, s->plan.data(), s->plan.size());
  }
  static void FromWire(const Wire& i, ObservationMsg* m) {
    m->world_id = i.world_id;
    m->drone_id = i.drone_id;
    m->tick = i.tick;
    m->incarnation = i.incarnation;
    m->reading.resize(i.reading._length);
    for (size_t e = 0; e < m->reading.size(); ++e)
      cyclone_backend::FromWire(i.reading._buffer[e], &m->reading[e]);
    m->reset.resize(i.reset._length);
    for (size_t k = 0; k < m->reset.size(); ++k) {
      m->reset[k].env = i.reset._buffer[k].env;
      cyclone_backend::FromWire(i.reset._buffer[k].reading, &m->reset[k].reading);
    }
    m->plan.resize(i.plan._length);
    for (size_t k = 0; k < m->plan.size(); ++k) {
      m->plan[k].env = i.plan._buffer[k].env;
      CopySeq(i.plan._buffer[k].walls, &m->plan[k].walls);
    }
  }
};

template <>
struct Traits<ActionMsg> {
  using Wire = uavloc_wire_Action;
  static const dds_topic_descriptor_t* Desc() { return &uavloc_wire_Action_desc; }
  using Scratch = NoScratch;
  static void ToWire(const ActionMsg& m, Scratch*, Wire* o) {
    o->world_id = m.world_id;
    o->drone_id = m.drone_id;
    o->tick = m.tick;
    Borrow(&o->actions, m.actions.data(), m.actions.size());
  }
  static void FromWire(const Wire& i, ActionMsg* m) {
    m->world_id = i.world_id;
    m->drone_id = i.drone_id;
    m->tick = i.tick;
    CopySeq(i.actions, &m->actions);
  }
};

template <>
struct Traits<MapDeltaMsg> {
  using Wire = uavloc_wire_MapDelta;
  static const dds_topic_descriptor_t* Desc() { return &uavloc_wire_MapDelta_desc; }
  struct Scratch {
    std::vector<uavloc_wire_EnvMapDelta> env;
    std::vector<std::vector<uavloc_wire_RelaySegment>> relay;  // [entry]
  };
  static void ToWire(const MapDeltaMsg& m, Scratch* s, Wire* o) {
    o->world_id = m.world_id;
    o->drone_id = m.drone_id;
    o->tick = m.tick;
    o->incarnation = m.incarnation;
    s->env.resize(m.env.size());
    if (s->relay.size() < m.env.size()) s->relay.resize(m.env.size());
    for (size_t k = 0; k < m.env.size(); ++k) {
      const MapDelta& d = m.env[k].delta;
      s->relay[k].resize(d.relay.size());
      for (size_t r = 0; r < d.relay.size(); ++r)
        s->relay[k][r] = {d.relay[r].origin, d.relay[r].cells, d.relay[r].obstacles,
                          d.relay[r].position, d.relay[r].step};
      Borrow(&s->env[k].relay, s->relay[k].data(), s->relay[k].size());
      s->env[k].env = m.env[k].env;
      s->env[k].episode = d.episode;
      Borrow(&s->env[k].cell, d.cell.data(), d.cell.size());
      Borrow(&s->env[k].visits, d.visits.data(), d.visits.size());
      Borrow(&s->env[k].obstacle, d.obstacle.data(), d.obstacle.size());
      s->env[k].position = d.position;
      s->env[k].step = d.step;
      Borrow(&s->env[k].signal_sum, d.signal_sum.data(), d.signal_sum.size());
    }
    Borrow(&o->env, s->env.data(), s->env.size());
  }
  static void FromWire(const Wire& i, MapDeltaMsg* m) {
    m->world_id = i.world_id;
    m->drone_id = i.drone_id;
    m->tick = i.tick;
    m->incarnation = i.incarnation;
    m->env.resize(i.env._length);
    for (size_t k = 0; k < m->env.size(); ++k) {
      const uavloc_wire_EnvMapDelta& d = i.env._buffer[k];
      m->env[k].env = d.env;
      m->env[k].delta.drone = i.drone_id;
      m->env[k].delta.episode = d.episode;
      CopySeq(d.cell, &m->env[k].delta.cell);
      CopySeq(d.visits, &m->env[k].delta.visits);
      CopySeq(d.obstacle, &m->env[k].delta.obstacle);
      m->env[k].delta.position = d.position;
      m->env[k].delta.step = d.step;
      CopySeq(d.signal_sum, &m->env[k].delta.signal_sum);
      m->env[k].delta.relay.resize(d.relay._length);
      for (size_t r = 0; r < d.relay._length; ++r) {
        const uavloc_wire_RelaySegment& g = d.relay._buffer[r];
        m->env[k].delta.relay[r] = {g.origin, g.cells, g.obstacles, g.position, g.step};
      }
    }
  }
};

template <>
struct Traits<GradientMsg> {
  using Wire = uavloc_wire_Gradient;
  static const dds_topic_descriptor_t* Desc() { return &uavloc_wire_Gradient_desc; }
  using Scratch = NoScratch;
  static void ToWire(const GradientMsg& m, Scratch*, Wire* o) {
    o->agent_id = m.agent_id;
    o->world_id = m.world_id;
    o->drone_id = m.drone_id;
    o->policy_version = m.policy_version;
    o->trainer_incarnation = m.trainer_incarnation;
    o->round = m.round;
    o->samples = m.samples;
    Borrow(&o->grad, m.grad.data(), m.grad.size());
    o->stats = {m.stats.policy_loss,    m.stats.value_loss,        m.stats.entropy,
                m.stats.approx_kl,      m.stats.clip_fraction,     m.stats.explained_variance,
                m.stats.grad_norm,      m.stats.mean_reward,       m.stats.episodes,
                m.stats.imitation_loss, m.stats.teacher_agreement, m.stats.labelled};
  }
  static void FromWire(const Wire& i, GradientMsg* m) {
    m->agent_id = i.agent_id;
    m->world_id = i.world_id;
    m->drone_id = i.drone_id;
    m->policy_version = i.policy_version;
    m->trainer_incarnation = i.trainer_incarnation;
    m->round = i.round;
    m->samples = i.samples;
    CopySeq(i.grad, &m->grad);
    const uavloc_wire_RolloutStats& s = i.stats;
    m->stats = {s.policy_loss,   s.value_loss,         s.entropy,           s.approx_kl,
                s.clip_fraction, s.explained_variance, s.grad_norm,         s.mean_reward,
                s.episodes,      s.imitation_loss,     s.teacher_agreement, s.labelled};
  }
};

template <>
struct Traits<PolicyWeightsMsg> {
  using Wire = uavloc_wire_PolicyWeights;
  static const dds_topic_descriptor_t* Desc() { return &uavloc_wire_PolicyWeights_desc; }
  using Scratch = NoScratch;
  static void ToWire(const PolicyWeightsMsg& m, Scratch*, Wire* o) {
    o->version = m.version;
    o->round = m.round;
    o->env_steps = m.env_steps;
    o->incarnation = m.incarnation;
    Borrow(&o->params, m.params.data(), m.params.size());
  }
  static void FromWire(const Wire& i, PolicyWeightsMsg* m) {
    m->version = i.version;
    m->round = i.round;
    m->env_steps = i.env_steps;
    m->incarnation = i.incarnation;
    CopySeq(i.params, &m->params);
  }
};

template <>
struct Traits<EpisodeStatsMsg> {
  using Wire = uavloc_wire_EpisodeStats;
  static const dds_topic_descriptor_t* Desc() { return &uavloc_wire_EpisodeStats_desc; }
  struct Scratch {
    std::vector<uavloc_wire_EpisodeRecord> episodes;
  };
  static void ToWire(const EpisodeStatsMsg& m, Scratch* s, Wire* o) {
    o->world_id = m.world_id;
    o->drone_id = m.drone_id;
    s->episodes.resize(m.episodes.size());
    for (size_t k = 0; k < m.episodes.size(); ++k) {
      const EpisodeRecord& e = m.episodes[k];
      s->episodes[k] = {e.env, e.episode, e.success, e.steps, e.crashes, e.episode_return};
    }
    Borrow(&o->episodes, s->episodes.data(), s->episodes.size());
  }
  static void FromWire(const Wire& i, EpisodeStatsMsg* m) {
    m->world_id = i.world_id;
    m->drone_id = i.drone_id;
    m->episodes.resize(i.episodes._length);
    for (size_t k = 0; k < m->episodes.size(); ++k) {
      const uavloc_wire_EpisodeRecord& r = i.episodes._buffer[k];
      m->episodes[k] = {r.env, r.episode, r.success, r.steps, r.crashes, r.episode_return};
    }
  }
};

template <>
struct Traits<MemberMsg> {
  using Wire = uavloc_wire_Member;
  static const dds_topic_descriptor_t* Desc() { return &uavloc_wire_Member_desc; }
  using Scratch = NoScratch;
  static void ToWire(const MemberMsg& m, Scratch*, Wire* o) {
    o->role = static_cast<uavloc_wire_MemberRole>(m.role);
    o->id = m.id;
    o->world_id = m.world_id;
    o->drone_id = m.drone_id;
    o->heartbeat = m.heartbeat;
    o->state = static_cast<uavloc_wire_MemberState>(m.state);
    o->policy_version = m.policy_version;
    o->incarnation = m.incarnation;
    // Cyclone's strings are char*: the sample only lives for the write, so it
    // may point into `m` (idlc never frees what ToWire sets).
    o->host = const_cast<char*>(m.host.c_str());
    o->pid = m.pid;
    o->progress = m.progress;
    o->rate = m.rate;
    o->dropped_invalid = m.dropped_invalid;
    o->dropped_other = m.dropped_other;
    o->paused = m.paused;
    o->control_seq = m.control_seq;
    o->control_ok = m.control_ok;
    o->control_note = const_cast<char*>(m.control_note.c_str());
    o->cert_expiry = m.cert_expiry;
  }
  static void FromWire(const Wire& i, MemberMsg* m) {
    m->role = static_cast<MemberRole>(int32_t(i.role));
    m->id = i.id;
    m->world_id = i.world_id;
    m->drone_id = i.drone_id;
    m->heartbeat = i.heartbeat;
    m->state = static_cast<MemberState>(int32_t(i.state));
    m->policy_version = i.policy_version;
    m->incarnation = i.incarnation;
    m->host = i.host ? i.host : "";
    m->pid = i.pid;
    m->progress = i.progress;
    m->rate = i.rate;
    m->dropped_invalid = i.dropped_invalid;
    m->dropped_other = i.dropped_other;
    m->paused = i.paused;
    m->control_seq = i.control_seq;
    m->control_ok = i.control_ok;
    m->control_note = i.control_note ? i.control_note : "";
    m->cert_expiry = i.cert_expiry;
  }
};

template <>
struct Traits<ControlMsg> {
  using Wire = uavloc_wire_Control;
  static const dds_topic_descriptor_t* Desc() { return &uavloc_wire_Control_desc; }
  using Scratch = NoScratch;
  static void ToWire(const ControlMsg& m, Scratch*, Wire* o) {
    o->seq = m.seq;
    o->command = static_cast<uavloc_wire_ControlCommand>(m.command);
    o->argument = m.argument;
    o->suite = const_cast<char*>(m.suite.c_str());
  }
  static void FromWire(const Wire& i, ControlMsg* m) {
    *m = {i.seq, static_cast<ControlCommand>(int32_t(i.command)), i.argument,
          i.suite ? i.suite : ""};
  }
};

}  // namespace uavloc::bus::cyclone_backend
