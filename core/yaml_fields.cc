#include "core/yaml_fields.h"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <sstream>

#include "core/text.h"

namespace monofrontier::yaml_fields {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Parses a YAML number literal: optional sign, decimal or scientific
// notation, or the YAML specials .inf / .nan. Returns false if `text` is
// not a number literal (it may still be an expression). A literal too small
// for a double ("1e-400") sets *underflow (when given) and *out = 0.
bool ParseNumberLiteral(const std::string& text, double* out, bool* underflow = nullptr) {
  if (text.empty()) return false;
  std::string body = text;
  bool negative = false;
  if (body[0] == '+' || body[0] == '-') {
    negative = body[0] == '-';
    body = body.substr(1);
  }
  if (body == ".inf" || body == ".Inf" || body == ".INF") {
    *out = negative ? -std::numeric_limits<double>::infinity()
                    : std::numeric_limits<double>::infinity();
    return true;
  }
  if (body == ".nan" || body == ".NaN" || body == ".NAN") {
    *out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  // Only digits, '.', exponents: keeps names like "nan" or "inf" out.
  if (body.empty() || !(std::isdigit(static_cast<unsigned char>(body[0])) || body[0] == '.')) {
    return false;
  }
  double value = 0.0;
  const char* begin = body.data();
  const char* end = body.data() + body.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ptr != end) return false;
  if (ec == std::errc::result_out_of_range) {
    // Overflow: let the caller report it as not finite. Underflow: say so.
    const double approx = std::strtod(std::string(body).c_str(), nullptr);
    if (std::abs(approx) < 1.0) {
      if (underflow != nullptr) *underflow = true;
      value = 0.0;
    } else {
      value = std::numeric_limits<double>::infinity();
    }
  } else if (ec != std::errc()) {
    return false;
  }
  *out = negative ? -value : value;
  return true;
}

// Parser events of a stream, for the position of its second document's root.
class DocumentCounter : public YAML::EventHandler {
 public:
  std::optional<YAML::Mark> second_root;

