#include "scoring/bounds.h"

#include <cmath>
#include <cstdio>

#include "core/files.h"
#include "core/yaml_fields.h"

namespace monofrontier::scoring {
namespace {

using yaml_fields::MapFields;
using yaml_fields::Source;

const std::vector<std::string> kBoundKeys = {"max_fp_rate", "max_fn_rate", "min_line_recall",
                                             "max_latency_m", "max_latency_frames"};

std::string Percent(double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f %%", 100.0 * fraction);
  return buf;
}

std::string Fixed(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

bool Digits(const std::string& s) {
  return !s.empty() && s.size() <= 9 &&
         s.find_first_not_of("0123456789") == std::string::npos;
}

Status ReadRate(const Source& source, const MapFields& map, const std::string& key,
                std::optional<RateLimit>* out) {
  if (!map.Has(key)) return Status::Ok();
  const YAML::Node& node = map.Value(key);
  const std::string field = map.Path(key);
  const std::string what = "must be a fraction K/N or a number in [0, 1]";
  if (!node.IsScalar()) {
    return yaml_fields::MakeError(source, map.MarkOf(key), field,
                                  what + ", got " + yaml_fields::Describe(node));
  }
  const std::string text = node.Scalar();
  RateLimit r;
  r.text = text;
  const size_t slash = text.find('/');
  if (slash != std::string::npos) {
    const std::string k = text.substr(0, slash), n = text.substr(slash + 1);
    if (!Digits(k) || !Digits(n) || std::stol(n) == 0) {
      return yaml_fields::MakeError(source, map.MarkOf(key), field,
                                    what + ", got " + yaml_fields::QuoteText(text));
    }
    r.value = static_cast<double>(std::stol(k)) / static_cast<double>(std::stol(n));
  } else {
    double v = 0.0;
    if (!yaml_fields::ReadPlainNumber(source, node, field, &v).ok()) {
      return yaml_fields::MakeError(source, map.MarkOf(key), field,
                                    what + ", got " + yaml_fields::QuoteText(text));
    }
    r.value = v;
  }
  if (!(r.value >= 0.0 && r.value <= 1.0)) {
    return yaml_fields::MakeError(source, map.MarkOf(key), field,
                                  what + ", got " + yaml_fields::QuoteText(text));
  }
  *out = r;
  return Status::Ok();
}

Status ReadOptionalNumber(const MapFields& map, const std::string& key,
                          const yaml_fields::Bound& bound, std::optional<double>* out) {
  if (!map.Has(key)) return Status::Ok();
  double v = 0.0;
  MF_RETURN_IF_ERROR(map.Number(key, &v, bound));
  *out = v;
  return Status::Ok();
}

Status ReadBoundKeys(const Source& source, const MapFields& map, BoundSet* out) {
  MF_RETURN_IF_ERROR(ReadRate(source, map, "max_fp_rate", &out->max_fp_rate));
  MF_RETURN_IF_ERROR(ReadRate(source, map, "max_fn_rate", &out->max_fn_rate));
  MF_RETURN_IF_ERROR(ReadOptionalNumber(map, "min_line_recall", yaml_fields::Bound::Closed(0, 1),
                                        &out->min_line_recall));
  MF_RETURN_IF_ERROR(ReadOptionalNumber(map, "max_latency_m", yaml_fields::Bound::NonNegative(),
                                        &out->max_latency_m));
  MF_RETURN_IF_ERROR(ReadOptionalNumber(map, "max_latency_frames",
                                        yaml_fields::Bound::NonNegative(),
                                        &out->max_latency_frames));
  return Status::Ok();
}

Status ReadBoundSet(const Source& source, const MapFields& parent, const std::string& key,
                    std::optional<BoundSet>* out) {
  if (!parent.Has(key)) return Status::Ok();
  MapFields map;
  MF_RETURN_IF_ERROR(MapFields::Open(source, parent.Value(key), parent.Path(key), kBoundKeys, &map,
                                     parent.MarkOf(key)));
  BoundSet set;
  MF_RETURN_IF_ERROR(ReadBoundKeys(source, map, &set));
  *out = set;
  return Status::Ok();
}

bool Near(double a, double b) { return std::abs(a - b) <= 1e-6; }

// The checks of one bound set against one cell's (or the totals') counts.
void CheckSet(const BoundSet& set, const CellCounts& c, BoundCheck base,
              std::vector<BoundCheck>* out) {
  auto rate = [&](const std::optional<RateLimit>& limit, long long k, long long n,
                  const char* what) {
    if (!limit) return;
    BoundCheck b = base;
    b.what = what;
    const double value = n > 0 ? static_cast<double>(k) / n : 0.0;
    b.value_text = std::to_string(k) + "/" + std::to_string(n) + " = " + Percent(value);
    b.limit_text = "<= " + limit->text + (limit->text.find('/') != std::string::npos
                                              ? " = " + Percent(limit->value)
                                              : " (" + Percent(limit->value) + ")");
    b.ok = value <= limit->value + 1e-12;
    if (!b.ok) b.by = Fixed(100.0 * (value - limit->value), 1) + " points";
    out->push_back(b);
  };
  rate(set.max_fp_rate, c.fp, c.tracks_neg, "FP rate");
  rate(set.max_fn_rate, c.fn, c.tracks_pos, "FN rate");
  if (set.min_line_recall && c.line_recall) {
    BoundCheck b = base;
    b.what = "line recall";
    b.value_text = Fixed(*c.line_recall, 3);
    b.limit_text = ">= " + yaml_fields::FormatNumber(*set.min_line_recall);
    b.ok = *c.line_recall + 1e-12 >= *set.min_line_recall;
    if (!b.ok) b.by = Fixed(*set.min_line_recall - *c.line_recall, 3);
    out->push_back(b);
  }
  if (set.max_latency_m && c.latency_m_median) {
    BoundCheck b = base;
    b.what = "median latency";
    b.value_text = Fixed(*c.latency_m_median, 2) + " m";
    b.limit_text = "<= " + yaml_fields::FormatNumber(*set.max_latency_m) + " m";
    b.ok = *c.latency_m_median <= *set.max_latency_m + 1e-12;
    if (!b.ok) b.by = Fixed(*c.latency_m_median - *set.max_latency_m, 2) + " m";
    out->push_back(b);
  }
  if (set.max_latency_frames && c.latency_frames_median) {
    BoundCheck b = base;
    b.what = "median latency";
    b.value_text = yaml_fields::FormatNumber(*c.latency_frames_median) + " frames";
    b.limit_text = "<= " + yaml_fields::FormatNumber(*set.max_latency_frames) + " frames";
    b.ok = *c.latency_frames_median <= *set.max_latency_frames + 1e-12;
    if (!b.ok) {
      b.by = yaml_fields::FormatNumber(*c.latency_frames_median - *set.max_latency_frames) +
             " frames";
    }
    out->push_back(b);
  }
}

// `over` with every key it sets replacing `base`'s.
BoundSet Merge(BoundSet base, const BoundSet& over) {
  if (over.max_fp_rate) base.max_fp_rate = over.max_fp_rate;
  if (over.max_fn_rate) base.max_fn_rate = over.max_fn_rate;
  if (over.min_line_recall) base.min_line_recall = over.min_line_recall;
  if (over.max_latency_m) base.max_latency_m = over.max_latency_m;
  if (over.max_latency_frames) base.max_latency_frames = over.max_latency_frames;
  return base;
}

}  // namespace

bool BoundSet::empty() const {
  return !max_fp_rate && !max_fn_rate && !min_line_recall && !max_latency_m &&
         !max_latency_frames;
}

Result<Bounds> LoadBounds(const std::string& path) {
  MF_ASSIGN_OR_RETURN(auto text, ReadFile(path));
  MF_ASSIGN_OR_RETURN(auto root,
                      yaml_fields::ParseSingleDocument(
                          text, path, 1 << 20, "empty bounds file (expected 'methods')",
                          "a bounds file holds one YAML document"));
  const Source source(path, {}, nullptr, "'methods'");
  MapFields top, methods;
  MF_RETURN_IF_ERROR(MapFields::Open(source, root, "", {"methods"}, &top));
  if (!top.Has("methods")) return top.Missing("methods");
  MF_RETURN_IF_ERROR(
      MapFields::OpenNamed(source, top.Value("methods"), "methods", 1000, &methods));
  Bounds bounds;
  bounds.path = path;
  for (const MapFields::Entry& entry : methods.entries()) {
    MethodBounds m;
    m.name = entry.key;
    m.where = yaml_fields::Position(source, entry.key_node.Mark());
    MapFields fields;
    const std::string field = methods.Path(entry.key);
    MF_RETURN_IF_ERROR(MapFields::Open(source, entry.value, field,
                                       {"mode", "pooled", "every_cell", "cells"}, &fields,
                                       entry.key_node.Mark()));
    int mode = 0;
    MF_RETURN_IF_ERROR(fields.Enum("mode", {"filtering", "smoothing", "map"}, &mode));
    m.mode = mode == 0 ? "filtering" : mode == 1 ? "smoothing" : "map";
    MF_RETURN_IF_ERROR(ReadBoundSet(source, fields, "pooled", &m.pooled));
    MF_RETURN_IF_ERROR(ReadBoundSet(source, fields, "every_cell", &m.every_cell));
    if (fields.Has("cells")) {
      const YAML::Node& list = fields.Value("cells");
      MF_RETURN_IF_ERROR(yaml_fields::CheckList(source, list, fields.Path("cells"), 10000));
      for (size_t i = 0; i < list.size(); ++i) {
        const std::string item = fields.Path("cells") + "[" + std::to_string(i) + "]";
        std::vector<std::string> allowed = {"frontier_type", "angle_deg", "distance_m"};
        allowed.insert(allowed.end(), kBoundKeys.begin(), kBoundKeys.end());
        MapFields cell;
        MF_RETURN_IF_ERROR(MapFields::Open(source, list[i], item, allowed, &cell));
        CellBounds c;
        MF_RETURN_IF_ERROR(cell.String("frontier_type", &c.frontier_type, /*required=*/true));
        MF_RETURN_IF_ERROR(cell.Number("angle_deg", &c.angle_deg, yaml_fields::Bound::Any(),
                                       /*required=*/true));
        MF_RETURN_IF_ERROR(cell.Number("distance_m", &c.distance_m,
                                       yaml_fields::Bound::NonNegative(), /*required=*/true));
        MF_RETURN_IF_ERROR(ReadBoundKeys(source, cell, &c.bounds));
        m.cells.push_back(std::move(c));
      }
    }
    bounds.methods.push_back(std::move(m));
  }
  return bounds;
}

std::string BoundCheck::Where() const {
  if (pooled) return "pooled";
  return frontier_type + " " + yaml_fields::FormatNumber(angle_deg) + "° " +
         yaml_fields::FormatNumber(distance_m) + " m";
}

std::string BoundCheck::Message() const {
  std::string m = method + ", " + (pooled ? std::string("pooled") : "cell " + Where()) + ": " +
                  what + " " + value_text + (ok ? " holds " : " violates ") + limit_text;
  if (!ok) m += " (by " + by + ")";
  return m;
}

std::vector<BoundCheck> CheckMethodBounds(const MethodBounds& bounds, const ResultsMethod& method,
                                          bool pooled) {
  std::vector<BoundCheck> out;
  BoundCheck base;
  base.method = method.name;
  if (pooled && bounds.pooled && method.totals) {
    BoundCheck b = base;
    b.pooled = true;
    CheckSet(*bounds.pooled, *method.totals, b, &out);
  }
  for (const ResultsCell& cell : method.cells) {
    BoundSet set = bounds.every_cell.value_or(BoundSet{});
    for (const CellBounds& c : bounds.cells) {
      if (c.frontier_type == cell.frontier_type && Near(c.angle_deg, cell.angle_deg) &&
          Near(c.distance_m, cell.distance_m)) {
        set = Merge(set, c.bounds);
      }
    }
    if (set.empty()) continue;
    BoundCheck b = base;
    b.frontier_type = cell.frontier_type;
    b.angle_deg = cell.angle_deg;
    b.distance_m = cell.distance_m;
    CheckSet(set, cell.counts, b, &out);
  }
  return out;
}

Result<std::vector<BoundCheck>> CheckBounds(const Bounds& bounds, const Results& results,
                                            bool pooled) {
  std::vector<BoundCheck> out;
  for (const MethodBounds& m : bounds.methods) {
    const ResultsMethod* found = nullptr;
    std::string names;
    for (const ResultsMethod& r : results.methods) {
      if (r.mode != "smoothing") names += (names.empty() ? "" : ", ") + r.name;
      const std::string mode = r.mode == "map" && m.mode == "filtering" ? "map" : m.mode;
      if (r.name == m.name && r.mode == mode) found = &r;
    }
    if (found == nullptr) {
      return Error{m.where + ": methods." + m.name + ": the results have no method \"" + m.name +
                   "\" (mode " + m.mode + "); they hold: " + (names.empty() ? "none" : names)};
    }
    std::vector<BoundCheck> checks = CheckMethodBounds(m, *found, pooled);
    out.insert(out.end(), checks.begin(), checks.end());
  }
  return out;
}

}  // namespace monofrontier::scoring
