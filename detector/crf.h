#pragma once

// Inference in the linear-chain CRF of paper eqs. (1)-(12) (DESIGN §2.6):
// stage 5 of the detector. The potentials are those documented in
// detector/crf_model.h; for a chain z_0 .. z_{T-1} the unnormalised score
// of a state sequence s_0 .. s_{T-1} is
//   log prior[s_0] + sum_t log Psi_m(s_t, z_t) + sum_{t>=1} log Psi_p(s_t, s_{t-1})
// and Z sums exp(score) over all 2^T sequences. Everything runs in log space
// (log-sum-exp) with per-step normalisation, so arbitrarily long chains and
// extreme observations neither underflow nor overflow.

#include <array>
#include <vector>

#include "detector/crf_model.h"
#include "detector/observations.h"
#include "detector/types.h"

namespace monofrontier::detector {

// log Psi_m(s, z) for both states at step `step` of its chain (0-based):
// sum_k lambda_k * log p(x_k | s) over the model's features, x_k =
// cues[cue_index[k]], lambda_k that of the step's segment
// (CrfModel::lambda_steps); a NaN value contributes 0. `cues` = CueValues(z),
// `cue_index` = model.CueIndices() (resolved once per model, not per step).
std::array<double, 2> MeasurementLogPotential(const CrfModel& model,
                                              const std::vector<int>& cue_index,
                                              const CueVector& cues, int step);
// The same for one observation, resolving the feature names on every call
// (tests and tools; the filter and the chain functions below resolve once).
std::array<double, 2> MeasurementLogPotential(const CrfModel& model, const Observation& z,
                                              int step);

// Online filtering P(s_t | z_0..t) for one track (eqs. 7-8, normalised).
// The model is copied; it must pass Check().
class CrfFilter {
 public:
  explicit CrfFilter(const CrfModel& model);

  // Adds the next observation (step steps() of the chain) and returns
  // P(s_t = frontier | z_0..t).
  double Step(const Observation& z);
  // P(frontier | observations so far); the prior before the first Step().
  double probability() const;
  // Number of Step() calls.
  int steps() const { return steps_; }
  // log p(z_0..t) up to the model's (unnormalised) potentials: log Z of the
  // chain so far (0 before the first step).
  double log_partition() const { return log_z_; }

 private:
  CrfModel model_;
  std::vector<int> cue_index_;  // model_.CueIndices()
  // lambda_p * log p(s_t | s_{t-1}), [from][to].
  std::array<std::array<double, 2>, 2> log_transition_;
  std::array<double, 2> log_alpha_;  // normalised: log P(s_t | z_0..t)
  double log_z_ = 0.0;
  int steps_ = 0;
};

// P(s_t = frontier | z_0..t) for every t (the CrfFilter outputs). Empty in,
// empty out.
std::vector<double> FilterMarginals(const CrfModel& model, const std::vector<Observation>& zs);

// P(s_t = frontier | z_0..T-1) for every t by forward-backward (eqs. 6-12).
// Empty in, empty out.
std::vector<double> SmoothMarginals(const CrfModel& model, const std::vector<Observation>& zs);

// log p(labels | z) = score(labels) - log Z (conditional, normalised), the
// training objective. labels.size() must equal zs.size() and each label be 0
// or 1 (checked: programmer error otherwise). 0 for empty sequences.
double SequenceLogLikelihood(const CrfModel& model, const std::vector<Observation>& zs,
                             const std::vector<int>& labels);

}  // namespace monofrontier::detector
