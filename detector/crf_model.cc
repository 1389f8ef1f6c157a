#include "detector/crf_model.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "core/files.h"
#include "core/yaml_fields.h"
#include "detector/observations.h"

namespace monofrontier::detector {
namespace {

using yaml_fields::Describe;
using yaml_fields::MapFields;

constexpr const char* kFormat = "monofrontier-crf-model";
constexpr int kVersion = 2;
constexpr double kSumTolerance = 1e-6;
constexpr size_t kMaxFileBytes = 16u << 20;
constexpr size_t kMaxBins = 100000;
const char* const kStateNames[2] = {"non_frontier", "frontier"};

// ---- Number formatting ------------------------------------------------------

// For messages: up to 12 significant digits, no "-0".
std::string Fmt(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  if (value == 0.0) value = 0.0;
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.12g", value);
  return buffer;
}

// For the file: round-trips exactly through from_chars.
std::string Exact(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

// ---- Constraints, shared by Check() and the loader ("" = satisfied) ---------

std::string QuoteName(const std::string& name) { return "'" + name + "'"; }

std::string PositiveProbability(double p) {
  return p > 0.0 && p <= 1.0 ? "" : "must be in (0, 1], got " + Fmt(p);
}

std::string SumsToOne(double sum) {
  return std::abs(sum - 1.0) <= kSumTolerance ? "" : "must sum to 1, got " + Fmt(sum);
}

std::string Lambda(double lambda) {
  return std::isfinite(lambda) && lambda >= 0.0 ? "" : "must be >= 0, got " + Fmt(lambda);
}

std::string Finite(double value) {
  return std::isfinite(value) ? "" : "must be a finite number, got " + Fmt(value);
}

std::string EdgeAfter(double previous, double edge) {
  if (!std::isfinite(edge)) return "must be a finite number, got " + Fmt(edge);
  return edge > previous
             ? ""
             : "must be greater than the previous edge " + Fmt(previous) + ", got " + Fmt(edge);
}

double Integral(const std::vector<double>& edges, const std::vector<double>& log_density) {
  double sum = 0.0;
  for (size_t i = 0; i < log_density.size(); ++i) {
    sum += std::exp(log_density[i]) * (edges[i + 1] - edges[i]);
  }
  return sum;
}

std::string Normalised(double integral) {
  return std::abs(integral - 1.0) <= kSumTolerance
             ? ""
             : "densities must integrate to 1 over the bins, got " + Fmt(integral);
}

std::string BinCount(size_t count, int bins) {
  return count == static_cast<size_t>(bins)
             ? ""
             : "must be a list of " + std::to_string(bins) + " numbers (one per bin), got " +
                   std::to_string(count);
}

std::string FeaturePath(size_t feature) { return "features[" + std::to_string(feature) + "]"; }

// "" when `name` is an ObservationCues() name, else the message naming them.
std::string KnownCue(const std::string& name) {
  std::string known;
  for (const CueInfo& cue : ObservationCues()) {
    if (name == cue.name) return "";
    known += (known.empty() ? "" : ", ") + std::string(cue.name);
  }
  return "unknown cue " + QuoteName(name) + " (known: " + known + ")";
}

// ---- Reading the file (core/yaml_fields.h) ------------------------------------

// A list of numbers; `expected` < 0 accepts any length up to kMaxBins + 1,
// otherwise `shape_message` is the error for a wrong shape.
Status ReadNumbers(const yaml_fields::Source& source, const YAML::Node& node,
                   const YAML::Mark& mark, const std::string& field, int expected,
                   const std::string& shape_message, std::vector<double>* out) {
  if (!node.IsSequence()) {
    return yaml_fields::MakeError(source, mark, field, shape_message + ", got " + Describe(node));
  }
  if ((expected >= 0 && node.size() != static_cast<size_t>(expected)) ||
      node.size() > kMaxBins + 1) {
    return yaml_fields::MakeError(source, mark, field,
                                  shape_message + ", got " + std::to_string(node.size()) +
                                      (node.size() == 1 ? " item" : " items"));
  }
  out->assign(node.size(), 0.0);
  for (size_t i = 0; i < node.size(); ++i) {
    MF_RETURN_IF_ERROR(yaml_fields::ReadNumber(source, node[i],
                                               field + "[" + std::to_string(i) + "]", &(*out)[i]));
  }
  return Status::Ok();
}

// Opens the map at `node` with the keys `keys`, all required, and the keys
// `optional`, which may be absent; any other key is an error.
Status OpenMap(const yaml_fields::Source& source, const YAML::Node& node, const std::string& path,
               const YAML::Mark& mark, const std::vector<std::string>& keys, MapFields* out,
               const std::vector<std::string>& optional = {}) {
  if (!node.IsMap() && !path.empty()) {
    return yaml_fields::MakeError(source, mark, path, "must be a map, got " + Describe(node));
  }
  std::vector<std::string> allowed = keys;
  allowed.insert(allowed.end(), optional.begin(), optional.end());
  MF_RETURN_IF_ERROR(MapFields::Open(source, node, path, allowed, out, mark));
  for (const std::string& key : keys) {
    if (!out->Has(key)) return out->Missing(key);
  }
  return Status::Ok();
}


// ---- The loader ---------------------------------------------------------------

class Loader {
 public:
  explicit Loader(const std::string& path) : source_(path, {}, nullptr, "CRF model") {}

  Result<CrfModel> Load(const YAML::Node& root, std::string header) {
    MF_RETURN_IF_ERROR(RefuseVersion1(root));
    CrfModel model;
    model.header_comment = std::move(header);
    MapFields top;
    MF_RETURN_IF_ERROR(OpenMap(source_, root, "", root.Mark(),
                                  {"format", "version", "prior", "transition",
                                   "lambda_transition", "features"},
                                  &top, {"lambda_steps"}));
    MF_RETURN_IF_ERROR(ReadHeaderKeys(top));
    MF_RETURN_IF_ERROR(ReadPrior(top, &model));
    MF_RETURN_IF_ERROR(ReadTransition(top, &model));
    MF_RETURN_IF_ERROR(ReadLambdaTransition(top, &model));
    MF_RETURN_IF_ERROR(ReadLambdaSteps(top, &model));
    MF_RETURN_IF_ERROR(ReadFeatures(top, &model));
    // Every constraint was checked above with its position; this is a last
    // line of defence that the two sets of checks agree.
    const Status status = model.Check();
    if (!status.ok()) return Error{source_.path + ": " + status.error().message};
    return model;
  }

 private:
  // A version 1 file would fail on its keys (lambda_obs, likelihood) before
  // its version is read: look at the version first and say what to do.
  Status RefuseVersion1(const YAML::Node& root) const {
    if (!root.IsMap()) return Status::Ok();
    for (auto it = root.begin(); it != root.end(); ++it) {
      const YAML::Node key = it->first;
      const YAML::Node value = it->second;
      if (!key.IsScalar() || key.Scalar() != "version" || !value.IsScalar()) continue;
      double version = 0.0;
      if (yaml_fields::ReadPlainNumber(source_, value, "version", &version).ok() &&
          version == 1.0) {
        return yaml_fields::MakeError(source_, value.Mark().is_null() ? key.Mark() : value.Mark(), "version",
                       "version 1 model files (two fixed cues) are no longer read; this build "
                       "reads version 2 (named features): retrain with monofrontier train");
      }
    }
    return Status::Ok();
  }

  Status ReadHeaderKeys(const MapFields& top) const {
    const YAML::Node& format = top.Value("format");
    if (!format.IsScalar() || format.Scalar() != kFormat) {
      return yaml_fields::MakeError(source_, top.MarkOf("format"), "format",
                     std::string("must be '") + kFormat + "', got " + Describe(format));
    }
    double version = 0.0;
    MF_RETURN_IF_ERROR(top.Number("version", &version));
    if (version != kVersion) {
      return yaml_fields::MakeError(source_, top.MarkOf("version"), "version",
                     "unsupported version " + Fmt(version) + " (this build reads version " +
                         std::to_string(kVersion) + ")");
    }
    return Status::Ok();
  }

  // Reports `violation` (if any) at the item `index` of the list `node`.
  Status At(const YAML::Node& list, const YAML::Mark& list_mark, size_t index,
            const std::string& field, const std::string& violation) const {
    if (violation.empty()) return Status::Ok();
    const YAML::Mark mark = list[index].Mark().is_null() ? list_mark : list[index].Mark();
    return yaml_fields::MakeError(source_, mark, field, violation);
  }

  Status ReadPrior(const MapFields& top, CrfModel* model) const {
    const YAML::Node& node = top.Value("prior");
    const YAML::Mark mark = top.MarkOf("prior");
    std::vector<double> prior;
    MF_RETURN_IF_ERROR(ReadNumbers(source_, node, mark, "prior", 2,
                                  "must be a list of 2 numbers [non_frontier, frontier]", &prior));
    for (size_t s = 0; s < 2; ++s) {
      MF_RETURN_IF_ERROR(
          At(node, mark, s, "prior[" + std::to_string(s) + "]", PositiveProbability(prior[s])));
    }
    const std::string sum = SumsToOne(prior[0] + prior[1]);
    if (!sum.empty()) return yaml_fields::MakeError(source_, mark, "prior", sum);
    model->prior = {prior[0], prior[1]};
    return Status::Ok();
  }

  Status ReadTransition(const MapFields& top, CrfModel* model) const {
    const YAML::Node& node = top.Value("transition");
    const YAML::Mark mark = top.MarkOf("transition");
    const std::string shape =
        "must be a list of 2 rows [p(non_frontier|s), p(frontier|s)], one per previous state s";
    if (!node.IsSequence()) return yaml_fields::MakeError(source_, mark, "transition", shape + ", got " + Describe(node));
    if (node.size() != 2) {
      return yaml_fields::MakeError(source_, mark, "transition", shape + ", got " + std::to_string(node.size()) +
                                             (node.size() == 1 ? " row" : " rows"));
    }
    for (size_t from = 0; from < 2; ++from) {
      const std::string field = "transition[" + std::to_string(from) + "]";
      const YAML::Node& row = node[from];
      const YAML::Mark row_mark = row.Mark().is_null() ? mark : row.Mark();
      std::vector<double> values;
      MF_RETURN_IF_ERROR(ReadNumbers(source_, row, row_mark, field, 2,
                                    "must be a list of 2 numbers [p(non_frontier|" +
                                        std::string(kStateNames[from]) + "), p(frontier|" +
                                        kStateNames[from] + ")]",
                                    &values));
      for (size_t to = 0; to < 2; ++to) {
        MF_RETURN_IF_ERROR(At(row, row_mark, to, field + "[" + std::to_string(to) + "]",
                              PositiveProbability(values[to])));
        model->transition(from, to) = values[to];
      }
      const std::string sum = SumsToOne(values[0] + values[1]);
      if (!sum.empty()) return yaml_fields::MakeError(source_, row_mark, field, sum);
    }
    return Status::Ok();
  }

  Status ReadLambdaTransition(const MapFields& top, CrfModel* model) const {
    MF_RETURN_IF_ERROR(top.Number("lambda_transition", &model->lambda_transition));
    const std::string violation = Lambda(model->lambda_transition);
    if (!violation.empty()) {
      return yaml_fields::MakeError(source_, top.MarkOf("lambda_transition"), "lambda_transition", violation);
    }
    return Status::Ok();
  }

  Status ReadLambdaSteps(const MapFields& top, CrfModel* model) const {
    if (!top.Has("lambda_steps")) return Status::Ok();
    const YAML::Node& node = top.Value("lambda_steps");
    const YAML::Mark mark = top.MarkOf("lambda_steps");
    const std::string shape =
        "must be a non-empty list of increasing whole step counts >= 1 (the segment boundaries)";
    std::vector<double> values;
    MF_RETURN_IF_ERROR(ReadNumbers(source_, node, mark, "lambda_steps", -1, shape, &values));
    if (values.empty()) return yaml_fields::MakeError(source_, mark, "lambda_steps", shape + ", got 0 items");
    for (size_t i = 0; i < values.size(); ++i) {
      const double v = values[i];
      if (!(v >= 1.0 && v <= 1e9 && v == std::floor(v))) {
        return At(node, mark, i, "lambda_steps[" + std::to_string(i) + "]",
                  "must be a whole step count >= 1, got " + Fmt(v));
      }
      if (i > 0 && v <= values[i - 1]) {
        return At(node, mark, i, "lambda_steps[" + std::to_string(i) + "]",
                  "must be greater than the previous boundary " + Fmt(values[i - 1]) + ", got " +
                      Fmt(v));
      }
      model->lambda_steps.push_back(static_cast<int>(v));
    }
    return Status::Ok();
  }

  Status ReadFeatures(const MapFields& top, CrfModel* model) const {
    const YAML::Node& node = top.Value("features");
    const YAML::Mark mark = top.MarkOf("features");
    const std::string shape = "must be a non-empty list of features {name, lambda, edges, log_density}";
    if (!node.IsSequence()) return yaml_fields::MakeError(source_, mark, "features", shape + ", got " + Describe(node));
    if (node.size() == 0) return yaml_fields::MakeError(source_, mark, "features", shape + ", got 0 items");
    if (node.size() > kMaxBins) {
      return yaml_fields::MakeError(source_, mark, "features", shape + ", got " + std::to_string(node.size()) + " items");
    }
    std::map<std::string, int> first_line;  // name -> 1-based line of its first use
    model->features.resize(node.size());
    for (size_t k = 0; k < node.size(); ++k) {
      const YAML::Node& item = node[k];
      const YAML::Mark item_mark = item.Mark().is_null() ? mark : item.Mark();
      const std::string path = FeaturePath(k);
      CrfModel::Feature& feature = model->features[k];
      MapFields map;
      MF_RETURN_IF_ERROR(OpenMap(source_, item, path, item_mark,
                                    {"name", "lambda", "edges", "log_density"}, &map,
                                    {"early_lambdas"}));
      const YAML::Node& name = map.Value("name");
      const YAML::Mark name_mark = map.MarkOf("name");
      if (!name.IsScalar() || name.Scalar().empty()) {
        return yaml_fields::MakeError(source_, name_mark, map.Path("name"),
                       "must be a cue name, got " + Describe(name));
      }
      feature.name = name.Scalar();
      if (const std::string v = KnownCue(feature.name); !v.empty()) {
        return yaml_fields::MakeError(source_, name_mark, map.Path("name"), v);
      }
      const auto seen = first_line.find(feature.name);
      if (seen != first_line.end()) {
        return yaml_fields::MakeError(source_, name_mark, map.Path("name"),
                       "duplicate feature " + QuoteName(feature.name) + " (first at line " +
                           std::to_string(seen->second) + ")");
      }
      first_line[feature.name] = name_mark.line + 1;
      MF_RETURN_IF_ERROR(map.Number("lambda", &feature.lambda));
      if (const std::string v = Lambda(feature.lambda); !v.empty()) {
        return yaml_fields::MakeError(source_, map.MarkOf("lambda"), map.Path("lambda"), v);
      }
      MF_RETURN_IF_ERROR(ReadEarlyLambdas(map, model->lambda_steps.size(), &feature));
      MF_RETURN_IF_ERROR(ReadHistogram(map, &feature.likelihood));
    }
    return Status::Ok();
  }

  // The early_lambdas of the feature map `map`: required with `boundaries`
  // lambda_steps, one per boundary; refused without lambda_steps.
  Status ReadEarlyLambdas(const MapFields& map, size_t boundaries, CrfModel::Feature* feature) const {
    const std::string field = map.Path("early_lambdas");
    if (boundaries == 0) {
      if (!map.Has("early_lambdas")) return Status::Ok();
      return yaml_fields::MakeError(source_, map.MarkOf("early_lambdas"), field,
                                    "is only allowed with lambda_steps (the model has one "
                                    "lambda per feature)");
    }
    if (!map.Has("early_lambdas")) return map.Missing("early_lambdas");
    const YAML::Node& node = map.Value("early_lambdas");
    const YAML::Mark mark = map.MarkOf("early_lambdas");
    MF_RETURN_IF_ERROR(ReadNumbers(source_, node, mark, field, static_cast<int>(boundaries),
                                   "must be a list of " + std::to_string(boundaries) +
                                       " numbers (one per lambda_steps boundary)",
                                   &feature->early_lambdas));
    for (size_t j = 0; j < boundaries; ++j) {
      MF_RETURN_IF_ERROR(At(node, mark, j, field + "[" + std::to_string(j) + "]",
                            Lambda(feature->early_lambdas[j])));
    }
    return Status::Ok();
  }

  // The edges and log_density of the feature map `map`.
  Status ReadHistogram(const MapFields& map, CrfModel::Histogram* out) const {
    const std::string edges_field = map.Path("edges");
    const YAML::Node& edges_node = map.Value("edges");
    const YAML::Mark edges_mark = map.MarkOf("edges");
    MF_RETURN_IF_ERROR(ReadNumbers(source_, edges_node, edges_mark, edges_field, -1,
                                  "must be a list of at least 2 increasing numbers (1 bin)",
                                  &out->edges));
    if (out->edges.size() < 2) {
      return yaml_fields::MakeError(source_, edges_mark, edges_field,
                     "must be a list of at least 2 increasing numbers (1 bin), got " +
                         std::to_string(out->edges.size()) +
                         (out->edges.size() == 1 ? " item" : " items"));
    }
    for (size_t i = 1; i < out->edges.size(); ++i) {
      MF_RETURN_IF_ERROR(At(edges_node, edges_mark, i, edges_field + "[" + std::to_string(i) + "]",
                            EdgeAfter(out->edges[i - 1], out->edges[i])));
    }
    const int bins = out->bins();

    MapFields density;
    MF_RETURN_IF_ERROR(OpenMap(source_, map.Value("log_density"), map.Path("log_density"),
                                  map.MarkOf("log_density"), {kStateNames[0], kStateNames[1]},
                                  &density));
    for (int s = 0; s < kCrfStates; ++s) {
      const std::string field = density.Path(kStateNames[s]);
      const YAML::Node& node = density.Value(kStateNames[s]);
      const YAML::Mark mark = density.MarkOf(kStateNames[s]);
      MF_RETURN_IF_ERROR(ReadNumbers(source_, 
          node, mark, field, bins,
          "must be a list of " + std::to_string(bins) + " numbers (one per bin)",
          &out->log_prob[s]));
      const std::string violation = Normalised(Integral(out->edges, out->log_prob[s]));
      if (!violation.empty()) return yaml_fields::MakeError(source_, mark, field, violation);
    }
    return Status::Ok();
  }

  yaml_fields::Source source_;
};

// The leading "#" lines of the file, without "#" and one following space.
std::string ReadHeader(const std::string& text) {
  std::string header;
  bool first = true;
  size_t pos = 0;
  while (pos < text.size() && text[pos] == '#') {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos + 1, end - pos - 1);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty() && line[0] == ' ') line.erase(0, 1);
    if (!first) header += '\n';
    header += line;
    first = false;
    pos = end + 1;
  }
  return header;
}

void WriteList(std::ostringstream& out, const std::vector<double>& values) {
  out << '[';
  for (size_t i = 0; i < values.size(); ++i) out << (i ? ", " : "") << Exact(values[i]);
  out << ']';
}

}  // namespace

