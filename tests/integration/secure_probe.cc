// uavloc_secure_probe: a participant for the DDS Security tests (secure*.sh).
//   uavloc_secure_probe --vendor V --domain D [--pki DIR --identity NAME]
//       [--seconds S] [--publish LIST] [--subscribe LIST] [--params N] [--envs B]
//       [--until-matched M] [--partition P] [--period-ms T] [--rejoin-unmatched S]
// Without --pki it is an outsider (no credentials); with --pki it is a process
// holding that identity's certificate and permissions. LIST is a comma list of
// obs, action, map_delta, gradient, weights, episode_stats, member, control
// (default: publish action,map_delta,weights,control; subscribe all). A topic
// it publishes is not also subscribed: its own writer would match its reader.
// For S seconds (default 8) it writes, every T ms (default 20), forgeries that an insecure
// run accepts: Control STOP (seq 2^40), PolicyWeights version 2^40 with N zero
// parameters (N = the policy's size, --params), actions of world 0 drone 0 for
// the latest tick it saw (or a sweep of ticks), map deltas of drone 0, and
// (every 10 T) a zero gradient of agent 0 for the latest weights it heard.
// --partition P: its Action, MapDelta and Gradient writers publish in DDS
// partition P (per-drone permissions, common/bus/partition.h). A writer
// or reader that access control refuses is reported and skipped. At the end
// it prints per topic what it matched and received, then
//   probe: matched M endpoints, received R samples, refused K endpoints: ...
// and exits 0 (2 on bad arguments, 1 if its own participant cannot start).
// SIGINT / SIGTERM end the forging early (the summary is still printed), and so
// does --until-matched M once its readers have M matches together (pairing bench).
// --rejoin-unmatched S: while one of its writers has no match S s after it
// joined, it starts over with a new participant, as a secure Fast DDS agent
// does (docs/security.md, "A lost handshake at start": Fast DDS 2.9 may lose
// a handshake at start and never retry it).
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include "common/bus/bus.h"
#include "common/bus/security.h"

using namespace uavloc;
using namespace uavloc::bus;

namespace {

volatile std::sig_atomic_t g_stop = 0;  // SIGINT / SIGTERM end the forging early
void OnSignal(int) { g_stop = 1; }

const std::map<std::string, Topic> kShort = {
    {"obs", Topic::kObservation},     {"action", Topic::kAction},
    {"map_delta", Topic::kMapDelta},  {"gradient", Topic::kGradient},
    {"weights", Topic::kWeights},     {"episode_stats", Topic::kEpisodeStats},
    {"member", Topic::kMember},       {"control", Topic::kControl}};

std::vector<Topic> ParseList(const std::string& list) {
  std::vector<Topic> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) {
      auto it = kShort.find(item);
      if (it == kShort.end()) throw std::invalid_argument("unknown topic '" + item + "'");
      out.push_back(it->second);
    }
  return out;
}

struct Probe {
  std::unique_ptr<Bus> bus;
  std::map<Topic, std::unique_ptr<Endpoint>> writers, readers;
  std::map<Topic, int> max_matched_w, max_matched_r, received;
  std::vector<std::string> refused;

  std::string partition;  // of the per-drone writers
  template <class T>
  void AddWriter(Topic t) {
    try {
      writers[t] = bus->Writer<T>(t, PerDrone(t) ? partition : "");
    } catch (const std::exception& e) {
      refused.push_back(std::string("writer ") + Spec(t).name);
      std::fprintf(stderr, "probe: writer on %s refused: %s\n", Spec(t).name, e.what());
    }
  }
  template <class T>
  void AddReader(Topic t) {
    try {
      readers[t] = bus->Reader<T>(t);
    } catch (const std::exception& e) {
      refused.push_back(std::string("reader ") + Spec(t).name);
      std::fprintf(stderr, "probe: reader on %s refused: %s\n", Spec(t).name, e.what());
    }
  }
  template <class T>
  TopicWriter<T>* W(Topic t) {
    auto it = writers.find(t);
    return it == writers.end() ? nullptr : static_cast<TopicWriter<T>*>(it->second.get());
  }
  template <class T>
  int Drain(Topic t, std::vector<T>* got) {
    auto it = readers.find(t);
    if (it == readers.end()) return 0;
    int n = static_cast<TopicReader<T>*>(it->second.get())->Take(got, 64);
    received[t] += n;
    return n;
  }
};

}  // namespace

