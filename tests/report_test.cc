#include "report/report.h"

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/files.h"
#include "report/html.h"
#include "report/paper_tables.h"
#include "report/results_file.h"
#include "tests/test_util.h"

// Suite names start with "Report" so that --gtest_filter='Report*' selects
// every test of report/ (the screenshot test too).

namespace monofrontier::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::SourcePath;
using testing::TempDir;

const char kCorridorRun[] = "runs/ci/corridor_a0_d2_s1";
const char kDoorRun[] = "runs/ci/door_a30_d2_s2";

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A plan-like picture: light background, dark walls, a blue trajectory.
cv::Mat TestImage(int width, int height) {
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(235, 235, 235));
  cv::rectangle(image, {width / 10, height / 10}, {width * 9 / 10, height * 9 / 10},
                cv::Scalar(40, 40, 40), 3);
  cv::line(image, {width / 5, height / 2}, {width * 4 / 5, height / 2}, cv::Scalar(180, 119, 31), 2);
  return image;
}

// The fixture harness output (tests/data/report/out) copied to dir/out, with
// the runs' images written by OpenCV. Returns the out directory.
std::string MakeFixture(const TempDir& dir) {
  const std::string out = dir.File("out");
  fs::copy(SourcePath("tests/data/report/out"), out, fs::copy_options::recursive);
  const std::string corridor = out + "/" + kCorridorRun + "/";
  const std::string door = out + "/" + kDoorRun + "/";
  EXPECT_TRUE(cv::imwrite(corridor + "topdown.png", TestImage(800, 400)));  // downscaled to 600
  EXPECT_TRUE(cv::imwrite(corridor + "overlay_0004.jpg", TestImage(320, 240)));
  EXPECT_TRUE(cv::imwrite(corridor + "overlay_0008.jpg", TestImage(320, 240)));
  EXPECT_TRUE(cv::imwrite(door + "topdown.png", TestImage(300, 200)));
  EXPECT_TRUE(cv::imwrite(door + "sparse_map.png", TestImage(300, 200)));
  EXPECT_TRUE(cv::imwrite(door + "overlay_0003.jpg", TestImage(320, 240)));
  return out;
}

json FixtureResults() {
  return json::parse(Slurp(SourcePath("tests/data/report/out/results.json")));
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The `count` lines that follow the first line equal to `heading`.
std::vector<std::string> LinesAfter(const std::string& text, const std::string& heading,
                                    size_t count) {
  const std::vector<std::string> lines = Lines(text);
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i] != heading) continue;
    std::vector<std::string> after(lines.begin() + i + 1,
                                   lines.begin() + std::min(lines.size(), i + 1 + count));
    return after;
  }
  ADD_FAILURE() << "no line \"" << heading << "\" in:\n" << text;
  return {};
}

bool HasLine(const std::string& text, const std::string& line) {
  const std::vector<std::string> lines = Lines(text);
  return std::find(lines.begin(), lines.end(), line) != lines.end();
}

std::string Markdown(const json& results) {
  const Result<std::string> md = RenderTableMarkdown(results);
  EXPECT_TRUE(md.ok()) << md.error().message;
  return md.ok() ? *md : "";
}

std::string Base64Decode(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  uint32_t buffer = 0;
  int bits = 0;
  for (const char c : text) {
    const size_t v = alphabet.find(c);
    if (v == std::string::npos) break;  // '=' padding ends the data
    buffer = buffer << 6 | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>(buffer >> bits & 0xFF);
    }
  }
  return out;
}

// The images of every data:image/jpeg URI in `html`, in order.
std::vector<cv::Mat> EmbeddedJpegs(const std::string& html) {
  std::vector<cv::Mat> images;
  const std::string prefix = "data:image/jpeg;base64,";
  for (size_t at = html.find(prefix); at != std::string::npos; at = html.find(prefix, at + 1)) {
    const size_t begin = at + prefix.size();
    const std::string bytes = Base64Decode(html.substr(begin, html.find('"', begin) - begin));
    images.push_back(cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1,
                                          const_cast<char*>(bytes.data())),
                                  cv::IMREAD_COLOR));
  }
  return images;
}

