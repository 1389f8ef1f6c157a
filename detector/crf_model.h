#pragma once

// The parameters of the linear-chain CRF (paper eqs. 1-5, DESIGN §2.6) and
// their model file.
//
// States: 0 = non-frontier, 1 = frontier (kNonFrontier, kFrontier).
//
// Reading of eqs. (1)-(5) used throughout detector/crf.h:
//  - transition potential  log Psi_p(s_t, s_{t-1}) = lambda_transition * log p(s_t | s_{t-1}).
//    The p(s_{t-1} | z_{t-1}) factor of eq. (4) is exactly what the forward
//    recursion (eq. 8) carries in alpha_{t-1}, so it is not a parameter.
//  - measurement potential log Psi_m(s_t, z_t, z_{t-1}) = sum_k lambda_k * log p(x_k,t | s_t)
//    over the model's N named features (CrfModel::features). Feature k's
//    value x_k,t is the cue of that name among ObservationCues() /
//    CueValues(z_t) (detector/observations.h), e.g. floor_spread (z1) or
//    flow_spread (z2). The observations already are the changes
//    h(z_t) - h(z_{t-1}) of eq. (5) (DESIGN §2.4, §2.5). A NaN value (not
//    measured; CueValues gives NaN for z1/z2 of an invalid observation)
//    contributes 0 (no evidence) for that feature; +-inf fall in the end bins.
//  - the chain starts with the prior: log alpha_0(s) = log prior[s] + log Psi_m(s, z_0).
//  - lambda_k may depend on the step's age in its track (lambda_steps): the
//    weight of a step's evidence is lambda_k,j for the step index t
//    (0-based, the t-th observation of the chain) in segment j, the segments
//    being [0, b_0), [b_0, b_1), ..., [b_last, inf) of the boundaries
//    lambda_steps = [b_0, ...]. Consecutive steps of one track are strongly
//    correlated, so a fit with one lambda per cue has to keep it small for
//    the long tracks, and a short track then never gathers enough evidence
//    to leave the prior; a larger weight for a track's first steps lets it
//    decide in time, the later steps adding little that is new
//    (DESIGN §2.6).
//
// Likelihoods p(x_k | s) are 1-D histograms on fixed bin edges (robust to the
// heavy tails of real observations), stored as normalised log densities.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/status.h"

namespace monofrontier::detector {

inline constexpr int kNonFrontier = 0;
inline constexpr int kFrontier = 1;
inline constexpr int kCrfStates = 2;

struct CrfModel {
  // p(s_0), indexed by state; each > 0, sums to 1. Default 0.5/0.5 (paper §2.7).
  std::array<double, 2> prior{0.5, 0.5};
  // p(s_t | s_{t-1}): row = s_{t-1}, column = s_t. Entries in (0, 1], rows sum to 1.
  Eigen::Matrix2d transition = Eigen::Matrix2d::Constant(0.5);
  // lambda_p of the transition potential; finite, >= 0. 0 makes the states independent.
  double lambda_transition = 1.0;

  // A piecewise-constant density on bins [e_i, e_{i+1}) of `edges`
  // (e_0 < e_1 < ... < e_n, n >= 1 bins). The first and last bins are open
  // ended for lookup: x < e_1 falls in bin 0, x >= e_{n-1} in bin n-1. The
  // densities are normalised over [e_0, e_n] with the nominal bin widths,
  // i.e. sum_i exp(log_prob[s][i]) * (e_{i+1} - e_i) = 1 for each state.
  struct Histogram {
    std::vector<double> edges;
    // Per state, per bin: log density (finite, i.e. probability > 0).
    std::array<std::vector<double>, 2> log_prob;

    int bins() const { return edges.size() < 2 ? 0 : static_cast<int>(edges.size()) - 1; }
    // The bin of `x` (finite x; +-inf go to the end bins). Requires bins() >= 1.
    int Bin(double x) const;
    // log p(x | state); requires a checked histogram and finite x.
    double LogDensity(int state, double x) const { return log_prob[state][Bin(x)]; }
  };
  // One term of the measurement potential: lambda * log p(x | s), x the
  // cue called `name`.
  struct Feature {
    // An ObservationCues() name; unique within the model.
    std::string name;
    // lambda_k for the steps of the last segment, t >= lambda_steps.back()
    // (every step when lambda_steps is empty); finite, >= 0. 0 switches the
    // feature off there.
    double lambda = 1.0;
    // lambda_k of the earlier segments: early_lambdas[j] for the steps
    // [b_{j-1}, b_j) (b_{-1} = 0); one per boundary of lambda_steps, each
    // finite and >= 0.
    std::vector<double> early_lambdas;
    // p(x_k | s).
    Histogram likelihood;

