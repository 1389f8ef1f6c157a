#include "core/text.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

namespace monofrontier {

int EditDistance(const std::string& a, const std::string& b) {
  std::vector<int> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    int diagonal = row[0];
    row[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const int above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates) {
  if (word.empty() || word.size() > 256) return "";
  std::string best;
  int best_distance = 3;
  for (const std::string& candidate : candidates) {
    if (candidate == word || candidate.size() > 256) continue;
    const int distance = EditDistance(word, candidate);
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
  }
  if (!best.empty()) return best;
  for (const std::string& candidate : candidates) {
    if (candidate == word) continue;
    const bool word_is_prefix = candidate.compare(0, word.size(), word) == 0;
    const bool candidate_is_prefix = word.compare(0, candidate.size(), candidate) == 0;
    if ((word_is_prefix && word.size() >= 2) || (candidate_is_prefix && candidate.size() >= 2)) {
      return candidate;
    }
  }
  return "";
}

bool ParseDecimal(const std::string& text, double* out) {
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  if (begin == end || !(std::isdigit(static_cast<unsigned char>(*begin)) || *begin == '.' ||
                        *begin == '-')) {
    return false;
  }
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, value, std::chars_format::general);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return false;
  *out = value;
  return true;
}

int JsonNestingDepth(const std::string& text, int limit) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > limit) return limit + 1;
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
    }
  }
  return deepest;
}

Result<std::pair<std::string, std::string>> SplitNameValue(const std::string& text,
                                                           const std::string& flag,
                                                           const std::string& form) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
    return Error{flag + ": expected " + form + ", got \"" + text + "\""};
  }
  return std::make_pair(text.substr(0, eq), text.substr(eq + 1));
}

Status CheckJsonDepth(const std::string& text, const std::string& where) {
  if (JsonNestingDepth(text) <= kMaxJsonDepth) return Status::Ok();
  return Error{where + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels"};
}

}  // namespace monofrontier