int CrfModel::Histogram::Bin(double x) const {
  MF_CHECK(edges.size() >= 2);
  // Interior edges e_1 .. e_{n-1}: the bin is the number of them <= x, so
  // the end bins are open ended.
  const auto first = edges.begin() + 1;
  const auto last = edges.end() - 1;
  return static_cast<int>(std::upper_bound(first, last, x) - first);
}

std::string LambdaStepsViolation(const std::vector<int>& steps) {
  for (size_t i = 0; i < steps.size(); ++i) {
    if (steps[i] < 1) return "[" + std::to_string(i) + "]: must be >= 1, got " + std::to_string(steps[i]);
    if (i > 0 && steps[i] <= steps[i - 1]) {
      return "[" + std::to_string(i) + "]: must be greater than the previous boundary " +
             std::to_string(steps[i - 1]) + ", got " + std::to_string(steps[i]);
    }
  }
  return "";
}

size_t CrfModel::SegmentOfStep(int step) const {
  return static_cast<size_t>(std::upper_bound(lambda_steps.begin(), lambda_steps.end(), step) -
                             lambda_steps.begin());
}

int CrfModel::FeatureIndex(const std::string& name) const {
  for (size_t k = 0; k < features.size(); ++k) {
    if (features[k].name == name) return static_cast<int>(k);
  }
  return -1;
}

