// Suite files <-> Scenarios; contract and error format in suite_io.h.
#include "common/map/suite_io.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include "common/text_format_error.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "common/map/map_io.h"

namespace uavloc {
namespace {

namespace pb = google::protobuf;
using Tree = pb::TextFormat::ParseInfoTree;


// "source:line:col: " for where field `field` of message type `d` (index-th
// value if repeated) was parsed in `tree` (0-based there); "source: " if unknown.
// The location is the start of the field name.
std::string At(const std::string& source, const Tree* tree, const pb::Descriptor* d,
               const char* field, int index) {
  const pb::FieldDescriptor* f = d->FindFieldByName(field);
  if (tree && f) {
    const auto loc = tree->GetLocation(f, f->is_repeated() ? index : -1);
    if (loc.line >= 0) {
      return source + ":" + std::to_string(loc.line + 1) + ":" + std::to_string(loc.column + 1) +
             ": ";
    }
  }
  return source + ": ";
}

// "source:line:col: " of character `c` of layout row string `r`: the value
// token ends right after its closing quote, so (for the plain '.'/'#' rows a
// suite holds, no escapes) the character sits at end - 1 - length + c.
std::string AtRowChar(const std::string& source, const Tree* lt, int r, int length, int c) {
  const pb::FieldDescriptor* f = proto::LayoutPb::descriptor()->FindFieldByName("row");
  if (lt) {
    const auto range = lt->GetLocationRange(f, r);
    if (range.end.line >= 0 && range.end.column - 1 - length + c >= 0) {
      return source + ":" + std::to_string(range.end.line + 1) + ":" +
             std::to_string(range.end.column - length + c) + ": ";
    }
  }
  return At(source, lt, proto::LayoutPb::descriptor(), "row", r);
}

const Tree* Nested(const Tree* tree, const pb::Descriptor* d, const char* field, int index) {
  if (!tree) return nullptr;
  const pb::FieldDescriptor* f = d->FindFieldByName(field);
  return tree->GetTreeForNested(f, f->is_repeated() ? index : -1);
}

std::string Where(Cell c) {
  return "(row " + std::to_string(c.row) + ", col " + std::to_string(c.col) + ")";
}

struct Layout {
  std::string name;
  Grid grid;
};

Grid CheckLayout(const proto::LayoutPb& l, int i, const std::string& source, const Tree* tree,
                 const Tree* lt) {
  const std::string at = At(source, tree, proto::SuitePb::descriptor(), "layout", i);
  const std::string what = "layout '" + l.name() + "'";
  if (!l.has_rows() || !l.has_cols()) {
    throw std::invalid_argument(at + what + ": missing " + (l.has_rows() ? "cols" : "rows") +
                                "; expected rows and cols (cells)");
  }
  if (l.row_size() != l.rows()) {
    throw std::invalid_argument(at + what + " has " + std::to_string(l.row_size()) +
                                " row strings; rows says " + std::to_string(l.rows()));
  }
  for (int r = 0; r < l.row_size(); ++r) {
    const std::string& row = l.row(r);
    if (int(row.size()) != l.cols()) {
      throw std::invalid_argument(At(source, lt, proto::LayoutPb::descriptor(), "row", r) + what +
                                  " row " + std::to_string(r + 1) + " has " +
                                  std::to_string(row.size()) + " chars; cols says " +
                                  std::to_string(l.cols()));
    }
    for (size_t c = 0; c < row.size(); ++c) {
      if (row[c] == '.' || row[c] == '#') continue;
      throw std::invalid_argument(AtRowChar(source, lt, r, int(row.size()), int(c)) + what +
                                  " row " + std::to_string(r + 1) + " column " +
                                  std::to_string(c + 1) + ": got '" + std::string(1, row[c]) +
                                  "'; expected '.' (free) or '#' (obstacle)");
    }
  }
  return ParseLayoutRows({l.row().begin(), l.row().end()}, at + what);
}

Cell CheckCell(const proto::CellPb& pbc, const std::string& at, const std::string& what,
               const Layout& layout) {
  if (!pbc.has_row() || !pbc.has_col()) {
    throw std::invalid_argument(at + what + ": missing " + (pbc.has_row() ? "col" : "row") +
                                "; expected { row: R col: C }");
  }
  const Cell c{pbc.row(), pbc.col()};
  const Grid& g = layout.grid;
  if (!g.InBounds(c)) {
    throw std::invalid_argument(at + what + " " + Where(c) + " is outside layout '" + layout.name +
                                "' (" + std::to_string(g.rows()) + "x" + std::to_string(g.cols()) +
                                ": rows 0.." + std::to_string(g.rows() - 1) + ", cols 0.." +
                                std::to_string(g.cols() - 1) + ")");
  }
  if (g.IsObstacle(c)) {
    throw std::invalid_argument(at + what + " " + Where(c) + " is on an obstacle of layout '" +
                                layout.name + "'; expected a free cell");
  }
  return c;
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (unsigned char ch : s) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += char(ch);
    } else if (ch < 0x20 || ch >= 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\%03o", ch);
      out += buf;
    } else {
      out += char(ch);
    }
  }
  return out + "\"";
}