// ------------------------------------------------------------------ table.md

TEST(ReportMarkdown, FirstTableLineByLineWithThePaperUnderIt) {
  const std::string md = Markdown(FixtureResults());
  EXPECT_EQ(LinesAfter(md, "### crf (filtering), 2 m", 12),
            (std::vector<std::string>{
                "",
                "| frontier type | 0° FP % | 0° FN % | 30° FP % | 30° FN % |",
                "|:---|---:|---:|---:|---:|",
                "| corridor | 0.7 | 16.7 | 0.0 | 10.0 |",
                "| door | 10.0 | – | – | – |",
                "",
                // The paper's Table 1 on the same rows and columns.
                "**Paper (Table 1, 2 m)**",
                "",
                "| frontier type | 0° FP % | 0° FN % | 30° FP % | 30° FN % |",
                "|:---|---:|---:|---:|---:|",
                "| corridor | 0.8 | 5.0 | 0.8 | 0.0 |",
                "| door | 0.4 | 5.2 | 0.4 | 0.2 |",
            }));
}

TEST(ReportMarkdown, PaperTable2At3m) {
  const std::string md = Markdown(FixtureResults());
  // 3 m: Table 2; desk 10° is 0.7 / 0.6 there.
  EXPECT_EQ(LinesAfter(md, "**Paper (Table 2, 3 m)**", 4),
            (std::vector<std::string>{
                "",
                "| frontier type | 10° FP % | 10° FN % |",
                "|:---|---:|---:|",
                "| desk | 0.7 | 0.6 |",
            }));
  // The sparse-map method sits at 2 m too and gets the paper's figures beside it.
  EXPECT_NE(md.find("### sparse_map (map), 2 m"), std::string::npos);
}

TEST(ReportMarkdown, DenominatorsAndWilsonIntervals) {
  const std::string md = Markdown(FixtureResults());
  EXPECT_TRUE(HasLine(md,
                      "- corridor 0°: FP 1/140 [0.1, 3.9] %, FN 2/12 [4.7, 44.8] %; 10 runs; "
                      "latency median 14.0 frames, 0.42 m; line recall 75.0 % (600/800); floor "
                      "IoU 0.81; per frame FP 30/5000 (0.6 %), FN 200/900 (22.2 %)"))
      << md;
  // No fp_ci95/fn_ci95 in the file: Wilson's computed; nulls and absent fields "–".
  EXPECT_TRUE(HasLine(md,
                      "- corridor 30°: FP 0/50 [0.0, 7.1] %, FN 1/10 [1.8, 40.4] %; 1 run; "
                      "latency median – frames, – m; line recall –; floor IoU –; per frame FP "
                      "–, FN –"))
      << md;
  // No frontier tracks: FN 0 of 0 has no rate and no interval.
  EXPECT_TRUE(HasLine(md,
                      "- door 0°: FP 2/20 [2.8, 30.1] %, FN 0/0 –; 2 runs; latency median – "
                      "frames, – m; line recall –; floor IoU –; per frame FP –, FN –"))
      << md;
  EXPECT_TRUE(HasLine(md,
                      "**Totals, crf (filtering):** FP 4/410 [0.4, 2.5] %, FN 3/52 [2.0, 15.6] "
                      "%; 16 runs; latency median 12.0 frames, 0.40 m; line recall –; floor IoU "
                      "–; per frame FP –, FN –"))
      << md;
  EXPECT_TRUE(HasLine(md,
                      "- door 30°: FP 3/6 [18.8, 81.2] %, FN 2/4 [15.0, 85.0] %; 1 run; latency "
                      "median – frames, – m; line recall –; floor IoU –; per frame FP –, FN –; "
                      "frontier cells into walls 40/100 (40.0 %)"))
      << md;
  // A method without totals.
  EXPECT_TRUE(HasLine(md, "**Totals, sparse_map (map):** –")) << md;
}