std::vector<int> CrfModel::CueIndices() const {
  const std::vector<CueInfo>& cues = ObservationCues();
  std::vector<int> out;
  out.reserve(features.size());
  for (const Feature& feature : features) {
    int index = -1;
    for (size_t c = 0; c < cues.size(); ++c) {
      if (feature.name == cues[c].name) index = static_cast<int>(c);
    }
    MF_CHECK(index >= 0);
    out.push_back(index);
  }
  return out;
}

Status CrfModel::Check() const {
  for (int s = 0; s < kCrfStates; ++s) {
    const std::string violation = PositiveProbability(prior[s]);
    if (!violation.empty()) return Error{"prior[" + std::to_string(s) + "]: " + violation};
  }
  if (const std::string v = SumsToOne(prior[0] + prior[1]); !v.empty()) {
    return Error{"prior: " + v};
  }
  for (int from = 0; from < kCrfStates; ++from) {
    const std::string row = "transition[" + std::to_string(from) + "]";
    for (int to = 0; to < kCrfStates; ++to) {
      const std::string v = PositiveProbability(transition(from, to));
      if (!v.empty()) return Error{row + "[" + std::to_string(to) + "]: " + v};
    }
    if (const std::string v = SumsToOne(transition(from, 0) + transition(from, 1)); !v.empty()) {
      return Error{row + ": " + v};
    }
  }
  if (const std::string v = Lambda(lambda_transition); !v.empty()) {
    return Error{"lambda_transition: " + v};
  }
  if (const std::string v = LambdaStepsViolation(lambda_steps); !v.empty()) {
    return Error{"lambda_steps" + v};
  }
  if (features.empty()) {
    return Error{"features: must be a non-empty list of features {name, lambda, edges, "
                 "log_density}, got 0 items"};
  }
  for (size_t k = 0; k < features.size(); ++k) {
    const Feature& feature = features[k];
    const std::string path = FeaturePath(k);
    if (const std::string v = KnownCue(feature.name); !v.empty()) {
      return Error{path + ".name: " + v};
    }
    for (size_t j = 0; j < k; ++j) {
      if (features[j].name == feature.name) {
        return Error{path + ".name: duplicate feature " + QuoteName(feature.name) +
                     " (first at " + FeaturePath(j) + ")"};
      }
    }
    if (const std::string v = Lambda(feature.lambda); !v.empty()) {
      return Error{path + ".lambda: " + v};
    }
    if (feature.early_lambdas.size() != lambda_steps.size()) {
      return Error{path + ".early_lambdas: must hold " + std::to_string(lambda_steps.size()) +
                   " numbers (one per lambda_steps boundary), got " +
                   std::to_string(feature.early_lambdas.size())};
    }
    for (size_t j = 0; j < feature.early_lambdas.size(); ++j) {
      if (const std::string v = Lambda(feature.early_lambdas[j]); !v.empty()) {
        return Error{path + ".early_lambdas[" + std::to_string(j) + "]: " + v};
      }
    }
    const Histogram& h = feature.likelihood;
    if (h.edges.size() < 2) {
      return Error{path + ".edges: must be a list of at least 2 increasing numbers (1 bin), got " +
                   std::to_string(h.edges.size()) + (h.edges.size() == 1 ? " item" : " items")};
    }
    if (const std::string v = Finite(h.edges[0]); !v.empty()) {
      return Error{path + ".edges[0]: " + v};
    }
    for (size_t i = 1; i < h.edges.size(); ++i) {
      if (const std::string v = EdgeAfter(h.edges[i - 1], h.edges[i]); !v.empty()) {
        return Error{path + ".edges[" + std::to_string(i) + "]: " + v};
      }
    }
    for (int s = 0; s < kCrfStates; ++s) {
      const std::string field = path + ".log_density." + kStateNames[s];
      if (const std::string v = BinCount(h.log_prob[s].size(), h.bins()); !v.empty()) {
        return Error{field + ": " + v};
      }
      for (size_t i = 0; i < h.log_prob[s].size(); ++i) {
        if (const std::string v = Finite(h.log_prob[s][i]); !v.empty()) {
          return Error{field + "[" + std::to_string(i) + "]: " + v};
        }
      }
      if (const std::string v = Normalised(Integral(h.edges, h.log_prob[s])); !v.empty()) {
        return Error{field + ": " + v};
      }
    }
  }
  return Status::Ok();
}

