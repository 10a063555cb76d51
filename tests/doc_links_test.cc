// Relative links of the markdown documents point at files that exist. Data and
// pictures live apart from the prose (docs/data/, docs/figures/), so a moved or
// renamed file silently breaks a document; this test is what notices.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace uavloc {
namespace {

namespace fs = std::filesystem;

struct Link {
  int line = 0;        // 1-based line of the target
  std::string target;  // as written, e.g. "data/x.csv#row"
  bool operator==(const Link&) const = default;
};

void PrintTo(const Link& l, std::ostream* os) { *os << l.line << ": " << l.target; }

// The text with every fenced code block (``` or ~~~, closed by a fence of the
// same character at least as long) replaced by empty lines: shell sessions and
// examples in fences are not links, and keeping the newlines keeps line numbers.
std::string BlankFencedBlocks(std::string_view text) {
  std::string out;
  char fence_char = 0;
  size_t fence_len = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    const size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = text.substr(pos, end - pos);
    // Any indentation counts: fences inside list items are indented.
    const size_t first = line.find_first_not_of(" \t");
    size_t run = 0;
    char c = first == std::string_view::npos ? 0 : line[first];
    if (c == '`' || c == '~') {
      while (first + run < line.size() && line[first + run] == c) ++run;
    }
    if (fence_char == 0 && run >= 3) {
      fence_char = c;
      fence_len = run;
    } else if (fence_char != 0 && c == fence_char && run >= fence_len &&
               line.find_first_not_of(" \t", first + run) == std::string_view::npos) {
      fence_char = 0;
    } else if (fence_char == 0) {
      out += line;
    }
    if (end < text.size()) out += '\n';
    pos = end + 1;
  }
  return out;
}

// Every inline link and image target `[text](target)` / `![alt](target)` of a
// markdown text outside code spans and fenced blocks, with its line. A title
// (`(target "title")`) and angle brackets (`(<target>)`) are dropped.
std::vector<Link> ExtractLinks(std::string_view markdown) {
  const std::string text = BlankFencedBlocks(markdown);
  std::vector<Link> links;
  int line = 1;
  int open_brackets = 0;  // '[' not yet closed: "](" outside link text is prose
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      if (i + 1 < text.size() && text[i + 1] == '\n') open_brackets = 0;  // paragraph end
    } else if (c == '\\' && i + 1 < text.size() && text[i + 1] != '\n') {
      ++i;  // an escaped character is never syntax
    } else if (c == '`') {
      // A code span: the next run of exactly as many backticks in the same
      // paragraph closes it; without one the backticks are literal.
      size_t run = 1;
      while (i + run < text.size() && text[i + run] == '`') ++run;
      const size_t para_end = std::min(text.find("\n\n", i), text.size());
      size_t close = i + run;
      while ((close = text.find(std::string(run, '`'), close)) < para_end &&
             close + run < text.size() && text[close + run] == '`') {
        close = text.find_first_not_of('`', close);
      }
      if (close < para_end) {
        line += int(std::count(text.begin() + long(i), text.begin() + long(close), '\n'));
        i = close + run - 1;
      } else {
        i += run - 1;
      }
    } else if (c == '[') {
      ++open_brackets;
    } else if (c == ']' && open_brackets > 0) {
      --open_brackets;
      if (i + 1 >= text.size() || text[i + 1] != '(') continue;
      size_t j = text.find_first_not_of(" \t", i + 2);
      if (j == std::string::npos) break;
      std::string target;
      if (text[j] == '<') {
        const size_t close = text.find('>', j);
        if (close == std::string::npos) continue;
        target = text.substr(j + 1, close - j - 1);
      } else {
        // Balanced parentheses belong to the target; whitespace starts a title.
        int depth = 0;
        for (; j < text.size() && !std::isspace(static_cast<unsigned char>(text[j])); ++j) {
          if (text[j] == '(') ++depth;
          if (text[j] == ')' && depth-- == 0) break;
          target += text[j];
        }
      }
      links.push_back({line, target});
    }
  }
  return links;
}

