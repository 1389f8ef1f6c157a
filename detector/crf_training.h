#pragma once

// Fitting the CRF (detector/crf_model.h) from labelled observation sequences
// as a CRF: what training::TrainCrf (training/training.h, `monofrontier
// train`) runs after stages 1-4 and the matching of tracks to the oracle's
// edges.
//
// The fit, deterministic (no randomness, no threads):
//  1. per feature, bin edges from the training data's quantiles (pooled over
//     both states, NaN values left out) and the likelihood histogram
//     p(x_k | s) by counting the non-NaN values of each state, Laplace
//     smoothed, converted to densities;
//  2. the transition matrix p(s_t | s_{t-1}) by counting label transitions
//     inside sequences, Laplace smoothed; the prior p(s_0) from the first
//     labels, Laplace smoothed (or 0.5/0.5 when fit_prior is false);
//  3. lambda_transition and every lambda_k by maximising the (optionally
//     class-weighted) conditional log-likelihood of the label sequences,
//       L = sum_i w_i log p(y_i | z_i),  log p(y | z) = score(y) - log Z(z)
//     (paper eqs. 1-12; log Z by the forward algorithm in log space), minus
//     the L2 penalty. The minimised objective (CrfObjective) is
//       f = -L / sum_i w_i T_i + l2_weight / 2 * (lambda_p^2 + sum_k lambda_k^2)
//     i.e. per (weighted) step, so l2_weight does not depend on the size of
//     the training set. Its analytic gradient is the difference of the
//     empirical and the expected feature counts:
//       dL/dlambda_k = sum_i w_i sum_t [phi_k(t, y_t) - sum_s P(s_t = s | z) phi_k(t, s)]
//       dL/dlambda_p = sum_i w_i sum_{t>=1} [psi(y_{t-1}, y_t)
//                      - sum_{a,b} P(s_{t-1} = a, s_t = b | z) psi(a, b)]
//     with phi_k(t, s) = log p(x_k,t | s) (0 when x_k,t is NaN) and
//     psi(a, b) = log p(s_t = b | s_{t-1} = a); the marginals and pairwise
//     marginals come from forward-backward in log space. With
//     CrfFitOptions::lambda_steps each feature has one lambda per segment
//     of a track's steps (detector/crf_model.h), and phi_k(t, s) counts
//     towards the lambda of step t's segment only. Solved by
//     ceres::GradientProblemSolver (L-BFGS with a line search).
//     The lambdas are parametrised as lambda = exp(theta): the solver is
//     unconstrained, and lambda must stay >= 0 (a negative lambda would
//     invert the likelihood ratio the histogram counted, and a negative
//     lambda_p would reward state changes). exp keeps every lambda > 0 and
//     lets it approach 0 smoothly; the L2 penalty on lambda (not theta)
//     pulls uninformative features towards 0. theta starts at 0 (lambda 1).
//  Class weighting (default on): each sequence weighs w_c = n / (2 n_c),
//  c its last label (the per-track truth), n_c the sequences of class c, so
//  frontier and non-frontier tracks weigh the same in total. Without it the
//  plain ML fit on weak, autocorrelated cues tends to lambda_k -> 0 and the
//  prior decides (every track non-frontier).

#include <array>
#include <cstdint>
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

// The names of every cue of ObservationCues(), in that order.
std::vector<std::string> AllCueNames();

