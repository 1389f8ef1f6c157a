#include "core/status.h"

#include <cmath>
#include <sstream>

namespace monofrontier {
namespace {

std::string WithUnit(std::string text, const std::string& unit) {
  return unit.empty() ? text : text + " " + unit;
}

}  // namespace

std::string FormatOptionValue(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

std::string FormatOptionValue(long long value) { return std::to_string(value); }

Error OptionCheck::MakeError(const std::string& prefix, const std::string& field,
                             const std::string& requirement, const std::string& got) {
  const std::string path = prefix.empty() ? field : prefix + "." + field;
  return Error{path + ": must be " + requirement + ", got " + got};
}

void OptionCheck::Fail(const std::string& field, const std::string& requirement,
                       const std::string& got) {
  if (!error_) error_ = MakeError(prefix_, field, requirement, got);
}

OptionCheck& OptionCheck::Gt(const std::string& field, double value, double bound,
                             const std::string& unit) {
  return That(value > bound, field, WithUnit("> " + FormatOptionValue(bound), unit), value);
}

OptionCheck& OptionCheck::Ge(const std::string& field, double value, double bound,
                             const std::string& unit) {
  return That(value >= bound, field, WithUnit(">= " + FormatOptionValue(bound), unit), value);
}

OptionCheck& OptionCheck::AtLeast(const std::string& field, long long value, long long bound,
                                  const std::string& unit) {
  return That(value >= bound, field, WithUnit(">= " + FormatOptionValue(bound), unit), value);
}

OptionCheck& OptionCheck::In(const std::string& field, double value, double lo, double hi,
                             Interval interval, const std::string& unit) {
  const bool lo_closed = interval == kClosedOpen || interval == kClosed;
  const bool hi_closed = interval == kOpenClosed || interval == kClosed;
  const bool ok = (lo_closed ? value >= lo : value > lo) && (hi_closed ? value <= hi : value < hi);
  const std::string range = std::string(lo_closed ? "[" : "(") + FormatOptionValue(lo) + ", " +
                            FormatOptionValue(hi) + (hi_closed ? "]" : ")");
  return That(ok, field, WithUnit("in " + range, unit), value);
}

OptionCheck& OptionCheck::InRange(const std::string& field, long long value, long long lo,
                                  long long hi, const std::string& unit) {
  return That(value >= lo && value <= hi, field,
              WithUnit("in " + FormatOptionValue(lo) + ".." + FormatOptionValue(hi), unit), value);
}

OptionCheck& OptionCheck::Finite(const std::string& field, double value) {
  return That(std::isfinite(value), field, "finite", value);
}

}  // namespace monofrontier
