#include "scoring/json_fields.h"

#include <cmath>
#include <limits>

namespace monofrontier::scoring::json_fields {

using nlohmann::json;

std::string Join(const std::string& key, const std::string& path) {
  if (path.empty()) return key;
  if (key.empty()) return path;
  return path[0] == '[' ? key + path : key + "." + path;
}

void Read(const json& value, double* out) {
  if (!value.is_number()) throw FieldError{"", "expected a number"};
  *out = value.get<double>();
}

void Read(const json& value, long long* out) {
  if (value.is_number_integer()) {
    *out = value.get<long long>();
    return;
  }
  if (value.is_number_float()) {
    const double d = value.get<double>();
    if (std::floor(d) == d && std::abs(d) <= 9e15) {
      *out = static_cast<long long>(d);
      return;
    }
  }
  throw FieldError{"", "expected an integer, got " + value.dump()};
}

void Read(const json& value, long* out) {
  long long v = 0;
  Read(value, &v);
  *out = static_cast<long>(v);
}

void Read(const json& value, int* out) {
  long long v = 0;
  Read(value, &v);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    throw FieldError{"", "expected an integer in the int range, got " + value.dump()};
  }
  *out = static_cast<int>(v);
}

void Read(const json& value, bool* out) {
  if (!value.is_boolean()) throw FieldError{"", "expected true or false"};
  *out = value.get<bool>();
}

void Read(const json& value, std::string* out) {
  if (!value.is_string()) throw FieldError{"", "expected a string"};
  *out = value.get<std::string>();
}

Fields::Fields(const json& object) : object_(object) {
  if (!object_.is_object()) throw FieldError{"", "expected an object"};
}

bool Fields::Has(const char* key) const {
  const auto it = object_.find(key);
  return it != object_.end() && !it->is_null();
}

void Fields::Fail(const std::string& key, const std::string& what) { throw FieldError{key, what}; }

}  // namespace monofrontier::scoring::json_fields
