#include "scoring/run_score.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <tuple>

#include "core/files.h"
#include "core/text.h"
#include "scoring/json_fields.h"

namespace monofrontier::scoring {
namespace {

using json_fields::Fields;
using json_fields::OrNull;
using nlohmann::json;

std::optional<double> Median(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Rounds to 1e-9 so results.json does not print 17 digits of noise; the
// value is still deterministic.
double Round9(double x) { return std::round(x * 1e9) / 1e9; }

// Per-frame probabilities: rounded to 1e-9 when written; null (NaN) allowed.
json SeriesJson(const std::vector<double>& p) {
  json out = json::array();
  for (double v : p) out.push_back(Round9(v));
  return out;
}

void ReadSeries(const Fields& f, const char* key, std::vector<double>* out) {
  std::vector<std::optional<double>> values;
  f.Required(key, &values);
  out->clear();
  for (const auto& v : values) out->push_back(v.value_or(std::numeric_limits<double>::quiet_NaN()));
}

json FrameCountsJson(const TrackRecord::FrameCounts& c) {
  return json::array({c.pos, c.neg, c.fp, c.fn});
}

// Edge kinds by name (EdgeKindName); "unknown edge kind" otherwise.
EdgeKind ReadEdgeKind(const Fields& f, const char* key) {
  std::string name;
  f.Required(key, &name);
  const std::optional<EdgeKind> kind = ParseEdgeKind(name);
  if (!kind) Fields::Fail(key, "unknown edge kind \"" + name + "\"");
  return *kind;
}

// A track's edge kind: "" when the track never matched.
std::optional<EdgeKind> ReadOptionalEdgeKind(const Fields& f, const char* key) {
  std::string name;
  f.Required(key, &name);
  if (name.empty()) return std::nullopt;
  return ReadEdgeKind(f, key);
}

void ReadFrameCounts(const Fields& f, const char* key, TrackRecord::FrameCounts* out) {
  std::vector<int> v;
  f.Required(key, &v);
  if (v.size() != 4) Fields::Fail(key, "expected 4 counts");
  *out = {v[0], v[1], v[2], v[3]};
}

// Counts summed over runs of one cell (or all runs).
struct Counts {
  int runs = 0, failed_runs = 0;
  int tracks_pos = 0, tracks_neg = 0, fp = 0, fn = 0;
  long frames_pos = 0, frames_neg = 0, frame_fp = 0, frame_fn = 0;
  long lines_visible = 0, lines_matched = 0;
  // Under the oracle's other label version, and how many track labels it changes.
  int alt_pos = 0, alt_neg = 0, alt_fp = 0, alt_fn = 0, labels_differ = 0;
  // Track purity: frames matched to the track's edge over all track frames.
  long purity_matched = 0, purity_frames = 0;
  std::vector<double> continuity;  // per frontier edge
  double floor_i = 0, floor_u = 0;
  std::vector<double> latency_frames, latency_m;
  long frontier_cells = 0, into_walls = 0, true_frontier_edges = 0, missed_unseen = 0,
       map_points = 0, map_points_walls = 0, map_points_floor = 0;
};

void AddRun(const MethodRecord& m, bool smoothing, Counts* c) {
  ++c->runs;
  if (!m.failure.empty()) {
    ++c->failed_runs;
    return;
  }
  if (m.edge_method()) {
    for (const EdgeDecision& e : m.edges) {
      if (e.truth) {
        ++c->tracks_pos;
        c->fn += e.decision ? 0 : 1;
      } else {
        ++c->tracks_neg;
        c->fp += e.decision ? 1 : 0;
      }
    }
    c->frontier_cells += m.frontier_cells;
    c->into_walls += m.frontier_cells_into_walls;
    c->true_frontier_edges += m.true_frontier_edges;
    c->missed_unseen += m.missed_unseen_floor;
    c->map_points += m.map_points;
    c->map_points_walls += m.map_points_walls;
    c->map_points_floor += m.map_points_floor;
    return;
  }
  for (const TrackRecord& t : m.tracks) {
    const bool decision = smoothing ? t.smoothing : t.filtering;
    if (t.truth) {
      ++c->tracks_pos;
      c->fn += decision ? 0 : 1;
      if (!smoothing && t.latency_frames) {
        c->latency_frames.push_back(*t.latency_frames);
        c->latency_m.push_back(t.latency_m.value_or(0.0));
      }
    } else {
      ++c->tracks_neg;
      c->fp += decision ? 1 : 0;
    }
    if (t.truth_alt) {
      ++c->alt_pos;
      c->alt_fn += decision ? 0 : 1;
    } else {
      ++c->alt_neg;
      c->alt_fp += decision ? 1 : 0;
    }
    c->labels_differ += t.truth != t.truth_alt ? 1 : 0;
    c->purity_matched += t.matched_frames;
    // The track's own frames: a re-identified track has a gap.
    c->purity_frames += !t.frames.empty() ? static_cast<int>(t.frames.size())
                        : t.frame_count > 0 ? t.frame_count
                                            : t.last_frame - t.first_frame + 1;
    const TrackRecord::FrameCounts& f = smoothing ? t.frames_smoothing : t.frames_filtering;
    c->frames_pos += f.pos;
    c->frames_neg += f.neg;
    c->frame_fp += f.fp;
    c->frame_fn += f.fn;
  }
  c->lines_visible += m.lines_visible;
  c->lines_matched += m.lines_matched;
  c->continuity.insert(c->continuity.end(), m.edge_continuity.begin(), m.edge_continuity.end());
  c->floor_i += m.floor_intersection;
  c->floor_u += m.floor_union;
}

CellCounts ToCellCounts(const Counts& c, bool edge_method) {
  auto rate = [](long k, long n) { return n > 0 ? Round9(static_cast<double>(k) / n) : 0.0; };
  const auto fp_ci = WilsonInterval(c.fp, c.tracks_neg);
  const auto fn_ci = WilsonInterval(c.fn, c.tracks_pos);
  auto round = [](const std::optional<double>& v) {
    return v ? std::optional<double>(Round9(*v)) : std::nullopt;
  };
  CellCounts out;
  out.edge_method = edge_method;
  out.runs = c.runs;
  if (c.failed_runs > 0) out.failed_runs = c.failed_runs;
  out.tracks_pos = c.tracks_pos;
  out.tracks_neg = c.tracks_neg;
  out.fp = c.fp;
  out.fn = c.fn;
  out.fp_rate = rate(c.fp, c.tracks_neg);
  out.fn_rate = rate(c.fn, c.tracks_pos);
  out.fp_ci95 = std::vector<double>{Round9(fp_ci.first), Round9(fp_ci.second)};
  out.fn_ci95 = std::vector<double>{Round9(fn_ci.first), Round9(fn_ci.second)};
  out.latency_frames_median = round(Median(c.latency_frames));
  out.latency_m_median = round(Median(c.latency_m));
  if (edge_method) {
    out.frontier_cells = c.frontier_cells;
    out.frontier_cells_into_walls = c.into_walls;
    out.into_walls_rate = rate(c.into_walls, c.frontier_cells);
    out.true_frontier_edges = c.true_frontier_edges;
    out.missed_unseen_floor = c.missed_unseen;
    out.map_points = c.map_points;
    out.map_points_walls = c.map_points_walls;
    out.map_points_floor = c.map_points_floor;
    return out;
  }
  out.frames_pos = c.frames_pos;
  out.frames_neg = c.frames_neg;
  out.frame_fp = c.frame_fp;
  out.frame_fn = c.frame_fn;
  out.frame_fp_rate = rate(c.frame_fp, c.frames_neg);
  out.frame_fn_rate = rate(c.frame_fn, c.frames_pos);
  out.lines_visible = c.lines_visible;
  out.lines_matched = c.lines_matched;
  if (c.lines_visible > 0) out.line_recall = rate(c.lines_matched, c.lines_visible);
  if (c.floor_u > 0) out.floor_iou = Round9(c.floor_i / c.floor_u);
  if (c.purity_frames > 0) out.track_purity = rate(c.purity_matched, c.purity_frames);
  out.continuity_median = round(Median(c.continuity));
  out.continuity_edges = static_cast<long long>(c.continuity.size());
  AltLabels alt;
  alt.tracks_pos = c.alt_pos;
  alt.tracks_neg = c.alt_neg;
  alt.fp = c.alt_fp;
  alt.fn = c.alt_fn;
  alt.fp_rate = rate(c.alt_fp, c.alt_neg);
  alt.fn_rate = rate(c.alt_fn, c.alt_pos);
  alt.labels_differ = c.labels_differ;
  out.alt_labels = alt;
  return out;
}

// Writes `value` at `key` when present.
template <typename T>
void Put(json& j, const char* key, const std::optional<T>& value) {
  if (value) j[key] = *value;
}

// `count` out of `total`: both >= 0 and count <= total.
void CheckCount(long long count, const char* count_key, long long total, const char* total_key) {
  if (total < 0) Fields::Fail(total_key, "must be >= 0, got " + std::to_string(total));
  if (count < 0) Fields::Fail(count_key, "must be >= 0, got " + std::to_string(count));
  if (count > total) {
    Fields::Fail(count_key, "must be <= " + std::string(total_key) + " = " + std::to_string(total) +
                                ", got " + std::to_string(count));
  }
}

// Reads the object at `key` with read(fields), prefixing errors with `key`.
template <typename ReadObject>
void ReadObjectAt(const Fields& f, const json& j, const char* key, ReadObject read) {
  if (!f.Has(key)) return;
  try {
    read(Fields(j.at(key)));
  } catch (json_fields::FieldError& e) {
    e.path = json_fields::Join(key, e.path);
    throw;
  }
}

int TypeRank(const std::string& label) {
  // "door speed-0.5" ranks as "door".
  const std::string type = label.substr(0, label.find(' '));
  if (type == "corridor") return 0;
  if (type == "door") return 1;
  if (type == "desk") return 2;
  return 3;
}

}  // namespace

std::pair<double, double> WilsonInterval(int k, int n, double z) {
  if (n <= 0) return {0.0, 0.0};
  const double p = static_cast<double>(k) / n;
  const double z2 = z * z;
  const double denom = 1.0 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::string RunDirName(const std::string& run_name) { return "runs/" + run_name; }

void CueHistogram::Add(double value, bool frontier) {
  if (!std::isfinite(value)) return;
  if (pos.empty()) pos.assign(kBins, 0), neg.assign(kBins, 0);
  const double f = (value - lo) / (hi - lo);
  const int bin = std::clamp(static_cast<int>(std::floor(f * kBins)), 0, kBins - 1);
  ++(frontier ? pos : neg)[bin];
}

long CueHistogram::Steps() const {
  long n = 0;
  for (size_t i = 0; i < pos.size(); ++i) n += pos[i] + neg[i];
  return n;
}

double CueHistogram::Auc() const {
  long n_pos = 0, n_neg = 0;
  for (size_t i = 0; i < pos.size(); ++i) n_pos += pos[i], n_neg += neg[i];
  if (n_pos == 0 || n_neg == 0) return 0.5;
  double below = 0.0, sum = 0.0;  // non-frontier steps in lower bins
  for (size_t i = 0; i < pos.size(); ++i) {
    sum += pos[i] * (below + 0.5 * neg[i]);
    below += neg[i];
  }
  return sum / (static_cast<double>(n_pos) * n_neg);
}

TrackRecord ScoreTrack(const detector::TrackHistory& history, const TrackTruth& truth,
                       const std::vector<double>& path_m, double threshold) {
  TrackRecord r;
  r.id = history.id;
  r.frames = history.frames;
  r.p_filtered = history.p_filtered;
  r.p_smoothed = history.p_smoothed;
  if (history.frames.empty()) return r;
  r.first_frame = history.frames.front();
  r.last_frame = history.frames.back();
  const TrackTruth::Truth t = truth.Get(history.id, r.last_frame);
  r.edge_id = t.edge_id;
  r.truth = t.edge_id >= 0 && t.frontier;
  r.truth_alt = t.edge_id >= 0 && t.frontier_alt;
  r.matched_frames = t.matched_frames;
  r.labels = truth.Labels(history.id, history.frames);
  r.truth_at.reserve(r.frames.size());
  for (int f : r.frames) {
    const auto it = t.label_at.find(f);
    r.truth_at.push_back(it == t.label_at.end() ? -1 : (it->second ? 1 : 0));
  }
  r.filtering = !r.p_filtered.empty() && r.p_filtered.back() >= threshold;
  int votes = 0;
  for (double p : r.p_smoothed) votes += p >= threshold ? 1 : 0;
  const int n = static_cast<int>(r.p_smoothed.size());
  r.smoothing = n > 0 && (2 * votes == n ? r.p_smoothed.back() >= threshold : 2 * votes > n);
  auto count = [&r, threshold](const std::vector<double>& p) {
    TrackRecord::FrameCounts c;
    for (size_t k = 0; k < r.labels.size() && k < p.size(); ++k) {
      const bool label = p[k] >= threshold;
      if (r.labels[k]) {
        ++c.pos;
        c.fn += label ? 0 : 1;
      } else {
        ++c.neg;
        c.fp += label ? 1 : 0;
      }
    }
    return c;
  };
  r.frames_filtering = count(r.p_filtered);
  r.frames_smoothing = count(r.p_smoothed);
  if (r.truth && r.filtering) {
    size_t k = r.p_filtered.size();
    while (k > 0 && r.p_filtered[k - 1] >= threshold) --k;
    const int settled = r.frames[k];
    const int sight =
        t.label_at.empty() ? r.first_frame : std::min(r.first_frame, t.label_at.begin()->first);
    r.latency_frames = settled - sight;
    auto at = [&path_m](int f) {
      return path_m.empty() ? 0.0 : path_m[std::min<size_t>(f, path_m.size() - 1)];
    };
    r.latency_m = Round9(at(settled) - at(sight));
  }
  return r;
}

std::optional<double> MethodRecord::FloorIou() const {
  if (!(floor_union > 0)) return std::nullopt;
  return Round9(floor_intersection / floor_union);
}

void to_json(json& j, const TrackRecord& t) {
  j = json::object();
  j["id"] = t.id;
  j["first_frame"] = t.first_frame;
  j["last_frame"] = t.last_frame;
  j["edge_id"] = t.edge_id;
  j["edge_kind"] = t.edge_kind ? EdgeKindName(*t.edge_kind) : "";
  j["truth"] = t.truth;
  j["truth_alt"] = t.truth_alt;
  j["matched_frames"] = t.matched_frames;
  j["filtering"] = t.filtering;
  j["smoothing"] = t.smoothing;
  j["latency_frames"] = OrNull(t.latency_frames);
  j["latency_m"] = OrNull(t.latency_m);
  j["frames"] = t.frames;
  j["p_filtered"] = SeriesJson(t.p_filtered);
  j["p_smoothed"] = SeriesJson(t.p_smoothed);
  j["truth_at"] = t.truth_at;
  j["labels"] = t.labels;
  j["frame_counts"] = {{"filtering", FrameCountsJson(t.frames_filtering)},
                       {"smoothing", FrameCountsJson(t.frames_smoothing)}};
}

void from_json(const json& j, TrackRecord& t) {
  const Fields f(j);
  f.Required("id", &t.id);
  f.Required("first_frame", &t.first_frame);
  f.Required("last_frame", &t.last_frame);
  f.Required("edge_id", &t.edge_id);
  t.edge_kind = ReadOptionalEdgeKind(f, "edge_kind");
  f.Required("truth", &t.truth);
  // Optional: written since oracle label version 2.
  t.truth_alt = t.truth;
  f.Optional("truth_alt", &t.truth_alt);
  t.matched_frames = 0;
  f.Optional("matched_frames", &t.matched_frames);
  f.Required("filtering", &t.filtering);
  f.Required("smoothing", &t.smoothing);
  f.Optional("latency_frames", &t.latency_frames);
  f.Optional("latency_m", &t.latency_m);
  f.Required("frames", &t.frames);
  ReadSeries(f, "p_filtered", &t.p_filtered);
  ReadSeries(f, "p_smoothed", &t.p_smoothed);
  f.Required("truth_at", &t.truth_at);
  // Per-step series are as long as frames (empty once stripped).
  for (const auto& [key, size] : {std::pair<const char*, size_t>{"p_filtered", t.p_filtered.size()},
                                  {"p_smoothed", t.p_smoothed.size()},
                                  {"truth_at", t.truth_at.size()}}) {
    if (size != 0 && size != t.frames.size()) {
      Fields::Fail(
          key, std::to_string(size) + " values but frames has " + std::to_string(t.frames.size()));
    }
  }
  f.Required("labels", &t.labels);
  if (!f.Has("frame_counts")) Fields::Fail("frame_counts", "missing (required)");
  ReadObjectAt(f, j, "frame_counts", [&t](const Fields& counts) {
    ReadFrameCounts(counts, "filtering", &t.frames_filtering);
    ReadFrameCounts(counts, "smoothing", &t.frames_smoothing);
  });
}

void to_json(json& j, const EdgeDecision& e) {
  j = {{"edge_id", e.edge_id},
       {"edge_kind", EdgeKindName(e.edge_kind)},
       {"truth", e.truth},
       {"decision", e.decision},
       {"last_frame", e.last_frame}};
}

void from_json(const json& j, EdgeDecision& e) {
  const Fields f(j);
  f.Required("edge_id", &e.edge_id);
  e.edge_kind = ReadEdgeKind(f, "edge_kind");
  f.Required("truth", &e.truth);
  f.Required("decision", &e.decision);
  f.Required("last_frame", &e.last_frame);
}

void to_json(json& j, const CueHistogram& c) {
  j = {{"name", c.name}, {"lo", c.lo}, {"hi", c.hi}, {"pos", c.pos}, {"neg", c.neg}};
}

void from_json(const json& j, CueHistogram& c) {
  const Fields f(j);
  f.Required("name", &c.name);
  f.Required("lo", &c.lo);
  f.Required("hi", &c.hi);
  f.Required("pos", &c.pos);
  f.Required("neg", &c.neg);
  if (c.pos.size() != c.neg.size() || (!c.pos.empty() && c.pos.size() != CueHistogram::kBins) ||
      !(c.hi > c.lo)) {
    throw json_fields::FieldError{"", "expected " + std::to_string(CueHistogram::kBins) +
                                          " counts in pos and neg and hi > lo"};
  }
}

void to_json(json& j, const MethodRecord& m) {
  j = json::object();
  j["name"] = m.name;
  j["ms_per_frame"] = Round9(m.ms_per_frame);
  if (!m.failure.empty()) {
    j["failure"] = m.failure;
    return;
  }
  if (m.edge_method()) {
    j["edges"] = m.edges.empty() ? json::array() : json(m.edges);
    j["frontier_cells"] = m.frontier_cells;
    j["frontier_cells_into_walls"] = m.frontier_cells_into_walls;
    j["true_frontier_edges"] = m.true_frontier_edges;
    j["missed_unseen_floor"] = m.missed_unseen_floor;
    j["map_points"] = m.map_points;
    j["map_points_walls"] = m.map_points_walls;
    j["map_points_floor"] = m.map_points_floor;
  } else {
    j["cues"] = m.cues.empty() ? json::array() : json(m.cues);
    j["tracks"] = m.tracks.empty() ? json::array() : json(m.tracks);
    j["lines_visible"] = m.lines_visible;
    j["lines_matched"] = m.lines_matched;
    j["floor_intersection"] = m.floor_intersection;
    j["floor_union"] = m.floor_union;
    j["floor_iou"] = OrNull(m.FloorIou());
    j["edge_continuity"] = SeriesJson(m.edge_continuity);
  }
}

void from_json(const json& j, MethodRecord& m) {
  const Fields f(j);
  f.Required("name", &m.name);
  f.Required("ms_per_frame", &m.ms_per_frame);
  m.failure.clear();
  f.Optional("failure", &m.failure);
  if (!m.failure.empty()) return;
  if (m.edge_method()) {
    f.Required("edges", &m.edges);
    f.Required("frontier_cells", &m.frontier_cells);
    f.Required("frontier_cells_into_walls", &m.frontier_cells_into_walls);
    f.Required("true_frontier_edges", &m.true_frontier_edges);
    f.Required("missed_unseen_floor", &m.missed_unseen_floor);
    f.Required("map_points", &m.map_points);
    f.Required("map_points_walls", &m.map_points_walls);
    f.Required("map_points_floor", &m.map_points_floor);
  } else {
    // Optional: run.json files written before cue histograms existed.
    m.cues.clear();
    f.Optional("cues", &m.cues);
    f.Required("tracks", &m.tracks);
    f.Required("lines_visible", &m.lines_visible);
    f.Required("lines_matched", &m.lines_matched);
    f.Required("floor_intersection", &m.floor_intersection);
    f.Required("floor_union", &m.floor_union);
    // Optional: run.json files written before continuity existed.
    m.edge_continuity.clear();
    f.Optional("edge_continuity", &m.edge_continuity);
  }
}

void to_json(json& j, const RunTiming& t) {
  j = {{"render_ms_per_frame", Round9(t.render_ms_per_frame)},
       {"oracle_ms_per_frame", Round9(t.oracle_ms_per_frame)},
       {"detect_ms_per_frame", Round9(t.detect_ms_per_frame)},
       {"baseline_ms_per_frame", Round9(t.baseline_ms_per_frame)},
       {"wall_s", Round9(t.wall_s)}};
}

void from_json(const json& j, RunTiming& t) {
  const Fields f(j);
  f.Required("render_ms_per_frame", &t.render_ms_per_frame);
  f.Required("oracle_ms_per_frame", &t.oracle_ms_per_frame);
  f.Required("detect_ms_per_frame", &t.detect_ms_per_frame);
  f.Required("baseline_ms_per_frame", &t.baseline_ms_per_frame);
  f.Required("wall_s", &t.wall_s);
}

void to_json(json& j, const RunRecord& run) {
  j = json::object();
  j["name"] = run.name;
  j["frontier_type"] = run.frontier_type;
  j["angle_deg"] = run.angle_deg;
  j["distance_m"] = run.distance_m;
  j["seed"] = run.seed;
  j["frames"] = run.frames;
  j["fps"] = run.fps;
  j["world"] = run.world;
  j["timing"] = run.timing;
  j["topdown"] = run.topdown;
  if (!run.sparse_map_image.empty()) j["sparse_map_image"] = run.sparse_map_image;
  j["overlays"] = json::array();
  for (const auto& [frame, file] : run.overlays) {
    j["overlays"].push_back({{"frame", frame}, {"file", file}});
  }
  j["methods"] = run.methods.empty() ? json::array() : json(run.methods);
}

namespace {

// "overlays": [{"frame": 4, "file": "overlay_0004.jpg"}, ...]
void ReadOverlays(const Fields& f, std::vector<std::pair<int, std::string>>* out) {
  std::vector<json> overlays;
  f.Required("overlays", &overlays);
  out->clear();
  for (size_t i = 0; i < overlays.size(); ++i) {
    try {
      const Fields o(overlays[i]);
      std::pair<int, std::string> overlay;
      o.Required("frame", &overlay.first);
      o.Required("file", &overlay.second);
      out->push_back(std::move(overlay));
    } catch (json_fields::FieldError& e) {
      e.path = json_fields::Join("overlays[" + std::to_string(i) + "]", e.path);
      throw;
    }
  }
}

}  // namespace

void from_json(const json& j, RunRecord& run) {
  const Fields f(j);
  f.Required("name", &run.name);
  f.Required("frontier_type", &run.frontier_type);
  f.Required("angle_deg", &run.angle_deg);
  f.Required("distance_m", &run.distance_m);
  f.Required("seed", &run.seed);
  f.Required("frames", &run.frames);
  f.Required("fps", &run.fps);
  ReadOverlays(f, &run.overlays);
  f.Required("world", &run.world);
  f.Required("timing", &run.timing);
  f.Required("topdown", &run.topdown);
  f.Optional("sparse_map_image", &run.sparse_map_image);
  f.Required("methods", &run.methods);
}

nlohmann::json RunRecordToJson(const RunRecord& run) { return run; }

Result<RunRecord> RunRecordFromJson(const nlohmann::json& j, const std::string& where) {
  return json_fields::Parse<RunRecord>(j, where);
}

Result<nlohmann::json> ParseJsonText(const std::string& text, const std::string& path) {
  MF_RETURN_IF_ERROR(CheckJsonDepth(text, path));
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    // Drop nlohmann's "[json.exception.parse_error.101] " tag.
    const size_t tag_end = what.find("] ");
    if (what.rfind("[json.exception.", 0) == 0 && tag_end != std::string::npos) {
      what = what.substr(tag_end + 2);
    }
    return Error{path + ": " + what};
  }
}

Result<nlohmann::json> ReadJsonFile(const std::string& path) {
  MF_ASSIGN_OR_RETURN(const std::string text, ReadFile(path));
  return ParseJsonText(text, path);
}

Result<RunRecord> ReadRunRecordFile(const std::string& path) {
  MF_ASSIGN_OR_RETURN(const nlohmann::json j, ReadJsonFile(path));
  return RunRecordFromJson(j, path);
}

void StripSeries(RunRecord* run) {
  for (MethodRecord& m : run->methods) {
    for (TrackRecord& t : m.tracks) {
      if (!t.frames.empty()) t.frame_count = static_cast<int>(t.frames.size());
      t.frames = {};
      t.p_filtered = {};
      t.p_smoothed = {};
      t.truth_at = {};
      t.labels = {};
    }
  }
}

namespace {

// Field lists written once for both directions: to_json puts each present
// field, from_json reads each as optional.
template <typename Counts, typename Visit>
void VisitTrackCounts(Counts& c, Visit visit) {
  visit("frames_pos", c.frames_pos);
  visit("frames_neg", c.frames_neg);
  visit("frame_fp", c.frame_fp);
  visit("frame_fn", c.frame_fn);
  visit("frame_fp_rate", c.frame_fp_rate);
  visit("frame_fn_rate", c.frame_fn_rate);
  visit("lines_visible", c.lines_visible);
  visit("lines_matched", c.lines_matched);
}

// CellCounts (edge methods) and SparseMapTotals share these fields.
template <typename Counts, typename Visit>
void VisitEdgeCounts(Counts& c, Visit visit) {
  visit("frontier_cells", c.frontier_cells);
  visit("frontier_cells_into_walls", c.frontier_cells_into_walls);
  visit("into_walls_rate", c.into_walls_rate);
  visit("true_frontier_edges", c.true_frontier_edges);
  visit("missed_unseen_floor", c.missed_unseen_floor);
  visit("map_points", c.map_points);
  visit("map_points_walls", c.map_points_walls);
  visit("map_points_floor", c.map_points_floor);
}

template <typename Timing, typename Visit>
void VisitTiming(Timing& t, Visit visit) {
  visit("frames", t.frames);
  visit("render_ms_per_frame", t.render_ms_per_frame);
  visit("oracle_ms_per_frame", t.oracle_ms_per_frame);
  visit("detect_ms_per_frame", t.detect_ms_per_frame);
  visit("baseline_ms_per_frame", t.baseline_ms_per_frame);
  visit("wall_s", t.wall_s);
}

// Visitors for the two directions.
auto Putter(json& j) {
  return [&j](const char* key, const auto& value) { Put(j, key, value); };
}
auto OptionalReader(const Fields& f) {
  return [&f](const char* key, auto& value) { f.Optional(key, &value); };
}

}  // namespace

void to_json(json& j, const AltLabels& a) {
  j = {{"tracks_pos", a.tracks_pos}, {"tracks_neg", a.tracks_neg}, {"fp", a.fp},
       {"fn", a.fn},                 {"fp_rate", a.fp_rate},       {"fn_rate", a.fn_rate},
       {"labels_differ", a.labels_differ}};
}

void from_json(const json& j, AltLabels& a) {
  const Fields f(j);
  f.Required("fp", &a.fp);
  f.Required("tracks_neg", &a.tracks_neg);
  CheckCount(a.fp, "fp", a.tracks_neg, "tracks_neg");
  f.Required("fn", &a.fn);
  f.Required("tracks_pos", &a.tracks_pos);
  CheckCount(a.fn, "fn", a.tracks_pos, "tracks_pos");
  f.Required("fp_rate", &a.fp_rate);
  f.Required("fn_rate", &a.fn_rate);
  f.Required("labels_differ", &a.labels_differ);
}

void to_json(json& j, const CueAuc& c) { j = {{"auc", c.auc}, {"steps", c.steps}}; }

void from_json(const json& j, CueAuc& c) {
  const Fields f(j);
  f.Required("auc", &c.auc);
  f.Required("steps", &c.steps);
}

void to_json(json& j, const OracleLabels& o) {
  j = {{"version", o.version}, {"alt_version", o.alt_version}};
}

void from_json(const json& j, OracleLabels& o) {
  const Fields f(j);
  f.Required("version", &o.version);
  f.Required("alt_version", &o.alt_version);
}

void to_json(json& j, const CellCounts& c) {
  j = json::object();
  Put(j, "runs", c.runs);
  Put(j, "failed_runs", c.failed_runs);
  j["tracks_pos"] = c.tracks_pos;
  j["tracks_neg"] = c.tracks_neg;
  j["fp"] = c.fp;
  j["fn"] = c.fn;
  Put(j, "fp_rate", c.fp_rate);
  Put(j, "fn_rate", c.fn_rate);
  Put(j, "fp_ci95", c.fp_ci95);
  Put(j, "fn_ci95", c.fn_ci95);
  j["latency_frames_median"] = OrNull(c.latency_frames_median);
  j["latency_m_median"] = OrNull(c.latency_m_median);
  if (c.edge_method) {
    VisitEdgeCounts(c, Putter(j));
    return;
  }
  VisitTrackCounts(c, Putter(j));
  j["line_recall"] = OrNull(c.line_recall);
  j["floor_iou"] = OrNull(c.floor_iou);
  j["track_purity"] = OrNull(c.track_purity);
  j["continuity_median"] = OrNull(c.continuity_median);
  Put(j, "continuity_edges", c.continuity_edges);
  Put(j, "alt_labels", c.alt_labels);
}

void from_json(const json& j, CellCounts& c) {
  const Fields f(j);
  f.Optional("runs", &c.runs);
  f.Optional("failed_runs", &c.failed_runs);
  f.Required("fp", &c.fp);
  f.Required("tracks_neg", &c.tracks_neg);
  CheckCount(c.fp, "fp", c.tracks_neg, "tracks_neg");
  f.Required("fn", &c.fn);
  f.Required("tracks_pos", &c.tracks_pos);
  CheckCount(c.fn, "fn", c.tracks_pos, "tracks_pos");
  f.Optional("fp_rate", &c.fp_rate);
  f.Optional("fn_rate", &c.fn_rate);
  f.Optional("fp_ci95", &c.fp_ci95);
  if (c.fp_ci95 && c.fp_ci95->size() != 2) Fields::Fail("fp_ci95", "expected [low, high]");
  f.Optional("fn_ci95", &c.fn_ci95);
  if (c.fn_ci95 && c.fn_ci95->size() != 2) Fields::Fail("fn_ci95", "expected [low, high]");
  f.Optional("latency_frames_median", &c.latency_frames_median);
  f.Optional("latency_m_median", &c.latency_m_median);
  VisitTrackCounts(c, OptionalReader(f));
  if (c.frame_fp && c.frames_neg) CheckCount(*c.frame_fp, "frame_fp", *c.frames_neg, "frames_neg");
  if (c.frame_fn && c.frames_pos) CheckCount(*c.frame_fn, "frame_fn", *c.frames_pos, "frames_pos");
  f.Optional("line_recall", &c.line_recall);
  f.Optional("floor_iou", &c.floor_iou);
  f.Optional("track_purity", &c.track_purity);
  f.Optional("continuity_median", &c.continuity_median);
  f.Optional("continuity_edges", &c.continuity_edges);
  f.Optional("alt_labels", &c.alt_labels);
  VisitEdgeCounts(c, OptionalReader(f));
  c.edge_method = c.frontier_cells.has_value();
}

void to_json(json& j, const ResultsCell& c) {
  j = c.counts;
  j["frontier_type"] = c.frontier_type;
  j["angle_deg"] = c.angle_deg;
  j["distance_m"] = c.distance_m;
}

void from_json(const json& j, ResultsCell& c) {
  const Fields f(j);
  f.Required("frontier_type", &c.frontier_type);
  f.Required("angle_deg", &c.angle_deg);
  f.Required("distance_m", &c.distance_m);
  from_json(j, c.counts);
}

void to_json(json& j, const ResultsMethod& m) {
  j = json::object();
  j["name"] = m.name;
  j["mode"] = m.mode;
  j["cells"] = m.cells.empty() ? json::array() : json(m.cells);
  Put(j, "totals", m.totals);
  if (m.cue_auc) {
    json auc = json::object();
    for (const auto& [name, a] : *m.cue_auc) auc[name] = a;
    j["cue_auc"] = auc;
  }
  Put(j, "ms_per_frame", m.ms_per_frame);
  Put(j, "failures", m.failures);
}

void from_json(const json& j, ResultsMethod& m) {
  const Fields f(j);
  f.Required("name", &m.name);
  f.Optional("mode", &m.mode);
  f.Required("cells", &m.cells);
  f.Optional("totals", &m.totals);
  m.cue_auc.reset();
  ReadObjectAt(f, j, "cue_auc", [&j, &m](const Fields&) {
    std::map<std::string, CueAuc> auc;
    for (const auto& [name, value] : j.at("cue_auc").items()) {
      json_fields::ReadAt(value, name, &auc[name]);
    }
    m.cue_auc = std::move(auc);
  });
  f.Optional("ms_per_frame", &m.ms_per_frame);
  f.Optional("failures", &m.failures);
}

void to_json(json& j, const RunFailure& r) { j = {{"run", r.run}, {"reason", r.reason}}; }

void from_json(const json& j, RunFailure& r) {
  const Fields f(j);
  f.Required("run", &r.run);
  f.Required("reason", &r.reason);
}

void to_json(json& j, const ResultsRun& r) {
  j = {{"name", r.name}, {"dir", r.dir}, {"frontier_type", r.frontier_type}};
  Put(j, "angle_deg", r.angle_deg);
  Put(j, "distance_m", r.distance_m);
  Put(j, "seed", r.seed);
  Put(j, "frames", r.frames);
}

void from_json(const json& j, ResultsRun& r) {
  const Fields f(j);
  f.Required("name", &r.name);
  f.Optional("dir", &r.dir);
  f.Optional("frontier_type", &r.frontier_type);
  f.Optional("angle_deg", &r.angle_deg);
  f.Optional("distance_m", &r.distance_m);
  f.Optional("seed", &r.seed);
  f.Optional("frames", &r.frames);
}

void to_json(json& j, const ResultsTiming& t) {
  j = json::object();
  VisitTiming(t, Putter(j));
}

void from_json(const json& j, ResultsTiming& t) {
  const Fields f(j);
  VisitTiming(t, OptionalReader(f));
}

void to_json(json& j, const SparseMapTotals& s) {
  j = json::object();
  VisitEdgeCounts(s, Putter(j));
}

void from_json(const json& j, SparseMapTotals& s) {
  const Fields f(j);
  VisitEdgeCounts(s, OptionalReader(f));
}

void to_json(json& j, const Results& r) {
  j = json::object();
  j["suite"] = r.suite;
  j["version"] = r.version;
  j["model"] = r.model;
  if (r.method_models) j["method_models"] = *r.method_models;
  if (r.shard_index || r.shard_count) {
    json shard = json::object();
    Put(shard, "index", r.shard_index);
    Put(shard, "count", r.shard_count);
    j["shard"] = shard;
  }
  Put(j, "methods_requested", r.methods_requested);
  Put(j, "max_frames", r.max_frames);
  Put(j, "oracle_labels", r.oracle_labels);
  Put(j, "opencv_threads", r.opencv_threads);
  j["runs"] = r.runs.empty() ? json::array() : json(r.runs);
  j["methods"] = r.methods.empty() ? json::array() : json(r.methods);
  Put(j, "sparse_map", r.sparse_map);
  Put(j, "timing", r.timing);
}

void from_json(const json& j, Results& r) {
  const Fields f(j);
  f.Optional("suite", &r.suite);
  f.Optional("version", &r.version);
  f.Optional("model", &r.model);
  if (f.Has("method_models")) {
    const json& mm = j.at("method_models");
    if (!mm.is_object()) Fields::Fail("method_models", "expected an object");
    std::map<std::string, std::string> models;
    for (const auto& [name, file] : mm.items()) {
      std::string path;
      json_fields::ReadAt(file, "method_models." + name, &path);
      models[name] = path;
    }
    r.method_models = std::move(models);
  }
  ReadObjectAt(f, j, "shard", [&r](const Fields& shard) {
    shard.Optional("index", &r.shard_index);
    shard.Optional("count", &r.shard_count);
  });
  f.Optional("methods_requested", &r.methods_requested);
  f.Optional("max_frames", &r.max_frames);
  f.Optional("oracle_labels", &r.oracle_labels);
  f.Optional("opencv_threads", &r.opencv_threads);
  f.Optional("runs", &r.runs);
  f.Optional("methods", &r.methods);
  f.Optional("sparse_map", &r.sparse_map);
  f.Optional("timing", &r.timing);
}

Result<Results> ResultsFromJson(const nlohmann::json& j) {
  return json_fields::Parse<Results>(j, "");
}

nlohmann::json AggregateResults(std::vector<RunRecord> runs, const ResultsMeta& meta) {
  std::sort(runs.begin(), runs.end(),
            [](const RunRecord& a, const RunRecord& b) { return a.name < b.name; });
  Results results;
  results.suite = meta.suite;
  results.version = meta.version;
  results.model = meta.model;
  if (!meta.method_models.empty()) results.method_models = meta.method_models;
  results.shard_index = meta.shard_index;
  results.shard_count = meta.shard_count;
  results.methods_requested = meta.methods;
  results.max_frames = meta.max_frames;
  results.oracle_labels = OracleLabels{meta.label_version, meta.label_version == 2 ? 1 : 2};
  results.opencv_threads = meta.opencv_threads;
  for (const RunRecord& r : runs) {
    ResultsRun entry;
    entry.name = r.name;
    entry.dir = RunDirName(r.name);
    entry.frontier_type = r.frontier_type;
    entry.angle_deg = r.angle_deg;
    entry.distance_m = r.distance_m;
    entry.seed = r.seed;
    entry.frames = r.frames;
    results.runs.push_back(std::move(entry));
  }
  // Methods in the order of the first run's records.
  std::vector<std::string> method_names;
  for (const RunRecord& r : runs) {
    for (const MethodRecord& m : r.methods) {
      if (std::find(method_names.begin(), method_names.end(), m.name) == method_names.end()) {
        method_names.push_back(m.name);
      }
    }
  }
  using CellKey = std::tuple<int, std::string, double, double>;
  for (const std::string& name : method_names) {
    const bool edge_method = IsMapMethod(name);
    const std::vector<std::pair<std::string, bool>> modes =
        edge_method ? std::vector<std::pair<std::string, bool>>{{"map", false}}
                    : std::vector<std::pair<std::string, bool>>{{"filtering", false},
                                                                {"smoothing", true}};
    for (const auto& [mode, smoothing] : modes) {
      std::map<CellKey, Counts> cells;
      Counts totals;
      for (const RunRecord& r : runs) {
        for (const MethodRecord& m : r.methods) {
          if (m.name != name) continue;
          const CellKey key{TypeRank(r.frontier_type), r.frontier_type, r.angle_deg,
                            r.distance_m};
          AddRun(m, smoothing, &cells[key]);
          AddRun(m, smoothing, &totals);
        }
      }
      ResultsMethod method;
      method.name = name;
      method.mode = mode;
      for (const auto& [key, counts] : cells) {
        method.cells.push_back({std::get<1>(key), std::get<2>(key), std::get<3>(key),
                                ToCellCounts(counts, edge_method)});
      }
      method.totals = ToCellCounts(totals, edge_method);
      if (!edge_method) {
        // Per-step AUC of each cue, pooled over the runs.
        std::vector<CueHistogram> pooled;
        for (const RunRecord& r : runs) {
          for (const MethodRecord& m : r.methods) {
            if (m.name != name) continue;
            for (const CueHistogram& c : m.cues) {
              auto it = std::find_if(pooled.begin(), pooled.end(),
                                     [&](const CueHistogram& p) { return p.name == c.name; });
              if (it == pooled.end()) {
                pooled.push_back(c);
                continue;
              }
              if (it->pos.empty()) it->pos.assign(c.pos.size(), 0), it->neg.assign(c.neg.size(), 0);
              for (size_t b = 0; b < c.pos.size() && b < it->pos.size(); ++b) {
                it->pos[b] += c.pos[b];
                it->neg[b] += c.neg[b];
              }
            }
          }
        }
        std::map<std::string, CueAuc> auc;
        for (const CueHistogram& c : pooled) auc[c.name] = CueAuc{Round9(c.Auc()), c.Steps()};
        method.cue_auc = std::move(auc);
      }
      // Time inside the method, frame-weighted over the runs (wall clock).
      double ms = 0;
      long frames = 0;
      for (const RunRecord& r : runs) {
        for (const MethodRecord& m : r.methods) {
          if (m.name != name) continue;
          ms += m.ms_per_frame * r.frames;
          frames += r.frames;
        }
      }
      method.ms_per_frame = frames > 0 ? Round9(ms / frames) : 0.0;
      std::vector<RunFailure> failures;
      for (const RunRecord& r : runs) {
        for (const MethodRecord& m : r.methods) {
          if (m.name == name && !m.failure.empty()) failures.push_back({r.name, m.failure});
        }
      }
      if (!failures.empty()) method.failures = std::move(failures);
      results.methods.push_back(std::move(method));
    }
    if (edge_method) {
      const CellCounts& t = *results.methods.back().totals;
      SparseMapTotals sparse;  // the totals' fields of the same names
      VisitEdgeCounts(sparse, [&t](const char* key, auto& value) {
        VisitEdgeCounts(t, [&](const char* from, const auto& v) {
          if (std::string(from) == key) value = v;
        });
      });
      results.sparse_map = sparse;
    }
  }
  RunTiming sum;
  long frames = 0;
  for (const RunRecord& r : runs) {
    frames += r.frames;
    sum.render_ms_per_frame += r.timing.render_ms_per_frame * r.frames;
    sum.oracle_ms_per_frame += r.timing.oracle_ms_per_frame * r.frames;
    sum.detect_ms_per_frame += r.timing.detect_ms_per_frame * r.frames;
    sum.baseline_ms_per_frame += r.timing.baseline_ms_per_frame * r.frames;
  }
  auto per_frame = [frames](double total) { return frames > 0 ? Round9(total / frames) : 0.0; };
  ResultsTiming timing;
  timing.frames = frames;
  timing.render_ms_per_frame = per_frame(sum.render_ms_per_frame);
  timing.oracle_ms_per_frame = per_frame(sum.oracle_ms_per_frame);
  timing.detect_ms_per_frame = per_frame(sum.detect_ms_per_frame);
  timing.baseline_ms_per_frame = per_frame(sum.baseline_ms_per_frame);
  timing.wall_s = Round9(meta.wall_s);
  results.timing = timing;
  return results;
}

}  // namespace monofrontier::scoring