Result<CrfModel> LoadCrfModelFromString(const std::string& yaml, const std::string& path) {
  MF_ASSIGN_OR_RETURN(
      const YAML::Node root,
      yaml_fields::ParseSingleDocument(
          yaml, path, kMaxFileBytes,
          "empty document (expected a CRF model map with format, version, prior, transition, "
          "lambda_transition, features)",
          "more than one YAML document (a model file holds exactly one)"));
  try {
    return Loader(path).Load(root, ReadHeader(yaml));
  } catch (const std::exception& e) {
    // The reader never converts through throwing yaml-cpp calls; this is a
    // last line of defence so that a malformed file can never crash.
    return Error{path + ": cannot read the CRF model: " + e.what()};
  }
}

Result<CrfModel> LoadCrfModel(const std::string& path) {
  MF_ASSIGN_OR_RETURN(std::string text, ReadFile(path, kMaxFileBytes));
  return LoadCrfModelFromString(text, path);
}

std::string CrfModelToString(const CrfModel& model) {
  const Status status = model.Check();
  MF_CHECK(status.ok());
  std::ostringstream out;
  if (!model.header_comment.empty()) {
    std::string line;
    size_t pos = 0;
    // One "#" line per '\n'-separated piece, empty pieces included, exactly
    // what ReadHeader gives back.
    while (pos <= model.header_comment.size()) {
      size_t end = model.header_comment.find('\n', pos);
      if (end == std::string::npos) end = model.header_comment.size();
      line = model.header_comment.substr(pos, end - pos);
      out << (line.empty() ? "#" : "# " + line) << '\n';
      pos = end + 1;
    }
    out << '\n';
  }
  out << "format: " << kFormat << '\n';
  out << "version: " << kVersion << '\n';
  out << "# states: 0 = non_frontier, 1 = frontier\n";
  out << "# p(s_t | s_{t-1}): one row per previous state s_{t-1}, columns s_t\n";
  out << "transition:\n";
  for (int from = 0; from < kCrfStates; ++from) {
    out << "  - ";
    WriteList(out, {model.transition(from, 0), model.transition(from, 1)});
    out << "  # from " << kStateNames[from] << '\n';
  }
  out << "lambda_transition: " << Exact(model.lambda_transition) << '\n';
  out << "# log Psi_m(s, z) = sum_k lambda_k log p(x_k | s), x_k the cue `name` of the\n"
         "# observation; log p(x_k | s) as log densities on the bins [e_i, e_{i+1}); the\n"
         "# end bins are open ended\n";
  if (!model.lambda_steps.empty()) {
    out << "# lambda_k of a track's steps t in [0, b_0), [b_0, b_1), ...: early_lambdas;\n"
           "# from the last boundary on: lambda\n";
    out << "lambda_steps: [";
    for (size_t i = 0; i < model.lambda_steps.size(); ++i) {
      out << (i ? ", " : "") << model.lambda_steps[i];
    }
    out << "]\n";
  }
  out << "features:\n";
  for (const CrfModel::Feature& feature : model.features) {
    const CrfModel::Histogram& h = feature.likelihood;
    out << "  - name: " << feature.name << '\n';
    out << "    lambda: " << Exact(feature.lambda) << '\n';
    if (!feature.early_lambdas.empty()) {
      out << "    early_lambdas: ";
      WriteList(out, feature.early_lambdas);
      out << '\n';
    }
    out << "    edges: ";
    WriteList(out, h.edges);
    out << "\n    log_density:\n";
    for (int s = 0; s < kCrfStates; ++s) {
      out << "      " << kStateNames[s] << ": ";
      WriteList(out, h.log_prob[s]);
      out << '\n';
    }
  }
  // The prior last: a flow list ending the file, so that a file truncated
  // anywhere (even between two features) fails to load.
  out << "# p(s_0): [non_frontier, frontier]\n";
  out << "prior: ";
  WriteList(out, {model.prior[0], model.prior[1]});
  out << '\n';
  return out.str();
}

