// detector/ and baseline/ must run on real footage: they may not include
// OpenGL, the renderer, the oracle, scenarios, worlds, the dataset layer or
// the tools (DESIGN §1.1; the baseline: DESIGN §5.6).
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace monofrontier {
namespace {

// Checks every #include of the .h/.cc files directly in `folder` against
// `forbidden` prefixes; returns how many files it read.
int ExpectNoForbiddenIncludes(const std::string& folder, const std::vector<const char*>& forbidden) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(testing::SourcePath(folder))) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".h" && ext != ".cc") continue;
    ++files;
    std::ifstream in(entry.path());
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (line.rfind("#include", 0) != 0) continue;
      for (const char* f : forbidden) {
        EXPECT_EQ(line.find(f), std::string::npos)
            << entry.path().string() << ":" << number << ": " << line;
      }
    }
  }
  return files;
}

TEST(Architecture, DetectorIncludesNoSimulationCode) {
  const int files = ExpectNoForbiddenIncludes(
      "detector", {"\"renderer/", "\"oracle/", "\"scenarios/", "\"worlds/", "\"tools/", "<GL/",
                   "<EGL/", "\"dataset/"});
  EXPECT_GT(files, 10);
}

TEST(Architecture, BaselineIncludesNoSimulationCode) {
  const int files = ExpectNoForbiddenIncludes(
      "baseline", {"\"renderer/", "\"oracle/", "\"scenarios/", "\"worlds/", "\"tools/",
                   "\"dataset/", "\"scoring/", "\"harness/", "\"report/", "<GL/", "<EGL/"});
  EXPECT_GE(files, 4);
}

TEST(Architecture, TrainingIncludesNoSimulationCode) {
  const int files = ExpectNoForbiddenIncludes(
      "training", {"\"renderer/", "\"oracle/", "\"scenarios/", "\"worlds/", "\"tools/",
                   "\"harness/", "\"report/", "<GL/", "<EGL/"});
  EXPECT_GE(files, 2);
}

TEST(Architecture, ReportIncludesNoHarnessOrGl) {
  const int files = ExpectNoForbiddenIncludes(
      "report", {"\"harness/", "\"renderer/", "\"tools/", "<GL/", "<EGL/"});
  EXPECT_GE(files, 8);
}

TEST(Architecture, BaselineLinksNoSimulationLibrary) {
  std::ifstream in(testing::SourcePath("baseline/CMakeLists.txt"));
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t link = file.find("target_link_libraries");
  ASSERT_NE(link, std::string::npos);
  const std::string text = file.substr(link, file.find(')', link) - link);
  for (const char* lib :
       {"monofrontier::renderer", "monofrontier::oracle", "monofrontier::scenarios",
        "monofrontier::worlds", "monofrontier::dataset", "monofrontier::commands", "OSMESA", "EGL",
        "OpenGL"}) {
    EXPECT_EQ(text.find(lib), std::string::npos) << lib;
  }
}

}  // namespace
}  // namespace monofrontier
