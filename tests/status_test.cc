#include "core/status.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

// Suite names start with "Status" so that one gtest filter (Status*) selects
// every test of core/status.h.

namespace monofrontier {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Message(const Status& status) { return status.ok() ? "ok" : status.error().message; }

TEST(StatusOptionCheck, PassingChecksAreOk) {
  const Status status = OptionCheck("flow")
                            .Gt("a", 1, 0)
                            .Ge("b", 0, 0)
                            .AtLeast("c", 3, 3)
                            .In("d", 1, 0, 1, OptionCheck::kOpenClosed)
                            .InRange("e", 64, 1, 64)
                            .Finite("f", -2.5)
                            .That(true, "g", "anything", 7);
  EXPECT_TRUE(status.ok());
}

TEST(StatusOptionCheck, ExactMessages) {
  EXPECT_EQ(Message(OptionCheck("flow").Gt("scale", 0, 0)), "flow.scale: must be > 0, got 0");
  EXPECT_EQ(Message(OptionCheck("tracker").Gt("max_match_px", -1.5, 0, "pixels")),
            "tracker.max_match_px: must be > 0 pixels, got -1.5");
  EXPECT_EQ(Message(OptionCheck("odometry").Ge("sigma", -0.001, 0)),
            "odometry.sigma: must be >= 0, got -0.001");
  EXPECT_EQ(Message(OptionCheck("x").AtLeast("count", 0, 1, "frames")),
            "x.count: must be >= 1 frames, got 0");
  EXPECT_EQ(Message(OptionCheck("x").In("p", 1, 0, 1, OptionCheck::kOpen)),
            "x.p: must be in (0, 1), got 1");
  EXPECT_EQ(Message(OptionCheck("x").In("p", 0, 0, 1, OptionCheck::kOpenClosed)),
            "x.p: must be in (0, 1], got 0");
  EXPECT_EQ(Message(OptionCheck("x").In("p", 1, 0, 1, OptionCheck::kClosedOpen)),
            "x.p: must be in [0, 1), got 1");
  EXPECT_EQ(Message(OptionCheck("x").In("angle", 91, -90, 90, OptionCheck::kClosed, "degrees")),
            "x.angle: must be in [-90, 90] degrees, got 91");
  EXPECT_EQ(Message(OptionCheck("x").InRange("jobs", 65, 1, 64)),
            "x.jobs: must be in 1..64, got 65");
  EXPECT_EQ(Message(OptionCheck("x").InRange("size", 2, 4, 256, "pixels")),
            "x.size: must be in 4..256 pixels, got 2");
  EXPECT_EQ(Message(OptionCheck("x").Finite("offset", kInf)), "x.offset: must be finite, got inf");
  EXPECT_EQ(Message(OptionCheck("x").That(false, "window", "an odd number >= 3", 8)),
            "x.window: must be an odd number >= 3, got 8");
  EXPECT_EQ(Message(OptionCheck("x").That(false, "name", "one of: a, b", std::string("'c'"))),
            "x.name: must be one of: a, b, got 'c'");
}

TEST(StatusOptionCheck, EmptyPrefixLeavesTheFieldAlone) {
  EXPECT_EQ(Message(OptionCheck("").Gt("--frames", 0, 0)), "--frames: must be > 0, got 0");
}

TEST(StatusOptionCheck, NanFailsEveryComparison) {
  EXPECT_EQ(Message(OptionCheck("x").Gt("a", kNaN, 0)), "x.a: must be > 0, got nan");
  EXPECT_EQ(Message(OptionCheck("x").Ge("a", kNaN, 0)), "x.a: must be >= 0, got nan");
  EXPECT_EQ(Message(OptionCheck("x").In("a", kNaN, 0, 1, OptionCheck::kClosed)),
            "x.a: must be in [0, 1], got nan");
  EXPECT_EQ(Message(OptionCheck("x").Finite("a", kNaN)), "x.a: must be finite, got nan");
}

TEST(StatusOptionCheck, FirstViolationWins) {
  const OptionCheck check = OptionCheck("x").Gt("a", 1, 0).Gt("b", -1, 0).Gt("c", -2, 0);
  EXPECT_FALSE(check.ok());
  EXPECT_EQ(Message(check), "x.b: must be > 0, got -1");
}

TEST(StatusOptionCheck, ValuesPrintAsTheStreamDoes) {
  EXPECT_EQ(FormatOptionValue(0.5), "0.5");
  EXPECT_EQ(FormatOptionValue(1e-5), "1e-05");
  EXPECT_EQ(FormatOptionValue(-kInf), "-inf");
  EXPECT_EQ(FormatOptionValue(123456789LL), "123456789");
  EXPECT_EQ(OptionCheck::MakeError("match", "min_overlap", "in (0, 1]", "0").message,
            "match.min_overlap: must be in (0, 1], got 0");
}

Result<int> Half(int x) {
  if (x % 2 != 0) return Error{"odd: " + std::to_string(x)};
  return x / 2;
}

Result<int> Quarter(int x) {
  MF_ASSIGN_OR_RETURN(const int half, Half(x));
  MF_ASSIGN_OR_RETURN(const int quarter, Half(half));
  return quarter;
}

Status QuarterInto(int x, int* out) {
  MF_ASSIGN_OR_RETURN(*out, Quarter(x));
  return Status::Ok();
}

Result<std::unique_ptr<int>> MakeBox(int x) {
  if (x < 0) return Error{"negative"};
  return std::make_unique<int>(x);
}

Result<int> Unbox(int x) {
  MF_ASSIGN_OR_RETURN(std::unique_ptr<int> box, MakeBox(x));  // move-only values move
  return *box;
}

TEST(StatusAssignOrReturn, AssignsOrPropagates) {
  ASSERT_TRUE(Quarter(8).ok());
  EXPECT_EQ(*Quarter(8), 2);
  EXPECT_EQ(Quarter(6).error().message, "odd: 3");
  EXPECT_EQ(Quarter(5).error().message, "odd: 5");
  int out = -1;
  EXPECT_TRUE(QuarterInto(12, &out).ok());
  EXPECT_EQ(out, 3);
  out = -1;
  EXPECT_EQ(QuarterInto(2, &out).error().message, "odd: 1");
  EXPECT_EQ(out, -1);
  EXPECT_EQ(*Unbox(4), 4);
  EXPECT_EQ(Unbox(-1).error().message, "negative");
}

}  // namespace
}  // namespace monofrontier