TEST(ReportMarkdown, HeaderAndFrontiersIntoWalls) {
  const std::string md = Markdown(FixtureResults());
  const std::vector<std::string> lines = Lines(md);
  ASSERT_GE(lines.size(), 6u);
  EXPECT_EQ(std::vector<std::string>(lines.begin(), lines.begin() + 6),
            (std::vector<std::string>{
                "# MonoFrontier results: ci",
                "",
                "- version: 0.1.0",
                "- model: detector/models/default.yaml",
                "- runs: 2 (shard 1 of 1)",
                "- timing: 16 frames; ms per frame: render 4.10, oracle 0.10, detect 5.20, "
                "baseline 0.00; wall 150.2 s",
            }));
  EXPECT_EQ(LinesAfter(md, "## Frontiers into walls", 6)[4],
            "|---:|---:|---:|---:|---:|---:|");
  EXPECT_EQ(LinesAfter(md, "## Frontiers into walls", 6)[5],
            "| 1234 | 500 | 40.5 | 40 | 12 | 3000 |");
  // Method sections in file order: filtering, smoothing, map.
  const size_t filtering = md.find("## crf (filtering)");
  const size_t smoothing = md.find("## crf (smoothing)");
  const size_t map = md.find("## sparse_map (map)");
  EXPECT_LT(filtering, smoothing);
  EXPECT_LT(smoothing, map);
  EXPECT_NE(map, std::string::npos);
}

TEST(ReportMarkdown, EveryTableRowHasTheHeaderColumnCount) {
  const std::string md = Markdown(FixtureResults());
  size_t columns = 0;
  for (const std::string& line : Lines(md)) {
    if (line.empty() || line[0] != '|') {
      columns = 0;
      continue;
    }
    const size_t pipes = std::count(line.begin(), line.end(), '|');
    if (columns == 0) columns = pipes;
    EXPECT_EQ(pipes, columns) << line;
  }
}

TEST(ReportPaperTables, ValuesAsPrinted) {
  EXPECT_EQ(PaperFigures().size(), 24u);
  const auto corridor = FindPaperFigure("corridor", 0.0, 2.0);
  ASSERT_TRUE(corridor.has_value());
  EXPECT_EQ(corridor->fp_percent, 0.8);
  EXPECT_EQ(corridor->fn_percent, 5.0);
  const auto door = FindPaperFigure("door", 0.0, 3.0);
  ASSERT_TRUE(door.has_value());
  EXPECT_EQ(door->fp_percent, 1.5);
  EXPECT_EQ(door->fn_percent, 6.0);
  const auto desk = FindPaperFigure("desk", 30.0, 3.0);
  ASSERT_TRUE(desk.has_value());
  EXPECT_EQ(desk->fp_percent, 0.3);
  EXPECT_EQ(desk->fn_percent, 0.4);
  EXPECT_FALSE(FindPaperFigure("window", 0.0, 2.0).has_value());
  EXPECT_FALSE(FindPaperFigure("corridor", 40.0, 2.0).has_value());
  EXPECT_EQ(PaperTableNumber(2.0), 1);
  EXPECT_EQ(PaperTableNumber(3.0), 2);
  EXPECT_FALSE(PaperTableNumber(2.5).has_value());
}

TEST(ReportText, AlignedColumnsWithPaperInBrackets) {
  std::ostringstream out;
  PrintTables(FixtureResults(), out);
  const std::string text = out.str();
  EXPECT_EQ(LinesAfter(text, "crf (filtering), 2 m: FP/FN % per track [Paper (Table 1, 2 m)]", 3),
            (std::vector<std::string>{
                "  type      0°                  30°",
                "  corridor  0.7/16.7 [0.8/5.0]  0.0/10.0 [0.8/0.0]",
                "  door      10.0/– [0.4/5.2]    –/– [0.4/0.2]",
            }))
      << text;
  EXPECT_TRUE(HasLine(text, "totals crf (filtering): FP 1.0 % (4/410, [0.4, 2.5] %), FN 5.8 % "
                            "(3/52, [2.0, 15.6] %)"))
      << text;
  EXPECT_EQ(Lines(text)[0],
            "MonoFrontier results: ci (version 0.1.0, model detector/models/default.yaml, 2 runs, "
            "shard 1 of 1)");
}

