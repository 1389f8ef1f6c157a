#include "detector/crf_training.h"

#include "core/hash.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <sstream>

#include <ceres/first_order_function.h>
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>

#include "detector/crf.h"
#include "detector/observations.h"

namespace monofrontier::detector {
namespace {

const char* const kStateNames[2] = {"non_frontier", "frontier"};

std::string Fmt(double value, const char* format = "%.6g") {
  if (value == 0.0) value = 0.0;
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

std::string Prefix(const std::string& message) { return "CRF training: " + message; }

double LogSumExp(double a, double b) {
  const double m = std::max(a, b);
  if (m == -std::numeric_limits<double>::infinity()) return m;
  return m + std::log(std::exp(a - m) + std::exp(b - m));
}

int CueIndex(const std::string& name) {
  const std::vector<CueInfo>& cues = ObservationCues();
  for (size_t c = 0; c < cues.size(); ++c) {
    if (name == cues[c].name) return static_cast<int>(c);
  }
  return -1;
}

// CrfObjective for ceres (which owns it; the objective outlives the solve).
class CeresObjective : public ceres::FirstOrderFunction {
 public:
  explicit CeresObjective(const CrfObjective* objective) : objective_(objective) {}
  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    const std::vector<double> theta(parameters, parameters + NumParameters());
    std::vector<double> g;
    *cost = objective_->Evaluate(theta, gradient != nullptr ? &g : nullptr);
    if (gradient != nullptr) std::copy(g.begin(), g.end(), gradient);
    return std::isfinite(*cost);
  }
  int NumParameters() const override { return objective_->parameters(); }

 private:
  const CrfObjective* objective_;
};

std::string BinName(const std::vector<double>& edges, size_t bin) {
  const std::string lo = bin == 0 ? "-inf" : Fmt(edges[bin], "%.4g");
  const std::string hi = bin + 2 == edges.size() ? "inf" : Fmt(edges[bin + 1], "%.4g");
  return "[" + lo + ", " + hi + ")";
}

std::string Pad(const std::string& text, size_t width, bool left = false) {
  if (text.size() >= width) return text;
  const std::string pad(width - text.size(), ' ');
  return left ? text + pad : pad + text;
}


}  // namespace

std::vector<std::string> AllCueNames() {
  std::vector<std::string> names;
  for (const CueInfo& cue : ObservationCues()) names.emplace_back(cue.name);
  return names;
}

Status CrfFitOptions::Check() const {
  if (features.empty()) {
    return Error{"CrfFitOptions.features: must name at least one cue"};
  }
  for (size_t k = 0; k < features.size(); ++k) {
    const std::string field = "CrfFitOptions.features[" + std::to_string(k) + "]";
    if (CueIndex(features[k]) < 0) {
      std::string known;
      for (const std::string& name : AllCueNames()) known += (known.empty() ? "" : ", ") + name;
      return Error{field + ": unknown cue '" + features[k] + "' (known: " + known + ")"};
    }
    for (size_t j = 0; j < k; ++j) {
      if (features[j] == features[k]) {
        return Error{field + ": duplicate feature '" + features[k] + "' (first at features[" +
                     std::to_string(j) + "])"};
      }
    }
  }
  if (const std::string v = LambdaStepsViolation(lambda_steps); !v.empty()) {
    return Error{"CrfFitOptions.lambda_steps" + v};
  }
  if (bins < 1 || bins > 1000) {
    return Error{"CrfFitOptions.bins: must be within 1..1000, got " + std::to_string(bins)};
  }
  if (!(tail >= 0.0 && tail < 0.5)) {
    return Error{"CrfFitOptions.tail: must be within [0, 0.5), got " + Fmt(tail)};
  }
  if (!(laplace > 0.0) || !std::isfinite(laplace)) {
    return Error{"CrfFitOptions.laplace: must be > 0, got " + Fmt(laplace)};
  }
  if (!(l2_weight >= 0.0) || !std::isfinite(l2_weight)) {
    return Error{"CrfFitOptions.l2_weight: must be >= 0, got " + Fmt(l2_weight)};
  }
  if (!(decision_threshold > 0.0 && decision_threshold < 1.0)) {
    return Error{"CrfFitOptions.decision_threshold: must be within (0, 1), got " +
                 Fmt(decision_threshold)};
  }
  if (max_iterations <= 0) {
    return Error{"CrfFitOptions.max_iterations: must be > 0, got " +
                 std::to_string(max_iterations)};
  }
  const std::pair<const char*, double> tolerances[3] = {
      {"function_tolerance", function_tolerance},
      {"gradient_tolerance", gradient_tolerance},
      {"parameter_tolerance", parameter_tolerance}};
  for (const auto& [name, value] : tolerances) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      return Error{std::string("CrfFitOptions.") + name + ": must be >= 0, got " + Fmt(value)};
    }
  }
  return Status::Ok();
}

