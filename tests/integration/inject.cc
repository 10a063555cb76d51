// uavloc_inject --vendor V --domain D [--envs B]: a hostile participant for the
// loopback tests. Until killed it publishes, every 20 ms, messages that pass
// the bus's validation but are semantically wrong for the runtime (an
// unknown drone, a future tick, a wrong env count or parameter count, a stray
// member) plus a few that fail validation (written unchecked: NaN gradient,
// bad enum). The runtime must drop, count and log them and train exactly as
// without them. It never sends a message that is right for the current
// round or tick: those are indistinguishable from a genuine peer (that is
// what DDS Security is for, docs/dds-notes.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "common/bus/bus.h"

using namespace uavloc;
using namespace uavloc::bus;

int main(int argc, char** argv) {
  proto::Vendor vendor = proto::FASTDDS;
  int domain = -1, envs = 4;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--vendor") vendor = v == "cyclonedds" ? proto::CYCLONEDDS : proto::FASTDDS;
    if (k == "--domain") domain = std::atoi(v.c_str());
    if (k == "--envs") envs = std::atoi(v.c_str());
  }
  if (domain < 0) {
    std::fprintf(stderr,
                 "usage: uavloc_inject --vendor fastdds|cyclonedds --domain D [--envs B]\n");
    return 2;
  }
  auto bus = MakeBus(vendor, domain, "injector");
  auto act_w = bus->Writer<ActionMsg>(Topic::kAction);
  auto obs_w = bus->Writer<ObservationMsg>(Topic::kObservation);
  auto delta_w = bus->Writer<MapDeltaMsg>(Topic::kMapDelta);
  auto grad_w = bus->Writer<GradientMsg>(Topic::kGradient);
  auto weights_w = bus->Writer<PolicyWeightsMsg>(Topic::kWeights);
  auto member_w = bus->Writer<MemberMsg>(Topic::kMember);
  auto control_w = bus->Writer<ControlMsg>(Topic::kControl);
  auto obs_r = bus->Reader<ObservationMsg>(Topic::kObservation);
  auto weights_r = bus->Reader<PolicyWeightsMsg>(Topic::kWeights);
  std::vector<ObservationMsg> seen;
  std::vector<PolicyWeightsMsg> weights;
  int64_t tick = 0, version = 0, round = 0, sent = 0;

  SensorReading r;
  r.position = {1, 1};
  r.map_rows = r.map_cols = 12;
  ObservationMsg future, wide;
  future.tick = int64_t(1) << 40;  // drone 0 of world 0, valid but far in the future
  future.reading.assign(size_t(envs), r);
  wide.tick = 1;
  wide.reading.assign(size_t(envs) + 1, r);  // one env too many
  ActionMsg unknown_drone, future_act, wrong_size;
  unknown_drone.drone_id = 7;
  unknown_drone.actions.assign(size_t(envs), 0);
  future_act.tick = int64_t(1) << 40;
  future_act.actions.assign(size_t(envs), 0);
  wrong_size.actions.assign(size_t(envs) + 3, 0);
  MapDeltaMsg stray_delta;
  stray_delta.drone_id = 9;
  stray_delta.env.resize(1);
  stray_delta.env[0].delta.drone = 9;
  GradientMsg short_grad, nan_grad;
  short_grad.agent_id = 5000;
  short_grad.samples = 10;
  short_grad.grad.assign(10, 0.5f);
  nan_grad = short_grad;
  nan_grad.grad[3] = std::nanf("");
  PolicyWeightsMsg tiny;
  tiny.version = int64_t(1) << 40;
  tiny.params.assign(10, 0.f);
  MemberMsg stray_member, bad_member;
  stray_member.role = MemberRole::kAgent;
  stray_member.id = 777;  // world 3, drone 12: not in the topology
  stray_member.world_id = 3;
  stray_member.drone_id = 12;
  stray_member.state = MemberState::kRunning;
  bad_member = stray_member;
  bad_member.role = static_cast<MemberRole>(9);
  ControlMsg bad_control;
  bad_control.seq = 99;
  bad_control.command = static_cast<ControlCommand>(42);
  for (;;) {
    while (obs_r->Take(&seen, 16) > 0)
      for (const ObservationMsg& o : seen)
        if (o.tick < future.tick) {  // not our own
          tick = std::max(tick, o.tick);
          // The running world's: an agent drops a delta of an older world
          // silently (a restarted world's leftovers), and would never log it.
          stray_delta.incarnation = std::max(stray_delta.incarnation, o.incarnation);
        }
    while (weights_r->Take(&weights, 4) > 0)
      for (const PolicyWeightsMsg& w : weights)
        if (w.params.size() > 10)
          version = std::max(version, w.version), round = std::max(round, w.round);
    act_w->Write(unknown_drone);
    act_w->Write(future_act);
    wrong_size.tick = tick;  // the current tick, but B + 3 actions
    act_w->Write(wrong_size);
    obs_w->Write(future);
    obs_w->Write(wide);
    delta_w->Write(stray_delta);
    short_grad.policy_version = version;  // the current round, but 10 values
    short_grad.round = round;
    grad_w->Write(short_grad);
    grad_w->WriteUnchecked(nan_grad);
    weights_w->Write(tiny);
    stray_member.heartbeat = sent;
    member_w->Write(stray_member);
    member_w->WriteUnchecked(bad_member);
    control_w->WriteUnchecked(bad_control);
    if (++sent % 50 == 1)
      std::fprintf(stderr, "injector: round %lld tick %lld\n", (long long)round, (long long)tick);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}