// --------------------------------------------------------------- report.html

TEST(ReportHtml, SelfContainedWithImagesAndPlots) {
  TempDir dir;
  const std::string out = MakeFixture(dir);
  std::ostringstream log;
  const Status status = WriteReports(out, ReportOptions(), log);
  ASSERT_TRUE(status.ok()) << status.error().message;
  EXPECT_EQ(log.str(), "wrote " + out + "/table.md\nwrote " + out + "/report.html (" +
                           std::to_string((fs::file_size(out + "/report.html") + 1023) / 1024) +
                           " KiB)\n");
  EXPECT_EQ(Slurp(out + "/table.md"), *RenderTableMarkdown(FixtureResults()));
  const std::string html = Slurp(out + "/report.html");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("</html>"), std::string::npos);
  const std::regex network(R"((src|href)\s*=\s*["']?\s*(https?:|//))", std::regex::icase);
  EXPECT_FALSE(std::regex_search(html, network));
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("stroke=\"#1f77b4\""), std::string::npos);
  EXPECT_NE(html.find("Paper (Table 1, 2 m)"), std::string::npos);
  EXPECT_NE(html.find("<h3>Frontiers into walls</h3>"), std::string::npos);
  // corridor 0° 2 m of ours and of the paper.
  EXPECT_NE(html.find("<td>corridor</td><td class=\"num bad\">0.7</td><td class=\"num bad\">16.7</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>corridor</td><td class=\"num\">0.8</td><td class=\"num\">5.0</td>"),
            std::string::npos);

  // Corridor run: top-down (800 px PNG -> 600 px JPEG) and two overlays; door
  // run: top-down, sparse map, one overlay.
  const std::vector<cv::Mat> images = EmbeddedJpegs(html);
  ASSERT_EQ(images.size(), 6u);
  EXPECT_EQ(images[0].size(), cv::Size(600, 300));
  EXPECT_EQ(images[1].size(), cv::Size(320, 240));
  EXPECT_EQ(images[3].size(), cv::Size(300, 200));
  // One plot per track (4) and per (method, distance) table (4).
  size_t svgs = 0;
  for (size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1)) ++svgs;
  EXPECT_EQ(svgs, 8u);
}

TEST(ReportHtml, RunListCountsAndDecisions) {
  TempDir dir;
  const std::string out = MakeFixture(dir);
  const Result<std::string> html = RenderReportHtml(FixtureResults(), out, ReportOptions());
  ASSERT_TRUE(html.ok()) << html.error().message;
  // Corridor run: tracks 5 (spurious, called frontier by filtering) and 8
  // are negatives, track 3 positive.
  EXPECT_NE(html->find("<td><a href=\"#run-1\">ci/corridor_a0_d2_s1</a></td><td>corridor · 0° · 2 m</td>"
                       "<td class=\"num\">10</td><td class=\"num bad\">1/2</td><td class=\"num "
                       "good\">0/1</td><td class=\"num good\">0/2</td><td class=\"num good\">0/1</td>"),
            std::string::npos)
      << *html;
  EXPECT_NE(html->find("<details id=\"run-2\">"), std::string::npos);
  EXPECT_NE(html->find("track 5 · no edge (unmatched) · truth non-frontier · filtering <span "
                       "class=\"bad\">frontier ✗</span> · smoothing <span "
                       "class=\"good\">non-frontier ✓</span>"),
            std::string::npos);
  EXPECT_NE(html->find("track 3 · edge 12 (wall_end) · truth frontier"), std::string::npos);
  // The sparse-map baseline's edge decisions in the door run.
  EXPECT_NE(html->find("<td class=\"num\">2</td><td>door_leaf_edge</td><td>frontier</td><td "
                       "class=\"bad\">non-frontier ✗</td>"),
            std::string::npos);
}

