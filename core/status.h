#pragma once

// Error policy of MonoFrontier (written down once, used everywhere):
//  - Programmer bugs (broken invariants inside the library) are caught by
//    MF_CHECK, which aborts with file:line and the failed condition.
//  - Bad user input (world files, flags, images) is never a crash: loaders
//    and entry points return Result<T> holding an Error whose message says
//    where (file:line:column and the field path) and what is expected.
//  - Likely misuse that still has a sensible meaning is a warning printed to
//    stderr with the "warning: " prefix.

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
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
