#pragma once

// Maximum-likelihood fitting of the CRF parameters (detector/crf_model.h)
// from labelled observation sequences: what training::TrainCrf
// (training/training.h, `monofrontier train`) runs after stages 1-4 and the
// matching of tracks to the oracle's edges.
//
// The fit, deterministic (no randomness, no threads):
//  1. likelihood histograms p(x_k | s) by counting the valid observations of
//     each state into fixed bins, Laplace smoothed, converted to densities;
//  2. the transition matrix p(s_t | s_{t-1}) by counting label transitions
//     inside sequences, Laplace smoothed;
//  3. the prior p(s_0) from the first label of each sequence, Laplace
//     smoothed (or 0.5/0.5 when fit_prior is false, as in the paper);
//  4. the weights lambda_p, lambda_1, lambda_2 maximising an objective over
//     a grid: by coordinate ascent from (1, 1, 1) (default) or by exhaustive
//     search. The objectives (CrfFitObjective):
//     - kLogLikelihood (CrfFitOptions' default, the paper's ML fit; the
//       shipped model is fitted on kBalancedTrackAccuracy instead, by
//       exhaustive search: training/training.h): the total conditional
//       log-likelihood sum_i SequenceLogLikelihood(model, z_i, labels_i),
//       computed by the normalised forward algorithm (log Z per sequence).
//       Concave in the lambdas (they enter the log-potentials linearly), so
//       coordinate ascent finds the grid optimum or a neighbour of it.
//     - kClassWeightedLogLikelihood: the same with each sequence weighted by
//       n / (2 n_c), c its last label (the per-track truth), n_c the
//       sequences of that class: frontier tracks (the minority) count as
//       much as non-frontier ones in total. Still concave.
//     - kBalancedTrackAccuracy: the paper's table metric made
//       class-balanced: the mean of the per-class rates of correct filtering
//       decisions (P(frontier) >= decision_threshold) at each sequence's last
//       step against its last label, ties broken by the class-weighted
//       log-likelihood. An always-non-frontier model scores 0.5, so any
//       informative model beats that degenerate solution. Piecewise constant:
//       use exhaustive_search (the grid is small).
//     Unbalanced ML on weakly informative, strongly autocorrelated cues
//     tends to lambda_obs -> 0 (evidence summed over ~60 correlated steps is
//     overconfident) and then the prior decides: every track non-frontier.

#include <array>
#include <string>
#include <vector>

#include "core/status.h"
#include "detector/crf_model.h"
#include "detector/types.h"

namespace monofrontier::detector {

// One track with its per-step truth.
struct TrainingSequence {
  std::vector<Observation> observations;
  std::vector<int> labels;  // per step: 0 non-frontier, 1 frontier
};

enum class CrfFitObjective {
  kLogLikelihood,
  kClassWeightedLogLikelihood,
  kBalancedTrackAccuracy,
};

struct CrfFitOptions {
  // Histogram bin edges for z1 (floor_spread, dimensionless). Default: 20
  // bins of 0.05 on [-0.5, 0.5], symmetric about 0; the end bins are open
  // ended (values beyond the range count in them).
  std::vector<double> bin_edges_z1 = SymmetricEdges(0.5, 20);
  // Histogram bin edges for z2 (flow_spread, pixels/frame). Default: 20
  // bins of 0.5 px/frame on [-5, 5], symmetric about 0, open ended.
  std::vector<double> bin_edges_z2 = SymmetricEdges(5.0, 20);
  // Laplace (add-k) pseudo-count added to every histogram bin, transition
  // and prior count; > 0 so that no probability is 0. Default 1.
  double laplace = 1.0;
  // Candidate values for each of lambda_p, lambda_1, lambda_2; finite, >= 0,
  // strictly increasing. Default 0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5,
  // 0.75, 1, 1.5, 2, 3: fine near 0, where weakly informative cues summed
  // over long tracks put the optimum.
  std::vector<double> lambda_grid = {0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3,
                                     0.5, 0.75, 1.0,  1.5,  2.0, 3.0};
  // What the lambdas maximise (see the file comment). Default
  // kLogLikelihood.
  CrfFitObjective objective = CrfFitObjective::kLogLikelihood;
  // Decision threshold on P(frontier) for kBalancedTrackAccuracy and the
  // reported decisions, (0, 1). Default 0.5 (DetectorOptions' default).
  double decision_threshold = 0.5;
  // true: exhaustive search over lambda_grid^3; false: coordinate ascent on
  // the grid from the grid values nearest to 1 (default), much cheaper.
  bool exhaustive_search = false;
  // Coordinate ascent sweeps at most (> 0). Default 50.
  int max_sweeps = 50;
  // Fit the prior from the first labels (default) or keep 0.5/0.5.
  bool fit_prior = true;

  // Ok, or "CrfFitOptions.<field>: <message>".
  Status Check() const;

  // `bins` equal bins on [-half_range, half_range] with 0 exactly an edge
  // for even `bins`. Requires half_range > 0 and bins >= 1.
  static std::vector<double> SymmetricEdges(double half_range, int bins);
  // lo, lo + step, ... up to hi (inclusive within step/1000). Requires step > 0.
  static std::vector<double> UniformGrid(double lo, double hi, double step);
};

struct CrfFitReport {
  CrfModel model;
  // Sum over sequences of SequenceLogLikelihood(model, ...) at the fitted model.
  double train_log_likelihood = 0.0;
  int sequences = 0;
  int steps = 0;
  std::array<int, 2> steps_per_state{0, 0};
  // Steps with a valid observation, per state.
  std::array<int, 2> valid_steps_per_state{0, 0};
  // Raw (unsmoothed) label transition counts, [from][to].
  std::array<std::array<int, 2>, 2> transition_counts{};
  // Raw histogram counts, [feature][state][bin].
  std::array<std::array<std::vector<int>, 2>, 2> bin_counts;
  // Number of lambda triples whose objective was evaluated.
  int lambda_evaluations = 0;
  // Filtering decisions at the sequences' last steps with the fitted model,
  // [last label][decision], and their balanced accuracy.
  std::array<std::array<int, 2>, 2> train_decisions{};
  double train_balanced_accuracy = 0.0;

  // One line: counts, lambdas and the log-likelihood per step.
  std::string Brief() const;
  // Multi-line (Ceres Summary style): counts, prior, transition matrix,
  // lambdas, per-bin counts and likelihoods.
  std::string Full() const;
};

// Fits the model (see the file comment). Errors, each word for word:
//   "CRF training: no training sequences (the model cannot be fitted from nothing)"
//   "CRF training: sequences[i]: <n> labels for <m> observations (each step needs one label)"
//   "CRF training: sequences[i].labels[j]: must be 0 (non-frontier) or 1 (frontier), got <v>"
//   "CRF training: the training set has no frontier steps (<n> steps, all non-frontier): the
//    model cannot be fitted without examples of both classes"  (one line; likewise for
//    "no non-frontier steps ... all frontier"; "no steps" when all sequences are empty)
//   "CRF training: " + the CrfFitOptions::Check() message.
Result<CrfFitReport> FitCrf(const std::vector<TrainingSequence>& sequences,
                            const CrfFitOptions& options);

}  // namespace monofrontier::detector
