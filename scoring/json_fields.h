#pragma once

// Located, typed reading of JSON inside nlohmann from_json functions, so that
// each file format (run.json, results.json) is defined once, by a
// to_json/from_json pair that its writer and its readers share. A failed read
// throws FieldError with the path of the offending field relative to the
// value being read; each enclosing Fields::Required/Optional prefixes its key,
// so that Parse() reports e.g.
//   "out/runs/x/run.json: methods[0].tracks[3].id: expected an integer, got 1.5".

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/status.h"

namespace monofrontier::scoring::json_fields {

// Thrown by the readers below (and so by from_json functions built on them).
struct FieldError {
  std::string path;  // relative: "", "id", "[2]", "tracks[3].id"
  std::string what;  // "expected a number"
};

// "key" + "" -> "key"; "key" + "[2].x" -> "key[2].x"; "key" + "x" -> "key.x".
std::string Join(const std::string& key, const std::string& path);

// Scalars: "expected a number", "expected an integer, got 1.5" (integral
// floating-point values are integers), "expected true or false",
// "expected a string".
void Read(const nlohmann::json& value, double* out);
void Read(const nlohmann::json& value, long long* out);
void Read(const nlohmann::json& value, long* out);
void Read(const nlohmann::json& value, int* out);
void Read(const nlohmann::json& value, bool* out);
void Read(const nlohmann::json& value, std::string* out);
// Any JSON value, as it is.
inline void Read(const nlohmann::json& value, nlohmann::json* out) { *out = value; }

// null -> nullopt, else the value.
template <typename T>
void Read(const nlohmann::json& value, std::optional<T>* out);
// "expected an array"; an item's errors are at "[i]".
template <typename T>
void Read(const nlohmann::json& value, std::vector<T>* out);
// Any other type: its from_json.
template <typename T>
void Read(const nlohmann::json& value, T* out) {
  value.get_to(*out);
}

// Reads `value` into *out, prefixing errors with `path`.
template <typename T>
void ReadAt(const nlohmann::json& value, const std::string& path, T* out) {
  try {
    Read(value, out);
  } catch (FieldError& e) {
    e.path = Join(path, e.path);
    throw;
  }
}

template <typename T>
void Read(const nlohmann::json& value, std::optional<T>* out) {
  if (value.is_null()) {
    out->reset();
    return;
  }
  T v{};
  Read(value, &v);
  *out = std::move(v);
}

template <typename T>
void Read(const nlohmann::json& value, std::vector<T>* out) {
  if (!value.is_array()) throw FieldError{"", "expected an array"};
  out->clear();
  out->reserve(value.size());
  for (size_t i = 0; i < value.size(); ++i) {
    T item{};
    ReadAt(value[i], "[" + std::to_string(i) + "]", &item);
    out->push_back(std::move(item));
  }
}

// The fields of one JSON object ("expected an object" otherwise). A key whose
// value is null counts as absent.
class Fields {
 public:
  explicit Fields(const nlohmann::json& object);

  bool Has(const char* key) const;
  // "missing (required)" when absent.
  template <typename T>
  void Required(const char* key, T* out) const {
    if (!Has(key)) throw FieldError{key, "missing (required)"};
    ReadAt(object_.at(key), key, out);
  }
  // Leaves *out as it is when absent (std::optional: nullopt).
  template <typename T>
  void Optional(const char* key, T* out) const {
    if (Has(key)) {
      ReadAt(object_.at(key), key, out);
    } else if constexpr (IsOptional<T>::value) {
      out->reset();
    }
  }
  // Throws FieldError{key, what}.
  [[noreturn]] static void Fail(const std::string& key, const std::string& what);

 private:
  template <typename T>
  struct IsOptional : std::false_type {};
  template <typename T>
  struct IsOptional<std::optional<T>> : std::true_type {};

  const nlohmann::json& object_;
};

// Reads a whole file's JSON as T; errors are "<where>: <path>: <what>"
// (without "<where>: " when `where` is empty), and "expected a JSON object"
// when the document is not an object.
template <typename T>
Result<T> Parse(const nlohmann::json& document, const std::string& where) {
  const std::string prefix = where.empty() ? "" : where + ": ";
  if (!document.is_object()) return Error{prefix + "expected a JSON object"};
  try {
    T value{};
    Read(document, &value);
    return value;
  } catch (const FieldError& e) {
    return Error{prefix + (e.path.empty() ? e.what : e.path + ": " + e.what)};
  } catch (const nlohmann::json::exception& e) {
    return Error{prefix + e.what()};
  }
}

// null for nullopt, else the value (for to_json).
template <typename T>
nlohmann::json OrNull(const std::optional<T>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

}  // namespace monofrontier::scoring::json_fields
