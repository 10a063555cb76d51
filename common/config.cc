#include "common/config.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include "common/text_format_error.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>

namespace uavloc {
namespace {

namespace pb = google::protobuf;


std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open config file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string FieldList(const pb::Descriptor* d) {
  std::string out;
  for (int i = 0; i < d->field_count(); ++i) out += (i ? ", " : "") + d->field(i)->name();
  return out;
}

// A range rule on one field path; `ok` sees the resolved value.
struct Rule {
  const char* path;
  std::function<bool(const proto::Config&)> ok;
  const char* allowed;
};

const std::vector<Rule>& Rules() {
  using C = proto::Config;
  static const std::vector<Rule> rules = {
      {"env.max_steps", [](const C& c) { return c.env().max_steps() >= 1 && c.env().max_steps() <= 100000; }, "1..100000"},
      {"env.paper_switch_every", [](const C& c) { return c.env().paper_switch_every() >= 1; }, ">= 1"},
      {"env.train_min_rows", [](const C& c) { return c.env().train_min_rows() >= 8 && c.env().train_min_rows() <= c.env().train_max_rows(); }, "8..env.train_max_rows"},
      {"env.train_max_rows", [](const C& c) { return c.env().train_max_rows() <= 512; }, "<= 512"},
      {"env.train_min_cols", [](const C& c) { return c.env().train_min_cols() >= 8 && c.env().train_min_cols() <= c.env().train_max_cols(); }, "8..env.train_max_cols"},
      {"env.train_max_cols", [](const C& c) { return c.env().train_max_cols() <= 512; }, "<= 512"},
      {"env.train_layout_pool", [](const C& c) { return c.env().train_layout_pool() >= 1 && c.env().train_layout_pool() <= 100000; }, "1..100000"},
      {"env.signal.weak_radius", [](const C& c) { return c.env().signal().weak_radius() > 0; }, "> 0"},
      {"env.signal.noise_std", [](const C& c) { return c.env().signal().noise_std() >= 0 && c.env().signal().noise_std() <= 1; }, "0..1"},
      {"env.radio.tx_power_dbm", [](const C& c) { return c.env().radio().tx_power_dbm() >= -40 && c.env().radio().tx_power_dbm() <= 30; }, "-40..30"},
      {"env.radio.path_loss_1m_db", [](const C& c) { return c.env().radio().path_loss_1m_db() >= 0 && c.env().radio().path_loss_1m_db() <= 100; }, "0..100"},
      {"env.radio.path_loss_exponent", [](const C& c) { return c.env().radio().path_loss_exponent() >= 1 && c.env().radio().path_loss_exponent() <= 6; }, "1..6"},
      {"env.radio.wall_loss_db", [](const C& c) { return c.env().radio().wall_loss_db() >= 0 && c.env().radio().wall_loss_db() <= 50; }, "0..50"},
      {"env.radio.shadowing_std_db", [](const C& c) { return c.env().radio().shadowing_std_db() >= 0 && c.env().radio().shadowing_std_db() <= 20; }, "0..20"},
      {"env.radio.noise_std_db", [](const C& c) { return c.env().radio().noise_std_db() >= 0 && c.env().radio().noise_std_db() <= 20; }, "0..20"},
      {"env.radio.sensitivity_dbm", [](const C& c) { return c.env().radio().sensitivity_dbm() < c.env().radio().tx_power_dbm() - c.env().radio().path_loss_1m_db(); }, "below env.radio.tx_power_dbm - env.radio.path_loss_1m_db (the 1 m level)"},
      {"env.radio.meters_per_cell", [](const C& c) { return c.env().radio().meters_per_cell() > 0 && c.env().radio().meters_per_cell() <= 100; }, "(0, 100]"},
      {"env.radio.quantum_db", [](const C& c) { return c.env().radio().quantum_db() >= 0 && c.env().radio().quantum_db() <= 10; }, "0..10"},
      {"env.links.range_cells", [](const C& c) { return c.env().links().range_cells() > 0 && c.env().links().range_cells() <= 1000; }, "(0, 1000]"},
      {"env.links.tx_power_dbm", [](const C& c) { return c.env().links().tx_power_dbm() >= -40 && c.env().links().tx_power_dbm() <= 30; }, "-40..30"},
      {"env.links.sensitivity_dbm", [](const C& c) { return c.env().links().sensitivity_dbm() < c.env().links().tx_power_dbm() - c.env().radio().path_loss_1m_db(); }, "below env.links.tx_power_dbm - env.radio.path_loss_1m_db (the 1 m level)"},
      {"env.links.fade_margin_db", [](const C& c) { return c.env().links().fade_margin_db() > 0 && c.env().links().fade_margin_db() <= 60; }, "(0, 60]"},
      {"env.links.edge_loss", [](const C& c) { return c.env().links().edge_loss() >= 0 && c.env().links().edge_loss() <= 1; }, "0..1"},
      {"env.links.relay_bytes", [](const C& c) { return c.env().links().relay_bytes() >= 0 && c.env().links().relay_bytes() <= 65536; }, "0..65536"},
      {"env.detection.near_range", [](const C& c) { return c.env().detection().near_range() >= 0; }, ">= 0"},
      {"env.detection.los_range", [](const C& c) { return c.env().detection().los_range() >= 0; }, ">= 0"},
      {"env.targets", [](const C& c) { return c.env().targets() >= 1 && c.env().targets() <= kMaxTargets; }, "1..8"},
      {"env.target_speed", [](const C& c) { return c.env().target_speed() >= 0 && c.env().target_speed() < 1; }, "[0, 1) (moves per step; a drone makes 1)"},
      {"env.input_searcher", [](const C& c) { return c.env().input_searcher() == "belief" || c.env().input_searcher() == "bayes"; }, "\"belief\" or \"bayes\""},
      {"env.map_delta_drop", [](const C& c) { return c.env().map_delta_drop() >= 0 && c.env().map_delta_drop() <= 1; }, "0..1"},
      {"env.map_delta_delay", [](const C& c) { return c.env().map_delta_delay() >= 0 && c.env().map_delta_delay() <= 1000; }, "0..1000"},
      {"env.map_full_sync_every", [](const C& c) { return c.env().map_full_sync_every() >= 1; }, ">= 1"},
      {"env.train_suite", [](const C& c) { return c.env().train_suite() == proto::TRAIN || c.env().train_suite() == proto::PAPER_TRAIN; }, "TRAIN or PAPER_TRAIN"},
      {"learner.total_env_steps", [](const C& c) { return c.learner().total_env_steps() >= 0; }, ">= 0"},
      {"learner.rollout_steps", [](const C& c) { return c.learner().rollout_steps() >= 1 && c.learner().rollout_steps() <= 100000; }, "1..100000"},
      {"learner.seq_len", [](const C& c) { return c.learner().seq_len() >= 1 && c.learner().seq_len() <= c.learner().rollout_steps() && c.learner().rollout_steps() % c.learner().seq_len() == 0; }, "1..learner.rollout_steps and dividing it"},
      {"learner.epochs", [](const C& c) { return c.learner().epochs() >= 1 && c.learner().epochs() <= 100; }, "1..100"},
      {"learner.minibatches", [](const C& c) { return c.learner().minibatches() >= 1; }, ">= 1 (and at most the number of sequences per rollout)"},
      {"learner.gamma", [](const C& c) { return c.learner().gamma() > 0 && c.learner().gamma() <= 1; }, "(0, 1]"},
      {"learner.gae_lambda", [](const C& c) { return c.learner().gae_lambda() >= 0 && c.learner().gae_lambda() <= 1; }, "[0, 1]"},
      {"learner.clip", [](const C& c) { return c.learner().clip() > 0 && c.learner().clip() < 1; }, "(0, 1)"},
      {"learner.value_coef", [](const C& c) { return c.learner().value_coef() >= 0; }, ">= 0"},
      {"learner.entropy_coef", [](const C& c) { return c.learner().entropy_coef() >= 0; }, ">= 0"},
      {"learner.learning_rate", [](const C& c) { return c.learner().learning_rate() > 0 && c.learner().learning_rate() < 1; }, "(0, 1)"},
      {"learner.adam_eps", [](const C& c) { return c.learner().adam_eps() > 0; }, "> 0"},
      {"learner.max_grad_norm", [](const C& c) { return c.learner().max_grad_norm() > 0; }, "> 0"},
      {"learner.lstm_hidden", [](const C& c) { return c.learner().lstm_hidden() >= 1 && c.learner().lstm_hidden() <= 4096; }, "1..4096"},
      {"learner.head_hidden", [](const C& c) { return c.learner().head_hidden() >= 1 && c.learner().head_hidden() <= 4096; }, "1..4096"},
      {"learner.clip_value", [](const C& c) { return c.learner().clip_value() >= 0; }, ">= 0 (0 = off)"},
      {"learner.threads", [](const C& c) { return c.learner().threads() >= 0 && c.learner().threads() <= 256; }, "0..256, 0 = one per hardware thread"},
      {"learner.parallel_parts", [](const C& c) { return c.learner().parallel_parts() >= 1 && c.learner().parallel_parts() <= 64; }, "1..64"},
      {"learner.imitation_coef", [](const C& c) { return c.learner().imitation_coef() >= 0; }, ">= 0 (0 = off)"},
      {"learner.imitation_env_steps", [](const C& c) { return c.learner().imitation_env_steps() >= 0; }, ">= 0"},
      {"eval.every_env_steps", [](const C& c) { return c.eval().every_env_steps() >= 0; }, ">= 0"},
      // Every fixed list of MapSuite (world/suites.cc LoadSuite(MapSuite)); TRAIN is endless.
      {"eval.suite", [](const C& c) { return c.eval().suite() != proto::SUITE_UNSET && c.eval().suite() != proto::TRAIN; }, "TEST, TEST_LARGE, TEST_RADIO, TEST_MULTI, TEST_MOVING, VAL or PAPER_TRAIN"},
      {"eval.max_scenarios", [](const C& c) { return c.eval().max_scenarios() >= 0; }, ">= 0"},
      {"topology.vendor", [](const C& c) { return c.topology().vendor() != proto::VENDOR_UNSET; }, "INPROC, FASTDDS or CYCLONEDDS"},
      {"topology.worlds", [](const C& c) { return c.topology().worlds() >= 1 && c.topology().worlds() <= 64; }, "1..64"},
      {"topology.drones_per_world", [](const C& c) { return c.topology().drones_per_world() >= 1 && c.topology().drones_per_world() <= kMaxDronesPerWorld; }, "1..32"},
      {"topology.envs_per_world", [](const C& c) { return c.topology().envs_per_world() >= 1 && c.topology().envs_per_world() <= 4096; }, "1..4096"},
      {"topology.domain_id", [](const C& c) { return c.topology().domain_id() >= 0 && c.topology().domain_id() <= 232; }, "0..232"},
      {"topology.round_quorum", [](const C& c) { return c.topology().round_quorum() > 0 && c.topology().round_quorum() <= 1; }, "(0, 1]"},
      {"topology.round_timeout_ms", [](const C& c) { return c.topology().round_timeout_ms() >= 1; }, ">= 1"},
      {"topology.heartbeat_ms", [](const C& c) { return c.topology().heartbeat_ms() >= 1; }, ">= 1"},
      {"topology.member_timeout_ms", [](const C& c) { return c.topology().member_timeout_ms() > c.topology().heartbeat_ms(); }, "> topology.heartbeat_ms"},
      {"logging.run_dir", [](const C& c) { return !c.logging().run_dir().empty(); }, "a non-empty path"},
      {"logging.progress_every_ms", [](const C& c) { return c.logging().progress_every_ms() >= 1; }, ">= 1"},
      {"logging.checkpoint_every_env_steps", [](const C& c) { return c.logging().checkpoint_every_env_steps() >= 0; }, ">= 0"},
  };
  return rules;
}

}  // namespace

void ApplyOverride(proto::Config* config, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("--set '" + assignment + "': expected field.path=value");
  const std::string path = assignment.substr(0, eq);
  std::string value = assignment.substr(eq + 1);
  pb::Message* msg = config;
  std::stringstream parts(path);
  std::string name;
  std::vector<std::string> names;
  while (std::getline(parts, name, '.')) names.push_back(name);
  for (size_t i = 0; i < names.size(); ++i) {
    const pb::Descriptor* d = msg->GetDescriptor();
    const pb::FieldDescriptor* f = d->FindFieldByName(names[i]);
    if (!f)
      throw std::invalid_argument("--set " + path + ": no field '" + names[i] + "' in " +
                                  d->name() + " (fields: " + FieldList(d) + ")");
    if (f->is_repeated())
      throw std::invalid_argument("--set " + path + ": repeated fields cannot be overridden");
    const bool last = i + 1 == names.size();
    if (f->type() == pb::FieldDescriptor::TYPE_MESSAGE) {
      if (last) throw std::invalid_argument("--set " + path + ": is a message; name one of its fields (" + FieldList(f->message_type()) + ")");
      msg = msg->GetReflection()->MutableMessage(msg, f);
      continue;
    }
    if (!last) throw std::invalid_argument("--set " + path + ": '" + names[i] + "' is not a message");
    if (f->type() == pb::FieldDescriptor::TYPE_ENUM) {
      std::transform(value.begin(), value.end(), value.begin(), ::toupper);
      if (!f->enum_type()->FindValueByName(value)) {
        std::string allowed;
        for (int k = 1; k < f->enum_type()->value_count(); ++k)
          allowed += (k > 1 ? ", " : "") + f->enum_type()->value(k)->name();
        throw std::invalid_argument("--set " + path + "=" + assignment.substr(eq + 1) +
                                    ": allowed values are " + allowed);
      }
    } else if (f->type() == pb::FieldDescriptor::TYPE_STRING) {
      std::string quoted = "\"";
      for (char ch : value) quoted += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
      value = quoted + "\"";
    }
    if (!pb::TextFormat::ParseFieldValueFromString(value, f, msg))
      throw std::invalid_argument("--set " + path + "=" + assignment.substr(eq + 1) +
                                  ": not a valid " + f->type_name() + " value");
  }
}

// "file:line" of the last line of `text` that sets the leaf of `path`, else "file".
static std::string Locate(const std::string& source, const std::string& text, const std::string& path) {
  const std::string leaf = path.substr(path.rfind('.') + 1);
  std::stringstream lines(text);
  std::string line;
  int n = 0, found = 0;
  while (std::getline(lines, line)) {
    ++n;
    const auto at = line.find(leaf);
    if (at == std::string::npos || (at > 0 && (std::isalnum(line[at - 1]) || line[at - 1] == '_')))
      continue;
    const auto rest = line.find_first_not_of(" \t", at + leaf.size());
    if (rest != std::string::npos && line[rest] == ':') found = n;
  }
  return found ? source + ":" + std::to_string(found) : source;
}

// security.dir must name a PKI directory (deploy/security/make_pki.sh) when
// security is on; the files in it are checked by the bus (common/bus/security.h)
// when a process knows which identity is its own.
static void ValidateSecurity(const proto::Config& c, const std::string& source,
                             const std::string& text) {
  if (!c.security().enabled()) return;
  const std::string& dir = c.security().dir();
  const std::string where = Locate(source, text, "security.dir");
  if (dir.empty())
    throw std::invalid_argument(where + ": field security.dir is empty but security.enabled is "
                                "true (allowed: a directory made by deploy/security/make_pki.sh)");
  if (c.topology().domain_id() > 230)
    throw std::invalid_argument(Locate(source, text, "topology.domain_id") +
                                ": field topology.domain_id " +
                                std::to_string(c.topology().domain_id()) +
                                " out of range with security.enabled (allowed: 0..230; Cyclone DDS "
                                "0.10 refuses larger ids in governance and permissions documents)");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw std::invalid_argument(where + ": field security.dir '" + dir +
                                "' is not a directory (make one with deploy/security/make_pki.sh)");
  if (!std::filesystem::is_regular_file(std::filesystem::path(dir) / "identity_ca.pem", ec))
    throw std::invalid_argument(where + ": field security.dir '" + dir +
                                "' has no identity_ca.pem (not made by deploy/security/make_pki.sh)");
}

void ValidateConfig(const proto::Config& c, const std::string& source) {
  ValidateConfigText(c, source, "");
}

void ValidateConfigText(const proto::Config& c, const std::string& source, const std::string& text) {
  for (const Rule& r : Rules()) {
    if (!r.ok(c))
      throw std::invalid_argument(Locate(source, text, r.path) + ": field " + r.path +
                                  " out of range (allowed: " + r.allowed + ")");
  }
  // Env options that build on another: "field env.X needs env.Y: true".
  struct Needs {
    const char* field;
    const char* needs;
    bool (*on)(const proto::EnvConfig&);
    bool (*needed_on)(const proto::EnvConfig&);
  };
  using E = proto::EnvConfig;
  static const Needs kNeeds[] = {
      {"belief_inputs", "coverage_inputs", [](const E& e) { return e.belief_inputs(); },
       [](const E& e) { return e.coverage_inputs(); }},
      {"input_searcher_joint", "belief_inputs", [](const E& e) { return e.input_searcher_joint(); },
       [](const E& e) { return e.belief_inputs(); }},
      {"joint_belief_inputs", "belief_inputs", [](const E& e) { return e.joint_belief_inputs(); },
       [](const E& e) { return e.belief_inputs(); }},
      {"score_inputs", "belief_inputs", [](const E& e) { return e.score_inputs(); },
       [](const E& e) { return e.belief_inputs(); }},
      {"crop_inputs", "coverage_inputs", [](const E& e) { return e.crop_inputs(); },
       [](const E& e) { return e.coverage_inputs(); }},
      {"mask_seal_corridors", "mask_peer_moves", [](const E& e) { return e.mask_seal_corridors(); },
       [](const E& e) { return e.mask_peer_moves(); }},
      {"mask_peer_moves", "mask_drone_cells", [](const E& e) { return e.mask_peer_moves(); },
       [](const E& e) { return e.mask_drone_cells(); }},
  };
  for (const Needs& n : kNeeds) {
    if (!n.on(c.env()) || n.needed_on(c.env())) continue;
    const std::string field = std::string("env.") + n.field;
    throw std::invalid_argument(Locate(source, text, field) + ": field " + field + " needs env." +
                                n.needs + ": true (allowed: " + n.field +
                                " false, or both true)");
  }
  // A link is decided at the step its delta is sent (common/sensing/links.h).
  if (c.env().links().enabled() && c.env().map_delta_delay() > 0)
    throw std::invalid_argument(Locate(source, text, "env.links.enabled") +
                                ": field env.links.enabled needs env.map_delta_delay: 0 "
                                "(allowed: links.enabled false, or map_delta_delay 0)");
  if (c.env().joint_belief_inputs() && c.env().input_searcher_joint())
    throw std::invalid_argument(Locate(source, text, "env.joint_belief_inputs") +
                                ": field env.joint_belief_inputs excludes "
                                "env.input_searcher_joint (allowed: at most one of them true)");
  if (c.env().score_inputs() && c.env().input_searcher_joint())
    throw std::invalid_argument(Locate(source, text, "env.score_inputs") +
                                ": field env.score_inputs excludes env.input_searcher_joint "
                                "(allowed: at most one of them true)");
  if (c.env().score_inputs() && c.env().input_searcher() != "belief")
    throw std::invalid_argument(
        Locate(source, text, "env.score_inputs") +
        ": field env.score_inputs needs env.input_searcher \"belief\", not \"" +
        c.env().input_searcher() + "\" (allowed: score_inputs false, or input_searcher \"belief\")");
  if (c.learner().imitate_joint_plan() && !c.env().joint_belief_inputs())
    throw std::invalid_argument(Locate(source, text, "learner.imitate_joint_plan") +
                                ": field learner.imitate_joint_plan needs env.joint_belief_inputs: "
                                "true (allowed: imitate_joint_plan false, or both true)");
  // The imitation labels are the belief inputs; without them, or with a
  // schedule of length 0, the term would silently do nothing.
  if (c.learner().imitation_coef() > 0 && !c.env().belief_inputs())
    throw std::invalid_argument(Locate(source, text, "learner.imitation_coef") +
                                ": field learner.imitation_coef > 0 needs env.belief_inputs: true "
                                "(allowed: imitation_coef 0, or belief_inputs true)");
  const std::string& teacher = c.learner().imitation_teacher();
  if (!teacher.empty() && teacher != "rollout")
    throw std::invalid_argument(Locate(source, text, "learner.imitation_teacher") +
                                ": field learner.imitation_teacher = '" + teacher +
                                "' unknown (allowed: \"\" for the belief inputs' move, or "
                                "\"rollout\")");
  if (!teacher.empty() && c.learner().imitation_coef() <= 0)
    throw std::invalid_argument(Locate(source, text, "learner.imitation_teacher") +
                                ": field learner.imitation_teacher needs learner.imitation_coef "
                                "> 0 (allowed: imitation_teacher \"\", or imitation_coef > 0)");
  const float temperature = c.learner().imitation_temperature();
  if (!(temperature >= 0) || !std::isfinite(temperature))
    throw std::invalid_argument(Locate(source, text, "learner.imitation_temperature") +
                                ": field learner.imitation_temperature = " +
                                std::to_string(temperature) +
                                " (allowed: 0 for the teacher's move alone, or > 0 steps)");
  if (temperature > 0 && teacher != "rollout")
    throw std::invalid_argument(Locate(source, text, "learner.imitation_temperature") +
                                ": field learner.imitation_temperature > 0 needs "
                                "learner.imitation_teacher: \"rollout\", the teacher that "
                                "prices its moves (allowed: imitation_temperature 0, or the "
                                "rollout teacher)");
  if (c.learner().imitation_coef() > 0 && c.learner().imitation_env_steps() <= 0)
    throw std::invalid_argument(Locate(source, text, "learner.imitation_coef") +
                                ": field learner.imitation_coef > 0 needs "
                                "learner.imitation_env_steps > 0 (allowed: imitation_coef 0, or "
                                "imitation_env_steps >= 1)");
  ValidateSecurity(c, source, text);
  const int seqs_per_rollout = c.topology().envs_per_world() * c.topology().drones_per_world() *
                               (c.learner().rollout_steps() / c.learner().seq_len());
  if (c.learner().minibatches() > seqs_per_rollout)
    throw std::invalid_argument(source + ": field learner.minibatches = " +
                                std::to_string(c.learner().minibatches()) + " exceeds the " +
                                std::to_string(seqs_per_rollout) + " sequences of one rollout");
}

proto::Config LoadConfig(const std::string& path, const std::vector<std::string>& overrides) {
  proto::Config config;
  std::string text;
  if (!path.empty()) {
    text = ReadFile(path);
    pb::TextFormat::Parser parser;
    FirstParseError errors(path);
    parser.RecordErrorsTo(&errors);
    if (!parser.ParseFromString(text, &config))
      throw std::invalid_argument(errors.error().empty() ? path + ": parse error" : errors.error());
  }
  for (const auto& o : overrides) ApplyOverride(&config, o);
  ValidateConfigText(config, path.empty() ? "<defaults>" : path, text);
  return config;
}

std::string ResolvedConfigText(const proto::Config& config) {
  // Make every default explicit so a run directory records what actually ran.
  proto::Config full = config;
  std::function<void(pb::Message*)> fill = [&](pb::Message* m) {
    const pb::Reflection* r = m->GetReflection();
    const pb::Descriptor* d = m->GetDescriptor();
    for (int i = 0; i < d->field_count(); ++i) {
      const pb::FieldDescriptor* f = d->field(i);
      if (f->is_repeated()) continue;
      if (f->type() == pb::FieldDescriptor::TYPE_MESSAGE) {
        fill(r->MutableMessage(m, f));
      } else if (!r->HasField(*m, f)) {
        std::string v;
        pb::TextFormat::PrintFieldValueToString(*m, f, -1, &v);
        pb::TextFormat::ParseFieldValueFromString(v, f, m);
      }
    }
  };
  fill(&full);
  std::string out;
  pb::TextFormat::PrintToString(full, &out);
  return out;
}

bool NeighbourInputs(const proto::Config& config) {
  return config.topology().drones_per_world() > 1 || config.env().neighbour_inputs();
}

bool PrivilegedTeacher(const proto::Config& config) {
  return !config.learner().imitation_teacher().empty() &&
         config.env().rollout().diagnostic_true_walls();
}

}  // namespace uavloc
