#include "training/training.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <map>
#include <utility>

#include "core/files.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "dataset/dataset.h"
#include "detector/crf_model.h"
#include "detector/observations.h"
#include "scoring/matching.h"
#include "training/sequences_file.h"

namespace monofrontier::training {

Status TrainingOptions::Check() const {
  if (runs.empty() && sequence_files.empty()) return Error{"train: no dataset runs to train on"};
  MF_RETURN_IF_ERROR(detector.Check());
  if (jobs < 1) return Error{"train: --jobs must be >= 1, got " + std::to_string(jobs)};
  if (!sequences_out.empty() && !sequence_files.empty()) {
    return Error{"train: --sequences-out writes what the detector observes; with --sequences "
                 "the input is already sequence files"};
  }
  if (!(validation_fraction >= 0.0 && validation_fraction < 1.0)) {
    return Error{"train: --validation-fraction must be within [0, 1), got " +
                 std::to_string(validation_fraction)};
  }
  if (validation_folds != 0 &&
      !(validation_folds >= 2 && validation_folds <= 100 && validation_fold >= 1 &&
        validation_fold <= validation_folds)) {
    return Error{"train: --validation-fold must be K/N with 2 <= N <= 100 and 1 <= K <= N, got " +
                 std::to_string(validation_fold) + "/" + std::to_string(validation_folds)};
  }
  if (const Status status = fit.Check(); !status.ok()) {
    // The fit's field names as the command's flags.
    std::string message = status.error().message;
    for (const auto& [field, flag] : {std::pair<std::string, std::string>{"CrfFitOptions.features", "--features"},
                                      {"CrfFitOptions.bins", "--bins"},
                                      {"CrfFitOptions.l2_weight", "--l2"},
                                      {"CrfFitOptions.lambda_steps", "--lambda-steps"}}) {
      if (message.rfind(field, 0) == 0) {
        message = flag + message.substr(field.size());
        break;
      }
    }
    return Error{"train: " + message};
  }
  return Status::Ok();
}

Result<std::vector<detector::TrainingSequence>> CollectTrainingSequences(
    const std::vector<std::string>& runs, const detector::DetectorOptions& detector_options,
    int max_frames, int jobs, const std::string& sequences_out, std::vector<size_t>* run_sizes) {
  if (jobs < 1) return Error{"train: --jobs must be >= 1, got " + std::to_string(jobs)};
  const detector::CrfModel untrained = detector::DefaultUntrainedModel();
  // One slot per run, filled by whichever worker takes it: the result is in
  // run order for any number of workers.
  std::vector<std::vector<detector::TrainingSequence>> per_run(runs.size());
  Progress progress("train: observations", static_cast<long>(runs.size()), "frames");
  // DIS splits its image into one stripe per OpenCV thread: one thread, so
  // that the observations do not depend on the host (core/parallel.h).
  const ScopedOpenCvThreads one_thread(1);
  const Status status = ForEachParallel(
      runs.size(), jobs, [](int) { return Status::Ok(); },
      [&](int, size_t item) -> Status {
        const std::string& run = runs[item];
        MF_ASSIGN_OR_RETURN(auto reader, dataset::DatasetReader::Open(run));
        if (!reader.has_edges()) {
          return Error{"train: " + run + " has no edges.jsonl (ground truth)"};
        }
        MF_ASSIGN_OR_RETURN(auto detector, detector::Detector::Create(
                                               detector_options, untrained,
                                               reader.calibration().camera,
                                               reader.calibration().mount));
        scoring::TrackTruth truth(scoring::MatchOptions{});
        std::vector<detector::TrainingSequence>& sequences = per_run[item];
        std::vector<int> track_ids;
        auto collect = [&](const std::vector<detector::TrackHistory>& ended) {
          for (const detector::TrackHistory& h : ended) {
            detector::TrainingSequence s;
            s.observations = h.observations;
            s.labels = truth.Labels(h.id, h.frames);
            sequences.push_back(std::move(s));
            track_ids.push_back(h.id);
            truth.Forget(h.id);
          }
        };
        const size_t n =
            max_frames > 0 ? std::min<size_t>(reader.size(), max_frames) : reader.size();
        for (size_t i = 0; i < n; ++i) {
          MF_ASSIGN_OR_RETURN(auto image, reader.ReadRgb(i));
          MF_ASSIGN_OR_RETURN(auto pose, reader.Odometry(i));
          auto result = detector->Process(image, pose, reader.timestamp(i));
          if (!result.ok()) return Error{reader.rgb_path(i) + ": " + result.error().message};
          std::vector<int> ids;
          std::vector<detector::LineSegment> lines;
          for (const detector::TrackState& t : result->tracks) {
            ids.push_back(t.id);
            lines.push_back(t.line);
          }
          truth.AddFrame(static_cast<int>(i), ids, lines, reader.Edges(i));
          collect(result->ended);
          progress.Advance(0, 1);
        }
        collect(detector->Finish());
        if (!sequences_out.empty()) {
          const std::string name = std::filesystem::path(run).filename().string();
          const std::string file =
              (std::filesystem::path(sequences_out) / (name + ".jsonl")).string();
          MF_RETURN_IF_ERROR(WriteFileAtomic(file, FormatSequences(sequences, track_ids)));
        }
        progress.Advance(1, 0);
        return Status::Ok();
      });
  progress.Finish();
  MF_RETURN_IF_ERROR(status);
  std::vector<detector::TrainingSequence> sequences;
  if (run_sizes != nullptr) run_sizes->clear();
  for (auto& run : per_run) {
    if (run_sizes != nullptr) run_sizes->push_back(run.size());
    for (auto& s : run) sequences.push_back(std::move(s));
  }
  return sequences;
}

std::string RunGroup(const std::string& run_name) {
  std::string world = run_name;
  for (size_t i = 0; i + 2 < run_name.size(); ++i) {
    if (run_name[i] == '_' && run_name[i + 1] == 'a' &&
        std::isdigit(static_cast<unsigned char>(run_name[i + 2]))) {
      world = run_name.substr(0, i);
      break;
    }
  }
  if (world == run_name) return run_name;
  const std::string tag = "_sensor-";
  const size_t at = run_name.rfind(tag);
  if (at != std::string::npos && at + tag.size() < run_name.size()) {
    world += " (" + run_name.substr(at + tag.size()) + ")";
  }
  return world;
}

Result<TrainingResult> TrainCrf(const TrainingOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  // Deterministic split by run folder name.
  std::vector<std::string> train_runs, validation_runs;
  const bool from_files = !options.sequence_files.empty();
  for (const std::string& run : from_files ? options.sequence_files : options.runs) {
    const std::filesystem::path p(run);
    const std::string name = from_files ? p.stem().string() : p.filename().string();
    const bool validation =
        options.validation_folds > 0
            ? detector::IsValidationFold(name, options.validation_fold, options.validation_folds)
            : detector::IsValidationRun(name, options.validation_fraction);
    (validation ? validation_runs : train_runs).push_back(run);
  }
  if (train_runs.empty()) {
    char split[48];
    if (options.validation_folds > 0) {
      std::snprintf(split, sizeof(split), "--validation-fold %d/%d", options.validation_fold,
                    options.validation_folds);
    } else {
      std::snprintf(split, sizeof(split), "--validation-fraction %g", options.validation_fraction);
    }
    return Error{"train: all " + std::to_string(validation_runs.size()) +
                 " runs fell into validation (" + split + "): none left to train on"};
  }
  TrainingResult result;
  result.train_runs = static_cast<int>(train_runs.size());
  result.validation_runs = static_cast<int>(validation_runs.size());
  const auto collect = [&](const std::vector<std::string>& runs, std::vector<size_t>* sizes)
      -> Result<std::vector<detector::TrainingSequence>> {
    if (!from_files) {
      return CollectTrainingSequences(runs, options.detector, options.max_frames, options.jobs,
                                      options.sequences_out, sizes);
    }
    std::vector<detector::TrainingSequence> all;
    for (const std::string& file : runs) {
      MF_ASSIGN_OR_RETURN(auto part, ReadSequencesFile(file));
      sizes->push_back(part.size());
      for (auto& s : part) all.push_back(std::move(s));
    }
    return all;
  };
  std::vector<size_t> train_sizes, validation_sizes;
  MF_ASSIGN_OR_RETURN(auto sequences, collect(train_runs, &train_sizes));
  std::vector<detector::TrainingSequence> validation;
  if (!validation_runs.empty()) {
    MF_ASSIGN_OR_RETURN(auto v, collect(validation_runs, &validation_sizes));
    validation = std::move(v);
  }
  result.train_tracks = static_cast<int>(sequences.size());
  result.validation_tracks = static_cast<int>(validation.size());
  log << "train: " << result.train_runs << " training runs (" << result.train_tracks
      << " tracks), " << result.validation_runs << " validation runs ("
      << result.validation_tracks << " tracks)\n";

  // Per-step separability of every cue on the training set (0.5 = no
  // information; < 0.5 = informative with the opposite sign).
  log << "train: per-step AUC on the training set:";
  const std::vector<detector::CueInfo>& cues = detector::ObservationCues();
  for (size_t c = 0; c < cues.size(); ++c) {
    TrainingResult::Cue cue;
    cue.name = cues[c].name;
    cue.auc = detector::CueAuc(sequences, static_cast<int>(c), &cue.steps);
    log << (c ? ", " : " ") << cue.name << " " << std::fixed << std::setprecision(3) << cue.auc
        << " (" << cue.steps << " steps)";
    result.cue_auc.push_back(std::move(cue));
  }
  log << "\n";

  detector::CrfFitOptions fit = options.fit;
  fit.decision_threshold = options.detector.frontier_threshold;
  MF_ASSIGN_OR_RETURN(auto report, detector::FitCrf(sequences, fit));
  result.report = std::move(report);
  const double threshold = options.detector.frontier_threshold;
  result.train = detector::EvaluateDecisions(result.report.model, sequences, threshold);
  result.validation = detector::EvaluateDecisions(result.report.model, validation, threshold);
  // The same decisions per group of validation runs.
  std::map<std::string, std::vector<detector::TrainingSequence>> groups;
  size_t at = 0;
  for (size_t r = 0; r < validation_runs.size() && r < validation_sizes.size(); ++r) {
    const std::filesystem::path p(validation_runs[r]);
    const std::string name = from_files ? p.stem().string() : p.filename().string();
    std::vector<detector::TrainingSequence>& group = groups[RunGroup(name)];
    for (size_t i = 0; i < validation_sizes[r]; ++i) group.push_back(validation[at + i]);
    at += validation_sizes[r];
  }
  for (const auto& [name, group] : groups) {
    result.validation_by_group.emplace_back(
        name, detector::EvaluateDecisions(result.report.model, group, threshold));
  }
  return result;
}

}  // namespace monofrontier::training
