// Text table and JSON for evaluation reports (contract in common/report/eval_format.h).
// JSON comes from protobuf's printer with the report as a message
// (common/proto/eval_report.proto), not from hand-built strings.
#include "common/report/eval_format.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/type_resolver_util.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "common/proto/eval_report.pb.h"

namespace uavloc {
namespace {

std::string Fixed(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// The summary columns after the first ones (episodes onwards).
std::vector<std::string> SummaryCells(const EvalSummary& s) {
  char interval[64];  // snprintf: GCC 12 misreports string concatenation (-Wrestrict)
  std::snprintf(interval, sizeof interval, "[%.1f, %.1f]", 100 * s.wilson_low, 100 * s.wilson_high);
  return {std::to_string(s.episodes),
          Fixed(100 * s.success_rate, 1),
          interval,
          s.successes > 0 ? Fixed(s.avg_steps, 1) : "-",
          s.successes > 0 ? Fixed(s.steps_over_oracle, 2) : "-",
          Fixed(s.crashes_per_episode, 2),
          Fixed(s.redundancy, 3)};
}

const std::vector<std::string> kSummaryHeader = {
    "episodes", "success %", "wilson 95%", "avg steps", "steps/oracle", "crashes/ep", "redundancy"};

std::string Align(const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> width;
  for (const auto& r : rows) {
    if (width.size() < r.size()) width.resize(r.size(), 0);
    for (size_t i = 0; i < r.size(); ++i) width[i] = std::max(width[i], r[i].size());
  }
  std::ostringstream o;
  for (const auto& r : rows) {
    std::string line;
    for (size_t i = 0; i < r.size(); ++i) {
      line += r[i];
      if (i + 1 < r.size()) line += std::string(width[i] - r[i].size() + 2, ' ');
    }
    o << line << "\n";
  }
  return o.str();
}

}  // namespace

std::string FormatEvalTable(const std::vector<EvalReport>& reports) {
  bool several = false;  // several targets: found per episode and steps to each
  for (const EvalReport& r : reports) several = several || r.overall.targets > 1;
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"policy", "drones"});
  rows[0].insert(rows[0].end(), kSummaryHeader.begin(), kSummaryHeader.end());
  if (several) rows[0].insert(rows[0].end(), {"targets found/ep", "steps to 1st / 2nd / ..."});
  for (const EvalReport& r : reports) {
    std::vector<std::string> row = {r.policy, std::to_string(r.drones)};
    const auto cells = SummaryCells(r.overall);
    row.insert(row.end(), cells.begin(), cells.end());
    if (several) {
      std::string each;
      for (double v : r.overall.steps_to_find) each += (each.empty() ? "" : " / ") + Fixed(v, 1);
      row.push_back(Fixed(r.overall.targets_found, 2) + " of " + std::to_string(r.overall.targets));
      row.push_back(each.empty() ? "-" : each);
    }
    rows.push_back(std::move(row));
  }
  return Align(rows);
}

std::string FormatLayoutTable(const EvalReport& report) {
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"layout"});
  rows[0].insert(rows[0].end(), kSummaryHeader.begin(), kSummaryHeader.end());
  for (const auto& [layout, s] : report.per_layout) {
    std::vector<std::string> row = {layout};
    const auto cells = SummaryCells(s);
    row.insert(row.end(), cells.begin(), cells.end());
    rows.push_back(std::move(row));
  }
  return Align(rows);
}

namespace {

template <class Pb>
void FillSummary(const EvalSummary& s, Pb* o) {
  o->set_episodes(s.episodes);
  o->set_successes(s.successes);
  o->set_success_rate(s.success_rate);
  o->set_avg_steps(s.avg_steps);
  o->set_wilson_low(s.wilson_low);
  o->set_wilson_high(s.wilson_high);
  o->set_steps_over_oracle(s.steps_over_oracle);
  o->set_crashes_per_episode(s.crashes_per_episode);
  o->set_redundancy(s.redundancy);
  o->set_targets(s.targets);
  o->set_targets_found(s.targets_found);
  for (double v : s.steps_to_find) o->add_steps_to_find(v);
}

}  // namespace

