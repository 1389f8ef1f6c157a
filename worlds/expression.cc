#include "worlds/expression.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <vector>

namespace monofrontier::worlds {
namespace {

bool IsNameStart(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool IsNameChar(char c) { return IsNameStart(c) || (c >= '0' && c <= '9'); }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// Printable form of one character for messages.
std::string Quote(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (u >= 0x20 && u < 0x7f) return std::string("'") + c + "'";
  char buffer[16];
  std::snprintf(buffer, sizeof(buffer), "byte 0x%02X", u);
  return buffer;
}

// Recursive-descent parser that evaluates while it parses. Every Parse*
// function returns false with error_ set on failure.
class Parser {
 public:
  Parser(const std::string& text, const std::map<std::string, double>& variables)
      : text_(text), variables_(variables) {}

  Result<double> Run() {
    SkipSpace();
    if (pos_ == text_.size()) return Error{"empty expression"};
    double value = 0.0;
    if (!ParseExpression(&value)) return Error{error_};
    SkipSpace();
    if (pos_ != text_.size()) {
      return Error{"unexpected " + Quote(text_[pos_]) + " at column " + Column()};
    }
    return value;
  }

 private:
  std::string Column() const { return std::to_string(pos_ + 1); }
  bool Fail(std::string message) {
    error_ = std::move(message);
    return false;
  }
  void SkipSpace() {
    while (pos_ < text_.size() &&
           (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' ||
            text_[pos_] == '\r')) {
      ++pos_;
    }
  }
  bool Peek(char c) {
    SkipSpace();
    return pos_ < text_.size() && text_[pos_] == c;
  }

  // Depth guard around every recursive production.
  bool Enter() {
    if (++depth_ > kMaxExpressionDepth) {
      return Fail("expression nested too deeply at column " + Column() + " (limit " +
                  std::to_string(kMaxExpressionDepth) + ")");
    }
    return true;
  }

  bool ParseExpression(double* out) {
    if (!Enter()) return false;
    double value = 0.0;
    if (!ParseTerm(&value)) return false;
    while (Peek('+') || Peek('-')) {
      const char op = text_[pos_++];
      double rhs = 0.0;
      if (!ParseTerm(&rhs)) return false;
      value = op == '+' ? value + rhs : value - rhs;
    }
    --depth_;
    *out = value;
    return true;
  }

  bool ParseTerm(double* out) {
    double value = 0.0;
    if (!ParseUnary(&value)) return false;
    while (Peek('*') || Peek('/')) {
      const size_t op_pos = pos_;
      const char op = text_[pos_++];
      double rhs = 0.0;
      if (!ParseUnary(&rhs)) return false;
      if (op == '*') {
        value *= rhs;
      } else {
        if (rhs == 0.0) {
          return Fail("division by zero at column " + std::to_string(op_pos + 1));
        }
        value /= rhs;
      }
    }
    *out = value;
    return true;
  }

  bool ParseUnary(double* out) {
    if (Peek('-') || Peek('+')) {
      const char op = text_[pos_++];
      if (!Enter()) return false;
      double value = 0.0;
      if (!ParseUnary(&value)) return false;
      --depth_;
      *out = op == '-' ? -value : value;
      return true;
    }
    return ParsePrimary(out);
  }

  bool ParsePrimary(double* out) {
    SkipSpace();
    if (pos_ == text_.size()) {
      return Fail("expected a number, a parameter or '(' at column " + Column());
    }
    const char c = text_[pos_];
    if (c == '(') {
      ++pos_;
      if (!ParseExpression(out)) return false;
      if (!Peek(')')) return Fail("expected ')' at column " + Column());
      ++pos_;
      return true;
    }
    if (IsDigit(c) || (c == '.' && pos_ + 1 < text_.size() && IsDigit(text_[pos_ + 1]))) {
      return ParseNumber(out);
    }
    if (IsNameStart(c)) return ParseName(out);
    return Fail("expected a number, a parameter or '(' at column " + Column() + ", got " +
                Quote(c));
  }

  bool ParseNumber(double* out) {
    const size_t start = pos_;
    while (pos_ < text_.size() && IsDigit(text_[pos_])) ++pos_;
    if (pos_ < text_.size() && text_[pos_] == '.') {
      ++pos_;
      while (pos_ < text_.size() && IsDigit(text_[pos_])) ++pos_;
    }
    if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
      size_t p = pos_ + 1;
      if (p < text_.size() && (text_[p] == '+' || text_[p] == '-')) ++p;
      if (p < text_.size() && IsDigit(text_[p])) {
        while (p < text_.size() && IsDigit(text_[p])) ++p;
        pos_ = p;
      }
    }
    double value = 0.0;
    const char* begin = text_.data() + start;
    const char* end = text_.data() + pos_;
    const auto [ptr, ec] = std::from_chars(begin, end, value);
    if (ec == std::errc::result_out_of_range) {
      pos_ = start;
      return Fail("number out of range at column " + Column());
    }
    if (ec != std::errc() || ptr != end) {
      pos_ = start;
      return Fail("malformed number at column " + Column());
    }
    *out = value;
    return true;
  }

  bool ParseName(double* out) {
    const size_t start = pos_;
    while (pos_ < text_.size() && IsNameChar(text_[pos_])) ++pos_;
    const std::string name = text_.substr(start, pos_ - start);
    if (Peek('(')) return ParseCall(name, start, out);
    const auto it = variables_.find(name);
    if (it == variables_.end()) {
      std::vector<std::string> names;
      for (const auto& [key, unused] : variables_) names.push_back(key);
      const std::string suggestion = DidYouMean(name, names);
      return Fail("unknown parameter '" + name + "'" +
                  (suggestion.empty() ? "" : " (did you mean '" + suggestion + "'?)"));
    }
    *out = it->second;
    return true;
  }

  bool ParseCall(const std::string& name, size_t start, double* out) {
    const std::string column = std::to_string(start + 1);
    static const std::vector<std::string> kFunctions = {"min", "max", "abs"};
    if (std::find(kFunctions.begin(), kFunctions.end(), name) == kFunctions.end()) {
      const std::string suggestion = DidYouMean(name, kFunctions);
      return Fail("unknown function '" + name + "' at column " + column +
                  (suggestion.empty() ? " (available: min, max, abs)"
                                      : " (did you mean '" + suggestion + "'?)"));
    }
    ++pos_;  // '('
    if (!Enter()) return false;
    std::vector<double> args;
    if (Peek(')')) {
      ++pos_;
    } else {
      while (true) {
        double value = 0.0;
        if (!ParseExpression(&value)) return false;
        args.push_back(value);
        if (Peek(',')) {
          ++pos_;
          continue;
        }
        if (Peek(')')) {
          ++pos_;
          break;
        }
        return Fail("expected ',' or ')' at column " + Column());
      }
    }
    --depth_;
    const size_t expected = name == "abs" ? 1 : 2;
    if (args.size() != expected) {
      return Fail("function '" + name + "' takes " + std::to_string(expected) +
                  (expected == 1 ? " argument" : " arguments") + ", got " +
                  std::to_string(args.size()) + " at column " + column);
    }
    if (name == "abs") {
      *out = std::abs(args[0]);
    } else if (name == "min") {
      *out = std::min(args[0], args[1]);
    } else {
      *out = std::max(args[0], args[1]);
    }
    return true;
  }

  const std::string& text_;
  const std::map<std::string, double>& variables_;
  size_t pos_ = 0;
  // The whole expression is level 0, so 64 nested parentheses (levels 1..64)
  // are within kMaxExpressionDepth, as the format reference says.
  int depth_ = -1;
  std::string error_;
};

}  // namespace

Result<double> EvaluateExpression(const std::string& text,
                                  const std::map<std::string, double>& variables) {
  if (text.size() > kMaxExpressionLength) {
    return Error{"expression longer than " + std::to_string(kMaxExpressionLength) +
                 " characters"};
  }
  return Parser(text, variables).Run();
}

bool IsIdentifier(const std::string& text) {
  if (text.empty() || !IsNameStart(text[0])) return false;
  return std::all_of(text.begin(), text.end(), IsNameChar);
}

}  // namespace monofrontier::worlds