  void OnDocumentStart(const YAML::Mark&) override { ++documents_; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { Node(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { Node(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string&) override {
    Node(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    Node(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    Node(mark);
  }
  void OnMapEnd() override {}

 private:
  void Node(const YAML::Mark& mark) {
    if (documents_ == 2 && !second_root) second_root = mark;
  }
  int documents_ = 0;
};

bool HasExpressionCharacters(const std::string& text) {
  return text.find_first_of("0123456789+-*/(),.") != std::string::npos;
}

}  // namespace

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  if (value == 0.0) value = 0.0;  // no "-0"
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.12g", value);
  return buffer;
}

std::string FormatMetres(double value) {
  std::string text = FormatNumber(value);
  if (text.find_first_of(".einf") == std::string::npos) text += ".0";
  return text;
}

std::string QuoteText(const std::string& text) {
  constexpr size_t kMaxShown = 40;
  std::string shown;
  for (size_t i = 0; i < text.size() && i < kMaxShown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      shown += static_cast<char>(c);
    } else {
      char buffer[8];
      std::snprintf(buffer, sizeof(buffer), "\\x%02X", c);
      shown += buffer;
    }
  }
  if (text.size() > kMaxShown) shown += "...";
  return "'" + shown + "'";
}

std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Scalar:
      return QuoteText(node.Scalar());
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

std::string Position(const Source& source, const YAML::Mark& mark) {
  if (mark.is_null() || mark.line < 0 || mark.column < 0) return source.path;
  return source.path + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

Result<YAML::Node> ParseSingleDocument(const std::string& yaml, const std::string& path,
                                       size_t max_bytes, const std::string& empty_message,
                                       const std::string& multiple_message) {
  const Source source(path);
  if (yaml.size() > max_bytes) {
    return Error{path + ": file too large (" + std::to_string(yaml.size()) + " bytes, limit " +
                 std::to_string(max_bytes) + ")"};
  }
  // Never YAML::LoadAll: on some malformed input (found by the fuzzers)
  // yaml-cpp 0.7 returns empty documents without end, growing memory until
  // killed. The first document is loaded; a second is only looked for.
  YAML::Node first;
  std::optional<YAML::Mark> second;
  try {
    first = YAML::Load(yaml);
    std::istringstream in(yaml);
    YAML::Parser parser(in);
    DocumentCounter counter;
    if (parser.HandleNextDocument(counter) && parser.HandleNextDocument(counter)) {
      second = counter.second_root.value_or(YAML::Mark());
    }
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp's own message for this is "bad file".
    return MakeError(source, e.mark, "", "YAML syntax error: nested too deeply");
  } catch (const YAML::Exception& e) {
    return MakeError(source, e.mark, "", "YAML syntax error: " + e.msg);
  } catch (const std::exception& e) {
    return Error{path + ": YAML syntax error: " + e.what()};
  }
  if (!first.IsDefined() || first.IsNull()) {
    return MakeError(source, YAML::Mark(), "", empty_message);
  }
  if (second.has_value()) return MakeError(source, *second, "", multiple_message);
  return first;
}

Error MakeError(const Source& source, const YAML::Mark& mark, const std::string& field,
                const std::string& message) {
  std::string text = Position(source, mark) + ": ";
  if (!field.empty()) text += field + ": ";
  return Error{text + message};
}

std::string BoundViolation(double value, const Bound& bound) {
  switch (bound.kind) {
    case Bound::Kind::kAny:
      return "";
    case Bound::Kind::kPositive:
      return value > 0.0 ? "" : "must be > 0, got " + FormatNumber(value);
    case Bound::Kind::kNonNegative:
      return value >= 0.0 ? "" : "must be >= 0, got " + FormatNumber(value);
    case Bound::Kind::kClosed:
      return value >= bound.lo && value <= bound.hi
                 ? ""
                 : "must be in [" + FormatNumber(bound.lo) + ", " + FormatNumber(bound.hi) +
                       "], got " + FormatNumber(value);
    case Bound::Kind::kPositiveAtMost:
      return value > 0.0 && value <= bound.hi
                 ? ""
                 : "must be in (0, " + FormatNumber(bound.hi) + "], got " + FormatNumber(value);
  }
  return "";
}

Status ReadNumber(const Source& source, const YAML::Node& node, const std::string& field,
                  double* out, const Bound& bound) {
  if (!node.IsScalar()) {
    return MakeError(source, node.Mark(), field, "must be a number, got " + Describe(node));
  }
  const std::string& text = node.Scalar();
  double value = 0.0;
  bool underflow = false;
  if (ParseNumberLiteral(text, &value, &underflow)) {
    if (underflow) {
      return MakeError(source, node.Mark(), field,
                       "must be 0 or at least 2.2e-308 in magnitude (the smallest double), got " +
                           QuoteText(text));
    }
    if (!std::isfinite(value)) {
      return MakeError(source, node.Mark(), field,
                       "must be a finite number, got " + QuoteText(text));
    }
  } else if (source.evaluate == nullptr) {
    return MakeError(source, node.Mark(), field, "must be a number, got " + QuoteText(text));
  } else {
    Result<double> result = source.evaluate(text, source.variables);
    if (!result.ok()) {
      const std::string& message = result.error().message;
      const bool suggested = message.rfind("unknown parameter", 0) == 0 &&
                             message.find("(did you mean") != std::string::npos;
      if (!suggested && !HasExpressionCharacters(text)) {
        const bool unknown_name = message.rfind("unknown parameter", 0) == 0;
        return MakeError(source, node.Mark(), field,
                         unknown_name ? "must be a number or a parameter name, got " +
                                            QuoteText(text) + " (no parameter of that name)"
                                      : "must be a number, got " + QuoteText(text));
      }
      return MakeError(source, node.Mark(), field, message);
    }
    value = *result;
    if (!std::isfinite(value)) {
      return MakeError(
          source, node.Mark(), field,
          "must be a finite number, got " + FormatNumber(value) + " from " + QuoteText(text));
    }
  }
  const std::string violation = BoundViolation(value, bound);
  if (!violation.empty()) return MakeError(source, node.Mark(), field, violation);
  *out = value;
  return Status::Ok();
}

Status ReadPlainNumber(const Source& source, const YAML::Node& node, const std::string& field,
                       double* out) {
  double value = 0.0;
  if (!node.IsScalar() || !ParseNumberLiteral(node.Scalar(), &value)) {
    return MakeError(source, node.Mark(), field,
                     "must be a plain number (no expressions here), got " + Describe(node));
  }
  if (!std::isfinite(value)) {
    return MakeError(source, node.Mark(), field,
                     "must be a finite number, got " + QuoteText(node.Scalar()));
  }
  *out = value;
  return Status::Ok();
}

Status ReadInteger(const Source& source, const YAML::Node& node, const std::string& field,
                   int* out, int lo, int hi) {
  double value = 0.0;
  MF_RETURN_IF_ERROR(ReadNumber(source, node, field, &value));
  if (value != std::floor(value)) {
    return MakeError(source, node.Mark(), field, "must be an integer, got " + FormatNumber(value));
  }
  if (value < lo || value > hi) {
    return MakeError(source, node.Mark(), field,
                     "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                         "], got " + FormatNumber(value));
  }
  *out = static_cast<int>(value);
  return Status::Ok();
}

Status ReadBool(const Source& source, const YAML::Node& node, const std::string& field, bool* out) {
  if (node.IsScalar()) {
    const std::string& text = node.Scalar();
    if (text == "true" || text == "True" || text == "TRUE") {
      *out = true;
      return Status::Ok();
    }
    if (text == "false" || text == "False" || text == "FALSE") {
      *out = false;
      return Status::Ok();
    }
  }
  return MakeError(source, node.Mark(), field, "must be true or false, got " + Describe(node));
}

Status ReadString(const Source& source, const YAML::Node& node, const std::string& field,
                  std::string* out) {
  if (!node.IsScalar()) {
    return MakeError(source, node.Mark(), field, "must be a string, got " + Describe(node));
  }
  *out = node.Scalar();
  return Status::Ok();
}

Status ReadEnum(const Source& source, const YAML::Node& node, const std::string& field,
                const std::vector<std::string>& allowed, int* out) {
  std::string list;
  for (size_t i = 0; i < allowed.size(); ++i) list += (i ? ", " : "") + allowed[i];
  if (node.IsScalar()) {
    for (size_t i = 0; i < allowed.size(); ++i) {
      if (node.Scalar() == allowed[i]) {
        *out = static_cast<int>(i);
        return Status::Ok();
      }
    }
  }
  return MakeError(source, node.Mark(), field,
                   "must be one of: " + list + "; got " + Describe(node));
}

Status ReadVec2(const Source& source, const YAML::Node& node, const std::string& field,
                Eigen::Vector2d* out, const Bound& bound) {
  if (!node.IsSequence() || node.size() != 2) {
    return MakeError(source, node.Mark(), field, "must be a list of 2 numbers [x, y]");
  }
  Eigen::Vector2d value;
  for (size_t i = 0; i < 2; ++i) {
    MF_RETURN_IF_ERROR(
        ReadNumber(source, node[i], field + "[" + std::to_string(i) + "]", &value[i], bound));
  }
  *out = value;
  return Status::Ok();
}

Status ReadVec3(const Source& source, const YAML::Node& node, const std::string& field,
                const std::string& form, Eigen::Vector3d* out, const Bound& bound) {
  if (!node.IsSequence() || node.size() != 3) {
    return MakeError(source, node.Mark(), field, "must be a list of 3 numbers " + form);
  }
  Eigen::Vector3d value;
  for (size_t i = 0; i < 3; ++i) {
    MF_RETURN_IF_ERROR(
        ReadNumber(source, node[i], field + "[" + std::to_string(i) + "]", &value[i], bound));
  }
  *out = value;
  return Status::Ok();
}

Status CheckList(const Source& source, const YAML::Node& node, const std::string& field,
                 size_t max_items) {
  if (node.IsNull()) return Status::Ok();
  if (!node.IsSequence()) {
    return MakeError(source, node.Mark(), field, "must be a list, got " + Describe(node));
  }
  if (node.size() > max_items) {
    return MakeError(source, node.Mark(), field,
                     "too many items (" + std::to_string(node.size()) + ", limit " +
                         std::to_string(max_items) + ")");
  }
  return Status::Ok();
}

namespace {

Status OpenMap(const Source& source, const YAML::Node& node, const std::string& path,
               const std::vector<std::string>* allowed, size_t max_entries,
               std::vector<MapFields::Entry>* entries) {
  if (node.IsNull()) return Status::Ok();
  if (!node.IsMap()) {
    if (path.empty()) {
      const std::string what = source.document_keys.empty() ? "the document must be a map"
                                                            : "the document must be a map of " +
                                                                  source.document_keys + " keys";
      return MakeError(source, node.Mark(), "", what + ", got " + Describe(node));
    }
    return MakeError(source, node.Mark(), path, "must be a map, got " + Describe(node));
  }
  if (node.size() > max_entries) {
    return MakeError(source, node.Mark(), path,
                     "too many entries (" + std::to_string(node.size()) + ", limit " +
                         std::to_string(max_entries) + ")");
  }
  std::map<std::string, int> first_line;
  for (auto it = node.begin(); it != node.end(); ++it) {
    // Copies (cheap handles): yaml-cpp's operator-> returns a temporary
    // proxy, so references to its members dangle (found by the fuzzers).
    const YAML::Node key = it->first;
    const YAML::Node value = it->second;
    if (!key.IsScalar()) {
      return MakeError(source, key.Mark(), path,
                       "keys must be plain strings, got " + Describe(key) + " as a key");
    }
    const std::string& name = key.Scalar();
    const std::string field = path.empty() ? name : path + "." + name;
    const auto seen = first_line.find(name);
    if (seen != first_line.end()) {
      return MakeError(source, key.Mark(), field,
                       "duplicate key (first at line " + std::to_string(seen->second) + ")");
    }
    first_line[name] = key.Mark().line + 1;
    if (allowed != nullptr) {
      bool known = false;
      for (const std::string& candidate : *allowed) known = known || candidate == name;
      if (!known) {
        const std::string suggestion = DidYouMean(name, *allowed);
        if (!suggestion.empty()) {
          return MakeError(source, key.Mark(), field,
                           "unknown key (did you mean '" + suggestion + "'?)");
        }
        std::string list;
        for (size_t i = 0; i < allowed->size(); ++i) list += (i ? ", " : "") + (*allowed)[i];
        return MakeError(source, key.Mark(), field, "unknown key (expected one of: " + list + ")");
      }
    } else if (name.empty()) {
      return MakeError(source, key.Mark(), path, "names must not be empty");
    }
    entries->push_back({name, key, value});
  }
  return Status::Ok();
}

}  // namespace

Status MapFields::Open(const Source& source, const YAML::Node& node, const std::string& path,
                       const std::vector<std::string>& allowed, MapFields* out,
                       const YAML::Mark& mark_if_null) {
  MapFields fields;
  fields.source_ = &source;
  fields.path_ = path;
  fields.mark_ = node.IsNull() && !mark_if_null.is_null() ? mark_if_null : node.Mark();
  MF_RETURN_IF_ERROR(
      OpenMap(source, node, path, &allowed, std::numeric_limits<size_t>::max(), &fields.entries_));
  for (size_t i = 0; i < fields.entries_.size(); ++i) fields.index_[fields.entries_[i].key] = i;
  *out = std::move(fields);
  return Status::Ok();
}

Status MapFields::OpenNamed(const Source& source, const YAML::Node& node, const std::string& path,
                            size_t max_entries, MapFields* out) {
  MapFields fields;
  fields.source_ = &source;
  fields.path_ = path;
  fields.mark_ = node.Mark();
  MF_RETURN_IF_ERROR(OpenMap(source, node, path, nullptr, max_entries, &fields.entries_));
  for (size_t i = 0; i < fields.entries_.size(); ++i) fields.index_[fields.entries_[i].key] = i;
  *out = std::move(fields);
  return Status::Ok();
}

bool MapFields::Has(const std::string& key) const { return index_.count(key) > 0; }

const YAML::Node& MapFields::Value(const std::string& key) const {
  const auto it = index_.find(key);
  MF_CHECK(it != index_.end());
  return entries_[it->second].value;
}

YAML::Mark MapFields::MarkOf(const std::string& key) const {
  const auto it = index_.find(key);
  if (it == index_.end()) return mark_;
  const Entry& entry = entries_[it->second];
  // yaml-cpp marks an empty value ("width:") at the token after it.
  if (entry.value.IsNull() || entry.value.Mark().is_null()) return entry.key_node.Mark();
  return entry.value.Mark();
}

std::string MapFields::Path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

Error MapFields::Missing(const std::string& key, const std::string& detail) const {
  return MakeError(*source_, mark_, Path(key), "missing (required" + detail + ")");
}

Status MapFields::Relocate(const std::string& key, Status status) const {
  if (status.ok() || !Value(key).IsNull()) return status;
  // The error is about the null value itself: point at its key instead.
  const std::string old_prefix = Position(*source_, Value(key).Mark());
  const std::string& message = status.error().message;
  if (message.compare(0, old_prefix.size(), old_prefix) != 0) return status;
  return Error{Position(*source_, MarkOf(key)) + message.substr(old_prefix.size())};
}

Status MapFields::Number(const std::string& key, double* out, const Bound& bound,
                         bool required) const {
  if (!Has(key)) return required ? Status(Missing(key)) : Status::Ok();
  return Relocate(key, ReadNumber(*source_, Value(key), Path(key), out, bound));
}

Status MapFields::Degrees(const std::string& key, double* out_radians,
                          const Bound& bound_deg) const {
  if (!Has(key)) return Status::Ok();
  double degrees = 0.0;
  MF_RETURN_IF_ERROR(
      Relocate(key, ReadNumber(*source_, Value(key), Path(key), &degrees, bound_deg)));
  *out_radians = degrees * kPi / 180.0;
  // Past 5.7e307 degrees the product overflows; the other order does not
  // (and changes no ordinary angle's rounding).
  if (!std::isfinite(*out_radians)) *out_radians = degrees * (kPi / 180.0);
  return Status::Ok();
}

Status MapFields::Integer(const std::string& key, int* out, bool required, int lo,
                         int hi) const {
  if (!Has(key)) return required ? Status(Missing(key)) : Status::Ok();
  return Relocate(key, ReadInteger(*source_, Value(key), Path(key), out, lo, hi));
}

Status MapFields::Bool(const std::string& key, bool* out) const {
  if (!Has(key)) return Status::Ok();
  return Relocate(key, ReadBool(*source_, Value(key), Path(key), out));
}

Status MapFields::String(const std::string& key, std::string* out, bool required) const {
  if (!Has(key)) return required ? Status(Missing(key)) : Status::Ok();
  return Relocate(key, ReadString(*source_, Value(key), Path(key), out));
}

Status MapFields::Enum(const std::string& key, const std::vector<std::string>& allowed,
                       int* out) const {
  if (!Has(key)) return Status::Ok();
  return Relocate(key, ReadEnum(*source_, Value(key), Path(key), allowed, out));
}

Status MapFields::Vec2(const std::string& key, Eigen::Vector2d* out, bool required,
                       const Bound& bound) const {
  if (!Has(key)) return required ? Status(Missing(key)) : Status::Ok();
  return Relocate(key, ReadVec2(*source_, Value(key), Path(key), out, bound));
}

Status MapFields::Vec3(const std::string& key, const std::string& form, Eigen::Vector3d* out,
                       const Bound& bound) const {
  if (!Has(key)) return Status::Ok();
  return Relocate(key, ReadVec3(*source_, Value(key), Path(key), form, out, bound));
}

}  // namespace monofrontier::yaml_fields
