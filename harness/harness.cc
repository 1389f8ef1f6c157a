#include "harness/harness.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "core/files.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/text.h"
#include "core/yaml_fields.h"
#include "detector/detector.h"
#include "harness/method_runner.h"
#include "harness/simulation.h"
#include "oracle/oracle_image.h"
#include "report/run_pictures.h"
#include "scenarios/suite.h"
#include "scoring/run_score.h"
#include "training/sequences_file.h"
#include "worlds/plan_image.h"
#include "report/report.h"

namespace monofrontier::harness {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Frames at which overlays are drawn: evenly spread, the last one included.
std::vector<int> OverlayFrames(int frames, int count) {
  std::vector<int> out;
  if (frames <= 0 || count <= 0) return out;
  for (int k = 1; k <= count; ++k) {
    const int f = static_cast<int>(std::lround(static_cast<double>(k) * (frames - 1) / count));
    if (out.empty() || out.back() != f) out.push_back(f);
  }
  return out;
}

std::string OverlayName(int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "overlay_%04d.jpg", frame);
  return name;
}

// One worker: a GL context reused for every run it takes.
class Worker {
 public:
  Status Init(renderer::GlBackend gl) {
    MF_ASSIGN_OR_RETURN(auto ctx, renderer::TryCreateGlContext(gl));
    context_ = std::move(ctx);
    return Status::Ok();
  }