struct CrfFitOptions {
  // The features of the model, ObservationCues() names, unique, at least
  // one, in the model's order. Default: every cue of ObservationCues().
  std::vector<std::string> features = AllCueNames();
  // Histogram bins per feature, 1..1000. The edges are the quantiles
  // tail, tail + (1 - 2 tail) / bins, ..., 1 - tail of the feature's
  // training values (equal counts per bin; repeated quantiles merged, so a
  // feature with few distinct values gets fewer bins; a constant one gets
  // one bin of width 1 around its value). Default 20.
  int bins = 20;
  // Fraction of the values left out of the range at each end, [0, 0.5);
  // they fall in the open-ended end bins. Default 0.01.
  double tail = 0.01;
  // Laplace (add-k) pseudo-count added to every histogram bin, transition
  // and prior count; > 0 so that no probability is 0. Default 1.
  double laplace = 1.0;
  // Weight of the L2 penalty l2_weight / 2 * sum lambda^2 against the
  // log-likelihood per step (nats per step per lambda^2), >= 0. Default 0.01.
  double l2_weight = 0.01;
  // Weight each sequence so that frontier and non-frontier tracks (by their
  // last label) weigh the same in total (see the file comment). Default true.
  bool class_weighting = true;
  // Weight each sequence by (mean length) / (its length) as well, so that
  // every track weighs the same whatever its length, as in the per-track
  // rates the tables report (DESIGN §5.3); without it a 200-step track
  // weighs twenty 10-step ones, and the fit serves the long tracks.
  // Default false.
  bool track_weighting = false;
  // The model's lambda_steps (detector/crf_model.h): segment boundaries of
  // a track's steps, each segment with its own lambda per feature, fitted
  // jointly in step 3; strictly increasing, each >= 1. Default empty: one
  // lambda per feature.
  std::vector<int> lambda_steps;
  // Fit the prior from the first labels (default) or keep 0.5/0.5.
  bool fit_prior = true;
  // Decision threshold on P(frontier) for the reported decisions, (0, 1).
  // Default 0.5 (DetectorOptions' default).
  double decision_threshold = 0.5;
  // Ceres GradientProblemSolver: iterations at most (> 0, default 2000: a
  // fit with lambda_steps, whose early lambdas of weak cues go towards 0 as
  // exp(theta), needed about 1100);
  // relative change of the objective |df| / f (default 1e-10), max-norm of
  // the gradient (default 1e-10, objective units per theta) and relative
  // change of theta (default 1e-10) at which it stops; each >= 0.
  int max_iterations = 2000;
  double function_tolerance = 1e-10;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-10;

  // Ok, or "CrfFitOptions.<field>: <message>".
  Status Check() const;
};

// The bin edges CrfFitOptions describes for `values` (NaN left out; must
// hold at least one finite value): strictly increasing, >= 2 edges.
std::vector<double> QuantileEdges(std::vector<double> values, int bins, double tail);

// Filtering decisions (P(frontier) >= threshold) at each sequence's last
// step against its last label; empty sequences are skipped.
struct TrackDecisions {
  // [last label][decision]
  std::array<std::array<int, 2>, 2> counts{};
  int false_positives() const { return counts[0][1]; }
  int false_negatives() const { return counts[1][0]; }
  int negatives() const { return counts[0][0] + counts[0][1]; }
  int positives() const { return counts[1][0] + counts[1][1]; }
  // Mean of the two classes' rates of right decisions (classes with tracks).
  double BalancedAccuracy() const;
  // "FP <fp>/<negatives> (<x.x> %), FN <fn>/<positives> (<x.x> %)".
  std::string Text() const;
};
TrackDecisions EvaluateDecisions(const CrfModel& model,
                                 const std::vector<TrainingSequence>& sequences,
                                 double threshold);

// Per-step AUC of the cue `cue` (an ObservationCues() index) separating
// frontier from non-frontier steps, over the steps where it is not NaN
// (ties count half; 0.5 = no information, < 0.5 = informative with the
// opposite sign); 0.5 when a class has no such steps. `*steps` (optional)
// gets the number of steps used.
double CueAuc(const std::vector<TrainingSequence>& sequences, int cue, long* steps = nullptr);

// true when the run called `name` belongs to the validation set: its 64-bit
// FNV-1a hash, as a fraction of 2^64, lies in the last `fraction` of [0, 1).
// fraction 0: never; 1: always. Deterministic across platforms.
uint64_t Fnv1a64(const std::string& text);
bool IsValidationRun(const std::string& name, double fraction);
// true when the run called `name` falls in fold `fold` of `folds` equal
// folds of the same hash fraction u: (fold − 1)/folds <= u < fold/folds
// (1 <= fold <= folds, aborts otherwise). Every run is in exactly one fold;
// the last of N folds is IsValidationRun(name, 1/N), so fold 4/4 is the
// default split.
bool IsValidationFold(const std::string& name, int fold, int folds);

