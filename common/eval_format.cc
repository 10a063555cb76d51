// Text table and JSON for evaluation reports (contract in common/eval_format.h).
// JSON is written by hand: the schema is flat and fixed, and the project has
// no JSON library among its Debian dependencies.
#include "common/eval_format.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace uavloc {
namespace {

std::string Fixed(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string JsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.10g", v);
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
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"policy", "drones"});
  rows[0].insert(rows[0].end(), kSummaryHeader.begin(), kSummaryHeader.end());
  for (const EvalReport& r : reports) {
    std::vector<std::string> row = {r.policy, std::to_string(r.drones)};
    const auto cells = SummaryCells(r.overall);
    row.insert(row.end(), cells.begin(), cells.end());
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

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += char(c);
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

namespace {

void SummaryFields(std::ostringstream& o, const EvalSummary& s) {
  o << "\"episodes\":" << s.episodes << ",\"successes\":" << s.successes
    << ",\"success_rate\":" << JsonNumber(s.success_rate)
    << ",\"avg_steps\":" << JsonNumber(s.avg_steps)
    << ",\"wilson_low\":" << JsonNumber(s.wilson_low)
    << ",\"wilson_high\":" << JsonNumber(s.wilson_high)
    << ",\"steps_over_oracle\":" << JsonNumber(s.steps_over_oracle)
    << ",\"crashes_per_episode\":" << JsonNumber(s.crashes_per_episode)
    << ",\"redundancy\":" << JsonNumber(s.redundancy);
}

}  // namespace

std::string EvalSummaryJson(const EvalSummary& summary) {
  std::ostringstream o;
  o << "{";
  SummaryFields(o, summary);
  o << "}";
  return o.str();
}

std::string EvalReportJson(const EvalReport& report, const std::string& maps, bool with_episodes) {
  std::ostringstream o;
  o << "{\"policy\":" << JsonString(report.policy) << ",\"drones\":" << report.drones
    << ",\"maps\":" << JsonString(maps) << ",";
  SummaryFields(o, report.overall);
  o << ",\"per_layout\":{";
  for (size_t i = 0; i < report.per_layout.size(); ++i) {
    o << (i ? "," : "") << JsonString(report.per_layout[i].first) << ":"
      << EvalSummaryJson(report.per_layout[i].second);
  }
  o << "}";
  if (with_episodes) {
    o << ",\"episode_results\":[";
    for (size_t i = 0; i < report.episodes.size(); ++i) {
      const EpisodeResult& e = report.episodes[i];
      o << (i ? "," : "") << "{\"scenario\":" << JsonString(e.scenario)
        << ",\"layout\":" << JsonString(e.layout)
        << ",\"success\":" << (e.success ? "true" : "false") << ",\"steps\":" << e.steps
        << ",\"oracle\":" << e.oracle << ",\"crashes\":" << e.crashes
        << ",\"redundancy\":" << JsonNumber(e.redundancy) << "}";
    }
    o << "]";
  }
  o << "}";
  return o.str();
}

}  // namespace uavloc
