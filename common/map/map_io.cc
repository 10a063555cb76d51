// Map file parsers, writers and scenario validation (contracts in map_io.h).
#include "common/map/map_io.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string_view>

namespace uavloc {
namespace {

[[noreturn]] void Fail(const std::string& source, const std::string& what) {
  throw std::invalid_argument(source + ": " + what);
}
[[noreturn]] void Fail(const std::string& source, size_t line, size_t col,
                       const std::string& what) {
  throw std::invalid_argument(source + ":" + std::to_string(line) + ":" + std::to_string(col) +
                              ": " + what);
}

// A character as it should appear in a message: 'x' when printable, else its byte value.
std::string Shown(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (u >= 0x21 && u <= 0x7e) return std::string("'") + c + "'";
  static const char* kHex = "0123456789abcdef";
  return std::string("byte 0x") + kHex[u >> 4] + kHex[u & 15];
}
std::string Quoted(std::string_view s) {
  constexpr size_t kMax = 20;  // garbage can be long; the message stays one line
  std::string out(s.substr(0, kMax));
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
  }
  return "'" + out + (s.size() > kMax ? "...'" : "'");
}
// Lines split on '\n', one trailing '\r' dropped (CRLF files). A UTF-8 byte
// order mark is skipped. A final newline does not open an extra line.
std::vector<std::string_view> SplitLines(std::string_view text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  std::vector<std::string_view> lines;
  while (!text.empty()) {
    const size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    if (nl == std::string_view::npos) break;
    text.remove_prefix(nl + 1);
  }
  return lines;
}

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }
std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsBlank(s.back())) s.remove_suffix(1);
  return s;
}

std::string ReadFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) Fail(path, "is a directory; expected a map file");
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open the file for reading");
  std::string text(kMaxMapFileBytes + 1, '\0');
  in.read(text.data(), std::streamsize(text.size()));
  text.resize(size_t(in.gcount()));
  if (text.size() > kMaxMapFileBytes) {
    Fail(path, "file is larger than " + std::to_string(kMaxMapFileBytes) + " bytes");
  }
  return text;
}

std::string Lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// CSV field separators: ',' and, as a typo of it, '.' — the authors'
// train_map23.csv line 6 reads "1,0.0,1,..." where the same layout in
// train_map22.csv has "1,0,0,1,..."; the row still has to have the right
// number of fields, so no other mistake slips through.
constexpr char kCsvTypoSeparator = '.';
constexpr const char* kCsvSeparators = ",.";

}  // namespace

Scenario ParseMovingAiMap(const std::string& text, const std::string& source,
                          const std::string& name) {
  const std::vector<std::string_view> lines = SplitLines(text);
  if (std::all_of(text.begin(), text.end(), [](char c) { return IsBlank(c) || c == '\n'; })) {
    Fail(source, "empty file; expected a MovingAI map starting with 'type octile'");
  }
  bool have_type = false;
  int height = -1, width = -1;
  size_t row0 = 0;  // index of the first map row
  for (size_t i = 0;; ++i) {
    if (i == lines.size()) Fail(source, i + 1, 1, "file ends in the header; expected 'map'");
    const std::string_view line = Trim(lines[i]);
    if (line.empty()) continue;
    if (line == "map") {
      row0 = i + 1;
      break;
    }
    const size_t sp = std::min(line.find(' '), line.find('\t'));
    const std::string_view key = line.substr(0, sp);
    const std::string_view value = sp == std::string_view::npos ? "" : Trim(line.substr(sp));
    const size_t value_col = size_t(value.data() - lines[i].data()) + 1;
    if (key == "type") {
      if (value != "octile") {
        Fail(source, i + 1, value_col, "expected 'octile' after 'type', got " + Quoted(value));
      }
      have_type = true;
    } else if (key == "height" || key == "width") {
      int* field = key == "height" ? &height : &width;
      if (*field >= 0) Fail(source, i + 1, 1, "duplicate '" + std::string(key) + "' field");
      int v = -1;
      const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
      if (ec != std::errc() || end != value.data() + value.size() || value.empty() ||
          v < kMinMapSide || v > kMaxMapSide) {
        Fail(source, i + 1, value_col,
             "expected " + std::string(key) + " an integer in " + std::to_string(kMinMapSide) +
                 ".." + std::to_string(kMaxMapSide) + ", got " + Quoted(value));
      }
      *field = v;
    } else {
      Fail(source, i + 1, 1,
           "expected a header field 'type', 'height', 'width' or 'map', got " + Quoted(key));
    }
  }
  if (!have_type) Fail(source, "header has no 'type octile' line");
  if (height < 0) Fail(source, "header has no 'height' field");
  if (width < 0) Fail(source, "header has no 'width' field");

  Scenario s;
  s.name = name;
  s.layout = name;
  s.target = {-1, -1};
  s.grid = Grid(height, width);
  for (int r = 0; r < height; ++r) {
    const size_t li = row0 + size_t(r);
    if (li >= lines.size()) {
      Fail(
          source, li + 1, 1,
          "file ends after " + std::to_string(r) + " map rows; expected " + std::to_string(height));
    }
    const std::string_view row = lines[li];
    for (int c = 0; c < width && c < int(row.size()); ++c) {
      const char ch = row[size_t(c)];
      const auto u = static_cast<unsigned char>(ch);
      if (u < 0x21 || u > 0x7e) {
        Fail(
            source, li + 1, size_t(c) + 1,
            "expected a map char ('.', 'G', 'S' free, other printable obstacle), got " + Shown(ch));
      }
      s.grid.SetObstacle({r, c}, !(ch == '.' || ch == 'G' || ch == 'S'));
    }
    if (row.size() != size_t(width)) {
      Fail(source, li + 1, std::min(row.size(), size_t(width)) + 1,
           "expected " + std::to_string(width) + " chars per row, got " +
               std::to_string(row.size()));
    }
  }
  for (size_t li = row0 + size_t(height); li < lines.size(); ++li) {
    if (!Trim(lines[li]).empty()) {
      Fail(source, li + 1, 1, "expected end of file after " + std::to_string(height) + " map rows");
    }
  }
  ValidateGrid(s.grid, source);
  return s;
}

