// Every "DESIGN §N" / "DESIGN §N.M" citation in the source tree names a
// section of docs/design.md, and no comment or document cites an issue
// number instead of saying what it means (docs/design.md §8.11).
//
// The rule: §N is a "## N. Title" heading of docs/design.md and §N.M a
// "### N.M Title" heading under it. A citation may continue as a list
// ("DESIGN §2.4, §2.5", "... and §6"); "§N step M" names §N.M (the oracle's
// numbered steps).
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace monofrontier {
namespace {

namespace fs = std::filesystem;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int LineOf(const std::string& text, size_t pos) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

// The sections of a design document in order of appearance: "N" for each
// "## N. Title" line, "N.M" for each "### N.M Title" line.
std::vector<std::string> DesignSections(const std::string& markdown) {
  static const std::regex kHeading(R"(^(##|###) (\d+)\.(\d*)[ ].*$)");
  std::vector<std::string> sections;
  std::istringstream in(markdown);
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (!std::regex_match(line, m, kHeading)) continue;
    if (m[1] == "##" && m[3].length() == 0) sections.push_back(m[2]);
    if (m[1] == "###" && m[3].length() > 0) sections.push_back(m[2].str() + "." + m[3].str());
  }
  return sections;
}

// Reads a section number "N" or "N.M" at text[*pos], advancing *pos; "" if
// there is none.
std::string ReadSectionNumber(const std::string& text, size_t* pos) {
  size_t p = *pos;
  auto digits = [&text, &p]() {
    const size_t b = p;
    while (p < text.size() && std::isdigit(static_cast<unsigned char>(text[p]))) ++p;
    return text.substr(b, p - b);
  };
  std::string number = digits();
  if (number.empty()) return "";
  const auto is_digit = [&text](size_t i) {
    return i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]));
  };
  if (p + 1 < text.size() && text[p] == '.' && is_digit(p + 1)) {
    ++p;
    number += "." + digits();
  } else if (text.compare(p, 6, " step ") == 0 && is_digit(p + 6)) {
    p += 6;
    number += "." + digits();
  }
  *pos = p;
  return number;
}

// Every section `text` cites (with the line of the citation).
struct Citation {
  std::string section;
  int line = 0;
};
std::vector<Citation> DesignCitations(const std::string& text) {
  static const std::string kDesign = "DESIGN \xC2\xA7";  // "DESIGN §"
  static const std::string kSection = "\xC2\xA7";
  static const std::vector<std::string> kListSeparators = {", ", " and ", " or ", "; "};
  std::vector<Citation> out;
  for (size_t at = text.find(kDesign); at != std::string::npos; at = text.find(kDesign, at + 1)) {
    size_t p = at + kDesign.size();
    while (true) {
      const size_t start = p;
      const std::string section = ReadSectionNumber(text, &p);
      if (section.empty()) break;
      out.push_back({section, LineOf(text, start)});
      bool more = false;
      for (const std::string& sep : kListSeparators) {
        if (text.compare(p, sep.size() + kSection.size(), sep + kSection) == 0) {
          p += sep.size() + kSection.size();
          more = true;
          break;
        }
      }
      if (!more) break;
    }
  }
  return out;
}

// "where:line: ..." for each citation of a section `sections` does not hold.
std::vector<std::string> UnresolvedCitations(const std::string& text, const std::string& where,
                                             const std::vector<std::string>& sections) {
  std::vector<std::string> problems;
  const std::set<std::string> known(sections.begin(), sections.end());
  for (const Citation& c : DesignCitations(text)) {
    if (known.count(c.section) == 0) {
      problems.push_back(where + ":" + std::to_string(c.line) + ": DESIGN \xC2\xA7" + c.section +
                         " is not a section of docs/design.md");
    }
  }
  return problems;
}

// "where:line: ..." for each reference to an issue number: the word issue or
// issues, then a number, with or without '#'.
std::vector<std::string> IssueReferences(const std::string& text, const std::string& where) {
  static const std::regex kIssue(R"(\bissues?\s+#?\d+)", std::regex::icase);
  std::vector<std::string> problems;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kIssue);
       it != std::sregex_iterator(); ++it) {
    problems.push_back(where + ":" + std::to_string(LineOf(text, it->position())) + ": '" +
                       it->str() + "' cites an issue; say what is meant instead");
  }
  return problems;
}

// The source and documentation files of the tree: *.h, *.cc, *.md, *.yaml,
// CMakeLists.txt and Makefile, outside hidden folders, build trees (a folder
// holding CMakeCache.txt) and the top-level out/ of generated results.
std::vector<fs::path> SourceFiles(const fs::path& root) {
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    const fs::path& path = it->path();
    const std::string name = path.filename().string();
    if (it->is_directory()) {
      if ((!name.empty() && name[0] == '.') || fs::exists(path / "CMakeCache.txt") ||
          (it.depth() == 0 && name == "out")) {
        it.disable_recursion_pending();
      }
      continue;
    }
    const std::string ext = path.extension().string();
    if (ext == ".h" || ext == ".cc" || ext == ".md" || ext == ".yaml" ||
        name == "CMakeLists.txt" || name == "Makefile") {
      files.push_back(path);
    }
  }
  return files;
}