std::vector<double> QuantileEdges(std::vector<double> values, int bins, double tail) {
  MF_CHECK(bins >= 1 && tail >= 0.0 && tail < 0.5);
  values.erase(std::remove_if(values.begin(), values.end(),
                              [](double v) { return !std::isfinite(v); }),
               values.end());
  MF_CHECK(!values.empty());
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  std::vector<double> edges;
  for (int i = 0; i <= bins; ++i) {
    const double q = tail + (1.0 - 2.0 * tail) * i / bins;
    const size_t k = std::min(n - 1, static_cast<size_t>(std::floor(q * (n - 1) + 0.5)));
    const double edge = values[k];
    if (edges.empty() || edge > edges.back()) edges.push_back(edge);
  }
  if (edges.size() < 2) {
    const double v = edges[0];
    edges = {v - 0.5, v + 0.5};
  }
  return edges;
}

double TrackDecisions::BalancedAccuracy() const {
  double sum = 0.0;
  int classes = 0;
  for (int c = 0; c < 2; ++c) {
    const int n = counts[c][0] + counts[c][1];
    if (n == 0) continue;
    sum += static_cast<double>(counts[c][c]) / n;
    ++classes;
  }
  return classes ? sum / classes : 0.0;
}

std::string TrackDecisions::Text() const {
  auto rate = [](int k, int n) { return Fmt(n ? 100.0 * k / n : 0.0, "%.1f"); };
  return "FP " + std::to_string(false_positives()) + "/" + std::to_string(negatives()) + " (" +
         rate(false_positives(), negatives()) + " %), FN " + std::to_string(false_negatives()) +
         "/" + std::to_string(positives()) + " (" + rate(false_negatives(), positives()) + " %)";
}

TrackDecisions EvaluateDecisions(const CrfModel& model,
                                 const std::vector<TrainingSequence>& sequences,
                                 double threshold) {
  TrackDecisions out;
  CrfFilter prototype(model);
  for (const TrainingSequence& s : sequences) {
    if (s.labels.empty()) continue;
    CrfFilter filter = prototype;
    for (const Observation& z : s.observations) filter.Step(z);
    ++out.counts[s.labels.back() == 1 ? 1 : 0][filter.probability() >= threshold ? 1 : 0];
  }
  return out;
}

