// The DDS runtime processes (DESIGN §1, §5) and `uavloc config`:
//   uavloc world   --config F [--set k=v]... [--vendor V] [--world-id W]
//                  [--eval-suite S [--limit K] [--json] [--eval-out FILE] [--checkpoint P]]
//                  [--max-ticks N]
//   uavloc agent   --config F [--set k=v]... [--vendor V] --world-id W --drone D [--checkpoint P]
//   uavloc trainer --config F [--set k=v]... [--vendor V] [--resume RUN_DIR]
//   uavloc config  --config F [--set k=v]... [--get field.path]
// V is fastdds, cyclonedds or inproc (inproc talks only within one process);
// it overrides topology.vendor. SIGINT / SIGTERM stop a process cleanly.
#include <google/protobuf/text_format.h>
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <sstream>

#include "agent/learned/learned_policy.h"
#include "agent/node/agent_node.h"
#include "common/bus/bus.h"
#include "common/bus/signal_wake.h"
#include "common/config.h"
#include "tools/commands.h"
#include "tools/process_security.h"
#include "trainer/trainer_node.h"
#include "world/world_node.h"

namespace uavloc::cli {
namespace {

struct Common {
  std::string config_path, vendor, name;
  std::vector<std::string> sets;
};

void AddCommon(CLI::App& app, Common* c) {
  app.add_option("--config", c->config_path, "experiment config (text-format proto)")->required();
  app.add_option("--set", c->sets, "override a config field, a.b=value (repeatable)");
  app.add_option("--vendor", c->vendor, "fastdds, cyclonedds or inproc (default topology.vendor)");
  app.add_option("--name", c->name, "process name in logs and on the bus");
}

proto::Config Resolve(const Common& c) {
  proto::Config config = LoadConfig(c.config_path, c.sets);
  if (!c.vendor.empty()) config.mutable_topology()->set_vendor(node::ParseVendor(c.vendor));
  return config;
}

// The runtime's processes need a DDS vendor: INPROC links only the
// participants of one process (a lone world would wait for its agents forever).
proto::Config ResolveForNode(const Common& c) {
  proto::Config config = Resolve(c);
  if (config.topology().vendor() == proto::INPROC)
    throw std::invalid_argument(
        "topology.vendor is INPROC, which connects only the threads of one process; pass "
        "--vendor fastdds or --vendor cyclonedds (or use `uavloc train` for in-process training)");
  return config;
}

// A secure node loads the identity named after its role and ids.
void EnableSecurity(const Common& c, const proto::Config& config, const std::string& identity) {
  cli::EnableSecurity(c.config_path, c.sets, c.vendor, config, identity);
}

// Runs a node with SIGINT / SIGTERM turned into a clean stop, and its DDS
// teardown bounded to 5 s (TeardownDeadline). SignalWake is created before the
// node (whose DDS participant starts threads).
int RunNode(int (*run)(const node::NodeOptions&, node::StopSignal*), const node::NodeOptions& o) {
  // A fixed mmap threshold: glibc's dynamic one rises to the size of a freed
  // 1.3 MB gradient / weights buffer, after which such buffers come from the
  // heap and its high-water mark only grows. 30-minute soaks (docs/soak.md):
  // agents' RSS crept 3-15 % per life and the trainer's sat ~10 MB higher
  // once resumed; with this setting every Cyclone process stayed within 6 %
  // and ~10 MB (agents) to ~25 MB (trainer) lower, at no loss of env steps/s
  // (Fast DDS agents still rise ~6 MB over a life's first 10 minutes).
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
  node::MsSinceStart();  // the clock of the log lines and the recovery times starts here
  node::Incarnation();   // fixed once, before any heartbeat
  node::TeardownDeadline teardown(std::chrono::seconds(5));
  node::StopSignal stop;
  stop.OnFinished([&](int code) { teardown.Arm(code); });
  bus::SignalWake wake([&] { stop.Stop(); });
  return run(o, &stop);
}

}  // namespace

int RunWorld(int argc, char** argv) {
  CLI::App app{"DDS runtime: the world process (ground truth, B envs x N drones)", "uavloc world"};
  Common c;
  node::NodeOptions o;
  AddCommon(app, &c);
  app.add_option("--world-id", o.world_id, "world index")->check(CLI::Range(0, 1023));
  app.add_option("--eval-suite", o.eval_suite, "evaluate: suite name, directory or map files");
  app.add_option("--limit", o.limit, "evaluate only the first K scenarios")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--json", o.json, "print the evaluation as one JSON object");
  app.add_option("--eval-out", o.eval_out, "also write the evaluation JSON to this file");
  app.add_option("--checkpoint", o.checkpoint, "policy name in the evaluation report");
  app.add_option("--max-ticks", o.max_ticks, "stop after this many ticks (0 = no limit)");
  CLI11_PARSE(app, argc, argv);
  o.config = ResolveForNode(c);
  o.name = c.name.empty() ? "world" + std::to_string(o.world_id) : c.name;
  EnableSecurity(c, o.config, "world" + std::to_string(o.world_id));
  return RunNode(node::RunWorldNode, o);
}

int RunAgent(int argc, char** argv) {
  CLI::App app{"DDS runtime: one drone's agent process", "uavloc agent"};
  Common c;
  node::NodeOptions o;
  AddCommon(app, &c);
  app.add_option("--world-id", o.world_id, "world index")->check(CLI::Range(0, 1023));
  app.add_option("--drone", o.drone, "drone index within the world")->required();
  app.add_option("--checkpoint", o.checkpoint, "run this policy without a trainer (argmax)");
  CLI11_PARSE(app, argc, argv);
  o.config = ResolveForNode(c);
  o.name = c.name.empty() ? "agent" + std::to_string(o.world_id) + "." + std::to_string(o.drone)
                          : c.name;
  EnableSecurity(c, o.config, "agent" + std::to_string(o.world_id) + "." + std::to_string(o.drone));
  return RunNode(node::RunAgentNode, o);
}

int RunTrainer(int argc, char** argv) {
  CLI::App app{"DDS runtime: the learner process", "uavloc trainer"};
  Common c;
  node::NodeOptions o;
  AddCommon(app, &c);
  app.add_option("--resume", o.resume, "continue the run in this directory from its checkpoint.pb");
  CLI11_PARSE(app, argc, argv);
  o.config = ResolveForNode(c);
  o.name = c.name.empty() ? "trainer" : c.name;
  EnableSecurity(c, o.config, "trainer");
  return RunNode(node::RunTrainerNode, o);
}

int RunConfig(int argc, char** argv) {
  CLI::App app{"Print the resolved config, or one field of it (for scripts)", "uavloc config"};
  Common c;
  std::string get, policy;
  AddCommon(app, &c);
  app.get_option("--config")->required(false);
  app.add_option("--policy", policy,
                 "instead of --config: the config a model file was trained with (PolicyPb.config)");
  app.add_option("--get", get, "a field path, e.g. topology.worlds");
  CLI11_PARSE(app, argc, argv);
  if (c.config_path.empty() == policy.empty())
    throw std::invalid_argument("give one of --config FILE or --policy MODEL");
  proto::PolicyPb meta;
  proto::Config config;
  if (policy.empty()) {
    config = Resolve(c);
  } else {
    LoadPolicyNetwork(policy, &meta);
    config = meta.config();
    for (const std::string& s : c.sets) ApplyOverride(&config, s);
  }
  if (get.empty()) {
    if (!policy.empty())
      std::cout << "# " << policy << ": version " << meta.version() << ", env_steps "
                << meta.env_steps() << "\n";
    std::cout << ResolvedConfigText(config);
    return 0;
  }
  namespace pb = google::protobuf;
  const pb::Message* msg = &config;
  std::stringstream parts(get);
  std::string part;
  std::vector<std::string> names;
  while (std::getline(parts, part, '.')) names.push_back(part);
  for (size_t i = 0; i < names.size(); ++i) {
    const pb::FieldDescriptor* f = msg->GetDescriptor()->FindFieldByName(names[i]);
    if (f == nullptr || f->is_repeated())
      throw std::invalid_argument("--get " + get + ": no field '" + names[i] + "' in " +
                                  msg->GetDescriptor()->name());
    if (f->type() == pb::FieldDescriptor::TYPE_MESSAGE) {
      if (i + 1 == names.size())
        throw std::invalid_argument("--get " + get + ": is a message; name one of its fields");
      msg = &msg->GetReflection()->GetMessage(*msg, f);
      continue;
    }
    if (i + 1 != names.size())
      throw std::invalid_argument("--get " + get + ": '" + names[i] + "' is not a message");
    if (f->type() == pb::FieldDescriptor::TYPE_STRING) {
      std::cout << msg->GetReflection()->GetString(*msg, f) << "\n";
    } else {
      std::string v;
      pb::TextFormat::PrintFieldValueToString(*msg, f, -1, &v);
      std::cout << v << "\n";
    }
  }
  return 0;
}

}  // namespace uavloc::cli