TEST(ReportHtml, EscapesRunNames) {
  TempDir dir;
  const std::string out = MakeFixture(dir);
  json results = FixtureResults();
  results["runs"][0]["name"] = "ci/<b>&\"x\"</b>";
  results["suite"] = "a<b>";
  const Result<std::string> html = RenderReportHtml(results, out, ReportOptions());
  ASSERT_TRUE(html.ok()) << html.error().message;
  EXPECT_NE(html->find("ci/&lt;b&gt;&amp;&quot;x&quot;&lt;/b&gt;"), std::string::npos);
  EXPECT_EQ(html->find("<b>&"), std::string::npos);
  EXPECT_NE(html->find("<h1>MonoFrontier results: a&lt;b&gt;</h1>"), std::string::npos);
}

TEST(ReportHtml, ImagesOnlyForTheFirstRuns) {
  TempDir dir;
  const std::string out = MakeFixture(dir);
  ReportOptions options;
  options.max_runs_with_images = 1;
  const Result<std::string> html = RenderReportHtml(FixtureResults(), out, options);
  ASSERT_TRUE(html.ok()) << html.error().message;
  EXPECT_NE(html->find("Images are embedded for the first 1 of 2 runs "
                       "(ReportOptions::max_runs_with_images); the others show tables and plots "
                       "only."),
            std::string::npos);
  EXPECT_EQ(EmbeddedJpegs(*html).size(), 3u);  // the corridor run's top-down and overlays
}

TEST(ReportHtml, MissingImageIsNotedNotAnError) {
  TempDir dir;
  const std::string out = MakeFixture(dir);
  fs::remove(out + "/" + kDoorRun + "/sparse_map.png");
  const Result<std::string> html = RenderReportHtml(FixtureResults(), out, ReportOptions());
  ASSERT_TRUE(html.ok()) << html.error().message;
  EXPECT_NE(html->find("<p class=\"missing\">sparse map and its frontiers: cannot read " + out + "/" +
                       kDoorRun + "/sparse_map.png: No such file or directory</p>"),
            std::string::npos);
}

TEST(ReportHtml, WithoutRunPagesReadsNoRunFiles) {
  TempDir dir;
  const std::string out = MakeFixture(dir);
  fs::remove_all(out + "/runs");
  ReportOptions options;
  options.include_run_pages = false;
  const Result<std::string> html = RenderReportHtml(FixtureResults(), out, options);
  ASSERT_TRUE(html.ok()) << html.error().message;
  EXPECT_NE(html->find("Per-run pages are off (ReportOptions::include_run_pages)."),
            std::string::npos);
  EXPECT_EQ(html->find("<details"), std::string::npos);
}

TEST(ReportHtml, ImageDataUriDownscalesWideImages) {
  TempDir dir;
  ASSERT_TRUE(cv::imwrite(dir.File("wide.png"), TestImage(1200, 300)));
  const Result<std::string> uri = ImageJpegDataUri(dir.File("wide.png"), 600, 85);
  ASSERT_TRUE(uri.ok()) << uri.error().message;
  const std::vector<cv::Mat> images = EmbeddedJpegs("\"" + *uri + "\"");
  ASSERT_EQ(images.size(), 1u);
  EXPECT_EQ(images[0].size(), cv::Size(600, 150));
  ASSERT_TRUE(WriteFileAtomic(dir.File("text.png"), "not an image").ok());
  EXPECT_EQ(ImageJpegDataUri(dir.File("text.png"), 600, 85).error().message,
            dir.File("text.png") + ": not a readable image");
}

