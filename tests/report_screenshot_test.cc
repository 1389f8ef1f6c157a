// report.html as a browser draws it: headless Chromium takes a screenshot of
// the fixture report and the picture must show the tables (text) and the
// plots (the first series colour). No GL: Chromium runs with --disable-gpu.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/files.h"
#include "report/report.h"
#include "tests/test_util.h"

namespace monofrontier::report {
namespace {

namespace fs = std::filesystem;
using testing::SourcePath;
using testing::TempDir;

constexpr char kChromium[] = "/usr/bin/chromium";

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Pixels within `tolerance` (per channel) of the BGR colour.
int CountColour(const cv::Mat& image, const cv::Vec3b& bgr, int tolerance) {
  int count = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - bgr[0]) <= tolerance && std::abs(p[1] - bgr[1]) <= tolerance &&
          std::abs(p[2] - bgr[2]) <= tolerance) {
        ++count;
      }
    }
  }
  return count;
}

TEST(ReportScreenshot, ChromiumShowsTablesAndPlots) {
  if (!fs::exists(kChromium)) {
    const std::string message = std::string(kChromium) +
                                " is missing: run `make deps` (it installs the Debian package "
                                "chromium) to take the report screenshot";
    if (std::getenv("MONOFRONTIER_REQUIRE_CHROMIUM") != nullptr) FAIL() << message;
    GTEST_SKIP() << message;
  }
  TempDir dir;
  const std::string out = dir.File("out");
  // Run files without their images: the page notes them missing inside the
  // closed per-run sections, which the screenshot does not show anyway.
  fs::copy(SourcePath("tests/data/report/out"), out, fs::copy_options::recursive);
  // Only the first method, so that its plots come within the 1600 px window.
  nlohmann::json results = nlohmann::json::parse(Slurp(out + "/results.json"));
  results["methods"] = nlohmann::json::array({results["methods"][0]});
  ASSERT_TRUE(WriteFileAtomic(out + "/results.json", results.dump(1)).ok());
  std::ostringstream log;
  const Status status = WriteReports(out, ReportOptions(), log);
  ASSERT_TRUE(status.ok()) << status.error().message;

  const std::string shot = dir.File("shot.png");
  const std::string chromium_log = dir.File("chromium.log");
  const std::string command =
      std::string("timeout 60 ") + kChromium +
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
      " --disable-background-networking --disable-component-update --disable-sync"
      " --hide-scrollbars --user-data-dir='" + dir.File("profile") +
      "' --window-size=1200,1600 --screenshot='" + shot + "' 'file://" + out +
      "/report.html' >'" + chromium_log + "' 2>&1";
  const int rc = std::system(command.c_str());
  const std::string chromium_output = Slurp(chromium_log);
  ASSERT_EQ(rc, 0) << command << "\n" << chromium_output;

  const cv::Mat image = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << "no screenshot at " << shot << "\n" << chromium_output;
  ASSERT_EQ(image.size(), cv::Size(1200, 1600));

  // The header and the first tables fill the top 800 px with text: many dark
  // pixels (a blank or error page has none or a few hundred).
  cv::Mat grey;
  cv::cvtColor(image(cv::Rect(0, 0, 1200, 800)), grey, cv::COLOR_BGR2GRAY);
  const int dark = cv::countNonZero(grey < 100);
  EXPECT_GT(dark, 8000) << "dark pixels in the top half";
  // Zebra-striped rows (#f3f6fa) and table headers (#e4e9f1).
  EXPECT_GT(CountColour(image, cv::Vec3b(0xfa, 0xf6, 0xf3), 1), 5000);
  EXPECT_GT(CountColour(image, cv::Vec3b(0xf1, 0xe9, 0xe4), 1), 5000);
  // The plots' first series, #1f77b4 (markers and lines; antialiased edges
  // differ, the cores do not).
  EXPECT_GT(CountColour(image, cv::Vec3b(0xb4, 0x77, 0x1f), 12), 200);
}

}  // namespace
}  // namespace monofrontier::report