    // lambda_k of segment `segment` (0 .. lambda_steps.size()).
    double LambdaOfSegment(size_t segment) const {
      return segment < early_lambdas.size() ? early_lambdas[segment] : lambda;
    }
    // Sets every lambda of the feature to 0 (ablations).
    void SwitchOff() {
      lambda = 0.0;
      for (double& l : early_lambdas) l = 0.0;
    }
  };
  // The features, at least one, in file order (the order does not change
  // the potentials).
  std::vector<Feature> features;
  // The boundaries of the step segments of the lambdas (file comment):
  // strictly increasing, each >= 1; empty (the default) = one lambda per
  // feature for every step. Every feature has lambda_steps.size()
  // early_lambdas.
  std::vector<int> lambda_steps;

  // The segment of step `step` (>= 0): the number of boundaries <= step.
  size_t SegmentOfStep(int step) const;

  // The index of the feature called `name`, or -1.
  int FeatureIndex(const std::string& name) const;
  // For every feature, the index of its cue in ObservationCues() /
  // CueValues(). Requires Check() to pass (every name is known).
  std::vector<int> CueIndices() const;

  // Free text kept as the "# ..." lines at the top of the model file (one
  // line per '\n'-separated line, without the "# "). Says how the model was
  // made, e.g. the command that regenerated it.
  std::string header_comment;

  // Ok, or the first violated constraint as "<field>: <message>", e.g.
  // "transition[1]: must sum to 1, got 1.2" or
  // "features[2].name: unknown cue 'x' (known: floor_spread, ...)".
  Status Check() const;
};

// "" when `steps` are valid CrfModel::lambda_steps (strictly increasing,
// each >= 1), else the first violation as "[i]: <message>", e.g. "[1]: must
// be greater than the previous boundary 25, got 10". Shared by Check() and
// CrfFitOptions::Check().
std::string LambdaStepsViolation(const std::vector<int>& steps);

// Loads a model file. Every error is "<path>:<line>:<col>: <field>: <message>"
// (just "<path>: ..." when there is no position, e.g. an empty or unreadable
// file). A corrupt or truncated file is an error, never a crash.
//
// Format (keys in any order; all required; unknown and duplicate keys rejected):
//   # header comment lines
//   format: monofrontier-crf-model
//   version: 2
//   transition:            # rows s_{t-1}, columns s_t
//     - [p(0|0), p(1|0)]
//     - [p(0|1), p(1|1)]
//   lambda_transition: 1
//   lambda_steps: [25]     # optional: segment boundaries, increasing, >= 1
//   features:              # a non-empty list, names unique
//     - name: floor_spread # an ObservationCues() name
//       lambda: 0.5        # steps >= the last boundary (every step without lambda_steps)
//       early_lambdas: [0.7]  # with lambda_steps only: one per boundary
//       edges: [e_0, ..., e_n]
//       log_density:
//         non_frontier: [n numbers]
//         frontier: [n numbers]
//     - name: flow_spread  # same layout
//       ...
//   prior: [p_non_frontier, p_frontier]
// Files without lambda_steps (all files before it) load as before, and the
// writer writes neither key when lambda_steps is empty.
// The writer puts the prior last, so that a file truncated anywhere (even
// between two features) is an error rather than a model with fewer features.
// Version 1 files (two fixed cues, lambda_obs and likelihood keys) are
// refused with "<path>:<line>:<col>: version: version 1 model files (two
// fixed cues) are no longer read; this build reads version 2 (named
// features): retrain with monofrontier train".
Result<CrfModel> LoadCrfModel(const std::string& path);
// The same from text; `path` is used in messages only.
Result<CrfModel> LoadCrfModelFromString(const std::string& yaml, const std::string& path);

// The model file text (header comment first, doubles printed with "%.17g" so
// that loading it gives back the identical model). Requires model.Check().
std::string CrfModelToString(const CrfModel& model);
// Writes CrfModelToString atomically (temporary file + rename). Fails with
// the Check() message (prefixed by the path) for an invalid model.
Status SaveCrfModel(const CrfModel& model, const std::string& path);

// An UNTRAINED model for tests and bootstrapping only: prior 0.5/0.5,
// transition [[0.9, 0.1], [0.1, 0.9]], all lambdas 1, and two features,
// floor_spread on [-0.5, 0.5] and flow_spread on [-5, 5], 20 bins each, with
// uniform (equal for both states, hence uninformative) likelihoods. Its
// header comment says it is untrained.
CrfModel DefaultUntrainedModel();

}  // namespace monofrontier::detector