  Result<scoring::RunRecord> Run(const scenarios::SuiteRun& run, const HarnessOptions& options,
                                 const detector::CrfModel& model,
                                 const std::map<std::string, detector::CrfModel>& method_models,
                                 Progress* progress) {
    const auto t0 = std::chrono::steady_clock::now();
    SimulationOptions sim_options;
    sim_options.max_frames = options.max_frames;
    sim_options.label_version = options.label_version;
    MF_ASSIGN_OR_RETURN(auto sim, SimulatedRun::Create(context_.get(), run.scenario, sim_options));
    const scenarios::Scenario& s = sim->resolved().scenario;

    scoring::RunRecord record;
    record.name = run.name;
    RunCell(run, &record);
    record.world = sim->world().name;
    std::vector<std::unique_ptr<MethodRunner>> runners;
    for (const std::string& name : options.methods) {
      const auto own = method_models.find(name);
      MF_ASSIGN_OR_RETURN(auto runner,
                          CreateMethodRunner(name, own != method_models.end() ? own->second : model,
                                             s, sim->oracle(), !options.sequences_out.empty()));
      runners.push_back(std::move(runner));
    }
    MF_ASSIGN_OR_RETURN(const std::string dir, OutputPath(options.out, scoring::RunDirName(run.name)));
    for (const ExternalMethod& external : options.externals) {
      ExternalRunOptions e;
      e.timeout_s = options.external_timeout_s;
      e.keep = options.keep_external;
      e.work_dir = (fs::path(options.out) / "external" / run.name / external.name).string();
      e.results_dir = dir;
      MF_ASSIGN_OR_RETURN(auto runner, CreateExternalRunner(external, e, s, sim->oracle()));
      runners.push_back(std::move(runner));
    }
    // Overlays show the first detector method's tracks.
    MethodRunner* overlay_source = nullptr;
    for (auto& r : runners) {
      if (r->LastTracks()) {
        overlay_source = r.get();
        break;
      }
    }
    const std::vector<int> overlay_frames = OverlayFrames(sim->frames(), options.overlays);

    double render_ms = 0, oracle_ms = 0;
    SimulatedFrame frame;
    while (true) {
      MF_ASSIGN_OR_RETURN(auto more, sim->Next(&frame));
      if (!more) break;
      render_ms += frame.render_ms;
      oracle_ms += frame.oracle_ms;
      const std::vector<dataset::EdgeRecord> edges = EdgeRecords(*frame.truth);
      for (auto& r : runners) {
        const Status st = r->Frame(frame, edges);
        if (!st.ok()) return Error{r->name() + ": frame " + std::to_string(frame.index) + ": " +
                                   st.error().message};
      }
      if (overlay_source && std::binary_search(overlay_frames.begin(), overlay_frames.end(),
                                               frame.index)) {
        const std::string file = OverlayName(frame.index);
        MF_RETURN_IF_ERROR(WriteImageAtomic(
            (fs::path(dir) / file).string(),
            report::DrawOverlay(frame.buffers->rgb, edges, *overlay_source->LastTracks(),
                                frame.index)));
        record.overlays.emplace_back(frame.index, file);
      }
      progress->Advance(0, 1);
    }
    record.frames = sim->frames();
    double detect_ms = 0, baseline_ms = 0;
    for (auto& r : runners) {
      auto m = r->Finish(sim->oracle());
      if (!m.ok()) return Error{r->name() + ": " + m.error().message};
      m->ms_per_frame = r->total_ms() / std::max(1, sim->frames());
      // The timing block reports the shipped detector (crf) and the baseline;
      // per-method times are in each method's record.
      if (m->edge_method()) {
        baseline_ms += r->total_ms();
      } else if (detect_ms == 0.0 || r->name() == scoring::kShippedMethod) {
        detect_ms = r->total_ms();
      }
      record.methods.push_back(std::move(m).value());
      if (!options.sequences_out.empty() && r->Sequences()) {
        const std::string stem = run.name.substr(run.name.find('/') + 1);
        const std::string file =
            (fs::path(options.sequences_out) / r->name() / (stem + ".jsonl")).string();
        MF_RETURN_IF_ERROR(
            WriteFileAtomic(file, training::FormatSequences(*r->Sequences(), *r->SequenceIds())));
      }
    }
    for (auto& r : runners) {
      auto picture = r->Picture(sim->world(), sim->oracle(), sim->driven());
      if (!picture) continue;
      if (!picture->ok()) return picture->error();
      cv::Mat image = **picture;
      MF_RETURN_IF_ERROR(report::DrawTrackDecisions(record, sim->world(), sim->oracle(), &image));
      record.sparse_map_image = r->name() + ".png";
      MF_RETURN_IF_ERROR(WriteImageAtomic((fs::path(dir) / record.sparse_map_image).string(), image));
    }
    MF_ASSIGN_OR_RETURN(auto topdown, oracle::RenderOracleImage(sim->world(), sim->oracle(), sim->driven(),
                                             sim->last_truth(), worlds::PlanImageOptions{}));
    record.topdown = "topdown.png";
    MF_RETURN_IF_ERROR(WriteImageAtomic((fs::path(dir) / record.topdown).string(), topdown));

    const double n = std::max(1, record.frames);
    record.timing.render_ms_per_frame = render_ms / n;
    record.timing.oracle_ms_per_frame = oracle_ms / n;
    record.timing.detect_ms_per_frame = detect_ms / n;
    record.timing.baseline_ms_per_frame = baseline_ms / n;
    record.timing.wall_s = SecondsSince(t0);
    MF_RETURN_IF_ERROR(WriteFileAtomic((fs::path(dir) / "run.json").string(),
                                       scoring::RunRecordToJson(record).dump(1) + "\n"));
    return record;
  }

 private:
  std::unique_ptr<renderer::GlContext> context_;
};

Status WriteResults(const std::string& out, const json& results, bool reports,
                    std::ostream& log) {
  MF_RETURN_IF_ERROR(
      WriteFileAtomic((fs::path(out) / "results.json").string(), results.dump(1) + "\n"));
  log << "wrote " << (fs::path(out) / "results.json").string() << "\n";
  if (reports) {
    // 240 runs with every picture: keep the one-file report near 30 MB.
    report::ReportOptions report_options;
    report_options.max_image_width_px = 480;
    report_options.jpeg_quality = 70;
    MF_RETURN_IF_ERROR(report::WriteReports(out, report_options, log));
  }
  return Status::Ok();
}

}  // namespace

