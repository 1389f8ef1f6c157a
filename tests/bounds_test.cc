// Bounds files and their checks, the JUnit XML and the suite's exit status
// (scoring/bounds.h, report/junit.h, tools::CheckSuiteResults; DESIGN §5.9).
#include "scoring/bounds.h"

#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "core/files.h"
#include "report/junit.h"
#include "tests/test_util.h"
#include "tools/commands.h"

namespace monofrontier::scoring {
namespace {

std::string WriteBounds(const testing::TempDir& dir, const std::string& yaml) {
  const std::string path = dir.File("bounds.yaml");
  EXPECT_TRUE(WriteFileAtomic(path, yaml).ok());
  return path;
}

// Two runs of two cells; `fp` of 4 negative tracks wrong in the door cell.
Results MakeResults(int door_fp, bool fail_external) {
  std::vector<RunRecord> runs;
  for (const char* type : {"corridor", "door"}) {
    RunRecord r;
    r.name = std::string("s/") + type;
    r.frontier_type = type;
    r.angle_deg = 0;
    r.distance_m = 2;
    r.frames = 10;
    MethodRecord m;
    m.name = "crf";
    for (int k = 0; k < 4; ++k) {
      TrackRecord t;
      t.id = k + 1;
      t.truth = false;
      t.filtering = t.smoothing = std::string(type) == "door" && k < door_fp;
      m.tracks.push_back(t);
    }
    TrackRecord pos;
    pos.id = 9;
    pos.truth = pos.filtering = pos.smoothing = true;
    pos.latency_frames = 12;
    pos.latency_m = 0.6;
    m.tracks.push_back(pos);
    m.lines_visible = 10;
    m.lines_matched = 6;
    r.methods.push_back(m);
    MethodRecord ext;
    ext.name = "mine";
    if (fail_external && std::string(type) == "door") ext.failure = "exit status 2 (stderr: mine.stderr.txt)";
    r.methods.push_back(ext);
    runs.push_back(r);
  }
  ResultsMeta meta;
  meta.suite = "s";
  auto parsed = ResultsFromJson(AggregateResults(runs, meta));
  EXPECT_TRUE(parsed.ok()) << parsed.error().message;
  return *parsed;
}

const char* kBounds = R"(# bounds
methods:
  crf:
    pooled: {max_fp_rate: 1/8, max_fn_rate: 0, min_line_recall: 0.5, max_latency_m: 1}
    every_cell: {max_fp_rate: 0.3}
    cells:
      - {frontier_type: door, angle_deg: 0, distance_m: 2, max_fp_rate: 1/4, max_latency_frames: 10}
)";

TEST(Bounds, LoadsEveryKey) {
  testing::TempDir dir;
  auto b = LoadBounds(WriteBounds(dir, kBounds));
  ASSERT_TRUE(b.ok()) << b.error().message;
  ASSERT_EQ(b->methods.size(), 1u);
  const MethodBounds& m = b->methods[0];
  EXPECT_EQ(m.name, "crf");
  EXPECT_EQ(m.mode, "filtering");
  EXPECT_EQ(m.pooled->max_fp_rate->value, 0.125);
  EXPECT_EQ(m.pooled->max_fp_rate->text, "1/8");
  EXPECT_EQ(m.pooled->max_fn_rate->value, 0.0);
  EXPECT_EQ(*m.pooled->min_line_recall, 0.5);
  EXPECT_EQ(m.every_cell->max_fp_rate->value, 0.3);
  ASSERT_EQ(m.cells.size(), 1u);
  EXPECT_EQ(m.cells[0].frontier_type, "door");
  EXPECT_EQ(*m.cells[0].bounds.max_latency_frames, 10.0);
}

TEST(Bounds, ErrorsAreLocatedLikeTheWorldFiles) {
  testing::TempDir dir;
  auto error = [&](const std::string& yaml) {
    auto b = LoadBounds(WriteBounds(dir, yaml));
    return b.ok() ? std::string("no error") : b.error().message;
  };
  const std::string p = dir.File("bounds.yaml");
  EXPECT_EQ(error("methods:\n  crf:\n    pooled: {max_fp_rate: 9/0}\n"),
            p + ":3:27: methods.crf.pooled.max_fp_rate: must be a fraction K/N or a number in "
                "[0, 1], got '9/0'");
  EXPECT_EQ(error("methods:\n  crf:\n    pooled: {max_fn_rate: 1.5}\n"),
            p + ":3:27: methods.crf.pooled.max_fn_rate: must be a fraction K/N or a number in "
                "[0, 1], got '1.5'");
  EXPECT_EQ(error("methods:\n  crf:\n    pooled: {max_fp: 0.1}\n"),
            p + ":3:14: methods.crf.pooled.max_fp: unknown key (did you mean 'max_fp_rate'?)");
  EXPECT_EQ(error("methods:\n  crf:\n    cells:\n      - {angle_deg: 0, distance_m: 2}\n"),
            p + ":4:9: methods.crf.cells[0].frontier_type: missing (required)");
  EXPECT_EQ(error("methods:\n  crf:\n    mode: best\n"),
            p + ":3:11: methods.crf.mode: must be one of: filtering, smoothing, map; got 'best'");
  EXPECT_EQ(error("method: {}\n"), p + ":1:1: method: unknown key (did you mean 'methods'?)");
}

TEST(Bounds, ChecksSayWhatWhereAndByHowMuch) {
  testing::TempDir dir;
  auto b = LoadBounds(WriteBounds(dir, kBounds));
  ASSERT_TRUE(b.ok()) << b.error().message;
  auto checks = CheckBounds(*b, MakeResults(2, false), /*pooled=*/true);
  ASSERT_TRUE(checks.ok()) << checks.error().message;
  std::vector<std::string> violated, held;
  for (const BoundCheck& c : *checks) (c.ok ? held : violated).push_back(c.Message());
  EXPECT_EQ(violated,
            (std::vector<std::string>{
                "crf, pooled: FP rate 2/8 = 25.0 % violates <= 1/8 = 12.5 % (by 12.5 points)",
                "crf, cell door 0° 2 m: FP rate 2/4 = 50.0 % violates <= 1/4 = 25.0 % (by 25.0 "
                "points)",
                "crf, cell door 0° 2 m: median latency 12 frames violates <= 10 frames (by 2 "
                "frames)"}));
  EXPECT_EQ(held.size(), 4u);  // pooled FN, recall, latency; corridor FP
  // Without the pooled bounds (a shard): only the cells.
  auto cells_only = CheckBounds(*b, MakeResults(0, false), /*pooled=*/false);
  ASSERT_TRUE(cells_only.ok());
  EXPECT_EQ(cells_only->size(), 3u);
  for (const BoundCheck& c : *cells_only) EXPECT_FALSE(c.pooled);

  auto missing = LoadBounds(WriteBounds(dir, "methods:\n  crf_x: {}\n"));
  ASSERT_TRUE(missing.ok());
  EXPECT_EQ(CheckBounds(*missing, MakeResults(0, false), true).error().message,
            dir.File("bounds.yaml") + ":2:3: methods.crf_x: the results have no method \"crf_x\" "
                                      "(mode filtering); they hold: crf, mine");
}

// A minimal XML reader for the test: elements with attributes and children.
struct Element {
  std::string tag;
  std::map<std::string, std::string> attributes;
  std::vector<Element> children;
  std::string text;
};

std::string Unescape(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '&') {
      out += s[i];
      continue;
    }
    const size_t end = s.find(';', i);
    const std::string entity = s.substr(i + 1, end - i - 1);
    static const std::map<std::string, std::string> kEntities = {
        {"amp", "&"}, {"lt", "<"}, {"gt", ">"}, {"quot", "\""}, {"apos", "'"}, {"#39", "'"}};
    EXPECT_TRUE(kEntities.count(entity)) << "unknown entity &" << entity << ";";
    out += kEntities.count(entity) ? kEntities.at(entity) : "";
    i = end;
  }
  return out;
}