TEST(ReportHtml, EscapeAndBase64) {
  EXPECT_EQ(HtmlEscape("a<b>&\"c\"'d'"), "a&lt;b&gt;&amp;&quot;c&quot;&#39;d&#39;");
  EXPECT_EQ(Base64Encode(""), "");
  EXPECT_EQ(Base64Encode("M"), "TQ==");
  EXPECT_EQ(Base64Encode("Ma"), "TWE=");
  EXPECT_EQ(Base64Encode("Man"), "TWFu");
  EXPECT_EQ(Base64Encode(std::string("\xff\x00\x10", 3)), "/wAQ");
}

// -------------------------------------------------------------------- errors

TEST(ReportErrors, MissingResultsJson) {
  TempDir dir;
  std::ostringstream log;
  const Status status = WriteReports(dir.File("out"), ReportOptions(), log);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message,
            dir.File("out") + "/results.json: no such file (run `monofrontier suite` first)");
  EXPECT_EQ(log.str(), "");
}

TEST(ReportErrors, MalformedField) {
  TempDir dir;
  const std::string out = MakeFixture(dir);
  json results = FixtureResults();
  results["methods"][0]["cells"][2]["fp"] = "2";
  ASSERT_TRUE(WriteFileAtomic(out + "/results.json", results.dump(1)).ok());
  std::ostringstream log;
  const Status status = WriteReports(out, ReportOptions(), log);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message,
            out + "/results.json: methods[0].cells[2].fp: expected an integer, got \"2\"");
  EXPECT_FALSE(fs::exists(out + "/table.md"));
  EXPECT_FALSE(fs::exists(out + "/report.html"));

  EXPECT_EQ(RenderTableMarkdown(results).error().message,
            "methods[0].cells[2].fp: expected an integer, got \"2\"");
  results = FixtureResults();
  results["methods"][1]["cells"][0].erase("tracks_neg");
  EXPECT_EQ(RenderTableMarkdown(results).error().message,
            "methods[1].cells[0].tracks_neg: missing (required)");
  results = FixtureResults();
  results["methods"][0]["cells"][0]["fp"] = 141;
  EXPECT_EQ(RenderTableMarkdown(results).error().message,
            "methods[0].cells[0].fp: must be <= tracks_neg = 140, got 141");
  results = FixtureResults();
  results["methods"][0]["totals"]["fn"] = 1.5;
  EXPECT_EQ(RenderTableMarkdown(results).error().message,
            "methods[0].totals.fn: expected an integer, got 1.5");
  results = FixtureResults();
  results["methods"][2]["cells"] = json::object();
  EXPECT_EQ(RenderTableMarkdown(results).error().message, "methods[2].cells: expected an array");
  EXPECT_EQ(RenderTableMarkdown(json::array()).error().message, "expected a JSON object");
}

TEST(ReportErrors, NotJson) {
  TempDir dir;
  const std::string out = dir.File("out");
  ASSERT_TRUE(WriteFileAtomic(out + "/results.json", "{\"suite\": \"ci\",\n").ok());
  std::ostringstream log;
  const Status status = WriteReports(out, ReportOptions(), log);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message,
            out + "/results.json: parse error at line 2, column 1: syntax error while parsing "
                  "object key - unexpected end of input; expected string literal");
}

TEST(ReportErrors, MissingRunJson) {
  TempDir dir;
  const std::string out = MakeFixture(dir);
  fs::remove(out + "/" + kDoorRun + "/run.json");
  std::ostringstream log;
  const Status status = WriteReports(out, ReportOptions(), log);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message, out + "/" + kDoorRun + "/run.json: no such file (listed as runs[1] in " +
                                        out + "/results.json)");
}

TEST(ReportErrors, MalformedRunJson) {
  TempDir dir;
  const std::string out = MakeFixture(dir);
  const std::string path = out + "/" + kCorridorRun + "/run.json";
  json run = json::parse(Slurp(path));
  run["methods"][0]["tracks"][1]["truth"] = "yes";
  ASSERT_TRUE(WriteFileAtomic(path, run.dump()).ok());
  EXPECT_EQ(RenderReportHtml(FixtureResults(), out, ReportOptions()).error().message,
            path + ": methods[0].tracks[1].truth: expected true or false");
  run = json::parse(Slurp(path));
  run["methods"][0]["tracks"][0]["p_filtered"].erase(0);
  ASSERT_TRUE(WriteFileAtomic(path, run.dump()).ok());
  EXPECT_EQ(RenderReportHtml(FixtureResults(), out, ReportOptions()).error().message,
            path + ": methods[0].tracks[0].p_filtered: 9 values but frames has 10");
}

