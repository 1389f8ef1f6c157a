// The method registry (scoring/methods.h): every method is built by the
// harness, documented in harness/README.md, and scored the way its kind says.
#include "scoring/methods.h"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "harness/method_runner.h"
#include "scoring/run_score.h"
#include "tests/test_util.h"

namespace monofrontier::scoring {
namespace {

TEST(Methods, NamesAreUniqueAndShippedIsFirst) {
  std::set<std::string> names;
  for (const MethodInfo& m : Methods()) {
    EXPECT_TRUE(names.insert(m.name).second) << m.name;
    EXPECT_NE(std::string(m.description), "") << m.name;
  }
  ASSERT_FALSE(Methods().empty());
  EXPECT_EQ(std::string(Methods().front().name), kShippedMethod);
  EXPECT_EQ(FindMethod(kShippedMethod)->kind, MethodKind::kTrack);
  EXPECT_EQ(FindMethod("ptam"), nullptr);
}

TEST(Methods, EveryMethodIsBuiltByTheHarness) {
  std::vector<std::string> registry;
  for (const MethodInfo& m : Methods()) registry.push_back(m.name);
  std::sort(registry.begin(), registry.end());
  EXPECT_EQ(harness::BuiltMethods(), registry);
}

TEST(Methods, KindDecidesHowARecordIsScored) {
  MethodRecord record;
  for (const MethodInfo& m : Methods()) {
    record.name = m.name;
    EXPECT_EQ(record.edge_method(), m.kind == MethodKind::kMap) << m.name;
    EXPECT_EQ(m.tracks(), m.kind != MethodKind::kMap) << m.name;
  }
  EXPECT_TRUE(FindMethod("sparse_map") && IsMapMethod("sparse_map"));
  EXPECT_FALSE(IsMapMethod("no_such_method"));
  EXPECT_EQ(FindMethod("random_labels")->kind, MethodKind::kSanity);
  EXPECT_EQ(MethodNameList().substr(0, 18), "crf, crf_deepflow,");
}

TEST(Methods, HarnessReadmeListsEveryMethod) {
  std::ifstream in(testing::SourcePath("harness/README.md"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t begin = text.find("## Methods");
  ASSERT_NE(begin, std::string::npos);
  const std::string section = text.substr(begin, text.find("\n## ", begin + 1) - begin);
  for (const MethodInfo& m : Methods()) {
    EXPECT_NE(section.find("`" + std::string(m.name) + "`"), std::string::npos) << m.name;
  }
}

}  // namespace
}  // namespace monofrontier::scoring
