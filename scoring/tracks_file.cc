#include "scoring/tracks_file.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "core/files.h"
#include "core/text.h"
#include "scoring/json_fields.h"

namespace monofrontier::scoring {
namespace {

using json_fields::FieldError;
using json_fields::Fields;
using nlohmann::json;

json LineJson(const detector::LineSegment& l) {
  return {{l.bottom.x(), l.bottom.y()}, {l.top.x(), l.top.y()}};
}

// Every named cue of the observation (null when not measured).
json CuesJson(const detector::Observation& z) {
  json j = json::object();
  const detector::CueVector values = detector::CueValues(z);
  const std::vector<detector::CueInfo>& cues = detector::ObservationCues();
  for (size_t k = 0; k < cues.size(); ++k) {
    j[cues[k].name] = std::isfinite(values[k]) ? json(values[k]) : json(nullptr);
  }
  return j;
}

// A probability: a number in [0, 1], or null (not known: NaN).
double ReadProbability(const json& value) {
  if (value.is_null()) return std::numeric_limits<double>::quiet_NaN();
  double p = 0.0;
  json_fields::Read(value, &p);
  if (!(p >= 0.0 && p <= 1.0)) {
    throw FieldError{"", "must be within [0, 1] or null, got " + value.dump()};
  }
  return p;
}

std::vector<double> ReadProbabilities(const Fields& f, const char* key) {
  std::vector<json> values;
  f.Required(key, &values);
  std::vector<double> out;
  out.reserve(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    try {
      out.push_back(ReadProbability(values[i]));
    } catch (FieldError& e) {
      e.path = std::string(key) + "[" + std::to_string(i) + "]";
      throw;
    }
  }
  return out;
}

Eigen::Vector2d ReadPoint(const json& value, const std::string& path) {
  std::vector<double> xy;
  json_fields::ReadAt(value, path, &xy);
  if (xy.size() != 2 || !std::isfinite(xy[0]) || !std::isfinite(xy[1])) {
    throw FieldError{path, "expected [x, y] (two finite numbers)"};
  }
  return {xy[0], xy[1]};
}

std::string OutOfRange(long long frame, int frames) {
  return std::to_string(frame) + " is out of range: the dataset has " + std::to_string(frames) +
         " frames (0.." + std::to_string(frames - 1) + ")";
}

}  // namespace

json TracksHeaderJson() { return {{"format", kTracksFormat}, {"version", kTracksVersion}}; }

json FrameTrackJson(int frame, double timestamp, const detector::TrackState& t) {
  return json{{"frame", frame},
              {"timestamp", timestamp},
              {"id", t.id},
              {"line", LineJson(t.line)},
              {"detected", t.detected},
              {"z1", t.observation.floor_spread},
              {"z2", t.observation.flow_spread},
              {"valid", t.observation.valid},
              {"cues", CuesJson(t.observation)},
              {"p", t.p_frontier},
              {"label", t.frontier ? "frontier" : "non_frontier"}};
}

json EndedTrackJson(const detector::TrackHistory& h) {
  return json{{"track", h.id},
              {"frames", h.frames},
              {"p_filtered", h.p_filtered},
              {"p_smoothed", h.p_smoothed}};
}

Result<TracksFile> ReadTracksFile(const std::string& path, int frames) {
  MF_ASSIGN_OR_RETURN(auto text, ReadFile(path));  // the error gives the system's reason
  TracksFile out;
  out.frames.resize(static_cast<size_t>(std::max(0, frames)));
  const std::string header = "{\"format\": \"" + std::string(kTracksFormat) +
                             "\", \"version\": " + std::to_string(kTracksVersion) + "}";
  std::map<int, int> track_line;  // track id -> line of its track line
  const std::vector<detector::CueInfo>& cue_info = detector::ObservationCues();
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool seen_header = false;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = path + ":" + std::to_string(number) + ": ";
    MF_RETURN_IF_ERROR(CheckJsonDepth(line, path + ":" + std::to_string(number)));
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded()) return Error{where + "not valid JSON"};
    if (!j.is_object()) return Error{where + "expected a JSON object"};
    try {
      const Fields f(j);
      if (!seen_header) {
        if (!f.Has("format") || !j.at("format").is_string() || j.at("format") != kTracksFormat) {
          return Error{where + "expected the header line " + header + " first"};
        }
        long long version = 0;
        f.Required("version", &version);
        if (version != kTracksVersion) {
          return Error{where + "version: unknown tracks.jsonl version " + std::to_string(version) +
                       " (this monofrontier reads version " + std::to_string(kTracksVersion) + ")"};
        }
        seen_header = true;
        continue;
      }
      if (f.Has("frame")) {
        long long frame = 0;
        f.Required("frame", &frame);
        if (frame < 0 || frame >= frames) return Error{where + "frame: " + OutOfRange(frame, frames)};
        FrameTrack t;
        f.Required("id", &t.id);
        json segment;
        f.Required("line", &segment);
        if (!segment.is_array() || segment.size() != 2) {
          throw FieldError{"line", "expected [[x_bottom, y_bottom], [x_top, y_top]]"};
        }
        t.line.bottom = ReadPoint(segment[0], "line[0]");
        t.line.top = ReadPoint(segment[1], "line[1]");
        if (!j.contains("p")) throw FieldError{"p", "missing (required)"};
        try {
          ReadProbability(j.at("p"));
        } catch (FieldError& e) {
          e.path = "p";
          throw;
        }
        f.Optional("detected", &t.detected);
        if (f.Has("label")) {
          std::string label;
          f.Required("label", &label);
          if (label != "frontier" && label != "non_frontier") {
            throw FieldError{"label", "must be \"frontier\" or \"non_frontier\", got \"" + label + "\""};
          }
        }
        if (f.Has("cues")) {
          const json& cues = j.at("cues");
          if (!cues.is_object()) throw FieldError{"cues", "expected an object"};
          detector::CueVector values;
          values.fill(std::numeric_limits<double>::quiet_NaN());
          for (size_t k = 0; k < cue_info.size(); ++k) {
            const auto it = cues.find(cue_info[k].name);
            if (it == cues.end() || it->is_null()) continue;
            json_fields::ReadAt(*it, std::string("cues.") + cue_info[k].name, &values[k]);
          }
          out.cues[{t.id, static_cast<int>(frame)}] = values;
        }
        out.frames[static_cast<size_t>(frame)].push_back(t);
        continue;
      }
      if (f.Has("track")) {
        detector::TrackHistory h;
        f.Required("track", &h.id);
        if (const auto it = track_line.find(h.id); it != track_line.end()) {
          return Error{where + "track: " + std::to_string(h.id) + " is listed twice (first on line " +
                       std::to_string(it->second) + ")"};
        }
        track_line[h.id] = number;
        f.Required("frames", &h.frames);
        for (size_t k = 0; k < h.frames.size(); ++k) {
          const std::string field = "frames[" + std::to_string(k) + "]";
          if (h.frames[k] < 0 || h.frames[k] >= frames) {
            return Error{where + field + ": " + OutOfRange(h.frames[k], frames)};
          }
          if (k > 0 && h.frames[k] <= h.frames[k - 1]) {
            return Error{where + field + ": must be greater than the previous frame (" +
                         std::to_string(h.frames[k - 1]) + "), got " + std::to_string(h.frames[k])};
          }
        }
        if (h.frames.empty()) return Error{where + "frames: must not be empty"};
        h.p_filtered = ReadProbabilities(f, "p_filtered");
        h.p_smoothed = f.Has("p_smoothed") ? ReadProbabilities(f, "p_smoothed") : h.p_filtered;
        for (const char* key : {"p_filtered", "p_smoothed"}) {
          const size_t n = std::string(key) == "p_filtered" ? h.p_filtered.size() : h.p_smoothed.size();
          if (n != h.frames.size()) {
            return Error{where + key + ": has " + std::to_string(n) + " values for " +
                         std::to_string(h.frames.size()) + " frames"};
          }
        }
        out.tracks.push_back(std::move(h));
        continue;
      }
      return Error{where + "expected a frame line (with \"frame\") or a track line (with \"track\")"};
    } catch (const FieldError& e) {
      return Error{where + (e.path.empty() ? e.what : e.path + ": " + e.what)};
    } catch (const nlohmann::json::exception& e) {
      return Error{where + e.what()};
    }
  }
  if (!seen_header) return Error{path + ": empty; expected the header line " + header + " first"};
  return out;
}