std::vector<std::string> ShippedSections() {
  return DesignSections(ReadText(testing::SourcePath("docs/design.md")));
}

TEST(DesignSections, ReadsNumberedHeadingsOnly) {
  const std::string doc =
      "# Title\n## 1. One\n### 1.1 Sub\ntext ## 7. not a heading\n### 1.2 Two words\n"
      "## 2. Two\n#### 2.1.1 too deep\n## Unnumbered\n";
  EXPECT_EQ(DesignSections(doc), (std::vector<std::string>{"1", "1.1", "1.2", "2"}));
  EXPECT_TRUE(DesignSections("").empty());
}

TEST(DesignCitations, ReadsSingleListAndStepForms) {
  const std::string s = "\xC2\xA7";
  const std::string text = "a (DESIGN " + s + "2.6) b\nDESIGN " + s + "2.4, " + s + "2.5 and " +
                           s + "7\nDESIGN " + s + "4 step 5; DESIGN " + s + "N, paper " + s +
                           "2.7";
  std::vector<std::string> got;
  std::vector<int> lines;
  for (const Citation& c : DesignCitations(text)) {
    got.push_back(c.section);
    lines.push_back(c.line);
  }
  EXPECT_EQ(got, (std::vector<std::string>{"2.6", "2.4", "2.5", "7", "4.5"}));
  EXPECT_EQ(lines, (std::vector<int>{1, 2, 2, 2, 3}));
}

// The negative case: the checker rejects a citation of a section that does
// not exist, and an issue number.
TEST(DesignCitations, RejectsAMadeUpSection) {
  const std::vector<std::string> sections = {"1", "1.1", "2"};
  const std::string s = "\xC2\xA7";
  const std::string missing = " is not a section of docs/design.md";
  EXPECT_TRUE(
      UnresolvedCitations("see DESIGN " + s + "1.1 and " + s + "2", "f.h", sections).empty());
  EXPECT_EQ(UnresolvedCitations("x\n// see DESIGN " + s + "1.2, " + s + "2", "f.h", sections),
            (std::vector<std::string>{"f.h:2: DESIGN " + s + "1.2" + missing}));
  EXPECT_EQ(UnresolvedCitations("DESIGN " + s + "3 step 1", "g.md", sections),
            (std::vector<std::string>{"g.md:1: DESIGN " + s + "3.1" + missing}));
  const std::string issue = std::string("iss") + "ue";
  const std::string say = "' cites an issue; say what is meant instead";
  EXPECT_EQ(IssueReferences("// The harness (" + issue + " 5).\n" + issue + "s 5 and 6", "h.cc"),
            (std::vector<std::string>{"h.cc:1: '" + issue + " 5" + say,
                                      "h.cc:2: '" + issue + "s 5" + say}));
  EXPECT_TRUE(IssueReferences("the " + issue + " asks; t" + issue + " 5", "h.cc").empty());
}

TEST(DesignDocument, SectionsAreNumberedInOrder) {
  const std::vector<std::string> sections = ShippedSections();
  ASSERT_GE(sections.size(), 9u) << "docs/design.md has too few numbered sections";
  int section = 0, sub = 0;
  for (const std::string& s : sections) {
    const size_t dot = s.find('.');
    if (dot == std::string::npos) {
      EXPECT_EQ(std::stoi(s), section + 1) << "section " << s << " out of order";
      section = std::stoi(s);
      sub = 0;
    } else {
      EXPECT_EQ(std::stoi(s.substr(0, dot)), section)
          << "subsection " << s << " outside its section";
      EXPECT_EQ(std::stoi(s.substr(dot + 1)), sub + 1) << "subsection " << s << " out of order";
      sub = std::stoi(s.substr(dot + 1));
    }
  }
}

TEST(DesignDocument, EveryCitationInTheTreeResolves) {
  const std::vector<std::string> sections = ShippedSections();
  const fs::path root(MF_SOURCE_DIR);
  int files = 0, citations = 0;
  for (const fs::path& path : SourceFiles(root)) {
    ++files;
    const std::string text = ReadText(path);
    const std::string where = fs::relative(path, root).string();
    citations += static_cast<int>(DesignCitations(text).size());
    for (const std::string& problem : UnresolvedCitations(text, where, sections)) {
      ADD_FAILURE() << problem;
    }
  }
  EXPECT_GT(files, 100) << "the scan found too few files under " << root;
  EXPECT_GT(citations, 50) << "the scan found too few citations";
}

TEST(DesignDocument, NoIssueNumbersAreCited) {
  const fs::path root(MF_SOURCE_DIR);
  for (const fs::path& path : SourceFiles(root)) {
    for (const std::string& problem :
         IssueReferences(ReadText(path), fs::relative(path, root).string())) {
      ADD_FAILURE() << problem;
    }
  }
}

}  // namespace
}  // namespace monofrontier