double CueAuc(const std::vector<TrainingSequence>& sequences, int cue, long* steps) {
  std::vector<std::pair<double, int>> v;
  for (const TrainingSequence& s : sequences) {
    for (size_t t = 0; t < s.observations.size() && t < s.labels.size(); ++t) {
      const double x = CueValues(s.observations[t])[cue];
      if (!std::isnan(x)) v.emplace_back(x, s.labels[t]);
    }
  }
  if (steps != nullptr) *steps = static_cast<long>(v.size());
  std::sort(v.begin(), v.end());
  double rank_sum = 0.0;
  long pos = 0, neg = 0;
  for (size_t i = 0; i < v.size();) {
    size_t j = i;
    while (j < v.size() && v[j].first == v[i].first) ++j;
    const double rank = 0.5 * static_cast<double>(i + 1 + j);  // mean 1-based rank of the ties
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
  return (rank_sum - 0.5 * static_cast<double>(pos) * static_cast<double>(pos + 1)) /
         (static_cast<double>(pos) * static_cast<double>(neg));
}

uint64_t Fnv1a64(const std::string& text) { return monofrontier::Fnv1a64(text); }

namespace {
// The top 53 bits of the name's FNV-1a hash as a fraction of 1, exactly
// representable.
double RunHashFraction(const std::string& name) {
  return static_cast<double>(Fnv1a64(name) >> 11) / 9007199254740992.0;
}
}  // namespace

bool IsValidationRun(const std::string& name, double fraction) {
  if (!(fraction > 0.0)) return false;
  if (fraction >= 1.0) return true;
  return RunHashFraction(name) >= 1.0 - fraction;
}

bool IsValidationFold(const std::string& name, int fold, int folds) {
  MF_CHECK(folds >= 1 && fold >= 1 && fold <= folds);
  const double u = RunHashFraction(name);
  // Compared as u * folds against integers: fold N/N is u >= (N-1)/N, the
  // same comparison IsValidationRun makes for 1/N up to rounding of 1 - 1/N.
  const double scaled = u * folds;
  return scaled >= fold - 1 && (fold == folds || scaled < fold);
}

CrfObjective::CrfObjective(const CrfModel& model, const std::vector<TrainingSequence>& sequences,
                           const std::vector<double>& weights, double l2_weight)
    : features_(static_cast<int>(model.features.size())), l2_weight_(l2_weight) {
  MF_CHECK(model.Check().ok());
  MF_CHECK(weights.size() == sequences.size());
  for (int s = 0; s < kCrfStates; ++s) log_prior_[s] = std::log(model.prior[s]);
  for (int a = 0; a < kCrfStates; ++a) {
    for (int b = 0; b < kCrfStates; ++b) log_transition_[a][b] = std::log(model.transition(a, b));
  }
  const std::vector<int> cue_index = model.CueIndices();
  const size_t K = model.features.size();
  segments_ = static_cast<int>(model.lambda_steps.size()) + 1;
  for (size_t i = 0; i < sequences.size(); ++i) {
    const TrainingSequence& seq = sequences[i];
    MF_CHECK(seq.labels.size() == seq.observations.size());
    if (seq.labels.empty() || weights[i] == 0.0) continue;
    Sequence out;
    out.labels = seq.labels;
    out.weight = weights[i];
    out.segment.resize(seq.labels.size());
    for (size_t t = 0; t < seq.labels.size(); ++t) {
      out.segment[t] = static_cast<int>(model.SegmentOfStep(static_cast<int>(t)));
    }
    out.phi.assign(seq.labels.size() * K * 2, 0.0);
    for (size_t t = 0; t < seq.labels.size(); ++t) {
      const CueVector cues = CueValues(seq.observations[t]);
      for (size_t k = 0; k < K; ++k) {
        const double x = cues[cue_index[k]];
        if (std::isnan(x)) continue;
        const CrfModel::Histogram& h = model.features[k].likelihood;
        const int bin = h.Bin(x);
        for (int s = 0; s < kCrfStates; ++s) out.phi[(t * K + k) * 2 + s] = h.log_prob[s][bin];
      }
    }
    total_weight_ += out.weight * static_cast<double>(seq.labels.size());
    sequences_.push_back(std::move(out));
  }
}

double CrfObjective::Evaluate(const std::vector<double>& theta,
                              std::vector<double>* gradient) const {
  MF_CHECK(static_cast<int>(theta.size()) == parameters());
  const int K = features_;
  std::vector<double> lambda(theta.size());
  for (size_t j = 0; j < theta.size(); ++j) lambda[j] = std::exp(theta[j]);
  double log_a[2][2];  // lambda_p * psi(a, b)
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) log_a[a][b] = lambda[0] * log_transition_[a][b];
  }
  // dL/dlambda (L = weighted log-likelihood), accumulated over sequences.
  std::vector<double> d_lambda(theta.size(), 0.0);
  double log_likelihood = 0.0;
  std::vector<std::array<double, 2>> m, alpha, beta;
  for (const Sequence& seq : sequences_) {
    const size_t n = seq.labels.size();
    m.assign(n, {0.0, 0.0});
    for (size_t t = 0; t < n; ++t) {
      const int base = LambdaIndex(seq.segment[t], 0);
      for (int k = 0; k < K; ++k) {
        const double* phi = &seq.phi[(t * K + k) * 2];
        m[t][0] += lambda[base + k] * phi[0];
        m[t][1] += lambda[base + k] * phi[1];
      }
    }
    // Forward (unnormalised log alpha) and backward (log beta).
    alpha.resize(n);
    beta.resize(n);
    for (int s = 0; s < 2; ++s) alpha[0][s] = log_prior_[s] + m[0][s];
    for (size_t t = 1; t < n; ++t) {
      for (int s = 0; s < 2; ++s) {
        alpha[t][s] =
            LogSumExp(alpha[t - 1][0] + log_a[0][s], alpha[t - 1][1] + log_a[1][s]) + m[t][s];
      }
    }
    beta[n - 1] = {0.0, 0.0};
    for (size_t t = n - 1; t-- > 0;) {
      for (int a = 0; a < 2; ++a) {
        beta[t][a] = LogSumExp(log_a[a][0] + m[t + 1][0] + beta[t + 1][0],
                               log_a[a][1] + m[t + 1][1] + beta[t + 1][1]);
      }
    }
    const double log_z = LogSumExp(alpha[n - 1][0], alpha[n - 1][1]);
    double score = log_prior_[seq.labels[0]];
    for (size_t t = 0; t < n; ++t) {
      const int y = seq.labels[t];
      score += m[t][y];
      if (t > 0) score += log_a[seq.labels[t - 1]][y];
    }
    log_likelihood += seq.weight * (score - log_z);
    if (gradient == nullptr) continue;
    for (size_t t = 0; t < n; ++t) {
      const int y = seq.labels[t];
      const double p1 = std::exp(alpha[t][1] + beta[t][1] - log_z);
      const double p[2] = {1.0 - p1, p1};
      const int base = LambdaIndex(seq.segment[t], 0);
      for (int k = 0; k < K; ++k) {
        const double* phi = &seq.phi[(t * K + k) * 2];
        d_lambda[base + k] += seq.weight * (phi[y] - p[0] * phi[0] - p[1] * phi[1]);
      }
      if (t == 0) continue;
      double expected = 0.0;
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) {
          const double pair =
              std::exp(alpha[t - 1][a] + log_a[a][b] + m[t][b] + beta[t][b] - log_z);
          expected += pair * log_transition_[a][b];
        }
      }
      d_lambda[0] += seq.weight * (log_transition_[seq.labels[t - 1]][y] - expected);
    }
  }
  const double scale = total_weight_ > 0.0 ? 1.0 / total_weight_ : 0.0;
  double penalty = 0.0;
  for (const double l : lambda) penalty += 0.5 * l2_weight_ * l * l;
  if (gradient != nullptr) {
    gradient->assign(theta.size(), 0.0);
    for (size_t j = 0; j < theta.size(); ++j) {
      // df/dtheta = df/dlambda * lambda (lambda = exp(theta)).
      (*gradient)[j] = (-scale * d_lambda[j] + l2_weight_ * lambda[j]) * lambda[j];
    }
  }
  return -scale * log_likelihood + penalty;
}

