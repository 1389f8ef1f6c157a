#include "worlds/expression.h"

#include <string>

#include <gtest/gtest.h>

namespace monofrontier::worlds {
namespace {

const std::map<std::string, double> kVariables = {
    {"corridor_width", 2.0}, {"door_angle_deg", 90.0}, {"w", 0.5}};

double Eval(const std::string& text) {
  Result<double> result = EvaluateExpression(text, kVariables);
  EXPECT_TRUE(result.ok()) << text << ": " << result.error().message;
  return result.ok() ? *result : 0.0;
}

std::string EvalError(const std::string& text) {
  Result<double> result = EvaluateExpression(text, kVariables);
  EXPECT_FALSE(result.ok()) << text << " evaluated to " << *result;
  return result.ok() ? "" : result.error().message;
}

TEST(Expression, Numbers) {
  EXPECT_DOUBLE_EQ(Eval("3"), 3.0);
  EXPECT_DOUBLE_EQ(Eval("2.5"), 2.5);
  EXPECT_DOUBLE_EQ(Eval(".5"), 0.5);
  EXPECT_DOUBLE_EQ(Eval("5."), 5.0);
  EXPECT_DOUBLE_EQ(Eval("1e3"), 1000.0);
  EXPECT_DOUBLE_EQ(Eval("2.5E-1"), 0.25);
  EXPECT_DOUBLE_EQ(Eval("  7  "), 7.0);
}

TEST(Expression, PrecedenceAndAssociativity) {
  EXPECT_DOUBLE_EQ(Eval("1 + 2 * 3"), 7.0);
  EXPECT_DOUBLE_EQ(Eval("(1 + 2) * 3"), 9.0);
  EXPECT_DOUBLE_EQ(Eval("10 - 4 - 3"), 3.0);
  EXPECT_DOUBLE_EQ(Eval("8 / 4 / 2"), 1.0);
  EXPECT_DOUBLE_EQ(Eval("-2 * 3"), -6.0);
  EXPECT_DOUBLE_EQ(Eval("2 * -3"), -6.0);
  EXPECT_DOUBLE_EQ(Eval("--2"), 2.0);
  EXPECT_DOUBLE_EQ(Eval("+2 - -2"), 4.0);
  EXPECT_DOUBLE_EQ(Eval("2-1"), 1.0);
}

TEST(Expression, VariablesAndFunctions) {
  EXPECT_DOUBLE_EQ(Eval("corridor_width"), 2.0);
  EXPECT_DOUBLE_EQ(Eval("corridor_width / 2 + w"), 1.5);
  EXPECT_DOUBLE_EQ(Eval("-corridor_width"), -2.0);
  EXPECT_DOUBLE_EQ(Eval("min(corridor_width, 1.5)"), 1.5);
  EXPECT_DOUBLE_EQ(Eval("max(1, 2)"), 2.0);
  EXPECT_DOUBLE_EQ(Eval("abs(-3.5)"), 3.5);
  EXPECT_DOUBLE_EQ(Eval("max(min(1, 2), abs(-0.5)) * 2"), 2.0);
  EXPECT_DOUBLE_EQ(Eval("min ( 4 , 3 )"), 3.0);
}

TEST(Expression, NestingUpToTheLimitIsFine) {
  const int depth = kMaxExpressionDepth - 2;
  EXPECT_DOUBLE_EQ(Eval(std::string(depth, '(') + "1" + std::string(depth, ')')), 1.0);
}

TEST(Expression, ErrorMessages) {
  EXPECT_EQ(EvalError("corridr_width"),
            "unknown parameter 'corridr_width' (did you mean 'corridor_width'?)");
  EXPECT_EQ(EvalError("zzz + 1"), "unknown parameter 'zzz'");
  EXPECT_EQ(EvalError("(1 + 2"), "expected ')' at column 7");
  EXPECT_EQ(EvalError("min(1, 2"), "expected ',' or ')' at column 9");
  EXPECT_EQ(EvalError("2 +"), "expected a number, a parameter or '(' at column 4");
  EXPECT_EQ(EvalError("2 + * 3"), "expected a number, a parameter or '(' at column 5, got '*'");
  EXPECT_EQ(EvalError("2 3"), "unexpected '3' at column 3");
  EXPECT_EQ(EvalError("1 + 2)"), "unexpected ')' at column 6");
  EXPECT_EQ(EvalError("1.2.3"), "unexpected '.' at column 4");
  EXPECT_EQ(EvalError("4 / (w - 0.5)"), "division by zero at column 3");
  EXPECT_EQ(EvalError("sqrt(4)"), "unknown function 'sqrt' at column 1 (available: min, max, abs)");
  EXPECT_EQ(EvalError("mx(1, 2)"), "unknown function 'mx' at column 1 (did you mean 'max'?)");
  EXPECT_EQ(EvalError("1 + min(1)"), "function 'min' takes 2 arguments, got 1 at column 5");
  EXPECT_EQ(EvalError("abs(1, 2)"), "function 'abs' takes 1 argument, got 2 at column 1");
  EXPECT_EQ(EvalError("abs()"), "function 'abs' takes 1 argument, got 0 at column 1");
  EXPECT_EQ(EvalError("1e999"), "number out of range at column 1");
  EXPECT_EQ(EvalError("2 # 3"), "unexpected '#' at column 3");
  EXPECT_EQ(EvalError("1 + \x01"), "expected a number, a parameter or '(' at column 5, got byte 0x01");
}

TEST(Expression, EmptyIsAnError) {
  EXPECT_EQ(EvalError(""), "empty expression");
  EXPECT_EQ(EvalError("   "), "empty expression");
}

TEST(Expression, DeepNestingIsAnErrorNotACrash) {
  const std::string message = "expression nested too deeply at column " +
                              std::to_string(kMaxExpressionDepth + 2) + " (limit " +
                              std::to_string(kMaxExpressionDepth) + ")";
  EXPECT_EQ(EvalError(std::string(1000, '(') + "1" + std::string(1000, ')')), message);
  // Unary chains and calls count too.
  EXPECT_EQ(EvalError(std::string(4000, '-') + "1").rfind("expression nested too deeply", 0), 0u);
  std::string calls;
  for (int i = 0; i < 500; ++i) calls += "abs(";
  calls += "1" + std::string(500, ')');
  EXPECT_EQ(EvalError(calls).rfind("expression nested too deeply", 0), 0u);
}

TEST(Expression, TooLongIsAnError) {
  std::string text = "1";
  while (text.size() <= kMaxExpressionLength) text += "+1";
  EXPECT_EQ(EvalError(text), "expression longer than 4096 characters");
}

TEST(ExpressionDidYouMean, PicksClosestOrPrefix) {
  const std::vector<std::string> keys = {"width", "height", "wall", "offset"};
  EXPECT_EQ(DidYouMean("widht", keys), "width");
  EXPECT_EQ(DidYouMean("wal", keys), "wall");
  EXPECT_EQ(DidYouMean("heig", keys), "height");    // prefix, distance 2
  EXPECT_EQ(DidYouMean("offs", keys), "offset");    // prefix, distance 2
  EXPECT_EQ(DidYouMean("colour", keys), "");
  EXPECT_EQ(DidYouMean("", keys), "");
  EXPECT_EQ(DidYouMean("width", keys), "");  // exact match is not a suggestion
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3);
  EXPECT_EQ(EditDistance("", "abc"), 3);
}

TEST(ExpressionIsIdentifier, Rules) {
  EXPECT_TRUE(IsIdentifier("corridor_width"));
  EXPECT_TRUE(IsIdentifier("_x1"));
  EXPECT_FALSE(IsIdentifier("1x"));
  EXPECT_FALSE(IsIdentifier("a-b"));
  EXPECT_FALSE(IsIdentifier(""));
}

}  // namespace
}  // namespace monofrontier::worlds