std::string CellLabel(const scenarios::SuiteRun& run) {
  auto cell = [&run](const char* key) -> const std::string* {
    const auto it = run.cell.find(key);
    return it == run.cell.end() ? nullptr : &it->second;
  };
  std::string label;
  if (const std::string* t = cell("frontier_type")) {
    label = *t;
  } else if (const std::string* t = cell("scenario")) {
    label = *t;
  } else {
    label = scenarios::FrontierTypeName(run.scenario.frontier_type);
  }
  // Other matrix axes (speed, sensor, ...) make cells of their own, named as
  // in run names: "<last path component>-<value>".
  for (const auto& [key, value] : run.cell) {
    if (key == "frontier_type" || key == "scenario" || key == "angle_deg" || key == "distance" ||
        key == "seed" || key == "seeds") {
      continue;
    }
    const size_t dot = key.rfind('.');
    label += " " + (dot == std::string::npos ? key : key.substr(dot + 1)) + "-" + value;
  }
  return label;
}

void RunCell(const scenarios::SuiteRun& run, scoring::RunRecord* record) {
  const scenarios::Scenario& s = run.scenario;
  record->frontier_type = CellLabel(run);
  const bool approach = s.trajectory.kind == scenarios::TrajectorySpec::Kind::kApproach;
  record->angle_deg = approach ? std::round(s.trajectory.approach.angle * 180.0 / M_PI * 1e6) / 1e6
                               : 0.0;
  record->distance_m = approach ? s.trajectory.approach.distance : 0.0;
  record->seed = static_cast<long long>(s.seed);
  record->fps = s.fps;
}

std::string DefaultModelPath() {
  return std::string(MONOFRONTIER_SOURCE_DIR) + "/detector/models/default.yaml";
}

Status HarnessOptions::Check() const {
  if (input.empty()) return Error{"a SCENARIO or SUITE file is required"};
  if (out.empty()) return Error{"--out DIR is required"};
  if (methods.empty() && externals.empty()) {
    return Error{"--methods: at least one method is required"};
  }
  std::set<std::string> seen;
  for (const std::string& m : methods) {
    if (scoring::FindMethod(m) == nullptr) {
      return Error{"--methods: unknown method \"" + m + "\" (known: " + scoring::MethodNameList() +
                   ")"};
    }
    if (!seen.insert(m).second) return Error{"--methods: \"" + m + "\" is listed twice"};
  }
  for (const ExternalMethod& e : externals) {
    if (scoring::FindMethod(e.name) != nullptr) {
      return Error{"--external " + e.name + ": name is a built-in method's (choose another)"};
    }
    if (!seen.insert(e.name).second) {
      return Error{"--external " + e.name + ": the name is used twice"};
    }
  }
  if (!(external_timeout_s > 0)) {
    return Error{"--external-timeout: must be > 0 s, got " + yaml_fields::FormatNumber(external_timeout_s)};
  }
  if (jobs < 1 || jobs > 64) {
    return Error{"--jobs: must be within 1..64, got " + std::to_string(jobs)};
  }
  if (shard_count < 1 || shard_index < 1 || shard_index > shard_count) {
    return Error{"--shard: expected K/N with 1 <= K <= N, got " + std::to_string(shard_index) +
                 "/" + std::to_string(shard_count)};
  }
  if (max_frames < 0) return Error{"--max-frames: must be >= 0, got " + std::to_string(max_frames)};
  if (label_version != 1 && label_version != 2) {
    return Error{"--labels: must be 1 or 2, got " + std::to_string(label_version)};
  }
  if (overlays < 0 || overlays > 10) {
    return Error{"--overlays: must be within 0..10, got " + std::to_string(overlays)};
  }
  for (const auto& [name, path] : method_models) {
    if (!seen.count(name)) {
      return Error{"--method-model: \"" + name + "\" is not one of --methods"};
    }
    const scoring::MethodInfo* info = scoring::FindMethod(name);
    if (info == nullptr || info->kind != scoring::MethodKind::kTrack) {
      return Error{"--method-model: \"" + name + "\" is not a track method with a CRF model"};
    }
    if (path.empty()) return Error{"--method-model: " + name + ": the model file is empty"};
  }
  return Status::Ok();
}