int main(int argc, char** argv) {
  proto::Vendor vendor = proto::FASTDDS;
  int domain = -1, envs = 4, seconds = 8, until_matched = 0, period_ms = 20, rejoin_s = 0;
  size_t params = 0;
  std::string partition, pki, identity, publish = "action,map_delta,weights,control",
                             subscribe = "obs,action,map_delta,gradient,weights,episode_stats,"
                                         "member,control";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--vendor") vendor = v == "cyclonedds" ? proto::CYCLONEDDS : proto::FASTDDS;
    else if (k == "--domain") domain = std::atoi(v.c_str());
    else if (k == "--pki") pki = v;
    else if (k == "--identity") identity = v;
    else if (k == "--seconds") seconds = std::atoi(v.c_str());
    else if (k == "--publish") publish = v;
    else if (k == "--subscribe") subscribe = v;
    else if (k == "--params") params = size_t(std::atoll(v.c_str()));
    else if (k == "--envs") envs = std::atoi(v.c_str());
    else if (k == "--until-matched") until_matched = std::atoi(v.c_str());
    else if (k == "--partition") partition = v;
    else if (k == "--period-ms") period_ms = std::max(1, std::atoi(v.c_str()));
    else if (k == "--rejoin-unmatched") rejoin_s = std::atoi(v.c_str());
  }
  if (domain < 0 || pki.empty() != identity.empty()) {
    std::fprintf(stderr, "usage: uavloc_secure_probe --vendor V --domain D [--pki DIR --identity "
                         "NAME] [--seconds S] [--publish L] [--subscribe L] [--params N]\n");
    return 2;
  }
  Probe p;
  p.partition = partition;
  // join(): a participant with the endpoints asked for (again, on a rejoin).
  auto join = [&] {
    p.writers.clear(), p.readers.clear(), p.refused.clear();
    p.bus.reset();
    p.bus = MakeBus(vendor, domain, identity.empty() ? "outsider" : "probe-" + identity);
    for (Topic t : ParseList(publish)) {
      VisitKind(Spec(t).kind, [&]<class T>(Tag<T>) { p.AddWriter<T>(t); });
    }
    for (Topic t : ParseList(subscribe)) {
      if (p.writers.count(t)) continue;  // its own writer would match (and feed) it
      VisitKind(Spec(t).kind, [&]<class T>(Tag<T>) { p.AddReader<T>(t); });
    }
  };
  try {
    if (!pki.empty()) SetProcessSecurity(pki, identity);
    join();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "probe: error: %s\n", e.what());
    return 1;
  }
  auto joined = std::chrono::steady_clock::now();
  int attempt = 1;
  std::fprintf(stderr, "probe: %s on %s, domain %d%s: forging for %d s\n",
               identity.empty() ? "outsider" : identity.c_str(), VendorName(vendor), domain,
               partition.empty() ? "" : (", partition '" + partition + "'").c_str(), seconds);

  ControlMsg stop;
  stop.seq = int64_t(1) << 40;
  stop.command = ControlCommand::kStop;
  PolicyWeightsMsg weights;
  weights.version = int64_t(1) << 40;
  weights.incarnation = int64_t(1) << 60;
  weights.params.assign(params > 0 ? params : 10, 0.f);
  ActionMsg act;
  act.actions.assign(size_t(envs), 0);  // drone 0 of world 0: always north
  MapDeltaMsg delta;
  delta.env.resize(1);
  GradientMsg grad;  // agent 0 = world 0 drone 0
  grad.samples = 1;
  grad.grad.assign(params > 0 ? params : 10, 0.f);
  auto last_grad = std::chrono::steady_clock::now();
  std::vector<ObservationMsg> obs;
  int64_t tick = 0, sweep = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  while (!g_stop && std::chrono::steady_clock::now() < end) {
    if (p.Drain(Topic::kObservation, &obs) > 0)
      for (const ObservationMsg& o : obs) tick = std::max(tick, o.tick);
    std::vector<ActionMsg> a; std::vector<MapDeltaMsg> d; std::vector<GradientMsg> g;
    std::vector<PolicyWeightsMsg> w; std::vector<EpisodeStatsMsg> s; std::vector<MemberMsg> m;
    std::vector<ControlMsg> c;
    p.Drain(Topic::kAction, &a), p.Drain(Topic::kMapDelta, &d), p.Drain(Topic::kGradient, &g);
    p.Drain(Topic::kWeights, &w), p.Drain(Topic::kEpisodeStats, &s), p.Drain(Topic::kMember, &m);
    for (const PolicyWeightsMsg& x : w) {
      grad.policy_version = x.version, grad.trainer_incarnation = x.incarnation;
      grad.round = x.round;
    }
    p.Drain(Topic::kControl, &c);
    if (auto* x = p.W<ControlMsg>(Topic::kControl)) x->Write(stop);
    if (auto* x = p.W<PolicyWeightsMsg>(Topic::kWeights)) x->Write(weights);
    act.tick = tick > 0 ? tick : sweep++;
    if (auto* x = p.W<ActionMsg>(Topic::kAction)) x->Write(act);
    delta.tick = act.tick;
    if (auto* x = p.W<MapDeltaMsg>(Topic::kMapDelta)) x->Write(delta);
    if (std::chrono::steady_clock::now() - last_grad > std::chrono::milliseconds(10 * period_ms)) {
      if (auto* x = p.W<GradientMsg>(Topic::kGradient)) x->Write(grad);
      last_grad = std::chrono::steady_clock::now();
    }
    for (auto& [t, e] : p.writers) p.max_matched_w[t] = std::max(p.max_matched_w[t], e->Matched());
    int readers_matched = 0;
    for (auto& [t, e] : p.readers) {
      p.max_matched_r[t] = std::max(p.max_matched_r[t], e->Matched());
      readers_matched += e->Matched();
    }
    if (until_matched > 0 && readers_matched >= until_matched) break;
    if (rejoin_s > 0 && std::chrono::steady_clock::now() - joined > std::chrono::seconds(rejoin_s)) {
      std::string unmatched;
      for (auto& [t, e] : p.writers)
        if (e->Matched() == 0) unmatched += std::string(unmatched.empty() ? "" : ", ") + Spec(t).name;
      if (!unmatched.empty()) {
        std::fprintf(stderr, "probe: writers %s not matched within %d s: starting over with a new "
                     "participant (attempt %d)\n", unmatched.c_str(), rejoin_s, ++attempt);
        try {
          join();
        } catch (const std::exception& e) {
          std::fprintf(stderr, "probe: error: %s\n", e.what());
          return 1;
        }
      }
      joined = std::chrono::steady_clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
  }
  int matched = 0, received = 0;
  for (const TopicSpec& spec : kTopics) {
    const Topic t = spec.topic;
    if (!p.writers.count(t) && !p.readers.count(t)) continue;
    std::printf("probe: %-26s writer matched %d, reader matched %d, received %d\n", spec.name,
                p.max_matched_w[t], p.max_matched_r[t], p.received[t]);
    matched += p.max_matched_w[t] + p.max_matched_r[t];
    received += p.received[t];
  }
  std::string refused;
  for (const std::string& r : p.refused) refused += (refused.empty() ? "" : ", ") + r;
  std::printf("probe: matched %d endpoints, received %d samples, refused %zu endpoints: %s\n",
              matched, received, p.refused.size(), refused.empty() ? "none" : refused.c_str());
  std::fflush(stdout);
  return 0;
}
