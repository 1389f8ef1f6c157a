#pragma once

// Arithmetic expressions over named parameters, used by world files for any
// numeric field (worlds/README.md "Expressions").
//
// Grammar (whitespace between tokens is ignored):
//   expression := term (('+' | '-') term)*
//   term       := unary (('*' | '/') unary)*
//   unary      := ('-' | '+') unary | primary
//   primary    := number | name | name '(' expression (',' expression)* ')'
//               | '(' expression ')'
//   number     := digits ['.' digits] [('e' | 'E') ['+' | '-'] digits]
//                 (also '.5' and '5.')
//   name       := [A-Za-z_][A-Za-z0-9_]*
// Functions: min(a, b), max(a, b), abs(x). A name not followed by '(' is a
// variable. Nesting deeper than kMaxExpressionDepth is an error, so no input
// can overflow the stack.

#include <map>
#include <string>
#include <vector>

#include "core/status.h"
#include "core/text.h"

namespace monofrontier::worlds {

// Maximum nesting of parentheses, unary operators and calls.
constexpr int kMaxExpressionDepth = 64;
// Longest expression text accepted, in characters.
constexpr size_t kMaxExpressionLength = 4096;

// Evaluates `text`. Errors are short and name the 1-based column inside
// `text`, e.g. "expected ')' at column 7", "division by zero at column 5",
// "unknown parameter 'corridr_width' (did you mean 'corridor_width'?)".
// The result may be inf only through overflow (e.g. 1e308 * 10); callers
// check finiteness.
Result<double> EvaluateExpression(const std::string& text,
                                  const std::map<std::string, double>& variables);

// True if `text` is a valid name for a variable: [A-Za-z_][A-Za-z0-9_]*.
bool IsIdentifier(const std::string& text);

// Edit distance and did-you-mean hints (core/text.h).
using ::monofrontier::DidYouMean;
using ::monofrontier::EditDistance;

}  // namespace monofrontier::worlds
