#include "training/sequences_file.h"

#include <cmath>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/files.h"
#include "core/text.h"
#include "scoring/json_fields.h"

namespace monofrontier::training {
namespace {

constexpr const char* kFormat = "monofrontier-sequence";
// Version 2 added top_height as the eighth step field; version 1 files
// (seven fields) are still read, with top_height not measured.
constexpr int kVersion = 2;
constexpr size_t kStepFields = 8;
constexpr size_t kStepFieldsV1 = 7;

nlohmann::json Number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

double ReadNumber(const nlohmann::json& v, const std::string& path) {
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!v.is_number()) throw scoring::json_fields::FieldError{path, "expected a number or null"};
  return v.get<double>();
}

}  // namespace

std::string FormatSequences(const std::vector<detector::TrainingSequence>& sequences,
                            const std::vector<int>& ids) {
  std::string out;
  for (size_t i = 0; i < sequences.size(); ++i) {
    const detector::TrainingSequence& s = sequences[i];
    nlohmann::ordered_json line;
    line["format"] = kFormat;
    line["version"] = kVersion;
    line["track"] = ids.size() == sequences.size() ? ids[i] : static_cast<int>(i + 1);
    line["labels"] = s.labels;
    nlohmann::json steps = nlohmann::json::array();
    for (const detector::Observation& z : s.observations) {
      steps.push_back({Number(z.floor_spread), Number(z.flow_spread), z.valid ? 1 : 0,
                       Number(z.parallax), Number(z.parallax_contrast), Number(z.floor_beyond),
                       Number(z.floor_side_max), Number(z.top_height)});
    }
    line["steps"] = std::move(steps);
    out += line.dump(-1, ' ', false, nlohmann::json::error_handler_t::strict);
    out += '\n';
  }
  return out;
}

Result<std::vector<detector::TrainingSequence>> ParseSequences(const std::string& text,
                                                               const std::string& path) {
  namespace jf = scoring::json_fields;
  std::vector<detector::TrainingSequence> out;
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = path + ":" + std::to_string(number);
    MF_RETURN_IF_ERROR(CheckJsonDepth(line, where));
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {
      return Error{where + ": not JSON: " + e.what()};
    }
    try {
      const jf::Fields fields(j);
      std::string format;
      int version = 0;
      fields.Required("format", &format);
      if (format != kFormat) {
        jf::Fields::Fail("format", std::string("must be \"") + kFormat + "\", got \"" + format + "\"");
      }
      fields.Required("version", &version);
      if (version != kVersion && version != 1) {
        jf::Fields::Fail("version", "must be 1 or " + std::to_string(kVersion) + ", got " +
                                        std::to_string(version));
      }
      const size_t step_fields = version == 1 ? kStepFieldsV1 : kStepFields;
      detector::TrainingSequence s;
      fields.Required("labels", &s.labels);
      for (size_t k = 0; k < s.labels.size(); ++k) {
        if (s.labels[k] != 0 && s.labels[k] != 1) {
          jf::Fields::Fail("labels[" + std::to_string(k) + "]",
                           "must be 0 or 1, got " + std::to_string(s.labels[k]));
        }
      }
      if (!j.contains("steps") || !j["steps"].is_array()) {
        jf::Fields::Fail("steps", "missing (required) or not an array");
      }
      const nlohmann::json& steps = j["steps"];
      for (size_t k = 0; k < steps.size(); ++k) {
        const std::string at = "steps[" + std::to_string(k) + "]";
        const nlohmann::json& st = steps[k];
        if (!st.is_array() || st.size() != step_fields) {
          throw jf::FieldError{at, "expected an array of " + std::to_string(step_fields) +
                                       " values"};
        }
        detector::Observation z;
        const auto field = [&](size_t f) { return ReadNumber(st[f], at + "[" + std::to_string(f) + "]"); };
        z.floor_spread = field(0);
        z.flow_spread = field(1);
        const double valid = field(2);
        if (valid != 0.0 && valid != 1.0) throw jf::FieldError{at + "[2]", "must be 0 or 1"};
        z.valid = valid == 1.0;
        if (z.valid && !(std::isfinite(z.floor_spread) && std::isfinite(z.flow_spread))) {
          throw jf::FieldError{at, "a valid step needs both floor_spread and flow_spread"};
        }
        if (!z.valid) z.floor_spread = z.flow_spread = 0.0;
        z.parallax = field(3);
        z.parallax_contrast = field(4);
        z.floor_beyond = field(5);
        z.floor_side_max = field(6);
        if (step_fields > kStepFieldsV1) z.top_height = field(kStepFieldsV1);
        s.observations.push_back(z);
      }
      if (s.observations.size() != s.labels.size()) {
        return Error{where + ": labels and steps differ in length (" +
                     std::to_string(s.labels.size()) + " and " +
                     std::to_string(s.observations.size()) + ")"};
      }
      out.push_back(std::move(s));
    } catch (const jf::FieldError& e) {
      return Error{where + ": " + (e.path.empty() ? e.what : e.path + ": " + e.what)};
    }
  }
  return out;
}

Result<std::vector<detector::TrainingSequence>> ReadSequencesFile(const std::string& path) {
  MF_ASSIGN_OR_RETURN(auto text, ReadFile(path));
  return ParseSequences(text, path);
}

}  // namespace monofrontier::training
