#include "detector/crf_training.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include "detector/crf.h"

namespace monofrontier::detector {
namespace {

const char* const kStateNames[2] = {"non_frontier", "frontier"};
const char* const kFeatureNames[2] = {"floor_spread z1", "flow_spread z2"};

std::string Fmt(double value, const char* format = "%.6g") {
  if (value == 0.0) value = 0.0;
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

std::string Prefix(const std::string& message) { return "CRF training: " + message; }

Status CheckEdges(const std::vector<double>& edges, const std::string& field) {
  if (edges.size() < 2) {
    return Error{field + ": must have at least 2 edges (1 bin), got " +
                 std::to_string(edges.size())};
  }
  for (size_t i = 0; i < edges.size(); ++i) {
    if (!std::isfinite(edges[i])) {
      return Error{field + "[" + std::to_string(i) + "]: must be finite, got " + Fmt(edges[i])};
    }
    if (i > 0 && !(edges[i] > edges[i - 1])) {
      return Error{field + "[" + std::to_string(i) + "]: must be greater than the previous edge " +
                   Fmt(edges[i - 1]) + ", got " + Fmt(edges[i])};
    }
  }
  return Status::Ok();
}

// Per-step evidence of one sequence with the histograms fixed: the lambdas
// are all that changes during the search, so log p(x_k | s) is looked up once.
struct Evidence {
  // [step][feature][state]; 0 where the feature gives no evidence.
  std::vector<std::array<std::array<double, 2>, 2>> log_density;
  std::vector<int> labels;
};

double LogSumExp(double a, double b) {
  const double m = std::max(a, b);
  return m + std::log(std::exp(a - m) + std::exp(b - m));
}

// The objective's ingredients for given lambdas: the same arithmetic as
// detector/crf.cc (forward algorithm, normalised per step) on precomputed
// evidence.
struct Evaluation {
  double log_likelihood = 0.0;           // sum of SequenceLogLikelihood
  double weighted_log_likelihood = 0.0;  // sum of weight(last label) * SequenceLogLikelihood
  // Filtering decision at each sequence's last step against its last label:
  // [truth][decision].
  std::array<std::array<int, 2>, 2> decisions{};
  double BalancedAccuracy() const {
    double sum = 0.0;
    int classes = 0;
    for (int c = 0; c < 2; ++c) {
      const int n = decisions[c][0] + decisions[c][1];
      if (n == 0) continue;
      sum += static_cast<double>(decisions[c][c]) / n;
      ++classes;
    }
    return classes ? sum / classes : 0.0;
  }
};

Evaluation Evaluate(const std::vector<Evidence>& data, const CrfModel& base, double lambda_p,
                    double lambda_1, double lambda_2, const std::array<double, 2>& class_weight,
                    double threshold) {
  double log_t[2][2];
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) log_t[a][b] = lambda_p * std::log(base.transition(a, b));
  }
  const double log_prior[2] = {std::log(base.prior[0]), std::log(base.prior[1])};
  Evaluation result;
  for (const Evidence& e : data) {
    if (e.labels.empty()) continue;
    double score = 0.0;
    double log_z = 0.0;
    double alpha[2] = {0.0, 0.0};
    for (size_t t = 0; t < e.labels.size(); ++t) {
      double m[2];
      for (int s = 0; s < 2; ++s) {
        m[s] = lambda_1 * e.log_density[t][0][s] + lambda_2 * e.log_density[t][1][s];
      }
      const int s = e.labels[t];
      score += m[s] + (t == 0 ? log_prior[s] : log_t[e.labels[t - 1]][s]);
      double raw[2];
      for (int j = 0; j < 2; ++j) {
        const double incoming =
            t == 0 ? log_prior[j] : LogSumExp(alpha[0] + log_t[0][j], alpha[1] + log_t[1][j]);
        raw[j] = incoming + m[j];
      }
      const double c = LogSumExp(raw[0], raw[1]);
      alpha[0] = raw[0] - c;
      alpha[1] = raw[1] - c;
      log_z += c;
    }
    const double ll = score - log_z;
    const int truth = e.labels.back();
    result.log_likelihood += ll;
    result.weighted_log_likelihood += class_weight[truth] * ll;
    ++result.decisions[truth][std::exp(alpha[1]) >= threshold ? 1 : 0];
  }
  return result;
}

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

std::vector<double> CrfFitOptions::SymmetricEdges(double half_range, int bins) {
  MF_CHECK(half_range > 0.0 && bins >= 1);
  std::vector<double> edges(bins + 1);
  // Sign-symmetric arithmetic: edges[bins - i] == -edges[i] exactly.
  for (int i = 0; i <= bins; ++i) edges[i] = half_range * (2 * i - bins) / bins;
  return edges;
}

std::vector<double> CrfFitOptions::UniformGrid(double lo, double hi, double step) {
  MF_CHECK(step > 0.0 && hi >= lo);
  std::vector<double> grid;
  for (int i = 0; lo + i * step <= hi + step * 1e-3; ++i) grid.push_back(lo + i * step);
  return grid;
}

Status CrfFitOptions::Check() const {
  MF_RETURN_IF_ERROR(CheckEdges(bin_edges_z1, "CrfFitOptions.bin_edges_z1"));
  MF_RETURN_IF_ERROR(CheckEdges(bin_edges_z2, "CrfFitOptions.bin_edges_z2"));
  if (!(laplace > 0.0) || !std::isfinite(laplace)) {
    return Error{"CrfFitOptions.laplace: must be > 0, got " + Fmt(laplace)};
  }
  if (lambda_grid.empty()) {
    return Error{"CrfFitOptions.lambda_grid: must not be empty"};
  }
  for (size_t i = 0; i < lambda_grid.size(); ++i) {
    const std::string field = "CrfFitOptions.lambda_grid[" + std::to_string(i) + "]";
    if (!std::isfinite(lambda_grid[i]) || lambda_grid[i] < 0.0) {
      return Error{field + ": must be finite and >= 0, got " + Fmt(lambda_grid[i])};
    }
    if (i > 0 && !(lambda_grid[i] > lambda_grid[i - 1])) {
      return Error{field + ": must be greater than the previous value " +
                   Fmt(lambda_grid[i - 1]) + ", got " + Fmt(lambda_grid[i])};
    }
  }
  if (!(decision_threshold > 0.0 && decision_threshold < 1.0)) {
    return Error{"CrfFitOptions.decision_threshold: must be within (0, 1), got " +
                 Fmt(decision_threshold)};
  }
  if (max_sweeps <= 0) {
    return Error{"CrfFitOptions.max_sweeps: must be > 0, got " + std::to_string(max_sweeps)};
  }
  return Status::Ok();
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

  CrfModel& model = report.model;
  const std::vector<double>* edges[2] = {&options.bin_edges_z1, &options.bin_edges_z2};

  // 1. Likelihood histograms by counting valid observations per state.
  for (int k = 0; k < kCrfFeatures; ++k) {
    model.likelihood[k].edges = *edges[k];
    for (int s = 0; s < kCrfStates; ++s) {
      report.bin_counts[k][s].assign(model.likelihood[k].bins(), 0);
    }
  }
  std::array<int, 2> first_labels{0, 0};
  for (const TrainingSequence& seq : sequences) {
    for (size_t t = 0; t < seq.labels.size(); ++t) {
      const Observation& z = seq.observations[t];
      const int s = seq.labels[t];
      if (t == 0) ++first_labels[s];
      if (t > 0) ++report.transition_counts[seq.labels[t - 1]][s];
      if (!z.valid) continue;
      ++report.valid_steps_per_state[s];
      const double x[2] = {z.floor_spread, z.flow_spread};
      for (int k = 0; k < kCrfFeatures; ++k) {
        if (std::isnan(x[k])) continue;  // no evidence, as in inference
        ++report.bin_counts[k][s][model.likelihood[k].Bin(x[k])];
      }
    }
  }
  const double laplace = options.laplace;
  for (int k = 0; k < kCrfFeatures; ++k) {
    CrfModel::Histogram& h = model.likelihood[k];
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

  // 2. Transition matrix and 3. prior, by counting.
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

  // 4. The lambdas on the grid.
  std::vector<Evidence> data(sequences.size());
  for (size_t i = 0; i < sequences.size(); ++i) {
    const TrainingSequence& seq = sequences[i];
    Evidence& e = data[i];
    e.labels = seq.labels;
    e.log_density.resize(seq.labels.size());
    for (size_t t = 0; t < seq.labels.size(); ++t) {
      const Observation& z = seq.observations[t];
      const double x[2] = {z.floor_spread, z.flow_spread};
      for (int k = 0; k < kCrfFeatures; ++k) {
        for (int s = 0; s < kCrfStates; ++s) {
          e.log_density[t][k][s] = z.valid && !std::isnan(x[k])
                                       ? model.likelihood[k].LogDensity(s, x[k])
                                       : 0.0;
        }
      }
    }
  }
  const std::vector<double>& grid = options.lambda_grid;
  const int n = static_cast<int>(grid.size());
  // Class weights by the sequences' last labels (the per-track truth).
  std::array<int, 2> last_labels{0, 0};
  for (const TrainingSequence& seq : sequences) {
    if (!seq.labels.empty()) ++last_labels[seq.labels.back()];
  }
  std::array<double, 2> class_weight{1.0, 1.0};
  if (options.objective != CrfFitObjective::kLogLikelihood) {
    const double total = last_labels[0] + last_labels[1];
    for (int c = 0; c < 2; ++c) {
      class_weight[c] = last_labels[c] > 0 ? total / (2.0 * last_labels[c]) : 0.0;
    }
  }
  const double per_step = 1.0 / std::max(1, report.steps);
  std::map<std::tuple<int, int, int>, double> cache;
  auto evaluate = [&](int ip, int i1, int i2) {
    const auto key = std::make_tuple(ip, i1, i2);
    const auto it = cache.find(key);
    if (it != cache.end()) return it->second;
    const Evaluation e = Evaluate(data, model, grid[ip], grid[i1], grid[i2], class_weight,
                                  options.decision_threshold);
    double value = e.log_likelihood;
    if (options.objective == CrfFitObjective::kClassWeightedLogLikelihood) {
      value = e.weighted_log_likelihood;
    } else if (options.objective == CrfFitObjective::kBalancedTrackAccuracy) {
      // Lexicographic: balanced accuracy (steps of >= 1/(2 n) >> 1e-6), then
      // the class-weighted log-likelihood per step (within about [-1, 0]).
      value = 1e6 * e.BalancedAccuracy() + e.weighted_log_likelihood * per_step;
    }
    cache.emplace(key, value);
    return value;
  };
  std::array<int, 3> best{0, 0, 0};
  if (options.exhaustive_search) {
    double best_value = -std::numeric_limits<double>::infinity();
    for (int ip = 0; ip < n; ++ip) {
      for (int i1 = 0; i1 < n; ++i1) {
        for (int i2 = 0; i2 < n; ++i2) {
          const double value = evaluate(ip, i1, i2);
          if (value > best_value) {
            best_value = value;
            best = {ip, i1, i2};
          }
        }
      }
    }
  } else {
    int start = 0;
    for (int i = 1; i < n; ++i) {
      if (std::abs(grid[i] - 1.0) < std::abs(grid[start] - 1.0)) start = i;
    }
    best = {start, start, start};
    double best_value = evaluate(start, start, start);
    for (int sweep = 0; sweep < options.max_sweeps; ++sweep) {
      bool changed = false;
      for (int c = 0; c < 3; ++c) {
        for (int i = 0; i < n; ++i) {
          std::array<int, 3> candidate = best;
          candidate[c] = i;
          const double value = evaluate(candidate[0], candidate[1], candidate[2]);
          if (value > best_value) {
            best_value = value;
            best = candidate;
            changed = true;
          }
        }
      }
      if (!changed) break;
    }
  }
  report.lambda_evaluations = static_cast<int>(cache.size());
  model.lambda_transition = grid[best[0]];
  model.lambda_obs = {grid[best[1]], grid[best[2]]};
  MF_CHECK(model.Check().ok());

  report.train_log_likelihood = 0.0;
  for (const TrainingSequence& seq : sequences) {
    report.train_log_likelihood += SequenceLogLikelihood(model, seq.observations, seq.labels);
  }
  const Evaluation fitted =
      Evaluate(data, model, model.lambda_transition, model.lambda_obs[0], model.lambda_obs[1],
               class_weight, options.decision_threshold);
  report.train_decisions = fitted.decisions;
  report.train_balanced_accuracy = fitted.BalancedAccuracy();
  return report;
}

std::string CrfFitReport::Brief() const {
  return "CRF fit: " + std::to_string(sequences) + " sequences, " + std::to_string(steps) +
         " steps (" + std::to_string(steps_per_state[0]) + " non-frontier, " +
         std::to_string(steps_per_state[1]) + " frontier); lambda_p " +
         Fmt(model.lambda_transition) + ", lambda_z1 " + Fmt(model.lambda_obs[0]) +
         ", lambda_z2 " + Fmt(model.lambda_obs[1]) + "; log-likelihood " +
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
    row(std::string("  ") + kStateNames[s], std::to_string(steps_per_state[s]) + " (valid " +
                                                std::to_string(valid_steps_per_state[s]) + ")");
  }
  row("prior p(s_0)", "[" + Fmt(model.prior[0]) + ", " + Fmt(model.prior[1]) + "]");
  out << "  transition p(s_t | s_{t-1})        rows s_{t-1}, columns s_t\n";
  for (int a = 0; a < 2; ++a) {
    row(std::string("  from ") + kStateNames[a],
        "[" + Fmt(model.transition(a, 0)) + ", " + Fmt(model.transition(a, 1)) +
            "]  (counts " + std::to_string(transition_counts[a][0]) + ", " +
            std::to_string(transition_counts[a][1]) + ")");
  }
  row("lambda_transition", Fmt(model.lambda_transition));
  row("lambda_obs z1 floor_spread", Fmt(model.lambda_obs[0]));
  row("lambda_obs z2 flow_spread", Fmt(model.lambda_obs[1]));
  row("lambda evaluations", std::to_string(lambda_evaluations));
  row("last-step decisions", "non-frontier tracks: " + std::to_string(train_decisions[0][0]) +
                                 " right, " + std::to_string(train_decisions[0][1]) +
                                 " FP; frontier tracks: " + std::to_string(train_decisions[1][1]) +
                                 " right, " + std::to_string(train_decisions[1][0]) + " FN");
  row("  balanced accuracy", Fmt(train_balanced_accuracy));
  row("train log-likelihood", Fmt(train_log_likelihood));
  row("  per step", Fmt(steps > 0 ? train_log_likelihood / steps : 0.0));
  for (int k = 0; k < 2; ++k) {
    const CrfModel::Histogram& h = model.likelihood[k];
    out << "  likelihood " << kFeatureNames[k] << "\n";
    out << "    " << Pad("bin", 22, true) << Pad("n_nonfr", 9) << Pad("n_front", 9)
        << Pad("p_nonfr", 11) << Pad("p_front", 11) << Pad("log ratio", 11) << '\n';
    for (int b = 0; b < h.bins(); ++b) {
      const double width = h.edges[b + 1] - h.edges[b];
      const double p0 = std::exp(h.log_prob[0][b]) * width;
      const double p1 = std::exp(h.log_prob[1][b]) * width;
      const bool have_counts = bin_counts[k][0].size() == static_cast<size_t>(h.bins()) &&
                               bin_counts[k][1].size() == static_cast<size_t>(h.bins());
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