std::string CellText(const char* field, const proto::CellPb& c) {
  return std::string(field) + " { row: " + std::to_string(c.row()) +
         " col: " + std::to_string(c.col()) + " }";
}

}  // namespace

std::vector<Scenario> ParseSuite(const std::string& text, const std::string& source) {
  proto::SuitePb suite;
  pb::TextFormat::Parser parser;
  FirstParseError errors(source);
  parser.RecordErrorsTo(&errors);
  Tree tree;
  parser.WriteLocationsTo(&tree);
  if (!parser.ParseFromString(text, &suite)) {
    throw std::invalid_argument(errors.error().empty() ? source + ": not a text-format SuitePb"
                                                       : errors.error());
  }
  if (suite.layout_size() == 0) {
    throw std::invalid_argument(source + ": no layout; expected at least one layout { ... }");
  }
  std::vector<Layout> layouts;
  std::map<std::string, int> by_name;
  for (int i = 0; i < suite.layout_size(); ++i) {
    const proto::LayoutPb& l = suite.layout(i);
    const std::string at = At(source, &tree, proto::SuitePb::descriptor(), "layout", i);
    if (l.name().empty()) {
      throw std::invalid_argument(at + "layout " + std::to_string(i) + ": missing name");
    }
    if (!by_name.emplace(l.name(), i).second) {
      throw std::invalid_argument(at + "layout '" + l.name() + "': name already used by layout " +
                                  std::to_string(by_name[l.name()]));
    }
    const Tree* lt = Nested(&tree, proto::SuitePb::descriptor(), "layout", i);
    layouts.push_back({l.name(), CheckLayout(l, i, source, &tree, lt)});
  }
  if (suite.placement_size() == 0) {
    throw std::invalid_argument(source + ": no placement; expected at least one placement { ... }");
  }
  std::vector<Scenario> out;
  std::vector<int> per_layout(layouts.size(), 0);
  for (int p = 0; p < suite.placement_size(); ++p) {
    const proto::PlacementPb& pl = suite.placement(p);
    const std::string at = At(source, &tree, proto::SuitePb::descriptor(), "placement", p);
    const std::string what = "placement " + std::to_string(p);
    const auto it = by_name.find(pl.layout());
    if (it == by_name.end()) {
      std::string names;
      for (const auto& l : layouts) names += (names.empty() ? "'" : ", '") + l.name + "'";
      throw std::invalid_argument(at + what + ": unknown layout '" + pl.layout() +
                                  "'; expected one of " + names);
    }
    const Layout& layout = layouts[size_t(it->second)];
    const Tree* pt = Nested(&tree, proto::SuitePb::descriptor(), "placement", p);
    if (!pl.has_target()) throw std::invalid_argument(at + what + ": missing target");
    if (pl.start_size() == 0) {
      throw std::invalid_argument(at + what + ": no start; expected at least one start { ... }");
    }
    Scenario s;
    s.layout = layout.name;
    s.name = layout.name + "_p" + std::to_string(per_layout[size_t(it->second)]++);
    s.target =
        CheckCell(pl.target(), At(source, pt, proto::PlacementPb::descriptor(), "target", -1),
                  what + " target", layout);
    for (int k = 0; k < pl.start_size(); ++k) {
      s.starts.push_back(CheckCell(pl.start(k),
                                   At(source, pt, proto::PlacementPb::descriptor(), "start", k),
                                   what + " start " + std::to_string(k), layout));
    }
    for (int k = 0; k < pl.extra_target_size(); ++k) {
      s.extra_targets.push_back(CheckCell(
          pl.extra_target(k), At(source, pt, proto::PlacementPb::descriptor(), "extra_target", k),
          what + " extra_target " + std::to_string(k), layout));
    }
    s.grid = layout.grid;
    ValidateScenario(s, at + what + " (layout '" + layout.name + "')");
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<Scenario> LoadSuiteFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open suite file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseSuite(ss.str(), path);
}

proto::SuitePb MakeSuitePb(const std::string& name, uint64_t generator_seed,
                           const std::vector<Scenario>& scenarios) {
  proto::SuitePb suite;
  suite.set_name(name);
  suite.set_generator_seed(generator_seed);
  std::map<std::string, const Grid*> grids;
  for (const Scenario& s : scenarios) {
    auto [it, fresh] = grids.emplace(s.layout, &s.grid);
    if (fresh) {
      proto::LayoutPb* l = suite.add_layout();
      l->set_name(s.layout);
      l->set_rows(s.grid.rows());
      l->set_cols(s.grid.cols());
      for (const std::string& row : FormatLayoutRows(s.grid)) l->add_row(row);
    } else if (it->second->rows() != s.grid.rows() || it->second->cols() != s.grid.cols() ||
               it->second->raw() != s.grid.raw()) {
      throw std::invalid_argument("MakeSuitePb: scenario '" + s.name + "' has layout '" + s.layout +
                                  "' but a different grid than its first scenario");
    }
    proto::PlacementPb* p = suite.add_placement();
    p->set_layout(s.layout);
    p->mutable_target()->set_row(s.target.row);
    p->mutable_target()->set_col(s.target.col);
    for (Cell c : s.starts) {
      proto::CellPb* pc = p->add_start();
      pc->set_row(c.row);
      pc->set_col(c.col);
    }
    for (Cell c : s.extra_targets) {
      proto::CellPb* pc = p->add_extra_target();
      pc->set_row(c.row);
      pc->set_col(c.col);
    }
  }
  return suite;
}

std::string FormatSuite(const proto::SuitePb& suite, const std::string& header) {
  std::string out;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) out += "# " + line + "\n";
  out += "name: " + Quote(suite.name()) + "\n";
  out += "generator_seed: " + std::to_string(suite.generator_seed()) + "\n";
  for (const proto::LayoutPb& l : suite.layout()) {
    out += "layout {\n  name: " + Quote(l.name()) + "\n  rows: " + std::to_string(l.rows()) +
           "\n  cols: " + std::to_string(l.cols()) + "\n";
    for (const std::string& row : l.row()) out += "  row: " + Quote(row) + "\n";
    out += "}\n";
  }
  for (const proto::PlacementPb& p : suite.placement()) {
    out += "placement { layout: " + Quote(p.layout()) + " " + CellText("target", p.target());
    for (const proto::CellPb& c : p.start()) out += " " + CellText("start", c);
    for (const proto::CellPb& c : p.extra_target()) out += " " + CellText("extra_target", c);
    out += " }\n";
  }
  return out;
}

void SaveSuiteFile(const std::string& path, const proto::SuitePb& suite,
                   const std::string& header) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << FormatSuite(suite, header);
    out.flush();
    if (!out) throw std::runtime_error(tmp + ": cannot write suite file");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error(path + ": cannot rename " + tmp + ": " + ec.message());
}

}  // namespace uavloc
