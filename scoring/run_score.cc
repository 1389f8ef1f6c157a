#include "scoring/run_score.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

namespace monofrontier::scoring {
namespace {

using nlohmann::json;

json OptionalJson(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
json OptionalJson(const std::optional<int>& v) { return v ? json(*v) : json(nullptr); }

std::optional<double> Median(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Rounds to 1e-9 so results.json does not print 17 digits of noise; the
// value is still deterministic.
double Round9(double x) { return std::round(x * 1e9) / 1e9; }

// Field readers that say where and what (`run.json: methods[0].tracks[3].id:
// expected an integer`).
class Reader {
 public:
  explicit Reader(std::string where) : where_(std::move(where)) {}
  std::optional<Error> error;

  const json* Field(const json& object, const std::string& path, const char* key) {
    if (error) return nullptr;
    if (!object.is_object()) {
      Fail(path, "expected an object");
      return nullptr;
    }
    const auto it = object.find(key);
    if (it == object.end()) {
      Fail(Join(path, key), "missing");
      return nullptr;
    }
    return &*it;
  }
  double Number(const json& o, const std::string& path, const char* key) {
    const json* v = Field(o, path, key);
    if (!v) return 0;
    if (!v->is_number()) return Fail(Join(path, key), "expected a number"), 0;
    return v->get<double>();
  }
  long long Integer(const json& o, const std::string& path, const char* key) {
    const json* v = Field(o, path, key);
    if (!v) return 0;
    if (!v->is_number_integer()) return Fail(Join(path, key), "expected an integer"), 0;
    return v->get<long long>();
  }
  bool Bool(const json& o, const std::string& path, const char* key) {
    const json* v = Field(o, path, key);
    if (!v) return false;
    if (!v->is_boolean()) return Fail(Join(path, key), "expected true or false"), false;
    return v->get<bool>();
  }
  std::string String(const json& o, const std::string& path, const char* key) {
    const json* v = Field(o, path, key);
    if (!v) return "";
    if (!v->is_string()) return Fail(Join(path, key), "expected a string"), "";
    return v->get<std::string>();
  }
  // An EdgeKindName; "" is none when `empty_ok`.
  std::optional<EdgeKind> Kind(const json& o, const std::string& path, const char* key,
                               bool empty_ok) {
    const std::string name = String(o, path, key);
    if (error || (empty_ok && name.empty())) return std::nullopt;
    const std::optional<EdgeKind> kind = ParseEdgeKind(name);
    if (!kind) Fail(Join(path, key), "unknown edge kind \"" + name + "\"");
    return kind;
  }
  template <typename T>
  std::optional<T> Optional(const json& o, const std::string& path, const char* key) {
    const json* v = Field(o, path, key);
    if (!v || v->is_null()) return std::nullopt;
    if (!v->is_number()) return Fail(Join(path, key), "expected a number or null"), std::nullopt;
    return v->get<T>();
  }
  template <typename T>
  std::vector<T> Array(const json& o, const std::string& path, const char* key) {
    std::vector<T> out;
    const json* v = Field(o, path, key);
    if (!v) return out;
    if (!v->is_array()) return Fail(Join(path, key), "expected an array"), out;
    for (size_t i = 0; i < v->size(); ++i) {
      const json& e = (*v)[i];
      if (!e.is_number()) {
        Fail(Join(path, key) + "[" + std::to_string(i) + "]", "expected a number");
        return out;
      }
      out.push_back(e.get<T>());
    }
    return out;
  }
  const json& List(const json& o, const std::string& path, const char* key) {
    static const json kEmpty = json::array();
    const json* v = Field(o, path, key);
    if (!v) return kEmpty;
    if (!v->is_array()) return Fail(Join(path, key), "expected an array"), kEmpty;
    return *v;
  }
  void Fail(const std::string& path, const std::string& what) {
    if (!error) error = Error{where_ + ": " + path + ": " + what};
  }
  static std::string Join(const std::string& path, const char* key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  std::string where_;
};

std::string Index(const std::string& path, const char* key, size_t i) {
  return Reader::Join(path, key) + "[" + std::to_string(i) + "]";
}

// Counts summed over runs of one cell (or all runs).
struct Counts {
  int runs = 0;
  int tracks_pos = 0, tracks_neg = 0, fp = 0, fn = 0;
  long frames_pos = 0, frames_neg = 0, frame_fp = 0, frame_fn = 0;
  long lines_visible = 0, lines_matched = 0;
  // Under the oracle's other label version, and how many track labels it changes.
  int alt_pos = 0, alt_neg = 0, alt_fp = 0, alt_fn = 0, labels_differ = 0;
  // Track purity: frames matched to the track's edge over all track frames.
  long purity_matched = 0, purity_frames = 0;
  double floor_i = 0, floor_u = 0;
  std::vector<double> latency_frames, latency_m;
  long frontier_cells = 0, into_walls = 0, true_frontier_edges = 0, missed_unseen = 0,
       map_points = 0, map_points_walls = 0, map_points_floor = 0;
};

void AddRun(const MethodRecord& m, bool smoothing, Counts* c) {
  ++c->runs;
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
    c->purity_frames += t.last_frame - t.first_frame + 1;
    const TrackRecord::FrameCounts& f = smoothing ? t.frames_smoothing : t.frames_filtering;
    c->frames_pos += f.pos;
    c->frames_neg += f.neg;
    c->frame_fp += f.fp;
    c->frame_fn += f.fn;
  }
  c->lines_visible += m.lines_visible;
  c->lines_matched += m.lines_matched;
  c->floor_i += m.floor_intersection;
  c->floor_u += m.floor_union;
}

json CountsJson(const Counts& c, bool edge_method) {
  auto rate = [](long k, long n) { return n > 0 ? Round9(static_cast<double>(k) / n) : 0.0; };
  const auto fp_ci = WilsonInterval(c.fp, c.tracks_neg);
  const auto fn_ci = WilsonInterval(c.fn, c.tracks_pos);
  json j;
  j["runs"] = c.runs;
  j["tracks_pos"] = c.tracks_pos;
  j["tracks_neg"] = c.tracks_neg;
  j["fp"] = c.fp;
  j["fn"] = c.fn;
  j["fp_rate"] = rate(c.fp, c.tracks_neg);
  j["fn_rate"] = rate(c.fn, c.tracks_pos);
  j["fp_ci95"] = {Round9(fp_ci.first), Round9(fp_ci.second)};
  j["fn_ci95"] = {Round9(fn_ci.first), Round9(fn_ci.second)};
  const auto lf = Median(c.latency_frames);
  const auto lm = Median(c.latency_m);
  j["latency_frames_median"] = lf ? json(Round9(*lf)) : json(nullptr);
  j["latency_m_median"] = lm ? json(Round9(*lm)) : json(nullptr);
  if (edge_method) {
    j["frontier_cells"] = c.frontier_cells;
    j["frontier_cells_into_walls"] = c.into_walls;
    j["into_walls_rate"] = rate(c.into_walls, c.frontier_cells);
    j["true_frontier_edges"] = c.true_frontier_edges;
    j["missed_unseen_floor"] = c.missed_unseen;
    j["map_points"] = c.map_points;
    j["map_points_walls"] = c.map_points_walls;
    j["map_points_floor"] = c.map_points_floor;
    return j;
  }
  j["frames_pos"] = c.frames_pos;
  j["frames_neg"] = c.frames_neg;
  j["frame_fp"] = c.frame_fp;
  j["frame_fn"] = c.frame_fn;
  j["frame_fp_rate"] = rate(c.frame_fp, c.frames_neg);
  j["frame_fn_rate"] = rate(c.frame_fn, c.frames_pos);
  j["lines_visible"] = c.lines_visible;
  j["lines_matched"] = c.lines_matched;
  j["line_recall"] = c.lines_visible > 0 ? json(rate(c.lines_matched, c.lines_visible))
                                         : json(nullptr);
  j["floor_iou"] = c.floor_u > 0 ? json(Round9(c.floor_i / c.floor_u)) : json(nullptr);
  j["track_purity"] = c.purity_frames > 0 ? json(rate(c.purity_matched, c.purity_frames))
                                          : json(nullptr);
  j["alt_labels"] = {{"tracks_pos", c.alt_pos},
                     {"tracks_neg", c.alt_neg},
                     {"fp", c.alt_fp},
                     {"fn", c.alt_fn},
                     {"fp_rate", rate(c.alt_fp, c.alt_neg)},
                     {"fn_rate", rate(c.alt_fn, c.alt_pos)},
                     {"labels_differ", c.labels_differ}};
  return j;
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

nlohmann::json RunRecordToJson(const RunRecord& run) {
  json j;
  j["name"] = run.name;
  j["frontier_type"] = run.frontier_type;
  j["angle_deg"] = run.angle_deg;
  j["distance_m"] = run.distance_m;
  j["seed"] = run.seed;
  j["frames"] = run.frames;
  j["fps"] = run.fps;
  j["world"] = run.world;
  j["timing"] = {{"render_ms_per_frame", Round9(run.timing.render_ms_per_frame)},
                 {"oracle_ms_per_frame", Round9(run.timing.oracle_ms_per_frame)},
                 {"detect_ms_per_frame", Round9(run.timing.detect_ms_per_frame)},
                 {"baseline_ms_per_frame", Round9(run.timing.baseline_ms_per_frame)},
                 {"wall_s", Round9(run.timing.wall_s)}};
  j["topdown"] = run.topdown;
  if (!run.sparse_map_image.empty()) j["sparse_map_image"] = run.sparse_map_image;
  j["overlays"] = json::array();
  for (const auto& [frame, file] : run.overlays) {
    j["overlays"].push_back({{"frame", frame}, {"file", file}});
  }
  j["methods"] = json::array();
  for (const MethodRecord& m : run.methods) {
    json jm;
    jm["name"] = m.name;
    jm["ms_per_frame"] = Round9(m.ms_per_frame);
    if (m.edge_method()) {
      jm["edges"] = json::array();
      for (const EdgeDecision& e : m.edges) {
        jm["edges"].push_back({{"edge_id", e.edge_id},
                               {"edge_kind", EdgeKindName(e.edge_kind)},
                               {"truth", e.truth},
                               {"decision", e.decision},
                               {"last_frame", e.last_frame}});
      }
      jm["frontier_cells"] = m.frontier_cells;
      jm["frontier_cells_into_walls"] = m.frontier_cells_into_walls;
      jm["true_frontier_edges"] = m.true_frontier_edges;
      jm["missed_unseen_floor"] = m.missed_unseen_floor;
      jm["map_points"] = m.map_points;
      jm["map_points_walls"] = m.map_points_walls;
      jm["map_points_floor"] = m.map_points_floor;
    } else {
      jm["cues"] = json::array();
      for (const CueHistogram& c : m.cues) {
        jm["cues"].push_back({{"name", c.name}, {"lo", c.lo}, {"hi", c.hi}, {"pos", c.pos},
                              {"neg", c.neg}});
      }
      jm["tracks"] = json::array();
      for (const TrackRecord& t : m.tracks) {
        json jt;
        jt["id"] = t.id;
        jt["first_frame"] = t.first_frame;
        jt["last_frame"] = t.last_frame;
        jt["edge_id"] = t.edge_id;
        jt["edge_kind"] = t.edge_kind ? EdgeKindName(*t.edge_kind) : "";
        jt["truth"] = t.truth;
        jt["truth_alt"] = t.truth_alt;
        jt["matched_frames"] = t.matched_frames;
        jt["filtering"] = t.filtering;
        jt["smoothing"] = t.smoothing;
        jt["latency_frames"] = OptionalJson(t.latency_frames);
        jt["latency_m"] = OptionalJson(t.latency_m);
        jt["frames"] = t.frames;
        json pf = json::array(), ps = json::array();
        for (double p : t.p_filtered) pf.push_back(Round9(p));
        for (double p : t.p_smoothed) ps.push_back(Round9(p));
        jt["p_filtered"] = pf;
        jt["p_smoothed"] = ps;
        jt["truth_at"] = t.truth_at;
        jt["labels"] = t.labels;
        auto counts = [](const TrackRecord::FrameCounts& c) {
          return json::array({c.pos, c.neg, c.fp, c.fn});
        };
        jt["frame_counts"] = {{"filtering", counts(t.frames_filtering)},
                              {"smoothing", counts(t.frames_smoothing)}};
        jm["tracks"].push_back(std::move(jt));
      }
      jm["lines_visible"] = m.lines_visible;
      jm["lines_matched"] = m.lines_matched;
      jm["floor_intersection"] = m.floor_intersection;
      jm["floor_union"] = m.floor_union;
      jm["floor_iou"] =
          m.floor_union > 0 ? json(Round9(m.floor_intersection / m.floor_union)) : json(nullptr);
    }
    j["methods"].push_back(std::move(jm));
  }
  return j;
}

Result<RunRecord> RunRecordFromJson(const nlohmann::json& j, const std::string& where) {
  Reader r(where);
  RunRecord run;
  run.name = r.String(j, "", "name");
  run.frontier_type = r.String(j, "", "frontier_type");
  run.angle_deg = r.Number(j, "", "angle_deg");
  run.distance_m = r.Number(j, "", "distance_m");
  run.seed = r.Integer(j, "", "seed");
  run.frames = static_cast<int>(r.Integer(j, "", "frames"));
  run.fps = r.Number(j, "", "fps");
  run.world = r.String(j, "", "world");
  if (const json* t = r.Field(j, "", "timing")) {
    run.timing.render_ms_per_frame = r.Number(*t, "timing", "render_ms_per_frame");
    run.timing.oracle_ms_per_frame = r.Number(*t, "timing", "oracle_ms_per_frame");
    run.timing.detect_ms_per_frame = r.Number(*t, "timing", "detect_ms_per_frame");
    run.timing.baseline_ms_per_frame = r.Number(*t, "timing", "baseline_ms_per_frame");
    run.timing.wall_s = r.Number(*t, "timing", "wall_s");
  }
  run.topdown = r.String(j, "", "topdown");
  if (j.is_object() && j.contains("sparse_map_image")) {
    run.sparse_map_image = r.String(j, "", "sparse_map_image");
  }
  const json& overlays = r.List(j, "", "overlays");
  for (size_t i = 0; i < overlays.size(); ++i) {
    const std::string p = Index("", "overlays", i);
    run.overlays.emplace_back(static_cast<int>(r.Integer(overlays[i], p, "frame")),
                              r.String(overlays[i], p, "file"));
  }
  const json& methods = r.List(j, "", "methods");
  for (size_t i = 0; i < methods.size() && !r.error; ++i) {
    const std::string p = Index("", "methods", i);
    MethodRecord m;
    m.name = r.String(methods[i], p, "name");
    m.ms_per_frame = r.Number(methods[i], p, "ms_per_frame");
    if (m.edge_method()) {
      const json& edges = r.List(methods[i], p, "edges");
      for (size_t k = 0; k < edges.size() && !r.error; ++k) {
        const std::string pe = Index(p, "edges", k);
        EdgeDecision e;
        e.edge_id = static_cast<int>(r.Integer(edges[k], pe, "edge_id"));
        e.edge_kind = r.Kind(edges[k], pe, "edge_kind", /*empty_ok=*/false).value_or(e.edge_kind);
        e.truth = r.Bool(edges[k], pe, "truth");
        e.decision = r.Bool(edges[k], pe, "decision");
        e.last_frame = static_cast<int>(r.Integer(edges[k], pe, "last_frame"));
        m.edges.push_back(e);
      }
      m.frontier_cells = r.Integer(methods[i], p, "frontier_cells");
      m.frontier_cells_into_walls = r.Integer(methods[i], p, "frontier_cells_into_walls");
      m.true_frontier_edges = r.Integer(methods[i], p, "true_frontier_edges");
      m.missed_unseen_floor = r.Integer(methods[i], p, "missed_unseen_floor");
      m.map_points = r.Integer(methods[i], p, "map_points");
      m.map_points_walls = r.Integer(methods[i], p, "map_points_walls");
      m.map_points_floor = r.Integer(methods[i], p, "map_points_floor");
    } else {
      // Optional: run.json files written before cue histograms existed.
      static const json kNoCues = json::array();
      const json& cues = methods[i].is_object() && methods[i].contains("cues")
                             ? r.List(methods[i], p, "cues")
                             : kNoCues;
      for (size_t k = 0; k < cues.size() && !r.error; ++k) {
        const std::string pc = Index(p, "cues", k);
        CueHistogram c;
        c.name = r.String(cues[k], pc, "name");
        c.lo = r.Number(cues[k], pc, "lo");
        c.hi = r.Number(cues[k], pc, "hi");
        c.pos = r.Array<long>(cues[k], pc, "pos");
        c.neg = r.Array<long>(cues[k], pc, "neg");
        if (!r.error && (c.pos.size() != c.neg.size() ||
                         (!c.pos.empty() && c.pos.size() != CueHistogram::kBins) ||
                         !(c.hi > c.lo))) {
          r.Fail(pc, "expected " + std::to_string(CueHistogram::kBins) +
                         " counts in pos and neg and hi > lo");
        }
        m.cues.push_back(std::move(c));
      }
      const json& tracks = r.List(methods[i], p, "tracks");
      for (size_t k = 0; k < tracks.size() && !r.error; ++k) {
        const std::string pt = Index(p, "tracks", k);
        const json& jt = tracks[k];
        TrackRecord t;
        t.id = static_cast<int>(r.Integer(jt, pt, "id"));
        t.first_frame = static_cast<int>(r.Integer(jt, pt, "first_frame"));
        t.last_frame = static_cast<int>(r.Integer(jt, pt, "last_frame"));
        t.edge_id = static_cast<int>(r.Integer(jt, pt, "edge_id"));
        t.edge_kind = r.Kind(jt, pt, "edge_kind", /*empty_ok=*/true);
        t.truth = r.Bool(jt, pt, "truth");
        // Optional: written since oracle label version 2.
        t.truth_alt = jt.is_object() && jt.contains("truth_alt") ? r.Bool(jt, pt, "truth_alt")
                                                                 : t.truth;
        t.matched_frames = jt.is_object() && jt.contains("matched_frames")
                               ? static_cast<int>(r.Integer(jt, pt, "matched_frames"))
                               : 0;
        t.filtering = r.Bool(jt, pt, "filtering");
        t.smoothing = r.Bool(jt, pt, "smoothing");
        t.latency_frames = r.Optional<int>(jt, pt, "latency_frames");
        t.latency_m = r.Optional<double>(jt, pt, "latency_m");
        t.frames = r.Array<int>(jt, pt, "frames");
        t.p_filtered = r.Array<double>(jt, pt, "p_filtered");
        t.p_smoothed = r.Array<double>(jt, pt, "p_smoothed");
        t.truth_at = r.Array<int>(jt, pt, "truth_at");
        t.labels = r.Array<int>(jt, pt, "labels");
        if (const json* fc = r.Field(jt, pt, "frame_counts")) {
          const std::string pc = Reader::Join(pt, "frame_counts");
          for (auto [key, out] : {std::pair<const char*, TrackRecord::FrameCounts*>{
                                      "filtering", &t.frames_filtering},
                                  {"smoothing", &t.frames_smoothing}}) {
            const std::vector<int> v = r.Array<int>(*fc, pc, key);
            if (!r.error && v.size() != 4) r.Fail(Reader::Join(pc, key), "expected 4 counts");
            if (r.error) break;
            *out = {v[0], v[1], v[2], v[3]};
          }
        }
        m.tracks.push_back(std::move(t));
      }
      m.lines_visible = r.Integer(methods[i], p, "lines_visible");
      m.lines_matched = r.Integer(methods[i], p, "lines_matched");
      m.floor_intersection = r.Number(methods[i], p, "floor_intersection");
      m.floor_union = r.Number(methods[i], p, "floor_union");
    }
    run.methods.push_back(std::move(m));
  }
  if (r.error) return *r.error;
  return run;
}

void StripSeries(RunRecord* run) {
  for (MethodRecord& m : run->methods) {
    for (TrackRecord& t : m.tracks) {
      t.frames = {};
      t.p_filtered = {};
      t.p_smoothed = {};
      t.truth_at = {};
      t.labels = {};
    }
  }
}

nlohmann::json AggregateResults(std::vector<RunRecord> runs, const ResultsMeta& meta) {
  std::sort(runs.begin(), runs.end(),
            [](const RunRecord& a, const RunRecord& b) { return a.name < b.name; });
  json j;
  j["suite"] = meta.suite;
  j["version"] = meta.version;
  j["model"] = meta.model;
  j["shard"] = {{"index", meta.shard_index}, {"count", meta.shard_count}};
  j["methods_requested"] = meta.methods;
  j["max_frames"] = meta.max_frames;
  j["oracle_labels"] = {{"version", meta.label_version},
                        {"alt_version", meta.label_version == 2 ? 1 : 2}};
  j["opencv_threads"] = meta.opencv_threads;
  j["runs"] = json::array();
  for (const RunRecord& r : runs) {
    j["runs"].push_back({{"name", r.name},
                         {"dir", RunDirName(r.name)},
                         {"frontier_type", r.frontier_type},
                         {"angle_deg", r.angle_deg},
                         {"distance_m", r.distance_m},
                         {"seed", r.seed},
                         {"frames", r.frames}});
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
  j["methods"] = json::array();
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
      json jm;
      jm["name"] = name;
      jm["mode"] = mode;
      jm["cells"] = json::array();
      for (const auto& [key, counts] : cells) {
        json c;
        c["frontier_type"] = std::get<1>(key);
        c["angle_deg"] = std::get<2>(key);
        c["distance_m"] = std::get<3>(key);
        c.update(CountsJson(counts, edge_method));
        jm["cells"].push_back(std::move(c));
      }
      jm["totals"] = CountsJson(totals, edge_method);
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
        json auc = json::object();
        for (const CueHistogram& c : pooled) {
          auc[c.name] = {{"auc", Round9(c.Auc())}, {"steps", c.Steps()}};
        }
        jm["cue_auc"] = auc;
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
      jm["ms_per_frame"] = frames > 0 ? Round9(ms / frames) : 0.0;
      j["methods"].push_back(std::move(jm));
    }
    if (edge_method) {
      const json& t = j["methods"].back()["totals"];
      j["sparse_map"] = {{"frontier_cells", t["frontier_cells"]},
                         {"frontier_cells_into_walls", t["frontier_cells_into_walls"]},
                         {"into_walls_rate", t["into_walls_rate"]},
                         {"true_frontier_edges", t["true_frontier_edges"]},
                         {"missed_unseen_floor", t["missed_unseen_floor"]},
                         {"map_points", t["map_points"]},
                         {"map_points_walls", t["map_points_walls"]},
                         {"map_points_floor", t["map_points_floor"]}};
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
  j["timing"] = {{"frames", frames},
                 {"render_ms_per_frame", per_frame(sum.render_ms_per_frame)},
                 {"oracle_ms_per_frame", per_frame(sum.oracle_ms_per_frame)},
                 {"detect_ms_per_frame", per_frame(sum.detect_ms_per_frame)},
                 {"baseline_ms_per_frame", per_frame(sum.baseline_ms_per_frame)},
                 {"wall_s", Round9(meta.wall_s)}};
  return j;
}

}  // namespace monofrontier::scoring
