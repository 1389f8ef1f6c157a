// detector/ must run on real footage: it may not include OpenGL, the
// renderer, the oracle, scenarios or worlds (DESIGN §1).
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace monofrontier {
namespace {

TEST(Architecture, DetectorIncludesNoSimulationCode) {
  const char* forbidden[] = {"\"renderer/", "\"oracle/", "\"scenarios/", "\"worlds/",
                             "\"tools/",    "<GL/",      "<EGL/",        "\"dataset/"};
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(testing::SourcePath("detector"))) {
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
  EXPECT_GT(files, 10);
}

}  // namespace
}  // namespace monofrontier