Element ParseElement(const std::string& xml, size_t* pos) {
  Element e;
  EXPECT_EQ(xml[*pos], '<');
  size_t i = *pos + 1;
  while (std::isalnum(static_cast<unsigned char>(xml[i]))) e.tag += xml[i++];
  while (true) {
    while (xml[i] == ' ' || xml[i] == '\n') ++i;
    if (xml.compare(i, 2, "/>") == 0) {
      *pos = i + 2;
      return e;
    }
    if (xml[i] == '>') break;
    const size_t eq = xml.find('=', i);
    const std::string name = xml.substr(i, eq - i);
    EXPECT_EQ(xml[eq + 1], '"') << "attribute " << name << " of <" << e.tag << "> is not quoted";
    const size_t close = xml.find('"', eq + 2);
    const std::string raw = xml.substr(eq + 2, close - eq - 2);
    EXPECT_EQ(raw.find('<'), std::string::npos);
    EXPECT_EQ(e.attributes.count(name), 0u) << "attribute " << name << " twice";
    e.attributes[name] = Unescape(raw);
    i = close + 1;
  }
  ++i;
  while (true) {
    const size_t lt = xml.find('<', i);
    e.text += Unescape(xml.substr(i, lt - i));
    if (xml.compare(lt, 2, "</") == 0) {
      const size_t gt = xml.find('>', lt);
      EXPECT_EQ(xml.substr(lt + 2, gt - lt - 2), e.tag) << "mismatched closing tag";
      *pos = gt + 1;
      return e;
    }
    size_t child = lt;
    e.children.push_back(ParseElement(xml, &child));
    i = child;
  }
}