// The file a link target names, relative to the document (or to the
// repository root when it starts with '/'), without #fragment or ?query;
// nullopt for URLs (http:, https:, mailto:, any scheme) and bare anchors.
std::optional<std::string> LocalPath(std::string_view target) {
  const size_t colon = target.find(':');
  const bool scheme =
      colon != std::string_view::npos && colon > 0 &&
      std::isalpha(static_cast<unsigned char>(target[0])) &&
      std::all_of(target.begin(), target.begin() + long(colon), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.';
      });
  const std::string_view path = target.substr(0, target.find_first_of("#?"));
  if (scheme || path.empty()) return std::nullopt;
  std::string decoded;  // "%20" in a target is a space in the file name
  for (size_t i = 0; i < path.size(); ++i) {
    if (path[i] == '%' && i + 2 < path.size() &&
        std::isxdigit(static_cast<unsigned char>(path[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(path[i + 2]))) {
      decoded += char(std::stoi(std::string(path.substr(i + 1, 2)), nullptr, 16));
      i += 2;
    } else {
      decoded += path[i];
    }
  }
  return decoded;
}

// README.md and every *.md under the source directories, sorted; build trees
// and run directories hold generated files, not documents.
std::vector<fs::path> MarkdownFiles(const fs::path& root) {
  std::vector<fs::path> files;
  if (fs::is_regular_file(root / "README.md")) files.push_back(root / "README.md");
  for (const char* dir :
       {"docs", "deploy", "agent", "common", "world", "trainer", "tools", "tests", "bench"}) {
    if (!fs::is_directory(root / dir)) continue;
    for (auto it = fs::recursive_directory_iterator(root / dir); it != fs::end(it); ++it) {
      const std::string name = it->path().filename().string();
      if (it->is_directory() && (name == "build" || name == "runs")) {
        it.disable_recursion_pending();
      } else if (it->is_regular_file() && it->path().extension() == ".md") {
        files.push_back(it->path());
      }
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// "file:line: target" for every relative link under `root` naming nothing.
std::vector<std::string> BrokenLinks(const fs::path& root) {
  std::vector<std::string> broken;
  for (const fs::path& file : MarkdownFiles(root)) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    for (const Link& link : ExtractLinks(text.str())) {
      const std::optional<std::string> path = LocalPath(link.target);
      if (!path) continue;
      const fs::path resolved =
          path->front() == '/' ? root / path->substr(1) : file.parent_path() / *path;
      if (!fs::exists(resolved)) {
        broken.push_back(fs::relative(file, root).string() + ":" + std::to_string(link.line) +
                         ": " + link.target);
      }
    }
  }
  return broken;
}

std::string Joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

TEST(DocLinks, ExtractsLinksAndImagesWithTheirLines) {
  // GIVEN links, an image, a title, angle brackets and parentheses in a target
  const std::string md =
      "# T\n"
      "See [a](a.md) and ![pic](figures/p.png \"title\").\n"
      "[b `code`](dir/b.md#part) [c](<with space.md>) [d](x_(1).csv)\n"
      "a [link over\n"
      "two lines](two.md), not a link: ](z.md) or [x] (y.md)\n";
  // WHEN extracted THEN each target with the line it is on
  EXPECT_EQ(ExtractLinks(md), (std::vector<Link>{{2, "a.md"},
                                                 {2, "figures/p.png"},
                                                 {3, "dir/b.md#part"},
                                                 {3, "with space.md"},
                                                 {3, "x_(1).csv"},
                                                 {5, "two.md"}}));
}

TEST(DocLinks, IgnoresCodeSpansAndFencedBlocks) {
  // GIVEN links inside inline code, a ``` fence, an indented ~~~~ fence, and after them
  const std::string md =
      "`[no](code.md)` and ``[no](`code`.md)``\n"
      "```sh\n"
      "echo [no](fenced.md)\n"
      "```\n"
      "  ~~~~\n"
      "  [no](tilde.md)\n"
      "  ~~~\n"
      "  ~~~~\n"
      "[yes](after.md) `unclosed [yes](too.md)\n";
  // WHEN extracted THEN only the links of the prose, on their own lines
  EXPECT_EQ(ExtractLinks(md), (std::vector<Link>{{9, "after.md"}, {9, "too.md"}}));
}

TEST(DocLinks, LocalPathSkipsUrlsAndAnchorsAndStripsFragments) {
  EXPECT_EQ(LocalPath("https://example.org/a.md"), std::nullopt);
  EXPECT_EQ(LocalPath("http://example.org"), std::nullopt);
  EXPECT_EQ(LocalPath("mailto:someone@example.org"), std::nullopt);
  EXPECT_EQ(LocalPath("#anchor"), std::nullopt);
  EXPECT_EQ(LocalPath(""), std::nullopt);
  EXPECT_EQ(LocalPath("results.md#one-drone"), "results.md");
  EXPECT_EQ(LocalPath("../README.md"), "../README.md");
  EXPECT_EQ(LocalPath("data/my%20file.csv?raw=1"), "data/my file.csv");
}

TEST(DocLinks, ReportsAPlantedBrokenLinkAndNotTheGoodOnes) {
  // GIVEN a small tree: good and broken links, a broken one in a fence, and
  // broken ones in build/, runs/ and a directory that is not scanned
  const fs::path root =
      fs::temp_directory_path() / ("uavloc_doc_links_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const auto write = [&](const std::string& rel, const std::string& text) {
    fs::create_directories((root / rel).parent_path());
    std::ofstream(root / rel) << text;
  };
  write("README.md", "[doc](docs/a.md) [gone](docs/missing.md) [web](https://x.org/y)\n");
  write("docs/a.md",
        "![fig](figures/f.png)\n[up](../README.md#top) [dir](data/) [root](/docs/a.md)\n"
        "```\n[fenced](nothing.md)\n```\n[planted](data/missing.csv#row)\n");
  write("docs/data/x.csv", "1\n");
  write("docs/figures/f.png", "");
  write("tools/sub/b.md", "[deep](../../docs/data/x.csv) [off](../../nowhere/)\n");
  write("tools/build/c.md", "[skipped](missing.md)\n");
  write("docs/runs/d.md", "[skipped](missing.md)\n");
  write("other/e.md", "[unscanned](missing.md)\n");
  // WHEN checked THEN exactly the broken links outside fences and skipped trees
  EXPECT_EQ(BrokenLinks(root), (std::vector<std::string>{"README.md:1: docs/missing.md",
                                                         "docs/a.md:6: data/missing.csv#row",
                                                         "tools/sub/b.md:1: ../../nowhere/"}));
  fs::remove_all(root);
}

TEST(DocLinks, RepositoryDocumentsHaveNoBrokenRelativeLinks) {
  const std::vector<std::string> broken = BrokenLinks(UAVLOC_SOURCE_DIR);
  EXPECT_TRUE(broken.empty()) << "broken relative links (file:line: target):\n" << Joined(broken);
  EXPECT_GT(MarkdownFiles(UAVLOC_SOURCE_DIR).size(), 15u);  // the scan found the documents
}

}  // namespace
}  // namespace uavloc
