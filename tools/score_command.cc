#include "tools/score_command.h"

#include <cmath>
#include <filesystem>

#include "core/files.h"
#include "dataset/dataset.h"
#include "harness/harness.h"
#include "scenarios/scenario.h"
#include "scenarios/suite.h"
#include "scoring/run_score.h"
#include "scoring/track_scorer.h"
#include "scoring/tracks_file.h"

namespace monofrontier::tools {
namespace fs = std::filesystem;

Status ScoreCommandOptions::Check() const {
  if (dataset.empty()) return Error{"score: --dataset DIR is required"};
  if (tracks.empty()) return Error{"score: --tracks FILE is required"};
  if (name.empty()) return Error{"score: --name must not be empty"};
  return Status::Ok();
}

Result<nlohmann::json> RunScore(const ScoreCommandOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_ASSIGN_OR_RETURN(auto reader, dataset::DatasetReader::Open(options.dataset));
  if (!reader.has_edges()) {
    return Error{"score: " + options.dataset +
                 " has no edges.jsonl (ground truth); export it with `monofrontier dataset`"};
  }
  const int frames = static_cast<int>(reader.size());
  MF_ASSIGN_OR_RETURN(auto tracks, scoring::ReadTracksFile(options.tracks, frames));

  // The run's identity and cell from its resolved scenario.
  const std::string scenario_path = (fs::path(options.dataset) / "scenario.yaml").string();
  scenarios::SuiteRun run;
  run.name = fs::path(options.dataset).lexically_normal().filename().string();
  if (run.name.empty()) run.name = fs::path(options.dataset).parent_path().filename().string();
  if (fs::exists(scenario_path)) {
    MF_ASSIGN_OR_RETURN(auto scenario, scenarios::LoadScenario(scenario_path));
    run.scenario = scenario;
  }
  scoring::RunRecord record;
  record.name = run.name;
  harness::RunCell(run, &record);
  record.frames = frames;

  // Per frame: the oracle's edges, metres driven by the base (true poses).
  std::vector<std::vector<dataset::EdgeRecord>> edges(frames);
  std::map<int, EdgeKind> kinds;
  std::vector<double> path_m(frames, 0.0);
  const CameraMount mount = reader.calibration().mount;
  const Eigen::Isometry3d camera_in_base = WorldFromCamera(Pose2{0.0, 0.0, 0.0}, mount);
  std::optional<Eigen::Vector2d> previous;
  double driven = 0.0;
  for (int i = 0; i < frames; ++i) {
    edges[i] = reader.Edges(i);
    for (dataset::EdgeRecord& e : edges[i]) {
      kinds[e.id] = e.kind;
      e.frontier_alt = e.frontier;  // the files hold one label version
    }
    if (const auto truth = reader.GroundTruth(i)) {
      const Eigen::Vector2d base = (*truth * camera_in_base.inverse()).translation().head<2>();
      if (previous) driven += (base - *previous).norm();
      previous = base;
    }
    path_m[i] = driven;
  }
  scoring::MethodRecord method = scoring::ScoreTracksFile(
      tracks, edges, path_m, kinds,
      scoring::MatchOptionsForWidth(reader.calibration().camera.width), options.name);
  record.methods.push_back(method);

  scoring::ResultsMeta meta;
  meta.suite = run.name;
  meta.version = MONOFRONTIER_VERSION;
  meta.methods = {options.name};
  nlohmann::json results = scoring::AggregateResults({record}, meta);
  if (!options.out.empty()) {
    const fs::path out(options.out);
    MF_RETURN_IF_ERROR(WriteFileAtomic((out / scoring::RunDirName(record.name) / "run.json").string(),
                                       scoring::RunRecordToJson(record).dump(1) + "\n"));
    MF_RETURN_IF_ERROR(WriteFileAtomic((out / "results.json").string(), results.dump(1) + "\n"));
    log << "wrote " << (out / "results.json").string() << "\n";
  }
  return results;
}

}  // namespace monofrontier::tools