Element ParseXml(const std::string& xml) {
  const std::string declaration = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  EXPECT_EQ(xml.substr(0, declaration.size()), declaration);
  size_t pos = declaration.size();
  Element root = ParseElement(xml, &pos);
  EXPECT_EQ(xml.substr(pos), "\n");
  return root;
}

int Count(const Element& e, const std::string& tag) {
  int n = 0;
  for (const Element& c : e.children) n += c.tag == tag ? 1 : 0;
  return n;
}

// The structure the JUnit schema (Jenkins, GitLab, GitHub reporters) requires.
void ExpectJunitStructure(const Element& root) {
  ASSERT_EQ(root.tag, "testsuites");
  int tests = 0, failures = 0, errors = 0;
  for (const Element& suite : root.children) {
    ASSERT_EQ(suite.tag, "testsuite");
    for (const char* a : {"name", "tests", "failures", "errors"}) {
      ASSERT_TRUE(suite.attributes.count(a)) << "testsuite without " << a;
    }
    int suite_failures = 0, suite_errors = 0;
    for (const Element& c : suite.children) {
      ASSERT_EQ(c.tag, "testcase");
      EXPECT_TRUE(c.attributes.count("name") && c.attributes.count("classname"));
      for (const Element& r : c.children) {
        EXPECT_TRUE(r.tag == "failure" || r.tag == "error") << r.tag;
        EXPECT_TRUE(r.attributes.count("message")) << r.tag << " without message";
      }
      EXPECT_LE(Count(c, "failure"), 1);
      EXPECT_LE(Count(c, "error"), 1);
      suite_failures += Count(c, "failure");
      suite_errors += Count(c, "error");
    }
    EXPECT_EQ(std::stoi(suite.attributes.at("tests")), static_cast<int>(suite.children.size()));
    EXPECT_EQ(std::stoi(suite.attributes.at("failures")), suite_failures);
    EXPECT_EQ(std::stoi(suite.attributes.at("errors")), suite_errors);
    tests += static_cast<int>(suite.children.size());
    failures += suite_failures;
    errors += suite_errors;
  }
  EXPECT_EQ(std::stoi(root.attributes.at("tests")), tests);
  EXPECT_EQ(std::stoi(root.attributes.at("failures")), failures);
  EXPECT_EQ(std::stoi(root.attributes.at("errors")), errors);
}

