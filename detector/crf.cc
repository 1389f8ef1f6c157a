#include "detector/crf.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "detector/observations.h"

namespace monofrontier::detector {
namespace {

double LogSumExp(double a, double b) {
  const double m = std::max(a, b);
  if (m == -std::numeric_limits<double>::infinity()) return m;
  return m + std::log(std::exp(a - m) + std::exp(b - m));
}

struct Chain {
  std::array<std::array<double, 2>, 2> log_transition;  // [from][to]
  std::vector<int> cue_index;                           // model.CueIndices()
};

Chain MakeChain(const CrfModel& model) {
  Chain chain;
  chain.cue_index = model.CueIndices();
  for (int from = 0; from < kCrfStates; ++from) {
    for (int to = 0; to < kCrfStates; ++to) {
      chain.log_transition[from][to] = model.lambda_transition * std::log(model.transition(from, to));
    }
  }
  return chain;
}

// One normalised forward step: from normalised log alpha_{t-1} (or the
// prior when `first`) to normalised log alpha_t. Returns the log normaliser.
double ForwardStep(const CrfModel& model, const std::array<std::array<double, 2>, 2>& log_transition,
                   const std::vector<int>& cue_index, const std::array<double, 2>& prev,
                   int step, const Observation& z, std::array<double, 2>* next) {
  const bool first = step == 0;
  const std::array<double, 2> m = MeasurementLogPotential(model, cue_index, CueValues(z), step);
  std::array<double, 2> raw;
  for (int s = 0; s < kCrfStates; ++s) {
    const double incoming = first ? std::log(model.prior[s])
                                  : LogSumExp(prev[0] + log_transition[0][s],
                                              prev[1] + log_transition[1][s]);
    raw[s] = incoming + m[s];
  }
  const double c = LogSumExp(raw[0], raw[1]);
  (*next)[0] = raw[0] - c;
  (*next)[1] = raw[1] - c;
  return c;
}

// P(state 1) from normalised log probabilities, clamped against rounding.
double FrontierProbability(const std::array<double, 2>& log_p) {
  // Written via the log-odds so that a tiny P(frontier) keeps its precision.
  const double log_odds = log_p[1] - log_p[0];
  const double p = log_odds >= 0.0 ? 1.0 / (1.0 + std::exp(-log_odds))
                                   : std::exp(log_odds) / (1.0 + std::exp(log_odds));
  return std::clamp(p, 0.0, 1.0);
}

}  // namespace

std::array<double, 2> MeasurementLogPotential(const CrfModel& model,
                                              const std::vector<int>& cue_index,
                                              const CueVector& cues, int step) {
  MF_CHECK(cue_index.size() == model.features.size());
  MF_CHECK(step >= 0);
  const size_t segment = model.SegmentOfStep(step);
  std::array<double, 2> out{0.0, 0.0};
  for (size_t k = 0; k < model.features.size(); ++k) {
    const CrfModel::Feature& feature = model.features[k];
    const double x = cues[cue_index[k]];
    if (std::isnan(x)) continue;  // no evidence; +-inf fall in the end bins
    const double lambda = feature.LambdaOfSegment(segment);
    if (lambda == 0.0) continue;
    const int bin = feature.likelihood.Bin(x);
    for (int s = 0; s < kCrfStates; ++s) {
      out[s] += lambda * feature.likelihood.log_prob[s][bin];
    }
  }
  return out;
}

std::array<double, 2> MeasurementLogPotential(const CrfModel& model, const Observation& z,
                                              int step) {
  return MeasurementLogPotential(model, model.CueIndices(), CueValues(z), step);
}

CrfFilter::CrfFilter(const CrfModel& model) : model_(model) {
  MF_CHECK(model_.Check().ok());
  const Chain chain = MakeChain(model_);
  log_transition_ = chain.log_transition;
  cue_index_ = chain.cue_index;
  log_alpha_ = {std::log(model_.prior[0]), std::log(model_.prior[1])};
}

double CrfFilter::Step(const Observation& z) {
  std::array<double, 2> next;
  log_z_ += ForwardStep(model_, log_transition_, cue_index_, log_alpha_, steps_, z, &next);
  log_alpha_ = next;
  ++steps_;
  return probability();
}

double CrfFilter::probability() const { return FrontierProbability(log_alpha_); }

std::vector<double> FilterMarginals(const CrfModel& model, const std::vector<Observation>& zs) {
  std::vector<double> out;
  out.reserve(zs.size());
  CrfFilter filter(model);
  for (const Observation& z : zs) out.push_back(filter.Step(z));
  return out;
}

std::vector<double> SmoothMarginals(const CrfModel& model, const std::vector<Observation>& zs) {
  MF_CHECK(model.Check().ok());
  const size_t n = zs.size();
  if (n == 0) return {};
  const Chain chain = MakeChain(model);
  // Forward (eqs. 7-8), normalised per step.
  std::vector<std::array<double, 2>> alpha(n);
  for (size_t t = 0; t < n; ++t) {
    ForwardStep(model, chain.log_transition, chain.cue_index, t == 0 ? alpha[0] : alpha[t - 1],
                static_cast<int>(t), zs[t], &alpha[t]);
  }
  // Backward (eqs. 9-10), also normalised per step: the scale of beta_t does
  // not change the marginal alpha_t * beta_t / Z (eq. 12).
  std::vector<double> out(n);
  std::array<double, 2> beta{0.0, 0.0};
  out[n - 1] = FrontierProbability(alpha[n - 1]);
  for (size_t t = n - 1; t-- > 0;) {
    const std::array<double, 2> m =
        MeasurementLogPotential(model, chain.cue_index, CueValues(zs[t + 1]), static_cast<int>(t + 1));
    std::array<double, 2> prev;
    for (int s = 0; s < kCrfStates; ++s) {
      prev[s] = LogSumExp(chain.log_transition[s][0] + m[0] + beta[0],
                          chain.log_transition[s][1] + m[1] + beta[1]);
    }
    const double c = LogSumExp(prev[0], prev[1]);
    beta = {prev[0] - c, prev[1] - c};
    const std::array<double, 2> joint{alpha[t][0] + beta[0], alpha[t][1] + beta[1]};
    const double norm = LogSumExp(joint[0], joint[1]);
    out[t] = FrontierProbability({joint[0] - norm, joint[1] - norm});
  }
  return out;
}

double SequenceLogLikelihood(const CrfModel& model, const std::vector<Observation>& zs,
                             const std::vector<int>& labels) {
  MF_CHECK(labels.size() == zs.size());
  MF_CHECK(model.Check().ok());
  const Chain chain = MakeChain(model);
  double score = 0.0;
  double log_z = 0.0;
  std::array<double, 2> alpha{0.0, 0.0};
  for (size_t t = 0; t < zs.size(); ++t) {
    const int s = labels[t];
    MF_CHECK(s == 0 || s == 1);
    score += MeasurementLogPotential(model, chain.cue_index, CueValues(zs[t]), static_cast<int>(t))[s];
    score += t == 0 ? std::log(model.prior[s]) : chain.log_transition[labels[t - 1]][s];
    std::array<double, 2> next;
    log_z += ForwardStep(model, chain.log_transition, chain.cue_index, alpha, static_cast<int>(t), zs[t], &next);
    alpha = next;
  }
  return score - log_z;
}

}  // namespace monofrontier::detector