MethodRecord ScoreTracksFile(const TracksFile& file,
                             const std::vector<std::vector<dataset::EdgeRecord>>& edges,
                             const std::vector<double>& path_m, std::map<int, EdgeKind> kinds,
                             const MatchOptions& match, const std::string& name) {
  TrackScorer scorer(match, std::move(kinds), kTracksFrontierThreshold);
  static const std::vector<dataset::EdgeRecord> kNone;
  for (size_t f = 0; f < file.frames.size(); ++f) {
    scorer.AddFrame(static_cast<int>(f), file.frames[f], f < edges.size() ? edges[f] : kNone,
                    f < path_m.size() ? path_m[f] : (path_m.empty() ? 0.0 : path_m.back()));
  }
  const bool any_cues = !file.cues.empty();
  for (const detector::TrackHistory& h : file.tracks) {
    std::vector<detector::CueVector> cues;
    if (any_cues) {
      for (int frame : h.frames) {
        const auto it = file.cues.find({h.id, frame});
        detector::CueVector v;
        v.fill(std::numeric_limits<double>::quiet_NaN());
        cues.push_back(it == file.cues.end() ? v : it->second);
      }
    }
    scorer.AddEnded(h, cues);
  }
  return scorer.Finish(name);
}

}  // namespace monofrontier::scoring