Status ParseShard(const std::string& text, int* index, int* count) {
  const Error error{"--shard: expected K/N with 1 <= K <= N, got \"" + text + "\""};
  const size_t slash = text.find('/');
  if (slash == std::string::npos) return error;
  auto parse = [](const std::string& s, int* v) {
    if (s.empty() || s.size() > 6 ||
        !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      return false;
    }
    *v = std::stoi(s);
    return true;
  };
  int k = 0, n = 0;
  if (!parse(text.substr(0, slash), &k) || !parse(text.substr(slash + 1), &n)) return error;
  if (k < 1 || n < 1 || k > n) return error;
  *index = k;
  *count = n;
  return Status::Ok();
}

Result<HarnessSummary> RunHarness(const HarnessOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  const auto t0 = std::chrono::steady_clock::now();
  MF_ASSIGN_OR_RETURN(auto all_runs, scenarios::LoadScenarioOrSuite(options.input));
  const std::string model_path = options.model.empty() ? DefaultModelPath() : options.model;
  MF_ASSIGN_OR_RETURN(auto model, detector::LoadCrfModel(model_path));
  std::map<std::string, detector::CrfModel> method_models;
  for (const auto& [name, path] : options.method_models) {
    MF_ASSIGN_OR_RETURN(auto own, detector::LoadCrfModel(path));
    method_models.emplace(name, std::move(own));
  }

  std::set<std::string> wanted(options.runs.begin(), options.runs.end());
  for (const std::string& name : wanted) {
    const bool found =
        std::any_of(all_runs.begin(), all_runs.end(),
                    [&name](const scenarios::SuiteRun& r) { return r.name == name; });
    if (!found) {
      return Error{"--runs: " + options.input + " has no run named \"" + name + "\""};
    }
  }
  std::vector<const scenarios::SuiteRun*> runs;
  for (size_t i = 0; i < all_runs.size(); ++i) {
    if (static_cast<int>(i % options.shard_count) != options.shard_index - 1) continue;
    if (!wanted.empty() && !wanted.count(all_runs[i].name)) continue;
    runs.push_back(&all_runs[i]);
  }
  // The suite's name: the part of the run names before the slash.
  std::string suite;
  if (!all_runs.empty()) {
    const std::string& first = all_runs.front().name;
    const size_t slash = first.find('/');
    suite = slash == std::string::npos ? first : first.substr(0, slash);
  }
  MF_RETURN_IF_ERROR(MakeDirs(options.out));
  // A clean slate (DESIGN §8.3): the results and reports of an earlier
  // invocation must not outlive a failed or interrupted one, and no run
  // folder may mix old files (overlays) with new ones. A whole suite (no
  // --shard, no --runs) starts from an empty runs/ tree; a slice removes the
  // folders of its own runs only, so shards may share a folder.
  std::error_code stale_ec;
  for (const char* file : {"results.json", "table.md", "report.html"}) {
    fs::remove(fs::path(options.out) / file, stale_ec);
  }
  if (options.shard_count == 1 && options.runs.empty()) {
    fs::remove_all(fs::path(options.out) / "runs", stale_ec);
  } else {
    for (const scenarios::SuiteRun* run : runs) {
      MF_ASSIGN_OR_RETURN(const std::string dir,
                          OutputPath(options.out, scoring::RunDirName(run->name)));
      fs::remove_all(dir, stale_ec);
    }
  }
  if (stale_ec) {
    return Error{"cannot remove the earlier results in " + options.out + ": " +
                 stale_ec.message()};
  }
  // OpenCV's own threads would make results depend on the host's core count
  // (DIS splits the image into one stripe per thread): one thread per
  // worker, --jobs gives the parallelism. Restored on return.
  const ScopedOpenCvThreads one_thread(1);
  log << suite << ": " << runs.size() << " runs";
  if (options.shard_count > 1) {
    log << " (shard " << options.shard_index << "/" << options.shard_count << " of "
        << all_runs.size() << ")";
  }
  log << ", methods";
  for (const std::string& m : options.methods) log << " " << m;
  for (const ExternalMethod& e : options.externals) log << " " << e.name << " (external)";
  log << ", " << options.jobs << " job" << (options.jobs > 1 ? "s" : "") << " -> "
      << options.out << "\n";

  std::unique_ptr<Progress> progress = std::make_unique<Progress>(
      suite, static_cast<long>(runs.size()), "frames", options.progress ? stderr : nullptr);
  std::vector<Worker> workers(static_cast<size_t>(std::max(1, options.jobs)));
  std::vector<scoring::RunRecord> records(runs.size());
  const Status status = ForEachParallel(
      runs.size(), options.jobs, [&](int w) { return workers[w].Init(options.gl); },
      [&](int w, size_t i) -> Status {
        auto record = workers[w].Run(*runs[i], options, model, method_models, progress.get());
        if (!record.ok()) return Error{runs[i]->name + ": " + record.error().message};
        scoring::StripSeries(&*record);
        records[i] = std::move(record).value();
        progress->Advance(1, 0);
        return Status::Ok();
      });
  progress->Finish();
  if (!options.keep_external && !options.externals.empty()) {
    std::error_code ec;
    fs::remove_all(fs::path(options.out) / "external", ec);
  }
  MF_RETURN_IF_ERROR(status);

  HarnessSummary summary;
  summary.runs = static_cast<int>(records.size());
  for (const auto& r : records) summary.frames += r.frames;
  summary.wall_s = SecondsSince(t0);
  scoring::ResultsMeta meta;
  meta.suite = suite;
  meta.version = MONOFRONTIER_VERSION;
  meta.model = options.model.empty() ? "detector/models/default.yaml" : options.model;
  meta.method_models = options.method_models;
  meta.shard_index = options.shard_index;
  meta.shard_count = options.shard_count;
  meta.methods = options.methods;
  for (const ExternalMethod& e : options.externals) meta.methods.push_back(e.name);
  meta.max_frames = options.max_frames;
  meta.label_version = options.label_version;
  meta.opencv_threads = 1;
  meta.wall_s = summary.wall_s;
  summary.results = scoring::AggregateResults(std::move(records), meta);
  MF_RETURN_IF_ERROR(WriteResults(options.out, summary.results, options.reports, log));
  log << suite << ": " << summary.runs << " runs, " << summary.frames << " frames in "
      << std::fixed << std::setprecision(1) << summary.wall_s << " s\n";
  return summary;
}

