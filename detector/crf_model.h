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
//  - measurement potential log Psi_m(s_t, z_t, z_{t-1}) = sum_k lambda_obs[k] * log p(x_k,t | s_t)
//    with x_1,t = z1 (Observation::floor_spread) and x_2,t = z2
//    (Observation::flow_spread). The observations already are the changes
//    h(z_t) - h(z_{t-1}) of eq. (5) (DESIGN §2.4, §2.5). An invalid observation
//    (Observation::valid == false), or a non-finite feature value, contributes
//    0 (no evidence) for that feature.
//  - the chain starts with the prior: log alpha_0(s) = log prior[s] + log Psi_m(s, z_0).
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
inline constexpr int kCrfFeatures = 2;  // 0: z1 floor_spread, 1: z2 flow_spread

struct CrfModel {
  // p(s_0), indexed by state; each > 0, sums to 1. Default 0.5/0.5 (paper §2.7).
  std::array<double, 2> prior{0.5, 0.5};
  // p(s_t | s_{t-1}): row = s_{t-1}, column = s_t. Entries in (0, 1], rows sum to 1.
  Eigen::Matrix2d transition = Eigen::Matrix2d::Constant(0.5);
  // lambda_p of the transition potential; finite, >= 0. 0 makes the states independent.
  double lambda_transition = 1.0;
  // lambda_k of the measurement potential, [z1, z2]; finite, >= 0.
  std::array<double, 2> lambda_obs{1.0, 1.0};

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
  // Indexed by feature: [0] z1 floor_spread, [1] z2 flow_spread.
  std::array<Histogram, 2> likelihood;

  // Free text kept as the "# ..." lines at the top of the model file (one
  // line per '\n'-separated line, without the "# "). Says how the model was
  // made, e.g. the command that regenerated it.
  std::string header_comment;

  // Ok, or the first violated constraint as "<field>: <message>", e.g.
  // "transition[1]: must sum to 1, got 1.2".
  Status Check() const;
};

// Loads a model file. Every error is "<path>:<line>:<col>: <field>: <message>"
// (just "<path>: ..." when there is no position, e.g. an empty or unreadable
// file). A corrupt or truncated file is an error, never a crash.
//
// Format (keys in any order; all required; unknown and duplicate keys rejected):
//   # header comment lines
//   format: monofrontier-crf-model
//   version: 1
//   prior: [p_non_frontier, p_frontier]
//   transition:            # rows s_{t-1}, columns s_t
//     - [p(0|0), p(1|0)]
//     - [p(0|1), p(1|1)]
//   lambda_transition: 1
//   lambda_obs: [lambda_z1, lambda_z2]
//   likelihood:
//     floor_spread:         # z1
//       edges: [e_0, ..., e_n]
//       log_density:
//         non_frontier: [n numbers]
//         frontier: [n numbers]
//     flow_spread:          # z2, same layout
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
// transition [[0.9, 0.1], [0.1, 0.9]], all lambdas 1, and uniform (equal for
// both states, hence uninformative) likelihoods on z1 in [-0.5, 0.5] and z2
// in [-5, 5], 20 bins each. Its header comment says it is untrained.
CrfModel DefaultUntrainedModel();

}  // namespace monofrontier::detector