TEST(ReportErrors, OptionsCheck) {
  ReportOptions options;
  EXPECT_TRUE(options.Check().ok());
  options.max_runs_with_images = -1;
  EXPECT_EQ(options.Check().error().message,
            "ReportOptions.max_runs_with_images: must be >= 0, got -1");
  options = ReportOptions();
  options.jpeg_quality = 0;
  EXPECT_EQ(options.Check().error().message, "ReportOptions.jpeg_quality: must be in [1, 100], got 0");
  options = ReportOptions();
  options.max_image_width_px = 0;
  EXPECT_EQ(options.Check().error().message, "ReportOptions.max_image_width_px: must be > 0, got 0");
  std::ostringstream log;
  EXPECT_EQ(WriteReports("/nonexistent", options, log).error().message,
            "ReportOptions.max_image_width_px: must be > 0, got 0");
}

// ---------------------------------------------------------------- degenerate

TEST(ReportDegenerate, NoRunsNoCells) {
  TempDir dir;
  const std::string out = dir.File("out");
  const json results = {{"suite", "empty"},
                        {"version", "0.1.0"},
                        {"runs", json::array()},
                        {"methods", {{{"name", "crf"}, {"mode", "filtering"}, {"cells", json::array()}}}}};
  ASSERT_TRUE(WriteFileAtomic(out + "/results.json", results.dump()).ok());
  std::ostringstream log;
  const Status status = WriteReports(out, ReportOptions(), log);
  ASSERT_TRUE(status.ok()) << status.error().message;
  const std::string md = Slurp(out + "/table.md");
  EXPECT_EQ(md,
            "# MonoFrontier results: empty\n\n- version: 0.1.0\n- model: –\n- runs: 0\n- timing: "
            "–\n\nPer track (DESIGN §5): FP % = false positives / non-frontier tracks, FN % = false "
            "negatives / frontier tracks, decided at the track's last frame.\n\n**No runs:** "
            "results.json lists no runs.\n\nNo scored cells.\n");
  const std::string html = Slurp(out + "/report.html");
  EXPECT_NE(html.find("<p><b>No runs:</b> results.json lists no runs.</p>"), std::string::npos);
  EXPECT_NE(html.find("<p>No runs: results.json lists no runs.</p>"), std::string::npos);
  EXPECT_EQ(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("</html>"), std::string::npos);

  std::ostringstream text;
  PrintTables(results, text);
  EXPECT_EQ(text.str(), "MonoFrontier results: empty (version 0.1.0, model –, 0 runs)\ntiming: –\nno runs\n");
}

TEST(ReportDegenerate, EmptyObjectAndZeroDenominators) {
  EXPECT_EQ(*RenderTableMarkdown(json::object()),
            "# MonoFrontier results\n\n- version: –\n- model: –\n- runs: 0\n- timing: –\n\nPer "
            "track (DESIGN §5): FP % = false positives / non-frontier tracks, FN % = false negatives "
            "/ frontier tracks, decided at the track's last frame.\n\n**No runs:** results.json "
            "lists no runs.\n\nNo scored cells.\n");
  const Proportion none = WilsonProportion(0, 0);
  EXPECT_EQ(none.ci_low, 0.0);
  EXPECT_EQ(none.ci_high, 0.0);
  const Proportion all = WilsonProportion(5, 5);
  EXPECT_NEAR(all.ci_low, 0.5655, 1e-4);  // Wilson: 5/5 -> [56.6 %, 100 %]
  EXPECT_EQ(all.ci_high, 1.0);
}

}  // namespace
}  // namespace monofrontier::report