// The objective of step 3 (file comment) for fixed histograms, transition
// and prior: parameters theta = [theta_p, theta_{0,1} .. theta_{0,K}, ...,
// theta_{S-1,1} .. theta_{S-1,K}] with lambda = exp(theta), theta_{j,k} the
// lambda of feature k in step segment j of the model's lambda_steps (S
// segments; without lambda_steps S = 1 and theta = [theta_p, theta_1 ..
// theta_K]). Holds the per-step log densities phi_k(t, s) of the sequences
// (K x 2 doubles per step).
class CrfObjective {
 public:
  // `model`: histograms, transition and prior (its lambdas are ignored);
  // must pass Check(). `weights`: one per sequence, >= 0.
  CrfObjective(const CrfModel& model, const std::vector<TrainingSequence>& sequences,
               const std::vector<double>& weights, double l2_weight);

  int parameters() const { return 1 + features_ * segments_; }
  // The index in theta of feature k's lambda in segment j.
  int LambdaIndex(int segment, int feature) const { return 1 + segment * features_ + feature; }
  // f(theta); fills `gradient` (resized to parameters()) when non-null.
  double Evaluate(const std::vector<double>& theta, std::vector<double>* gradient) const;

 private:
  struct Sequence {
    std::vector<double> phi;  // [t][k][s] flattened: (t * K + k) * 2 + s
    std::vector<int> labels;
    std::vector<int> segment;  // per step: its lambda segment
    double weight = 1.0;
  };
  int features_ = 0;
  int segments_ = 1;
  std::array<double, 2> log_prior_{};
  std::array<std::array<double, 2>, 2> log_transition_{};  // psi(a, b)
  std::vector<Sequence> sequences_;
  double total_weight_ = 0.0;  // sum_i w_i T_i
  double l2_weight_ = 0.0;
};

struct CrfFitReport {
  CrfModel model;
  // Sum over sequences of SequenceLogLikelihood(model, ...) at the fitted model.
  double train_log_likelihood = 0.0;
  // The minimised objective f at the start (all lambdas 1) and the end.
  double initial_objective = 0.0;
  double final_objective = 0.0;
  int sequences = 0;
  int steps = 0;
  std::array<int, 2> steps_per_state{0, 0};
  // Tracks per last label and their weights (1, 1 without class weighting).
  std::array<int, 2> tracks_per_class{0, 0};
  std::array<double, 2> class_weight{1.0, 1.0};
  // Raw (unsmoothed) label transition counts, [from][to].
  std::array<std::array<int, 2>, 2> transition_counts{};
  // Raw histogram counts, [feature][state][bin], and the non-NaN steps per
  // feature and state.
  std::vector<std::array<std::vector<int>, 2>> bin_counts;
  std::vector<std::array<int, 2>> measured_steps;
  // Ceres: iterations and its termination message (Summary::message).
  int iterations = 0;
  std::string solver_message;
  // Filtering decisions at the sequences' last steps with the fitted model.
  TrackDecisions train_decisions;

  // One line: counts, lambdas and the log-likelihood per step.
  std::string Brief() const;
  // Multi-line (Ceres Summary style): counts, prior, transition matrix,
  // lambdas, solver, per-bin counts and likelihoods.
  std::string Full() const;
};

// Fits the model (see the file comment). Errors, each word for word:
//   "CRF training: no training sequences (the model cannot be fitted from nothing)"
//   "CRF training: sequences[i]: <n> labels for <m> observations (each step needs one label)"
//   "CRF training: sequences[i].labels[j]: must be 0 (non-frontier) or 1 (frontier), got <v>"
//   "CRF training: the training set has no frontier steps (<n> steps, all non-frontier): the
//    model cannot be fitted without examples of both classes"  (one line; likewise for
//    "no non-frontier steps ... all frontier"; "no steps" when all sequences are empty)
//   "CRF training: class weighting needs tracks of both classes by their last label (<n>
//    tracks, all non-frontier)"  (one line; likewise "all frontier")
//   "CRF training: feature <name> is never measured (NaN at every step): it cannot be fitted"
//   "CRF training: " + the CrfFitOptions::Check() message.
Result<CrfFitReport> FitCrf(const std::vector<TrainingSequence>& sequences,
                            const CrfFitOptions& options);

}  // namespace monofrontier::detector
