#pragma once

// Hints for misspelt names in messages ("did you mean 'width'?"), and the
// small text parsers that flags and files share.

#include <string>
#include <utility>
#include <vector>

#include "core/status.h"

namespace monofrontier {

// Levenshtein edit distance (insert, delete, substitute; cost 1 each).
int EditDistance(const std::string& a, const std::string& b);

// The candidate `word` was most likely meant as: the one with the smallest
// edit distance if that is <= 2, else the first candidate that `word` is a
// prefix of (or that is a prefix of `word`), else "". Ties go to the earlier
// candidate. `word` itself is never suggested.
std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates);

// Parses the whole of `text` as a finite decimal number ("-1.5", "2e-3",
// "+7"); false for anything else: hexadecimal ("0x10"), "inf", "nan",
// trailing characters ("1.5s"), an out-of-range value ("1e999").
bool ParseDecimal(const std::string& text, double* out);

// Splits a flag's "NAME=VALUE" at its first '=' (the value may hold more).
// Error when there is no '=' or either side is empty:
// `<flag>: expected <form>, got "<text>"`, e.g.
// `--external: expected NAME=COMMAND, got "mine"`.
Result<std::pair<std::string, std::string>> SplitNameValue(const std::string& text,
                                                           const std::string& flag,
                                                           const std::string& form);

// JSON nested deeper than this is refused before it is parsed (DESIGN §8.3):
// nlohmann-json copies and prints values recursively, so a line of 200 000
// '[' would overflow the stack.
constexpr int kMaxJsonDepth = 64;
// Deepest nesting of arrays and objects in JSON `text` ('[' and '{' outside
// strings), counted without parsing; stops at limit + 1.
int JsonNestingDepth(const std::string& text, int limit = kMaxJsonDepth);
// "<where>: JSON nested deeper than 64 levels" when `text` is, else Ok.
Status CheckJsonDepth(const std::string& text, const std::string& where);

}  // namespace monofrontier