Result<CrfFitReport> FitCrf(const std::vector<TrainingSequence>& sequences,
                            const CrfFitOptions& options) {
  if (const Status status = options.Check(); !status.ok()) {
    return Error{Prefix(status.error().message)};
  }
  if (sequences.empty()) {
    return Error{Prefix("no training sequences (the model cannot be fitted from nothing)")};
  }
  CrfFitReport report;
  report.sequences = static_cast<int>(sequences.size());
  for (size_t i = 0; i < sequences.size(); ++i) {
    const TrainingSequence& seq = sequences[i];
    const std::string field = "sequences[" + std::to_string(i) + "]";
    if (seq.labels.size() != seq.observations.size()) {
      return Error{Prefix(field + ": " + std::to_string(seq.labels.size()) + " labels for " +
                          std::to_string(seq.observations.size()) +
                          " observations (each step needs one label)")};
    }
    for (size_t t = 0; t < seq.labels.size(); ++t) {
      const int label = seq.labels[t];
      if (label != 0 && label != 1) {
        return Error{Prefix(field + ".labels[" + std::to_string(t) +
                            "]: must be 0 (non-frontier) or 1 (frontier), got " +
                            std::to_string(label))};
      }
      ++report.steps_per_state[label];
      ++report.steps;
    }
    if (!seq.labels.empty()) ++report.tracks_per_class[seq.labels.back()];
  }
  if (report.steps == 0) {
    return Error{Prefix("the training set has no steps (" + std::to_string(sequences.size()) +
                        (sequences.size() == 1 ? " sequence, empty" : " sequences, all empty") +
                        "): the model cannot be fitted")};
  }
  for (int missing = 0; missing < 2; ++missing) {
    if (report.steps_per_state[missing] == 0) {
      const std::string steps = std::to_string(report.steps) +
                                (report.steps == 1 ? " step" : " steps");
      const std::string present = missing == kFrontier ? "non-frontier" : "frontier";
      const std::string absent = missing == kFrontier ? "frontier" : "non-frontier";
      return Error{Prefix("the training set has no " + absent + " steps (" + steps + ", all " +
                          present +
                          "): the model cannot be fitted without examples of both classes")};
    }
  }
  const int tracks = report.tracks_per_class[0] + report.tracks_per_class[1];
  if (options.class_weighting) {
    for (int missing = 0; missing < 2; ++missing) {
      if (report.tracks_per_class[missing] > 0) continue;
      return Error{Prefix("class weighting needs tracks of both classes by their last label (" +
                          std::to_string(tracks) + (tracks == 1 ? " track, " : " tracks, all ") +
                          (missing == kFrontier ? "non-frontier" : "frontier") + ")")};
    }
    for (int c = 0; c < 2; ++c) {
      report.class_weight[c] = tracks / (2.0 * report.tracks_per_class[c]);
    }
  }

  CrfModel& model = report.model;
  model.lambda_steps = options.lambda_steps;
  const size_t K = options.features.size();
  std::vector<int> cue_index(K);
  for (size_t k = 0; k < K; ++k) cue_index[k] = CueIndex(options.features[k]);

  // 1. Bin edges from the quantiles, then the histograms by counting.
  std::vector<std::vector<double>> values(K);
  for (const TrainingSequence& seq : sequences) {
    for (const Observation& z : seq.observations) {
      const CueVector cues = CueValues(z);
      for (size_t k = 0; k < K; ++k) {
        if (std::isfinite(cues[cue_index[k]])) values[k].push_back(cues[cue_index[k]]);
      }
    }
  }
  model.features.resize(K);
  report.bin_counts.resize(K);
  report.measured_steps.assign(K, {0, 0});
  for (size_t k = 0; k < K; ++k) {
    if (values[k].empty()) {
      return Error{Prefix("feature " + options.features[k] +
                          " is never measured (NaN at every step): it cannot be fitted")};
    }
    model.features[k].name = options.features[k];
    model.features[k].lambda = 1.0;
    model.features[k].early_lambdas.assign(options.lambda_steps.size(), 1.0);
    model.features[k].likelihood.edges = QuantileEdges(std::move(values[k]), options.bins,
                                                       options.tail);
    for (int s = 0; s < kCrfStates; ++s) {
      report.bin_counts[k][s].assign(model.features[k].likelihood.bins(), 0);
    }
  }
  std::array<int, 2> first_labels{0, 0};
  for (const TrainingSequence& seq : sequences) {
    for (size_t t = 0; t < seq.labels.size(); ++t) {
      const int s = seq.labels[t];
      if (t == 0) ++first_labels[s];
      if (t > 0) ++report.transition_counts[seq.labels[t - 1]][s];
      const CueVector cues = CueValues(seq.observations[t]);
      for (size_t k = 0; k < K; ++k) {
        const double x = cues[cue_index[k]];
        if (std::isnan(x)) continue;  // no evidence, as in inference
        ++report.measured_steps[k][s];
        ++report.bin_counts[k][s][model.features[k].likelihood.Bin(x)];
      }
    }
  }
  const double laplace = options.laplace;
  for (size_t k = 0; k < K; ++k) {
    CrfModel::Histogram& h = model.features[k].likelihood;
    const int bins = h.bins();
    for (int s = 0; s < kCrfStates; ++s) {
      double total = 0.0;
      for (int count : report.bin_counts[k][s]) total += count;
      total += laplace * bins;
      h.log_prob[s].resize(bins);
      for (int b = 0; b < bins; ++b) {
        const double probability = (report.bin_counts[k][s][b] + laplace) / total;
        h.log_prob[s][b] = std::log(probability / (h.edges[b + 1] - h.edges[b]));
      }
    }
  }

  // 2. Transition matrix and prior, by counting.
  for (int from = 0; from < kCrfStates; ++from) {
    const double row = report.transition_counts[from][0] + report.transition_counts[from][1] +
                       2.0 * laplace;
    for (int to = 0; to < kCrfStates; ++to) {
      model.transition(from, to) = (report.transition_counts[from][to] + laplace) / row;
    }
  }
  if (options.fit_prior) {
    const double total = first_labels[0] + first_labels[1] + 2.0 * laplace;
    model.prior = {(first_labels[0] + laplace) / total, (first_labels[1] + laplace) / total};
  } else {
    model.prior = {0.5, 0.5};
  }
  model.lambda_transition = 1.0;
  MF_CHECK(model.Check().ok());

  // 3. The lambdas: the class-weighted conditional log-likelihood by L-BFGS.
  std::vector<double> weights(sequences.size(), 1.0);
  double mean_length = 0.0;
  int nonempty = 0;
  for (const TrainingSequence& s : sequences) {
    if (s.labels.empty()) continue;
    mean_length += static_cast<double>(s.labels.size());
    ++nonempty;
  }
  if (nonempty > 0) mean_length /= nonempty;
  for (size_t i = 0; i < sequences.size(); ++i) {
    if (sequences[i].labels.empty()) continue;
    weights[i] = report.class_weight[sequences[i].labels.back()];
    if (options.track_weighting) weights[i] *= mean_length / sequences[i].labels.size();
  }
  const CrfObjective objective(model, sequences, weights, options.l2_weight);
  std::vector<double> theta(objective.parameters(), 0.0);
  report.initial_objective = objective.Evaluate(theta, nullptr);
  ceres::GradientProblem problem(new CeresObjective(&objective));
  ceres::GradientProblemSolver::Options solver_options;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(solver_options, problem, theta.data(), &summary);
  report.iterations = static_cast<int>(summary.iterations.size());
  report.solver_message = summary.message;
  report.final_objective = objective.Evaluate(theta, nullptr);
  model.lambda_transition = std::exp(theta[0]);
  const int last_segment = static_cast<int>(model.lambda_steps.size());
  for (size_t k = 0; k < K; ++k) {
    CrfModel::Feature& feature = model.features[k];
    feature.lambda = std::exp(theta[objective.LambdaIndex(last_segment, static_cast<int>(k))]);
    for (int j = 0; j < last_segment; ++j) {
      feature.early_lambdas[j] = std::exp(theta[objective.LambdaIndex(j, static_cast<int>(k))]);
    }
  }
  MF_CHECK(model.Check().ok());

  report.train_log_likelihood = 0.0;
  for (const TrainingSequence& seq : sequences) {
    report.train_log_likelihood += SequenceLogLikelihood(model, seq.observations, seq.labels);
  }
  report.train_decisions = EvaluateDecisions(model, sequences, options.decision_threshold);
  return report;
}

