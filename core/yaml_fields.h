#pragma once

// Typed, validated reading of yaml-cpp nodes: the one YAML field reader of
// every file format (worlds, scenarios, suites, CRF models, calibrations).
// Every failure is an Error formatted as
//   "<path>:<line>:<column>: <field path>: <message>"
// with 1-based line and column taken from the offending node's Mark.
// Nodes are only ever read through `const YAML::Node&` (the non-const
// operator[] inserts keys) and only through the checked helpers below, so no
// yaml-cpp conversion exception can escape.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/status.h"

namespace monofrontier::yaml_fields {

// Evaluates a scalar that is not a number literal over named values
// (worlds/expression.h); errors are short, e.g. "expected ')' at column 7".
using ExpressionEvaluator = Result<double> (*)(const std::string& text,
                                               const std::map<std::string, double>& variables);

// What every reader needs: the file name for messages and, for formats
// whose numbers may be expressions, the evaluator and the values it may use.
struct Source {
  Source() = default;
  explicit Source(std::string path, std::map<std::string, double> variables = {},
                  ExpressionEvaluator evaluate = nullptr, std::string document_keys = "")
      : path(std::move(path)),
        variables(std::move(variables)),
        evaluate(evaluate),
        document_keys(std::move(document_keys)) {}

  std::string path;
  std::map<std::string, double> variables;
  // Null: only number literals are numbers ("must be a number, got 'x'").
  ExpressionEvaluator evaluate = nullptr;
  // What the root map holds, for "the document must be a map of <...> keys";
  // empty: "the document must be a map".
  std::string document_keys;
};

// "-0.9", "3", "1e-05": up to 12 significant digits, no trailing zeros.
std::string FormatNumber(double value);
// Like FormatNumber but always with a decimal point: "3.0", "2.55".
std::string FormatMetres(double value);
// A scalar quoted for messages, shortened past 40 characters and with
// non-printable bytes escaped: 'abc'.
std::string QuoteText(const std::string& text);
// What a node is, for "got ..." messages: 'abc', null, a list, a map.
std::string Describe(const YAML::Node& node);

// "<path>:<line>:<column>" (just "<path>" for a null mark).
std::string Position(const Source& source, const YAML::Mark& mark);
// Parses `yaml` (at most `max_bytes`) that must hold exactly one non-empty
// YAML document. Errors: "<path>: file too large (...)", syntax errors with
// their mark ("nested too deeply" past yaml-cpp's depth limit),
// `empty_message` for an empty document and `multiple_message` (at the
// second document) for more than one.
Result<YAML::Node> ParseSingleDocument(const std::string& yaml, const std::string& path,
                                       size_t max_bytes, const std::string& empty_message,
                                       const std::string& multiple_message);

// "<position>: <field>: <message>"; an empty field is left out.
Error MakeError(const Source& source, const YAML::Mark& mark, const std::string& field,
                const std::string& message);

// A constraint on a number, with its standard message.
struct Bound {
  enum class Kind { kAny, kPositive, kNonNegative, kClosed, kPositiveAtMost };
  Kind kind = Kind::kAny;
  double lo = 0.0;
  double hi = 0.0;
  static Bound Any() { return {}; }
  static Bound Positive() { return {Kind::kPositive, 0.0, 0.0}; }                // "must be > 0"
  static Bound NonNegative() { return {Kind::kNonNegative, 0.0, 0.0}; }          // "must be >= 0"
  static Bound Closed(double lo, double hi) { return {Kind::kClosed, lo, hi}; }  // "[lo, hi]"
  static Bound PositiveAtMost(double hi) { return {Kind::kPositiveAtMost, 0.0, hi}; }  // "(0, hi]"
};
// "" if `value` satisfies `bound`, else e.g. "must be > 0, got -0.9".
std::string BoundViolation(double value, const Bound& bound);

// Single-node readers. `field` is the node's full field path.
// A number literal or (with source.evaluate) an expression over
// source.variables; must be finite.
Status ReadNumber(const Source& source, const YAML::Node& node, const std::string& field,
                  double* out, const Bound& bound = Bound::Any());
// A number literal only (no expressions), finite.
Status ReadPlainNumber(const Source& source, const YAML::Node& node, const std::string& field,
                       double* out);
// A number/expression with an integral value in [lo, hi] (at most 1e9 in
// magnitude): "must be an integer in [0, 1000000000], got 5e+09".
constexpr int kMaxIntegerMagnitude = 1000000000;
Status ReadInteger(const Source& source, const YAML::Node& node, const std::string& field,
                   int* out, int lo = -kMaxIntegerMagnitude, int hi = kMaxIntegerMagnitude);
Status ReadBool(const Source& source, const YAML::Node& node, const std::string& field, bool* out);
Status ReadString(const Source& source, const YAML::Node& node, const std::string& field,
                  std::string* out);
// One of `allowed`; *out is the index into `allowed`.
Status ReadEnum(const Source& source, const YAML::Node& node, const std::string& field,
                const std::vector<std::string>& allowed, int* out);
// [x, y]: "must be a list of 2 numbers [x, y]"; `bound` applies to each.
Status ReadVec2(const Source& source, const YAML::Node& node, const std::string& field,
                Eigen::Vector2d* out, const Bound& bound = Bound::Any());
// `form` names the components for the message, e.g. "[r, g, b]"; `bound`
// applies to each component.
Status ReadVec3(const Source& source, const YAML::Node& node, const std::string& field,
                const std::string& form, Eigen::Vector3d* out, const Bound& bound = Bound::Any());
// A list (null counts as empty) of at most `max_items` items.
Status CheckList(const Source& source, const YAML::Node& node, const std::string& field,
                 size_t max_items);

// The keys of one YAML map, checked for duplicates and (optionally) unknown
// keys when opened. Null counts as an empty map.
class MapFields {
 public:
  struct Entry {
    std::string key;
    YAML::Node key_node;
    YAML::Node value;
  };

