#include "report/results_file.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

#include "scoring/run_score.h"

namespace monofrontier::report {
namespace {

using nlohmann::json;

// Thrown inside this file only and turned into an Error at the two entry
// points: it keeps the many field reads free of per-line error plumbing.
struct FieldError {
  std::string message;
};

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw FieldError{path.empty() ? what : path + ": " + what};
}

bool IsAbsent(const json& obj, const char* key) {
  const auto it = obj.find(key);
  return it == obj.end() || it->is_null();
}

// Field reads on one JSON object at `path` ("methods[0].cells[2]").
class Fields {
 public:
  Fields(const json& obj, std::string path) : obj_(obj), path_(std::move(path)) {
    if (!obj_.is_object()) Fail(path_, path_.empty() ? "expected a JSON object" : "expected an object");
  }

  std::string Path(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

  const json& Required(const char* key) const {
    if (IsAbsent(obj_, key)) Fail(Path(key), "missing (required)");
    return obj_.at(key);
  }

  std::string String(const char* key) const { return AsString(Required(key), Path(key)); }
  std::string OptionalString(const char* key) const {
    return IsAbsent(obj_, key) ? std::string() : AsString(obj_.at(key), Path(key));
  }

  double Number(const char* key) const { return AsNumber(Required(key), Path(key)); }
  std::optional<double> OptionalNumber(const char* key) const {
    if (IsAbsent(obj_, key)) return std::nullopt;
    return AsNumber(obj_.at(key), Path(key));
  }

  int64_t Integer(const char* key) const { return AsInteger(Required(key), Path(key)); }
  std::optional<int64_t> OptionalInteger(const char* key) const {
    if (IsAbsent(obj_, key)) return std::nullopt;
    return AsInteger(obj_.at(key), Path(key));
  }

  bool Bool(const char* key) const { return AsBool(Required(key), Path(key)); }
  std::optional<bool> OptionalBool(const char* key) const {
    if (IsAbsent(obj_, key)) return std::nullopt;
    return AsBool(obj_.at(key), Path(key));
  }

  // The array at `key`, or nullptr when absent/null (and not required).
  const json* Array(const char* key, bool required) const {
    if (IsAbsent(obj_, key)) {
      if (required) Fail(Path(key), "missing (required)");
      return nullptr;
    }
    const json& value = obj_.at(key);
    if (!value.is_array()) Fail(Path(key), "expected an array");
    return &value;
  }

  // The object at `key` as Fields, or nullopt when absent/null.
  std::optional<Fields> OptionalObject(const char* key) const {
    if (IsAbsent(obj_, key)) return std::nullopt;
    return Fields(obj_.at(key), Path(key));
  }

  static std::string AsString(const json& v, const std::string& path) {
    if (!v.is_string()) Fail(path, "expected a string");
    return v.get<std::string>();
  }
  static double AsNumber(const json& v, const std::string& path) {
    if (!v.is_number()) Fail(path, "expected a number");
    return v.get<double>();
  }
  static int64_t AsInteger(const json& v, const std::string& path) {
    if (v.is_number_integer()) return v.get<int64_t>();
    const double d = AsNumber(v, path);
    if (std::floor(d) != d || std::abs(d) > 9e15) {
      Fail(path, "expected an integer, got " + v.dump());
    }
    return static_cast<int64_t>(d);
  }
  static bool AsBool(const json& v, const std::string& path) {
    if (!v.is_boolean()) Fail(path, "expected true or false");
    return v.get<bool>();
  }

 private:
  const json& obj_;
  std::string path_;
};

std::string Index(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

// Per-step numbers; null entries are NaN when `allow_null`.
std::vector<double> NumberArray(const Fields& f, const char* key, bool allow_null) {
  std::vector<double> values;
  const json* array = f.Array(key, false);
  if (array == nullptr) return values;
  values.reserve(array->size());
  for (size_t i = 0; i < array->size(); ++i) {
    const json& v = (*array)[i];
    if (allow_null && v.is_null()) {
      values.push_back(std::numeric_limits<double>::quiet_NaN());
    } else {
      values.push_back(Fields::AsNumber(v, Index(f.Path(key), i)));
    }
  }
  return values;
}

Proportion CountOver(const Fields& f, const char* count_key, const char* total_key) {
  const int64_t count = f.Integer(count_key);
  const int64_t total = f.Integer(total_key);
  if (total < 0) Fail(f.Path(total_key), "must be >= 0, got " + std::to_string(total));
  if (count < 0) Fail(f.Path(count_key), "must be >= 0, got " + std::to_string(count));
  if (count > total) {
    Fail(f.Path(count_key), "must be <= " + std::string(total_key) + " = " +
                                std::to_string(total) + ", got " + std::to_string(count));
  }
  return WilsonProportion(count, total);
}

// Uses the harness's interval when given (it is the contract's figure) and
// Wilson's otherwise.
void ReadInterval(const Fields& f, const char* key, Proportion& p) {
  const json* ci = f.Array(key, false);
  if (ci == nullptr) return;
  if (ci->size() != 2) Fail(f.Path(key), "expected [low, high]");
  p.ci_low = Fields::AsNumber((*ci)[0], Index(f.Path(key), 0));
  p.ci_high = Fields::AsNumber((*ci)[1], Index(f.Path(key), 1));
}

std::optional<Proportion> OptionalCountOver(const Fields& f, const char* count_key,
                                            const char* total_key) {
  const std::optional<int64_t> count = f.OptionalInteger(count_key);
  const std::optional<int64_t> total = f.OptionalInteger(total_key);
  if (!count || !total) return std::nullopt;
  return CountOver(f, count_key, total_key);
}

CellStats ReadStats(const Fields& f) {
  CellStats s;
  s.runs = f.OptionalInteger("runs");
  s.fp = CountOver(f, "fp", "tracks_neg");
  s.fn = CountOver(f, "fn", "tracks_pos");
  ReadInterval(f, "fp_ci95", s.fp);
  ReadInterval(f, "fn_ci95", s.fn);
  s.frame_fp = OptionalCountOver(f, "frame_fp", "frames_neg");
  s.frame_fn = OptionalCountOver(f, "frame_fn", "frames_pos");
  s.latency_frames_median = f.OptionalNumber("latency_frames_median");
  s.latency_m_median = f.OptionalNumber("latency_m_median");
  s.lines_visible = f.OptionalInteger("lines_visible");
  s.lines_matched = f.OptionalInteger("lines_matched");
  s.line_recall = f.OptionalNumber("line_recall");
  if (!s.line_recall && s.lines_visible && s.lines_matched && *s.lines_visible > 0) {
    s.line_recall = static_cast<double>(*s.lines_matched) / *s.lines_visible;
  }
  s.floor_iou = f.OptionalNumber("floor_iou");
  s.frontier_cells = f.OptionalInteger("frontier_cells");
  s.frontier_cells_into_walls = f.OptionalInteger("frontier_cells_into_walls");
  return s;
}

ResultsFile ReadResults(const json& root) {
  const Fields f(root, "");
  ResultsFile r;
  r.suite = f.OptionalString("suite");
  r.version = f.OptionalString("version");
  r.model = f.OptionalString("model");
  if (const auto shard = f.OptionalObject("shard")) {
    r.shard_index = shard->OptionalInteger("index");
    r.shard_count = shard->OptionalInteger("count");
  }
  if (const json* runs = f.Array("runs", false)) {
    for (size_t i = 0; i < runs->size(); ++i) {
      const Fields rf((*runs)[i], Index("runs", i));
      RunEntry run;
      run.name = rf.String("name");
      run.dir = rf.OptionalString("dir");
      if (run.dir.empty()) run.dir = "runs/" + run.name;
      run.frontier_type = rf.OptionalString("frontier_type");
      run.angle_deg = rf.OptionalNumber("angle_deg");
      run.distance_m = rf.OptionalNumber("distance_m");
      run.seed = rf.OptionalInteger("seed");
      run.frames = rf.OptionalInteger("frames");
      r.runs.push_back(std::move(run));
    }
  }
  if (const json* methods = f.Array("methods", false)) {
    for (size_t i = 0; i < methods->size(); ++i) {
      const Fields mf((*methods)[i], Index("methods", i));
      MethodResults m;
      m.name = mf.String("name");
      m.mode = mf.OptionalString("mode");
      const json* cells = mf.Array("cells", true);
      for (size_t j = 0; j < cells->size(); ++j) {
        const Fields cf((*cells)[j], Index(mf.Path("cells"), j));
        ResultCell cell;
        cell.frontier_type = cf.String("frontier_type");
        cell.angle_deg = cf.Number("angle_deg");
        cell.distance_m = cf.Number("distance_m");
        cell.stats = ReadStats(cf);
        m.cells.push_back(std::move(cell));
      }
      if (const auto totals = mf.OptionalObject("totals")) m.totals = ReadStats(*totals);
      r.methods.push_back(std::move(m));
    }
  }
  if (const auto timing = f.OptionalObject("timing")) {
    ResultsTiming t;
    t.frames = timing->OptionalNumber("frames");
    t.render_ms_per_frame = timing->OptionalNumber("render_ms_per_frame");
    t.oracle_ms_per_frame = timing->OptionalNumber("oracle_ms_per_frame");
    t.detect_ms_per_frame = timing->OptionalNumber("detect_ms_per_frame");
    t.baseline_ms_per_frame = timing->OptionalNumber("baseline_ms_per_frame");
    t.wall_s = timing->OptionalNumber("wall_s");
    r.timing = t;
  }
  if (const auto sm = f.OptionalObject("sparse_map")) {
    SparseMapFigures s;
    s.frontier_cells = sm->OptionalInteger("frontier_cells");
    s.frontier_cells_into_walls = sm->OptionalInteger("frontier_cells_into_walls");
    s.into_walls_rate = sm->OptionalNumber("into_walls_rate");
    if (!s.into_walls_rate && s.frontier_cells && s.frontier_cells_into_walls &&
        *s.frontier_cells > 0) {
      s.into_walls_rate = static_cast<double>(*s.frontier_cells_into_walls) / *s.frontier_cells;
    }
    s.true_frontier_edges = sm->OptionalInteger("true_frontier_edges");
    s.missed_unseen_floor = sm->OptionalInteger("missed_unseen_floor");
    s.map_points = sm->OptionalInteger("map_points");
    r.sparse_map = s;
  }
  return r;
}

void CheckLength(const Fields& f, const char* key, size_t size, size_t frames) {
  if (size != 0 && size != frames) {
    Fail(f.Path(key), std::to_string(size) + " values but frames has " + std::to_string(frames));
  }
}

TrackRecord ReadTrack(const Fields& f) {
  TrackRecord t;
  t.id = f.Integer("id");
  t.first_frame = f.OptionalInteger("first_frame");
  t.last_frame = f.OptionalInteger("last_frame");
  t.edge_id = f.OptionalInteger("edge_id").value_or(-1);
  t.edge_kind = f.OptionalString("edge_kind");
  t.truth = f.Bool("truth");
  t.filtering = f.OptionalBool("filtering");
  t.smoothing = f.OptionalBool("smoothing");
  t.latency_frames = f.OptionalNumber("latency_frames");
  t.latency_m = f.OptionalNumber("latency_m");
  t.frames = NumberArray(f, "frames", false);
  t.p_filtered = NumberArray(f, "p_filtered", true);
  t.p_smoothed = NumberArray(f, "p_smoothed", true);
  for (const double v : NumberArray(f, "truth_at", false)) t.truth_at.push_back(static_cast<int>(v));
  CheckLength(f, "p_filtered", t.p_filtered.size(), t.frames.size());
  CheckLength(f, "p_smoothed", t.p_smoothed.size(), t.frames.size());
  CheckLength(f, "truth_at", t.truth_at.size(), t.frames.size());
  return t;
}

RunFile ReadRun(const json& root) {
  const Fields f(root, "");
  RunFile r;
  r.name = f.OptionalString("name");
  r.world = f.OptionalString("world");
  r.frames = f.OptionalInteger("frames");
  r.fps = f.OptionalNumber("fps");
  r.topdown = f.OptionalString("topdown");
  r.sparse_map_image = f.OptionalString("sparse_map_image");
  if (const json* overlays = f.Array("overlays", false)) {
    for (size_t i = 0; i < overlays->size(); ++i) {
      const Fields of((*overlays)[i], Index("overlays", i));
      r.overlays.push_back({of.OptionalInteger("frame").value_or(0), of.String("file")});
    }
  }
  if (const json* methods = f.Array("methods", false)) {
    for (size_t i = 0; i < methods->size(); ++i) {
      const Fields mf((*methods)[i], Index("methods", i));
      RunMethod m;
      m.name = mf.String("name");
      if (const json* tracks = mf.Array("tracks", false)) {
        for (size_t k = 0; k < tracks->size(); ++k) {
          m.tracks.push_back(ReadTrack(Fields((*tracks)[k], Index(mf.Path("tracks"), k))));
        }
      }
      if (const json* edges = mf.Array("edges", false)) {
        for (size_t k = 0; k < edges->size(); ++k) {
          const Fields ef((*edges)[k], Index(mf.Path("edges"), k));
          EdgeRecord e;
          e.edge_id = ef.Integer("edge_id");
          e.edge_kind = ef.OptionalString("edge_kind");
          e.truth = ef.Bool("truth");
          e.decision = ef.OptionalBool("decision");
          e.last_frame = ef.OptionalInteger("last_frame");
          m.edges.push_back(std::move(e));
        }
      }
      m.lines_visible = mf.OptionalInteger("lines_visible");
      m.lines_matched = mf.OptionalInteger("lines_matched");
      m.floor_iou = mf.OptionalNumber("floor_iou");
      m.frontier_cells = mf.OptionalInteger("frontier_cells");
      m.frontier_cells_into_walls = mf.OptionalInteger("frontier_cells_into_walls");
      m.map_points = mf.OptionalInteger("map_points");
      r.methods.push_back(std::move(m));
    }
  }
  return r;
}

}  // namespace

Proportion WilsonProportion(int64_t count, int64_t total) {
  Proportion p;
  p.count = count;
  p.total = total;
  if (total <= 0) return p;
  std::tie(p.ci_low, p.ci_high) =
      scoring::WilsonInterval(static_cast<int>(count), static_cast<int>(total));
  return p;
}

std::string MethodResults::Label() const { return mode.empty() ? name : name + " (" + mode + ")"; }

Result<ResultsFile> ParseResults(const nlohmann::json& results) {
  try {
    return ReadResults(results);
  } catch (const FieldError& e) {
    return Error{e.message};
  }
}

Result<RunFile> ParseRun(const nlohmann::json& run) {
  try {
    return ReadRun(run);
  } catch (const FieldError& e) {
    return Error{e.message};
  }
}

Result<nlohmann::json> ParseJsonText(const std::string& text, const std::string& path) {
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

}  // namespace monofrontier::report