Scenario ParseCsvMap(const std::string& text, const std::string& source, const std::string& name) {
  std::vector<std::string_view> lines = SplitLines(text);
  while (!lines.empty() && Trim(lines.back()).empty()) lines.pop_back();
  if (lines.empty()) Fail(source, "empty file; expected comma-separated rows of 0, 1, * and +");
  if (lines.size() > size_t(kMaxMapSide)) {
    Fail(source, size_t(kMaxMapSide) + 1, 1,
         "too many rows; expected at most " + std::to_string(kMaxMapSide));
  }
  const int rows = int(lines.size());
  auto is_sep = [](char c) { return c == ',' || c == kCsvTypoSeparator; };
  const int cols = int(std::count_if(lines[0].begin(), lines[0].end(), is_sep)) + 1;
  if (cols < kMinMapSide || cols > kMaxMapSide) {
    Fail(source, 1, 1,
         "row has " + std::to_string(cols) + " fields; expected " + std::to_string(kMinMapSide) +
             ".." + std::to_string(kMaxMapSide));
  }
  Scenario s;
  s.name = name;
  s.layout = std::to_string(rows) + "x" + std::to_string(cols);
  s.target = {-1, -1};
  s.grid = Grid(rows, cols);
  size_t target_line = 0, target_col = 0;
  for (int r = 0; r < rows; ++r) {
    const std::string_view line = lines[size_t(r)];
    const size_t ln = size_t(r) + 1;
    if (Trim(line).empty()) {
      Fail(source, ln, 1, "empty row; expected " + std::to_string(cols) + " fields");
    }
    size_t pos = 0;
    int c = 0;
    for (;; ++c) {
      const size_t sep = line.find_first_of(kCsvSeparators, pos);
      const std::string_view raw =
          line.substr(pos, sep == std::string_view::npos ? sep : sep - pos);
      const std::string_view field = Trim(raw);
      const size_t col = pos + size_t(field.data() - raw.data()) + 1;
      if (c >= cols) {
        Fail(source, ln, pos + 1,
             "expected " + std::to_string(cols) + " fields (as line 1), got more");
      }
      const char ch = field.size() == 1 ? field[0] : '\0';
      if (ch != '0' && ch != '1' && ch != '*' && ch != '+') {
        Fail(source, ln, col,
             "expected one of '0' (free), '1' (obstacle), '*' (target), '+' (start), got " +
                 (field.size() == 1 ? Shown(field[0]) : Quoted(field)));
      }
      const Cell cell{r, c};
      s.grid.SetObstacle(cell, ch == '1');
      if (ch == '*') {
        if (HasPlacement(s)) {
          Fail(source, ln, col,
               "second target '*'; the first is at line " + std::to_string(target_line) +
                   ", column " + std::to_string(target_col));
        }
        s.target = cell;
        target_line = ln;
        target_col = col;
      } else if (ch == '+') {
        s.starts.push_back(cell);
      }
      if (sep == std::string_view::npos) break;
      pos = sep + 1;
    }
    if (c + 1 != cols) {
      Fail(
          source, ln, line.size() + 1,
          "expected " + std::to_string(cols) + " fields (as line 1), got " + std::to_string(c + 1));
    }
  }
  if (rows < kMinMapSide) {
    Fail(source, "map has " + std::to_string(rows) + " rows; expected " +
                     std::to_string(kMinMapSide) + ".." + std::to_string(kMaxMapSide));
  }
  if (!HasPlacement(s)) Fail(source, "no target '*' in the map; expected exactly one");
  if (s.starts.empty()) Fail(source, "no drone start '+' in the map; expected at least one");
  ValidateScenario(s, source);
  return s;
}

Scenario LoadMapFile(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string ext = Lower(p.extension().string());
  if (ext != ".map" && ext != ".csv") {
    Fail(path, "unknown map file extension " + Quoted(p.extension().string()) +
                   "; expected .map (MovingAI) or .csv (the authors' format)");
  }
  const std::string text = ReadFile(path);
  const std::string name = p.stem().string();
  return ext == ".map" ? ParseMovingAiMap(text, path, name) : ParseCsvMap(text, path, name);
}

std::vector<Scenario> LoadMapDir(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) Fail(dir, "is not a directory");
  std::vector<std::string> files;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string ext = Lower(it->path().extension().string());
    if ((ext == ".map" || ext == ".csv") && it->is_regular_file(ec)) {
      files.push_back(it->path().filename().string());
    }
  }
  if (ec) Fail(dir, "cannot list the directory: " + ec.message());
  if (files.empty()) Fail(dir, "has no .map or .csv files");
  std::sort(files.begin(), files.end());
  std::vector<Scenario> out;
  out.reserve(files.size());
  for (const std::string& f : files)
    out.push_back(LoadMapFile((std::filesystem::path(dir) / f).string()));
  return out;
}

}  // namespace uavloc