  // `allowed` lists the accepted keys; unknown keys get a did-you-mean hint.
  // `mark_if_null` is the map's position when `node` is null (yaml-cpp puts
  // an empty value's mark at the next token); pass the key's mark.
  static Status Open(const Source& source, const YAML::Node& node, const std::string& path,
                     const std::vector<std::string>& allowed, MapFields* out,
                     const YAML::Mark& mark_if_null = YAML::Mark::null_mark());
  // A map whose keys are user-chosen names (materials, parameters, poses).
  static Status OpenNamed(const Source& source, const YAML::Node& node, const std::string& path,
                          size_t max_entries, MapFields* out);

  const std::string& path() const { return path_; }
  YAML::Mark mark() const { return mark_; }
  const std::vector<Entry>& entries() const { return entries_; }
  bool Has(const std::string& key) const;
  // Requires Has(key).
  const YAML::Node& Value(const std::string& key) const;
  // Mark of the key's value (or of the map when absent).
  YAML::Mark MarkOf(const std::string& key) const;
  // Field path of a key: "<path>.<key>", or "<key>" at the root.
  std::string Path(const std::string& key) const;
  // "<path>.<key>: missing (required<detail>)" at the map's mark.
  Error Missing(const std::string& key, const std::string& detail = "") const;

  // Typed readers: an absent optional key leaves *out unchanged (the default).
  Status Number(const std::string& key, double* out, const Bound& bound = Bound::Any(),
                bool required = false) const;
  // Reads "<key>" in degrees (checked against `bound_deg`) into radians.
  Status Degrees(const std::string& key, double* out_radians,
                 const Bound& bound_deg = Bound::Any()) const;
  Status Integer(const std::string& key, int* out, bool required = false,
                 int lo = -kMaxIntegerMagnitude, int hi = kMaxIntegerMagnitude) const;
  Status Bool(const std::string& key, bool* out) const;
  Status String(const std::string& key, std::string* out, bool required = false) const;
  Status Enum(const std::string& key, const std::vector<std::string>& allowed, int* out) const;
  Status Vec2(const std::string& key, Eigen::Vector2d* out, bool required = false,
              const Bound& bound = Bound::Any()) const;
  Status Vec3(const std::string& key, const std::string& form, Eigen::Vector3d* out,
              const Bound& bound = Bound::Any()) const;

 private:
  // Moves an error about a null value to its key's position.
  Status Relocate(const std::string& key, Status status) const;

  const Source* source_ = nullptr;
  std::string path_;
  YAML::Mark mark_;
  std::vector<Entry> entries_;
  std::map<std::string, size_t> index_;
};

}  // namespace monofrontier::yaml_fields