Status MergeOptions::Check() const {
  if (inputs.empty()) return Error{"merge: at least one input folder is required"};
  if (out.empty()) return Error{"merge: --out DIR is required"};
  return Status::Ok();
}

Result<nlohmann::json> MergeResults(const MergeOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<scoring::RunRecord> records;
  std::map<std::string, std::string> owner;  // run name -> input folder
  scoring::ResultsMeta meta;
  bool first = true;
  int shards = 0;
  int shard_count = 1;
  std::map<int, std::string> shard_seen;  // shard index -> input
  json methods_requested, max_frames;
  std::string first_input;
  for (const std::string& input : options.inputs) {
    const std::string path = (fs::path(input) / "results.json").string();
    auto text = ReadFile(path);
    if (!text.ok()) return Error{text.error().message + " (run `monofrontier suite` first)"};
    MF_ASSIGN_OR_RETURN(json results, scoring::ParseJsonText(*text, path));
    if (!results.is_object()) return Error{path + ": expected a JSON object"};
    const std::string suite = results.value("suite", "");
    const json shard = results.value("shard", json{{"index", 1}, {"count", 1}});
    const int k = shard.value("index", 1), n = shard.value("count", 1);
    if (first) {
      meta.suite = suite;
      meta.version = results.value("version", "");
      meta.model = results.value("model", "");
      methods_requested = results.value("methods_requested", json::array());
      max_frames = results.value("max_frames", json(0));
      meta.label_version = results.value("oracle_labels", json::object()).value("version", 2);
      shard_count = n;
      first_input = input;
      first = false;
    } else {
      auto differs = [&](const std::string& what) {
        return Error{path + ": " + what + " differs from " + first_input +
                     " (shards of one suite run must share it)"};
      };
      if (suite != meta.suite) return differs("suite \"" + suite + "\"");
      if (results.value("version", "") != meta.version) return differs("version");
      if (results.value("model", "") != meta.model) return differs("model");
      if (results.value("methods_requested", json::array()) != methods_requested) {
        return differs("--methods");
      }
      if (results.value("max_frames", json(0)) != max_frames) return differs("--max-frames");
      if (results.value("oracle_labels", json::object()).value("version", 2) != meta.label_version) {
        return differs("--labels");
      }
      if (n != shard_count) {
        return Error{path + ": shard " + std::to_string(k) + "/" + std::to_string(n) +
                     " is not part of the " + std::to_string(shard_count) + "-way split of " +
                     first_input};
      }
    }
    if (n > 1 || k > 1) {
      if (const auto it = shard_seen.find(k); it != shard_seen.end()) {
        return Error{path + ": shard " + std::to_string(k) + "/" + std::to_string(n) +
                     " is also " + it->second};
      }
      shard_seen[k] = input;
    }
    ++shards;
    if (!results.contains("runs") || !results["runs"].is_array()) {
      return Error{path + ": runs: expected an array"};
    }
    for (const json& run : results["runs"]) {
      const std::string name = run.value("name", "");
      const std::string dir = run.value("dir", "");
      if (name.empty() || dir.empty()) return Error{path + ": runs: entry without name or dir"};
      if (const auto it = owner.find(name); it != owner.end()) {
        return Error{"merge: run " + name + " is in both " + it->second + " and " + input};
      }
      owner[name] = input;
      const std::string run_json = (fs::path(input) / dir / "run.json").string();
      MF_ASSIGN_OR_RETURN(auto record, scoring::ReadRunRecordFile(run_json));
      const fs::path from = fs::path(input) / dir;
      MF_ASSIGN_OR_RETURN(const std::string to_dir, OutputPath(options.out, dir));
      const fs::path to(to_dir);
      std::error_code ec;
      if (fs::weakly_canonical(from, ec) != fs::weakly_canonical(to, ec)) {
        MF_RETURN_IF_ERROR(MakeDirs(to.string()));
        fs::directory_iterator it(from, ec);
        if (ec) return Error{"merge: cannot list " + from.string() + ": " + ec.message()};
        for (const auto& entry : it) {
          const std::string file = entry.path().filename().string();
          // Only finished files (WriteFileAtomic's temporaries hold ".tmp.").
          if (!entry.is_regular_file(ec) || file.find(".tmp.") != std::string::npos) continue;
          MF_ASSIGN_OR_RETURN(auto bytes, ReadFile(entry.path().string()));
          MF_RETURN_IF_ERROR(WriteFileAtomic((to / file).string(), bytes));
        }
      }
      scoring::StripSeries(&record);
      records.push_back(std::move(record));
    }
  }
  if (shard_count > 1) {
    for (int k = 1; k <= shard_count; ++k) {
      if (!shard_seen.count(k)) {
        return Error{"merge: shard " + std::to_string(k) + "/" + std::to_string(shard_count) +
                     " is missing (merge needs every shard of the split)"};
      }
    }
  }
  if (methods_requested.is_array()) {
    for (const json& m : methods_requested) {
      if (m.is_string()) meta.methods.push_back(m.get<std::string>());
    }
  }
  if (max_frames.is_number_integer()) meta.max_frames = max_frames.get<int>();
  meta.wall_s = SecondsSince(t0);
  const size_t n = records.size();
  json results = scoring::AggregateResults(std::move(records), meta);
  MF_RETURN_IF_ERROR(MakeDirs(options.out));
  MF_RETURN_IF_ERROR(WriteResults(options.out, results, options.reports, log));
  log << "merge: " << n << " runs from " << shards << " input" << (shards > 1 ? "s" : "")
      << " into " << options.out << "\n";
  return results;
}

}  // namespace monofrontier::harness