Status SaveCrfModel(const CrfModel& model, const std::string& path) {
  const Status status = model.Check();
  if (!status.ok()) {
    return Error{"cannot save the CRF model to " + path + ": " + status.error().message};
  }
  return WriteFileAtomic(path, CrfModelToString(model));
}

CrfModel DefaultUntrainedModel() {
  CrfModel model;
  model.prior = {0.5, 0.5};
  model.transition << 0.9, 0.1, 0.1, 0.9;
  model.lambda_transition = 1.0;
  const char* const names[2] = {"floor_spread", "flow_spread"};
  const double half_range[2] = {0.5, 5.0};
  constexpr int kBins = 20;
  model.features.resize(2);
  for (int k = 0; k < 2; ++k) {
    model.features[k].name = names[k];
    model.features[k].lambda = 1.0;
    CrfModel::Histogram& h = model.features[k].likelihood;
    h.edges.resize(kBins + 1);
    for (int i = 0; i <= kBins; ++i) {
      h.edges[i] = half_range[k] * (2 * i - kBins) / kBins;  // exactly symmetric
    }
    for (int s = 0; s < kCrfStates; ++s) {
      h.log_prob[s].assign(kBins, -std::log(2.0 * half_range[k]));
    }
  }
  model.header_comment =
      "UNTRAINED default CRF model (DefaultUntrainedModel): uniform likelihoods, for tests and\n"
      "bootstrapping only. Train a real one with `monofrontier train`.";
  return model;
}

}  // namespace monofrontier::detector