TEST(Junit, OneSuitePerMethodOneCasePerCellFailuresAndErrors) {
  testing::TempDir dir;
  auto b = LoadBounds(WriteBounds(dir, kBounds));
  ASSERT_TRUE(b.ok());
  const Results results = MakeResults(2, true);
  auto checks = CheckBounds(*b, results, true);
  ASSERT_TRUE(checks.ok());
  const Element root = ParseXml(report::JunitXml(results, *checks));
  ExpectJunitStructure(root);
  ASSERT_EQ(root.children.size(), 2u);  // crf and mine (the smoothing entries left out)
  const Element& crf = root.children[0];
  EXPECT_EQ(crf.attributes.at("name"), "crf");
  ASSERT_EQ(crf.children.size(), 3u);  // pooled, corridor, door
  EXPECT_EQ(crf.children[0].attributes.at("name"), "pooled");
  EXPECT_EQ(crf.children[1].attributes.at("name"), "corridor 0° 2 m");
  EXPECT_EQ(crf.children[1].attributes.at("classname"), "s.crf");
  EXPECT_TRUE(crf.children[1].children.empty());
  const Element& door = crf.children[2];
  ASSERT_EQ(door.children.size(), 1u);
  EXPECT_EQ(door.children[0].tag, "failure");
  EXPECT_EQ(door.children[0].attributes.at("message"),
            "crf, cell door 0° 2 m: FP rate 2/4 = 50.0 % violates <= 1/4 = 25.0 % (by 25.0 "
            "points) (and 1 more)");
  const Element& mine = root.children[1];
  EXPECT_EQ(mine.attributes.at("errors"), "1");
  const Element& failed = mine.children[1];
  ASSERT_EQ(failed.children.size(), 1u);
  EXPECT_EQ(failed.children[0].tag, "error");
  EXPECT_EQ(failed.children[0].attributes.at("message"),
            "s/door: exit status 2 (stderr: mine.stderr.txt)");
}

TEST(CheckSuiteResults, ExitStatusThreeOnAViolatedBoundOrAFailedRun) {
  testing::TempDir dir;
  std::string yaml = kBounds;
  yaml.replace(yaml.find(", max_latency_frames: 10"), std::string(", max_latency_frames: 10").size(), "");
  auto b = LoadBounds(WriteBounds(dir, yaml));
  ASSERT_TRUE(b.ok());
  auto status = [&](int door_fp, bool fail, const std::optional<Bounds>& bounds,
                    std::string* printed) {
    std::ostringstream out;
    const nlohmann::json results = MakeResults(door_fp, fail);
    auto r = tools::CheckSuiteResults(results, bounds, dir.File("junit.xml"), true, out);
    *printed = out.str();
    return r.ok() ? *r : -1;
  };
  std::string printed;
  EXPECT_EQ(status(0, false, *b, &printed), 0);
  EXPECT_NE(printed.find("bounds: 6 of 6 held"), std::string::npos) << printed;
  EXPECT_EQ(status(2, false, *b, &printed), 3);
  EXPECT_NE(printed.find("bound violated: crf, pooled: FP rate 2/8 = 25.0 % violates <= 1/8 = "
                         "12.5 % (by 12.5 points)\n"),
            std::string::npos)
      << printed;
  EXPECT_EQ(status(0, true, std::nullopt, &printed), 3);
  EXPECT_EQ(printed, "failed: mine on s/door: exit status 2 (stderr: mine.stderr.txt)\nwrote " +
                         dir.File("junit.xml") + "\n");
  ExpectJunitStructure(ParseXml(*ReadFile(dir.File("junit.xml"))));
}

}  // namespace
}  // namespace monofrontier::scoring
