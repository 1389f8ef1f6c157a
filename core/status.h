#pragma once

// Error policy of MonoFrontier (written down once, used everywhere):
//  - Programmer bugs (broken invariants inside the library) are caught by
//    MF_CHECK, which aborts with file:line and the failed condition.
//  - Bad user input (world files, flags, images) is never a crash: loaders
//    and entry points return Result<T> holding an Error whose message says
//    where (file:line:column and the field path) and what is expected.
//  - Likely misuse that still has a sensible meaning is a warning printed to
//    stderr with the "warning: " prefix.
//  - Options structs validate themselves in `Status Check() const` through
//    OptionCheck below, so that every option error reads the same:
//    "<prefix>.<field>: must be <requirement>, got <value>".

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

namespace monofrontier {

// A user-facing error. `message` is complete and printable as is, e.g.
// "worlds/door.yaml:12:5: doors[0].width: must be > 0, got -0.9".
struct Error {
  std::string message;
};

// Either a value or an Error. Cheap to move; copying copies the value.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}      // NOLINT: implicit on purpose
  Result(Error error) : data_(std::move(error)) {}  // NOLINT: implicit on purpose

  bool ok() const { return std::holds_alternative<T>(data_); }
  explicit operator bool() const { return ok(); }

  const T& value() const& { return std::get<T>(data_); }
  T& value() & { return std::get<T>(data_); }
  T&& value() && { return std::get<T>(std::move(data_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  const Error& error() const { return std::get<Error>(data_); }

 private:
  std::variant<T, Error> data_;
};

// Result for operations without a value.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}  // NOLINT: implicit on purpose
  static Status Ok() { return Status(); }

  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return *error_; }

 private:
  std::optional<Error> error_;
};

// A value for an option message: numbers as `std::ostream` prints them by
// default ("0.5", "1e-05", "nan", "-inf"), integers exactly.
std::string FormatOptionValue(double value);
std::string FormatOptionValue(long long value);
inline std::string FormatOptionValue(const std::string& value) { return value; }
inline std::string FormatOptionValue(const char* value) { return value; }

// The checks of one options struct, after COLMAP's CHECK_OPTION_* and Ceres'
// OPTION_GT. Every check records the first violation only, as
//   "<prefix>.<field>: must be <requirement>, got <value>"
// ("<field>: ..." for an empty prefix), and the result is status():
//
//   Status FlowOptions::Check() const {
//     return OptionCheck("flow")
//         .Ge("margin_px", margin_px, 0)
//         .In("scale", scale, 0, 1, OptionCheck::kOpenClosed)
//         .status();
//   }
//
// NaN fails every comparison. `unit` (e.g. "pixels") follows the bound:
// "must be > 0 pixels, got -1".
class OptionCheck {
 public:
  // Which ends of an interval belong to it: (lo, hi), (lo, hi], [lo, hi), [lo, hi].
  enum Interval { kOpen, kOpenClosed, kClosedOpen, kClosed };

  explicit OptionCheck(std::string prefix) : prefix_(std::move(prefix)) {}

  // The general form: fails with `requirement` when `ok` is false.
  template <typename T>
  OptionCheck& That(bool ok, const std::string& field, const std::string& requirement,
                    const T& got) {
    if (!ok) Fail(field, requirement, Format(got));
    return *this;
  }
  // "must be > <bound>[ unit]".
  OptionCheck& Gt(const std::string& field, double value, double bound,
                  const std::string& unit = "");
  // "must be >= <bound>[ unit]".
  OptionCheck& Ge(const std::string& field, double value, double bound,
                  const std::string& unit = "");
  // Integers: "must be >= <bound>[ unit]".
  OptionCheck& AtLeast(const std::string& field, long long value, long long bound,
                       const std::string& unit = "");
  // "must be in (lo, hi][ unit]" and the other three interval forms.
  OptionCheck& In(const std::string& field, double value, double lo, double hi, Interval interval,
                  const std::string& unit = "");
  // Integers: "must be in lo..hi[ unit]".
  OptionCheck& InRange(const std::string& field, long long value, long long lo, long long hi,
                       const std::string& unit = "");
  // "must be finite".
  OptionCheck& Finite(const std::string& field, double value);

  bool ok() const { return !error_.has_value(); }
  Status status() const { return error_ ? Status(*error_) : Status::Ok(); }
  operator Status() const { return status(); }  // NOLINT: implicit on purpose

  // The message of one violation, for checks that are not options fields.
  static Error MakeError(const std::string& prefix, const std::string& field,
                         const std::string& requirement, const std::string& got);

 private:
  template <typename T>
  static std::string Format(const T& got) {
    if constexpr (std::is_integral_v<T>) {
      return FormatOptionValue(static_cast<long long>(got));
    } else if constexpr (std::is_floating_point_v<T>) {
      return FormatOptionValue(static_cast<double>(got));
    } else {
      return FormatOptionValue(got);
    }
  }
  void Fail(const std::string& field, const std::string& requirement, const std::string& got);

  std::string prefix_;
  std::optional<Error> error_;
};

}  // namespace monofrontier

#define MF_CHECK(cond)                                                   \
  do {                                                                   \
    if (!(cond)) {                                                       \
      std::fprintf(stderr, "%s:%d: internal check failed: %s\n", __FILE__, \
                   __LINE__, #cond);                                     \
      std::abort();                                                      \
    }                                                                    \
  } while (0)

// Propagates a failed Status/Result from the current function.
#define MF_RETURN_IF_ERROR(expr)          \
  do {                                    \
    auto mf_status_ = (expr);             \
    if (!mf_status_.ok()) {               \
      return mf_status_.error();          \
    }                                     \
  } while (0)

#define MF_STATUS_CONCAT_INNER_(a, b) a##b
#define MF_STATUS_CONCAT_(a, b) MF_STATUS_CONCAT_INNER_(a, b)

// Evaluates `expr` (a Result<T>), returns its error from the current function
// if it failed, and otherwise moves the value into `lhs`, which may declare a
// variable:
//   MF_ASSIGN_OR_RETURN(const World world, LoadWorld(path));
//   MF_ASSIGN_OR_RETURN(image, ReadImage(file));
// Expands to more than one statement: do not use it as the body of an
// unbraced if or loop.
#define MF_ASSIGN_OR_RETURN(lhs, ...) \
  MF_ASSIGN_OR_RETURN_IMPL_(MF_STATUS_CONCAT_(mf_result_, __LINE__), lhs, __VA_ARGS__)
#define MF_ASSIGN_OR_RETURN_IMPL_(result, lhs, ...) \
  auto result = (__VA_ARGS__);                      \
  if (!result.ok()) return result.error();          \
  lhs = std::move(result).value()
