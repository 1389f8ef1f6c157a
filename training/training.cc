#include "training/training.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <utility>

#include "core/progress.h"
#include "dataset/dataset.h"
#include "detector/crf.h"
#include "detector/crf_model.h"
#include "scoring/matching.h"

namespace monofrontier::training {

Status TrainingOptions::Check() const {
  if (runs.empty()) return Error{"train: no dataset runs to train on"};
  return detector.Check();
}

Result<std::vector<detector::TrainingSequence>> CollectTrainingSequences(
    const TrainingOptions& options) {
  MF_RETURN_IF_ERROR(options.Check());
  const detector::CrfModel untrained = detector::DefaultUntrainedModel();
  std::vector<detector::TrainingSequence> sequences;
  Progress progress("train: observations", static_cast<long>(options.runs.size()), "frames");
  for (const std::string& run : options.runs) {
    auto reader = dataset::DatasetReader::Open(run);
    if (!reader.ok()) return reader.error();
    if (!reader->has_edges()) return Error{"train: " + run + " has no edges.jsonl (ground truth)"};
    auto detector = detector::Detector::Create(options.detector, untrained,
                                               reader->calibration().camera,
                                               reader->calibration().mount);
    if (!detector.ok()) return detector.error();
    scoring::TrackTruth truth(scoring::MatchOptions{});
    auto collect = [&](const std::vector<detector::TrackHistory>& ended) {
      for (const detector::TrackHistory& h : ended) {
        detector::TrainingSequence s;
        s.observations = h.observations;
        s.labels = truth.Labels(h.id, h.frames);
        sequences.push_back(std::move(s));
        truth.Forget(h.id);
      }
    };
    const size_t n = options.max_frames > 0
                         ? std::min<size_t>(reader->size(), options.max_frames)
                         : reader->size();
    for (size_t i = 0; i < n; ++i) {
      auto image = reader->ReadRgb(i);
      if (!image.ok()) return image.error();
      auto pose = reader->Odometry(i);
      if (!pose.ok()) return pose.error();
      auto result = (*detector)->Process(*image, *pose, reader->timestamp(i));
      if (!result.ok()) return Error{reader->rgb_path(i) + ": " + result.error().message};
      std::vector<int> ids;
      std::vector<detector::LineSegment> lines;
      for (const detector::TrackState& t : result->tracks) {
        ids.push_back(t.id);
        lines.push_back(t.line);
      }
      truth.AddFrame(static_cast<int>(i), ids, lines, reader->Edges(i));
      collect(result->ended);
      progress.Advance(0, 1);
    }
    collect((*detector)->Finish());
    progress.Advance(1, 0);
  }
  progress.Finish();
  return sequences;
}

double CueAuc(const std::vector<detector::TrainingSequence>& sequences,
              double (*cue)(const detector::Observation&)) {
  std::vector<std::pair<double, int>> v;
  for (const detector::TrainingSequence& s : sequences) {
    for (size_t t = 0; t < s.observations.size(); ++t) {
      if (!s.observations[t].valid) continue;
      const double x = cue(s.observations[t]);
      if (std::isfinite(x)) v.emplace_back(x, s.labels[t]);
    }
  }
  std::sort(v.begin(), v.end());
  double rank_sum = 0.0;
  long pos = 0, neg = 0;
  for (size_t i = 0; i < v.size();) {
    size_t j = i;
    while (j < v.size() && v[j].first == v[i].first) ++j;
    const double rank = 0.5 * (i + 1 + j);  // mean 1-based rank of the ties
    for (size_t k = i; k < j; ++k) {
      if (v[k].second == 1) {
        rank_sum += rank;
        ++pos;
      } else {
        ++neg;
      }
    }
    i = j;
  }
  if (pos == 0 || neg == 0) return 0.5;
  return (rank_sum - 0.5 * pos * (pos + 1)) / (static_cast<double>(pos) * neg);
}

detector::CrfFitOptions FitOptionsFor(const std::vector<detector::TrainingSequence>& sequences,
                                      double decision_threshold) {
  // Histogram ranges from the data: symmetric, covering 98 % of the valid
  // values of each cue (fixed edges wasted most bins on empty tails).
  detector::CrfFitOptions fit_options;
  std::vector<double> abs_z1, abs_z2;
  for (const detector::TrainingSequence& s : sequences) {
    for (const detector::Observation& z : s.observations) {
      if (!z.valid) continue;
      if (std::isfinite(z.floor_spread)) abs_z1.push_back(std::abs(z.floor_spread));
      if (std::isfinite(z.flow_spread)) abs_z2.push_back(std::abs(z.flow_spread));
    }
  }
  auto quantile = [](std::vector<double> v, double q, double fallback) {
    if (v.empty()) return fallback;
    const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * v.size()));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k] > 0 ? v[k] : fallback;
  };
  fit_options.bin_edges_z1 =
      detector::CrfFitOptions::SymmetricEdges(quantile(abs_z1, 0.98, 0.5), 20);
  fit_options.bin_edges_z2 =
      detector::CrfFitOptions::SymmetricEdges(quantile(abs_z2, 0.98, 5.0), 20);
  // The lambdas on the paper's per-track decision, class-balanced: the plain
  // conditional log-likelihood drove lambda_z1 = lambda_z2 = 0 (every track
  // non-frontier: training FN 784/784) with the weak, autocorrelated cues.
  fit_options.objective = detector::CrfFitObjective::kBalancedTrackAccuracy;
  fit_options.exhaustive_search = true;
  fit_options.decision_threshold = decision_threshold;
  return fit_options;
}

TrainingSetScore ScoreTrainingSet(const detector::CrfModel& model,
                                  const std::vector<detector::TrainingSequence>& sequences,
                                  double decision_threshold) {
  TrainingSetScore score;
  for (const detector::TrainingSequence& s : sequences) {
    if (s.labels.empty()) continue;
    const std::vector<double> p = detector::FilterMarginals(model, s.observations);
    const bool said = p.back() >= decision_threshold;
    if (s.labels.back() == 1) {
      ++score.positives;
      score.fn += !said;
    } else {
      ++score.negatives;
      score.fp += said;
    }
  }
  return score;
}

Result<TrainingResult> TrainCrf(const TrainingOptions& options, std::ostream& log) {
  auto sequences = CollectTrainingSequences(options);
  if (!sequences.ok()) return sequences.error();
  log << std::fixed << std::setprecision(3) << "train: cue AUC: z1 "
      << CueAuc(*sequences, [](const detector::Observation& z) { return z.floor_spread; })
      << ", |z1| "
      << CueAuc(*sequences,
                [](const detector::Observation& z) { return std::abs(z.floor_spread); })
      << ", z2 "
      << CueAuc(*sequences, [](const detector::Observation& z) { return z.flow_spread; })
      << ", |z2| "
      << CueAuc(*sequences, [](const detector::Observation& z) { return std::abs(z.flow_spread); })
      << "\n";
  const double threshold = options.detector.frontier_threshold;
  auto report = detector::FitCrf(*sequences, FitOptionsFor(*sequences, threshold));
  if (!report.ok()) return report.error();
  TrainingResult result;
  result.report = std::move(report).value();
  result.runs = static_cast<int>(options.runs.size());
  result.tracks = static_cast<int>(sequences->size());
  result.training_set = ScoreTrainingSet(result.report.model, *sequences, threshold);
  return result;
}

}  // namespace monofrontier::training