std::string ProtoJson(const google::protobuf::Message& m) {
  std::string binary;
  {
    google::protobuf::io::StringOutputStream raw(&binary);
    google::protobuf::io::CodedOutputStream out(&raw);
    out.SetSerializationDeterministic(true);
    m.SerializeToCodedStream(&out);
  }
  static const std::unique_ptr<google::protobuf::util::TypeResolver> resolver(
      google::protobuf::util::NewTypeResolverForDescriptorPool(
          "type.googleapis.com", google::protobuf::DescriptorPool::generated_pool()));
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  std::string json;
  const auto status = google::protobuf::util::BinaryToJsonString(
      resolver.get(), "type.googleapis.com/" + m.GetDescriptor()->full_name(), binary, &json,
      options);
  if (!status.ok()) throw std::runtime_error("JSON printer: " + status.ToString());
  return json;
}


std::string EvalSummaryJson(const EvalSummary& summary) {
  proto::EvalSummaryPb pb;
  FillSummary(summary, &pb);
  return ProtoJson(pb);
}

std::string EvalReportJson(const EvalReport& report, const std::string& maps, bool with_episodes) {
  proto::EvalReportPb pb;
  pb.set_policy(report.policy);
  pb.set_drones(report.drones);
  pb.set_maps(maps);
  FillSummary(report.overall, &pb);
  for (const auto& [layout, summary] : report.per_layout)
    FillSummary(summary, &(*pb.mutable_per_layout())[layout]);
  if (with_episodes) {
    for (const EpisodeResult& e : report.episodes) {
      proto::EpisodeResultPb* o = pb.add_episode_results();
      o->set_scenario(e.scenario);
      o->set_layout(e.layout);
      o->set_success(e.success);
      o->set_steps(e.steps);
      o->set_oracle(e.oracle);
      o->set_crashes(e.crashes);
      o->set_redundancy(e.redundancy);
      o->set_targets(e.targets);
      for (int v : e.found_steps) o->add_found_steps(v);
    }
  }
  return ProtoJson(pb);
}

std::string FormatPhases(const EvalReport& report) {
  double before = 0, after = 0;
  int heard = 0, long_approach = 0;
  // Least squares of the steps after the hearing on the hearing drone's
  // Chebyshev distance c to the target: after ~ a + b c.
  double sc = 0, sa = 0, scc = 0, sca = 0;
  for (const EpisodeResult& e : report.episodes) {
    if (!e.success || e.first_heard < 0) continue;
    ++heard;
    const double a = e.steps - e.first_heard, c = e.heard_chebyshev;
    before += e.first_heard;
    after += a;
    long_approach += a > 20;
    sc += c, sa += a, scc += c * c, sca += c * a;
  }
  std::ostringstream out;
  out << "phases " << report.policy << ": drones " << report.drones
      << ", steps to the first hearing " << Fixed(heard ? before / heard : 0, 2)
      << ", after it " << Fixed(heard ? after / heard : 0, 2) << " (" << heard
      << " successful episodes heard; " << long_approach << " needed over 20 steps after)";
  const double var = heard * scc - sc * sc;
  if (heard >= 2 && var > 0) {
    const double b = (heard * sca - sc * sa) / var, a = (sa - b * sc) / heard;
    out << "; after ~ " << Fixed(a, 2) << " + " << Fixed(b, 2)
        << " x the hearing drone's Chebyshev distance to the target (mean " << Fixed(sc / heard, 2)
        << ")";
  }
  return out.str();
}

std::string JsonQuote(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\', out += char(c);
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += char(c);
    }
  }
  return out + "\"";
}

}  // namespace uavloc