namespace {
// A feature's lambda, or with lambda_steps its lambdas per segment, first
// to last: "[0.07, 0.0001]".
std::string LambdaText(const CrfModel& model, const CrfModel::Feature& f) {
  if (model.lambda_steps.empty()) return Fmt(f.lambda);
  std::string out = "[";
  for (size_t j = 0; j <= model.lambda_steps.size(); ++j) {
    out += (j ? ", " : "") + Fmt(f.LambdaOfSegment(j));
  }
  return out + "]";
}
}  // namespace

std::string CrfFitReport::Brief() const {
  std::string lambdas;
  for (const CrfModel::Feature& f : model.features) {
    lambdas += ", lambda " + f.name + " " + LambdaText(model, f);
  }
  return "CRF fit: " + std::to_string(sequences) + " sequences, " + std::to_string(steps) +
         " steps (" + std::to_string(steps_per_state[0]) + " non-frontier, " +
         std::to_string(steps_per_state[1]) + " frontier); lambda_p " +
         Fmt(model.lambda_transition) + lambdas + "; log-likelihood " +
         Fmt(train_log_likelihood) + " (" +
         Fmt(steps > 0 ? train_log_likelihood / steps : 0.0) + " per step)";
}

std::string CrfFitReport::Full() const {
  std::ostringstream out;
  auto row = [&](const std::string& name, const std::string& value) {
    out << "  " << Pad(name, 30, true) << value << '\n';
  };
  out << "CRF fit report\n";
  row("sequences", std::to_string(sequences));
  row("steps", std::to_string(steps));
  for (int s = 0; s < 2; ++s) {
    row(std::string("  ") + kStateNames[s], std::to_string(steps_per_state[s]));
  }
  row("tracks by last label", std::to_string(tracks_per_class[0]) + " non-frontier, " +
                                  std::to_string(tracks_per_class[1]) + " frontier");
  row("  class weights", "[" + Fmt(class_weight[0]) + ", " + Fmt(class_weight[1]) + "]");
  row("prior p(s_0)", "[" + Fmt(model.prior[0]) + ", " + Fmt(model.prior[1]) + "]");
  out << "  transition p(s_t | s_{t-1})        rows s_{t-1}, columns s_t\n";
  for (int a = 0; a < 2; ++a) {
    row(std::string("  from ") + kStateNames[a],
        "[" + Fmt(model.transition(a, 0)) + ", " + Fmt(model.transition(a, 1)) +
            "]  (counts " + std::to_string(transition_counts[a][0]) + ", " +
            std::to_string(transition_counts[a][1]) + ")");
  }
  row("lambda_transition", Fmt(model.lambda_transition));
  if (!model.lambda_steps.empty()) {
    std::string steps;
    for (const int b : model.lambda_steps) steps += (steps.empty() ? "" : ", ") + std::to_string(b);
    row("lambda_steps", "[" + steps + "] (lambdas of the segments [0, " +
                            std::to_string(model.lambda_steps[0]) + "), ..., [" +
                            std::to_string(model.lambda_steps.back()) + ", inf))");
  }
  for (const CrfModel::Feature& f : model.features) row("lambda " + f.name, LambdaText(model, f));
  row("objective", Fmt(initial_objective) + " -> " + Fmt(final_objective) +
                       " (weighted nats per step + L2)");
  row("solver iterations", std::to_string(iterations));
  row("  termination", solver_message);
  row("last-step decisions", train_decisions.Text());
  row("  balanced accuracy", Fmt(train_decisions.BalancedAccuracy()));
  row("train log-likelihood", Fmt(train_log_likelihood));
  row("  per step", Fmt(steps > 0 ? train_log_likelihood / steps : 0.0));
  for (size_t k = 0; k < model.features.size(); ++k) {
    const CrfModel::Histogram& h = model.features[k].likelihood;
    out << "  likelihood " << model.features[k].name;
    if (k < measured_steps.size()) {
      out << " (measured at " << measured_steps[k][0] << " non-frontier, " << measured_steps[k][1]
          << " frontier steps)";
    }
    out << "\n";
    out << "    " << Pad("bin", 22, true) << Pad("n_nonfr", 9) << Pad("n_front", 9)
        << Pad("p_nonfr", 11) << Pad("p_front", 11) << Pad("log ratio", 11) << '\n';
    const bool have_counts = k < bin_counts.size() &&
                             bin_counts[k][0].size() == static_cast<size_t>(h.bins()) &&
                             bin_counts[k][1].size() == static_cast<size_t>(h.bins());
    for (int b = 0; b < h.bins(); ++b) {
      const double width = h.edges[b + 1] - h.edges[b];
      const double p0 = std::exp(h.log_prob[0][b]) * width;
      const double p1 = std::exp(h.log_prob[1][b]) * width;
      out << "    " << Pad(BinName(h.edges, b), 22, true)
          << Pad(have_counts ? std::to_string(bin_counts[k][0][b]) : "-", 9)
          << Pad(have_counts ? std::to_string(bin_counts[k][1][b]) : "-", 9)
          << Pad(Fmt(p0, "%.4f"), 11) << Pad(Fmt(p1, "%.4f"), 11)
          << Pad(Fmt(h.log_prob[1][b] - h.log_prob[0][b], "%+.3f"), 11) << '\n';
    }
  }
  return out.str();
}

}  // namespace monofrontier::detector
