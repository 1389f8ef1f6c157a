// CRF fitting (detector/crf_training.h): the objective's analytic gradient
// against central finite differences and against SequenceLogLikelihood, an
// informative feature kept and a noise feature dropped, held-out accuracy on
// a known generative model, quantile bins, Laplace counting, the run split,
// decisions and AUC, determinism, error messages word for word.

#include "detector/crf_training.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/files.h"
#include "detector/crf.h"
#include "detector/crf_model.h"
#include "detector/observations.h"
#include "tests/test_util.h"

namespace monofrontier::detector {
namespace {

using monofrontier::testing::TempDir;

// The generative model of the synthetic data: a Markov chain on the labels
// with known transitions; z1 ~ N(0.2, 0.05) on frontier steps and
// N(0, 0.05) otherwise; z2 ~ N(1.0, 1.5) vs N(0, 1.5) (weak); 5 % invalid.
struct Generator {
  Eigen::Matrix2d transition = (Eigen::Matrix2d() << 0.95, 0.05, 0.10, 0.90).finished();
  double p_frontier_start = 0.4;

  TrainingSequence Draw(std::mt19937* rng, int length) const {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> noise(0.0, 1.0);
    TrainingSequence seq;
    int s = unit(*rng) < p_frontier_start ? 1 : 0;
    for (int t = 0; t < length; ++t) {
      if (t > 0) s = unit(*rng) < transition(s, 1) ? 1 : 0;
      Observation z;
      z.floor_spread = (s == 1 ? 0.2 : 0.0) + 0.05 * noise(*rng);
      z.flow_spread = (s == 1 ? 1.0 : 0.0) + 1.5 * noise(*rng);
      z.valid = unit(*rng) >= 0.05;
      seq.observations.push_back(z);
      seq.labels.push_back(s);
    }
    return seq;
  }

  std::vector<TrainingSequence> DrawMany(uint32_t seed, int count, int length) const {
    std::mt19937 rng(seed);
    std::vector<TrainingSequence> out;
    for (int i = 0; i < count; ++i) out.push_back(Draw(&rng, length));
    return out;
  }
};

std::string Message(const Result<CrfFitReport>& r) { return r.ok() ? "(ok)" : r.error().message; }

// Options for data that has floor_spread and flow_spread only (the
// geometric cues are never measured in these synthetic sequences).
CrfFitOptions TwoCues() {
  CrfFitOptions options;
  options.features = {"floor_spread", "flow_spread"};
  return options;
}

TEST(CrfFitOptions, DefaultsUseEveryCueAndAreValid) {
  const CrfFitOptions options;
  EXPECT_TRUE(options.Check().ok()) << options.Check().error().message;
  ASSERT_EQ(options.features.size(), ObservationCues().size());
  for (size_t c = 0; c < ObservationCues().size(); ++c) {
    EXPECT_EQ(options.features[c], ObservationCues()[c].name);
  }
  EXPECT_EQ(options.bins, 20);
  EXPECT_TRUE(options.class_weighting);
}

TEST(CrfFitOptions, CheckMessages) {
  auto message = [](const CrfFitOptions& o) {
    const Status s = o.Check();
    return s.ok() ? std::string("(ok)") : s.error().message;
  };
  std::string known;
  for (const CueInfo& cue : ObservationCues()) known += (known.empty() ? "" : ", ") + std::string(cue.name);
  CrfFitOptions o;
  o.features = {};
  EXPECT_EQ(message(o), "CrfFitOptions.features: must name at least one cue");
  o.features = {"floor_spread", "z9"};
  EXPECT_EQ(message(o), "CrfFitOptions.features[1]: unknown cue 'z9' (known: " + known + ")");
  o.features = {"flow_spread", "floor_spread", "flow_spread"};
  EXPECT_EQ(message(o),
            "CrfFitOptions.features[2]: duplicate feature 'flow_spread' (first at features[0])");
  o = CrfFitOptions();
  o.lambda_steps = {0};
  EXPECT_EQ(message(o), "CrfFitOptions.lambda_steps[0]: must be >= 1, got 0");
  o.lambda_steps = {10, 30, 30};
  EXPECT_EQ(message(o),
            "CrfFitOptions.lambda_steps[2]: must be greater than the previous boundary 30, got 30");
  o.lambda_steps = {10, 30};
  EXPECT_EQ(message(o), "(ok)");
  o = CrfFitOptions();
  o.bins = 0;
  EXPECT_EQ(message(o), "CrfFitOptions.bins: must be within 1..1000, got 0");
  o = CrfFitOptions();
  o.tail = 0.5;
  EXPECT_EQ(message(o), "CrfFitOptions.tail: must be within [0, 0.5), got 0.5");
  o = CrfFitOptions();
  o.laplace = 0.0;
  EXPECT_EQ(message(o), "CrfFitOptions.laplace: must be > 0, got 0");
  o = CrfFitOptions();
  o.l2_weight = -1.0;
  EXPECT_EQ(message(o), "CrfFitOptions.l2_weight: must be >= 0, got -1");
  o = CrfFitOptions();
  o.decision_threshold = 1.0;
  EXPECT_EQ(message(o), "CrfFitOptions.decision_threshold: must be within (0, 1), got 1");
  o = CrfFitOptions();
  o.max_iterations = 0;
  EXPECT_EQ(message(o), "CrfFitOptions.max_iterations: must be > 0, got 0");
  o = CrfFitOptions();
  o.gradient_tolerance = -1e-3;
  EXPECT_EQ(message(o), "CrfFitOptions.gradient_tolerance: must be >= 0, got -0.001");
}

TEST(QuantileEdges, EqualCountsTiesMergedConstantGetsOneBin) {
  std::vector<double> values;
  for (int i = 0; i <= 100; ++i) values.push_back(i);
  values.push_back(std::numeric_limits<double>::quiet_NaN());  // left out
  EXPECT_EQ(QuantileEdges(values, 4, 0.0), (std::vector<double>{0, 25, 50, 75, 100}));
  EXPECT_EQ(QuantileEdges(values, 2, 0.1), (std::vector<double>{10, 50, 90}));
  // Three distinct values, ten bins asked: the repeated quantiles merge.
  const std::vector<double> few = {0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2};
  EXPECT_EQ(QuantileEdges(few, 10, 0.0), (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(QuantileEdges({3.0, 3.0, 3.0}, 5, 0.01), (std::vector<double>{2.5, 3.5}));
}

// A small random problem: random labels, three features (one NaN at times).
std::vector<TrainingSequence> RandomSequences(uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<TrainingSequence> out;
  for (int i = 0; i < 8; ++i) {
    TrainingSequence seq;
    const int length = 3 + static_cast<int>(rng() % 10);
    int s = static_cast<int>(rng() % 2);
    for (int t = 0; t < length; ++t) {
      if (rng() % 5 == 0) s = 1 - s;
      Observation z;
      z.valid = rng() % 6 != 0;
      z.floor_spread = 0.3 * s + 0.3 * noise(rng);
      z.flow_spread = noise(rng) - 0.5 * s;
      z.parallax = rng() % 3 == 0 ? std::numeric_limits<double>::quiet_NaN() : noise(rng) + s;
      seq.observations.push_back(z);
      seq.labels.push_back(s);
    }
    out.push_back(seq);
  }
  return out;
}

// The analytic gradient at `theta` against central differences with h =
// 1e-5 on an objective of order 1: truncation error ~h^2 and rounding
// ~1e-16 / h, so agreement to 1e-7 absolute plus 1e-6 relative is well above
// both and far below any real mistake. Returns the objective's value there.
double ExpectGradientMatchesFiniteDifferences(const CrfObjective& objective,
                                              const std::vector<double>& theta,
                                              const std::string& what) {
  constexpr double kH = 1e-5;
  std::vector<double> gradient;
  const double value = objective.Evaluate(theta, &gradient);
  EXPECT_EQ(gradient.size(), theta.size()) << what;
  for (size_t j = 0; j < theta.size() && j < gradient.size(); ++j) {
    std::vector<double> plus = theta, minus = theta;
    plus[j] += kH;
    minus[j] -= kH;
    const double fd =
        (objective.Evaluate(plus, nullptr) - objective.Evaluate(minus, nullptr)) / (2.0 * kH);
    EXPECT_NEAR(gradient[j], fd, 1e-7 + 1e-6 * std::abs(fd)) << what << " j " << j;
  }
  return value;
}

TEST(CrfObjective, GradientMatchesCentralFiniteDifferences) {
  const std::vector<TrainingSequence> seqs = RandomSequences(11);
  CrfFitOptions options;
  options.features = {"floor_spread", "flow_spread", "parallax"};
  options.bins = 4;
  options.class_weighting = false;
  options.max_iterations = 1;
  const Result<CrfFitReport> fit = FitCrf(seqs, options);
  ASSERT_TRUE(fit.ok()) << Message(fit);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> uniform(-1.5, 1.5), weight(0.2, 2.0);
  std::vector<double> weights(seqs.size());
  for (double& w : weights) w = weight(rng);
  const CrfObjective objective(fit->model, seqs, weights, 0.3);
  ASSERT_EQ(objective.parameters(), 4);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> theta(4);
    for (double& x : theta) x = uniform(rng);
    ExpectGradientMatchesFiniteDifferences(objective, theta, "trial " + std::to_string(trial));
  }
}

TEST(CrfObjective, ValueIsTheWeightedConditionalLogLikelihoodPerStepPlusL2) {
  const std::vector<TrainingSequence> seqs = RandomSequences(13);
  CrfFitOptions options;
  options.features = {"floor_spread", "parallax"};
  options.bins = 3;
  options.class_weighting = false;
  const Result<CrfFitReport> fit = FitCrf(seqs, options);
  ASSERT_TRUE(fit.ok()) << Message(fit);
  std::vector<double> weights;
  for (size_t i = 0; i < seqs.size(); ++i) weights.push_back(1.0 + 0.5 * i);
  const double l2 = 0.2;
  const CrfObjective objective(fit->model, seqs, weights, l2);
  const std::vector<double> theta = {std::log(0.7), std::log(1.3), std::log(0.2)};
  CrfModel model = fit->model;
  model.lambda_transition = 0.7;
  model.features[0].lambda = 1.3;
  model.features[1].lambda = 0.2;
  double ll = 0.0, steps = 0.0;
  for (size_t i = 0; i < seqs.size(); ++i) {
    ll += weights[i] * SequenceLogLikelihood(model, seqs[i].observations, seqs[i].labels);
    steps += weights[i] * seqs[i].labels.size();
  }
  const double expected = -ll / steps + 0.5 * l2 * (0.49 + 1.69 + 0.04);
  EXPECT_NEAR(objective.Evaluate(theta, nullptr), expected, 1e-12);
}

// `tracks` tracks of `length` steps, labels alternating by track and
// changing with probability `switch_probability` per step after the first;
// floor_spread ~ N(+-1, 1) by the label in the first `evidence_steps` steps
// and N(0, 1) after, flow_spread ~ N(0, 1) whatever the label (pure noise).
std::vector<TrainingSequence> FloorEvidence(uint32_t seed, int tracks, int length,
                                            double switch_probability, int evidence_steps) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<TrainingSequence> out;
  for (int i = 0; i < tracks; ++i) {
    TrainingSequence seq;
    int s = i % 2;
    for (int t = 0; t < length; ++t) {
      if (switch_probability > 0.0 && t > 0 && unit(rng) < switch_probability) s = 1 - s;
      Observation z;
      z.valid = true;
      z.floor_spread = (t < evidence_steps ? (s ? 1.0 : -1.0) : 0.0) + noise(rng);
      z.flow_spread = noise(rng);
      seq.observations.push_back(z);
      seq.labels.push_back(s);
    }
    out.push_back(seq);
  }
  return out;
}

// A Markov chain that changes state with probability 0.1 per step, the floor
// evidence at every step.
std::vector<TrainingSequence> InformativeAndNoise(uint32_t seed) {
  return FloorEvidence(seed, 400, 30, 0.1, 30);
}

// Constant labels per track, the floor evidence in the first 10 of 60 steps only.
std::vector<TrainingSequence> EarlyEvidenceOnly(uint32_t seed) {
  return FloorEvidence(seed, 300, 60, 0.0, 10);
}

TEST(CrfObjective, WithLambdaStepsGradientAndValueMatchTheSegmentedModel) {
  // Boundaries at steps 2 and 5: three lambdas per feature, theta laid out
  // [theta_p, segment 0's K, segment 1's K, segment 2's K].
  const std::vector<TrainingSequence> seqs = RandomSequences(17);
  CrfFitOptions options;
  options.features = {"floor_spread", "flow_spread", "parallax"};
  options.bins = 4;
  options.class_weighting = false;
  options.max_iterations = 1;
  options.lambda_steps = {2, 5};
  const Result<CrfFitReport> fit = FitCrf(seqs, options);
  ASSERT_TRUE(fit.ok()) << Message(fit);
  ASSERT_EQ(fit->model.lambda_steps, (std::vector<int>{2, 5}));
  std::vector<double> weights;
  for (size_t i = 0; i < seqs.size(); ++i) weights.push_back(0.5 + 0.25 * i);
  const double l2 = 0.3;
  const CrfObjective objective(fit->model, seqs, weights, l2);
  ASSERT_EQ(objective.parameters(), 1 + 3 * 3);
  EXPECT_EQ(objective.LambdaIndex(0, 0), 1);
  EXPECT_EQ(objective.LambdaIndex(2, 1), 8);
  std::mt19937 rng(18);
  std::uniform_real_distribution<double> uniform(-1.5, 1.5);
  for (int trial = 0; trial < 4; ++trial) {
    std::vector<double> theta(10);
    for (double& x : theta) x = uniform(rng);
    const double value =
        ExpectGradientMatchesFiniteDifferences(objective, theta, "trial " + std::to_string(trial));
    // The value is that of the model with these lambdas per segment.
    CrfModel model = fit->model;
    model.lambda_transition = std::exp(theta[0]);
    double penalty = std::exp(2.0 * theta[0]);  // lambda_p^2, then every lambda_k,j^2
    for (int k = 0; k < 3; ++k) {
      model.features[k].early_lambdas = {std::exp(theta[1 + k]), std::exp(theta[4 + k])};
      model.features[k].lambda = std::exp(theta[7 + k]);
    }
    for (int j = 1; j < 10; ++j) penalty += std::exp(2.0 * theta[j]);
    double ll = 0.0, steps = 0.0;
    for (size_t i = 0; i < seqs.size(); ++i) {
      ll += weights[i] * SequenceLogLikelihood(model, seqs[i].observations, seqs[i].labels);
      steps += weights[i] * seqs[i].labels.size();
    }
    EXPECT_NEAR(value, -ll / steps + 0.5 * l2 * penalty, 1e-12) << "trial " << trial;
  }
}

TEST(FitCrf, LambdaStepsWeighTheStepsWhereTheEvidenceIs) {
  CrfFitOptions options = TwoCues();
  options.bins = 5;
  options.lambda_steps = {10};
  const Result<CrfFitReport> r = FitCrf(EarlyEvidenceOnly(31), options);
  ASSERT_TRUE(r.ok()) << Message(r);
  const CrfModel& m = r->model;
  ASSERT_EQ(m.lambda_steps, (std::vector<int>{10}));
  ASSERT_EQ(m.features[0].early_lambdas.size(), 1u);
  // floor_spread: its weight is in the first segment, where its signal is.
  EXPECT_GT(m.features[0].early_lambdas[0], 0.5) << r->Full();
  EXPECT_LT(m.features[0].lambda, 0.1 * m.features[0].early_lambdas[0]) << r->Full();
  // The report names the segments.
  EXPECT_NE(r->Full().find("lambda_steps                  [10] (lambdas of the segments [0, 10), "
                           "..., [10, inf))"),
            std::string::npos)
      << r->Full();
  // Held out, at the last (60th) step, the segmented model keeps what the
  // first steps told; one lambda per feature, fitted on the same data, lets
  // the 50 steps of noise weigh as much as the 10 of signal.
  const std::vector<TrainingSequence> test = EarlyEvidenceOnly(32);
  const TrackDecisions segmented = EvaluateDecisions(m, test, 0.5);
  const Result<CrfFitReport> one = FitCrf(EarlyEvidenceOnly(31), TwoCues());
  ASSERT_TRUE(one.ok()) << Message(one);
  const TrackDecisions single = EvaluateDecisions(one->model, test, 0.5);
  EXPECT_GT(segmented.BalancedAccuracy(), 0.9) << segmented.Text();
  EXPECT_GT(segmented.BalancedAccuracy(), single.BalancedAccuracy() + 0.02)
      << segmented.Text() << " against " << single.Text();
  // Saved and loaded back exactly.
  EXPECT_EQ(CrfModelToString(*LoadCrfModelFromString(CrfModelToString(m), "m.yaml")),
            CrfModelToString(m));
}

TEST(FitCrf, KeepsAnInformativeFeatureAndDropsANoiseOne) {
  // Few bins, so that the noise feature's histograms, counted on the same
  // data, overfit little (that in-sample fit is all a noise lambda can buy).
  CrfFitOptions options = TwoCues();
  options.bins = 5;
  const Result<CrfFitReport> r = FitCrf(InformativeAndNoise(21), options);
  ASSERT_TRUE(r.ok()) << Message(r);
  const CrfModel& m = r->model;
  ASSERT_EQ(m.features.size(), 2u);
  EXPECT_EQ(m.features[0].name, "floor_spread");
  EXPECT_GT(m.features[0].lambda, 0.5) << r->Full();
  EXPECT_LT(m.features[1].lambda, 0.05) << r->Full();
  EXPECT_LT(m.features[1].lambda, 0.05 * m.features[0].lambda);
  EXPECT_LT(r->final_objective, r->initial_objective);
  EXPECT_GT(r->iterations, 0);
  // Held out: most tracks right at their last step.
  const TrackDecisions held_out = EvaluateDecisions(m, InformativeAndNoise(22), 0.5);
  EXPECT_EQ(held_out.negatives() + held_out.positives(), 400);
  EXPECT_GT(held_out.BalancedAccuracy(), 0.85) << held_out.Text();
}

TEST(FitCrf, HeldOutFilteringAccuracyOnAKnownGenerativeModel) {
  const Generator gen;
  const Result<CrfFitReport> r = FitCrf(gen.DrawMany(1, 200, 40), TwoCues());
  ASSERT_TRUE(r.ok()) << Message(r);
  const std::vector<TrainingSequence> test = gen.DrawMany(2, 100, 40);
  int right = 0, total = 0;
  for (const TrainingSequence& seq : test) {
    const std::vector<double> p = FilterMarginals(r->model, seq.observations);
    for (size_t t = 0; t < p.size(); ++t) {
      right += (p[t] >= 0.5) == (seq.labels[t] == 1);
      ++total;
    }
  }
  // z1 separates the states by 4 standard deviations: per-step accuracy
  // well above 90 % (5 % of the steps carry no evidence).
  EXPECT_GT(static_cast<double>(right) / total, 0.93) << r->Full();
  // The transition matrix is counted: near the generator's.
  EXPECT_NEAR(r->model.transition(0, 1), 0.05, 0.02);
  EXPECT_NEAR(r->model.transition(1, 0), 0.10, 0.03);
}

TEST(FitCrf, IsDeterministicAndRoundTripsExactly) {
  TempDir dir;
  const Generator gen;
  const std::vector<TrainingSequence> train = gen.DrawMany(5, 80, 30);
  const Result<CrfFitReport> a = FitCrf(train, TwoCues());
  const Result<CrfFitReport> b = FitCrf(train, TwoCues());
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE(SaveCrfModel(a->model, dir.File("a.yaml")).ok());
  ASSERT_TRUE(SaveCrfModel(b->model, dir.File("b.yaml")).ok());
  const Result<std::string> bytes_a = ReadFile(dir.File("a.yaml"));
  const Result<std::string> bytes_b = ReadFile(dir.File("b.yaml"));
  ASSERT_TRUE(bytes_a.ok() && bytes_b.ok());
  EXPECT_EQ(*bytes_a, *bytes_b);
  const Result<CrfModel> loaded = LoadCrfModel(dir.File("a.yaml"));
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(CrfModelToString(*loaded), *bytes_a);
  EXPECT_EQ(loaded->transition, a->model.transition);
  EXPECT_EQ(loaded->features[0].likelihood.log_prob, a->model.features[0].likelihood.log_prob);
  EXPECT_EQ(a->Full(), b->Full());
}

TEST(FitCrf, CountsWithLaplaceSmoothing) {
  // Two sequences, hand countable: labels 0 0 1 and 1 1.
  std::vector<TrainingSequence> train(2);
  Observation z;
  z.valid = true;
  z.flow_spread = 7.0;  // constant: one bin [6.5, 7.5]
  const double z1[3] = {-0.5, -0.3, 0.3};
  for (int t = 0; t < 3; ++t) {
    z.floor_spread = z1[t];
    train[0].observations.push_back(z);
    train[0].labels.push_back(t == 2 ? 1 : 0);
  }
  for (double value : {0.5, 0.9}) {
    z.floor_spread = value;
    train[1].observations.push_back(z);
    train[1].labels.push_back(1);
  }
  train[1].observations[1].valid = false;  // z1, z2 NaN: not counted
  CrfFitOptions options = TwoCues();
  options.bins = 2;
  options.tail = 0.0;
  options.laplace = 1.0;
  options.class_weighting = false;  // both tracks end frontier
  const Result<CrfFitReport> r = FitCrf(train, options);
  ASSERT_TRUE(r.ok()) << Message(r);
  // Transitions: 0->0 once, 0->1 once, 1->1 once.
  EXPECT_DOUBLE_EQ(r->model.transition(0, 0), 2.0 / 4.0);
  EXPECT_DOUBLE_EQ(r->model.transition(0, 1), 2.0 / 4.0);
  EXPECT_DOUBLE_EQ(r->model.transition(1, 0), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(r->model.transition(1, 1), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(r->model.prior[0], 0.5);  // first labels 0 and 1
  // z1 values -0.5 -0.3 0.3 0.5: quantiles 0, 1/2, 1 at -0.5, 0.3, 0.5.
  const CrfModel::Histogram& h = r->model.features[0].likelihood;
  EXPECT_EQ(h.edges, (std::vector<double>{-0.5, 0.3, 0.5}));
  // Non-frontier: 2 steps in bin 0: (2+1)/4 over width 0.8, 1/4 over 0.2.
  EXPECT_DOUBLE_EQ(h.log_prob[0][0], std::log(0.75 / 0.8));
  EXPECT_DOUBLE_EQ(h.log_prob[0][1], std::log(0.25 / 0.2));
  // Frontier: 0.3 and 0.5 in bin 1.
  EXPECT_DOUBLE_EQ(h.log_prob[1][0], std::log(0.25 / 0.8));
  EXPECT_DOUBLE_EQ(h.log_prob[1][1], std::log(0.75 / 0.2));
  const CrfModel::Histogram& h2 = r->model.features[1].likelihood;
  EXPECT_EQ(h2.edges, (std::vector<double>{6.5, 7.5}));
  EXPECT_EQ(h2.log_prob[0][0], 0.0);
  EXPECT_EQ(r->steps_per_state[0], 2);
  EXPECT_EQ(r->steps_per_state[1], 3);
  EXPECT_EQ(r->measured_steps[0][1], 2);
  EXPECT_EQ(r->transition_counts[0][1], 1);
  EXPECT_EQ(r->bin_counts[0][1][1], 2);
  EXPECT_EQ(r->class_weight[0], 1.0);
  // fit_prior = false keeps the paper's 0.5 / 0.5.
  options.fit_prior = false;
  train[0].labels = {1, 0, 1};
  const Result<CrfFitReport> r2 = FitCrf(train, options);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->model.prior[1], 0.5);
}

TEST(FitCrf, ClassWeightsBalanceTheTracksByLastLabel) {
  const Generator gen;
  const std::vector<TrainingSequence> train = gen.DrawMany(8, 60, 20);
  const Result<CrfFitReport> r = FitCrf(train, TwoCues());
  ASSERT_TRUE(r.ok()) << Message(r);
  const int n0 = r->tracks_per_class[0], n1 = r->tracks_per_class[1];
  EXPECT_EQ(n0 + n1, 60);
  EXPECT_DOUBLE_EQ(r->class_weight[0] * n0, 30.0);
  EXPECT_DOUBLE_EQ(r->class_weight[1] * n1, 30.0);
}

TEST(FitCrf, ReportsAreReadable) {
  const Generator gen;
  const Result<CrfFitReport> r = FitCrf(gen.DrawMany(6, 20, 20), TwoCues());
  ASSERT_TRUE(r.ok());
  const std::string brief = r->Brief();
  EXPECT_EQ(brief.rfind("CRF fit: 20 sequences, 400 steps (", 0), 0u) << brief;
  EXPECT_EQ(brief.find('\n'), std::string::npos);
  EXPECT_NE(brief.find("lambda floor_spread "), std::string::npos) << brief;
  const std::string full = r->Full();
  for (const char* part : {"CRF fit report", "transition p(s_t | s_{t-1})", "lambda_transition",
                           "lambda flow_spread", "likelihood floor_spread (measured at",
                           "likelihood flow_spread", "[-inf, ", ", inf)", "solver iterations",
                           "last-step decisions", "FP ", "train log-likelihood"}) {
    EXPECT_NE(full.find(part), std::string::npos) << part << "\n" << full;
  }
}

TEST(FitCrf, ErrorsWordForWord) {
  const CrfFitOptions options = TwoCues();
  EXPECT_EQ(Message(FitCrf({}, options)),
            "CRF training: no training sequences (the model cannot be fitted from nothing)");
  TrainingSequence s;
  s.observations.resize(3);
  s.labels = {0, 1};
  EXPECT_EQ(Message(FitCrf({TrainingSequence(), s}, options)),
            "CRF training: sequences[1]: 2 labels for 3 observations (each step needs one label)");
  s.labels = {0, 1, 2};
  EXPECT_EQ(Message(FitCrf({s}, options)),
            "CRF training: sequences[0].labels[2]: must be 0 (non-frontier) or 1 (frontier), "
            "got 2");
  // One class only: nothing to tell it from.
  s.labels = {0, 0, 0};
  EXPECT_EQ(Message(FitCrf({s, s}, options)),
            "CRF training: the training set has no frontier steps (6 steps, all non-frontier): "
            "the model cannot be fitted without examples of both classes");
  s.labels = {1, 1, 1};
  EXPECT_EQ(Message(FitCrf({s}, options)),
            "CRF training: the training set has no non-frontier steps (3 steps, all frontier): "
            "the model cannot be fitted without examples of both classes");
  EXPECT_EQ(Message(FitCrf({TrainingSequence(), TrainingSequence()}, options)),
            "CRF training: the training set has no steps (2 sequences, all empty): the model "
            "cannot be fitted");
  // Both step classes, but every track ends non-frontier.
  s.labels = {1, 0, 0};
  EXPECT_EQ(Message(FitCrf({s, s}, options)),
            "CRF training: class weighting needs tracks of both classes by their last label (2 "
            "tracks, all non-frontier)");
  TrainingSequence t = s;
  t.labels = {0, 1, 1};
  for (Observation& z : s.observations) z.valid = true;
  for (Observation& z : t.observations) z.valid = true;
  CrfFitOptions geometric = options;
  geometric.features = {"floor_spread", "parallax"};
  EXPECT_EQ(Message(FitCrf({s, t}, geometric)),
            "CRF training: feature parallax is never measured (NaN at every step): it cannot be "
            "fitted");
  CrfFitOptions bad = options;
  bad.laplace = -1.0;
  EXPECT_EQ(Message(FitCrf({s, t}, bad)),
            "CRF training: CrfFitOptions.laplace: must be > 0, got -1");
  EXPECT_TRUE(FitCrf({s, t}, options).ok());
}

TEST(RunSplit, Fnv1aAndTheValidationFraction) {
  // Published FNV-1a 64-bit test vectors.
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv1a64("foobar"), 0x85944171f73967e8ull);
  int quarter = 0, half = 0;
  for (int i = 0; i < 2000; ++i) {
    const std::string name = "corridor_a" + std::to_string(i) + "_d2_s1";
    EXPECT_FALSE(IsValidationRun(name, 0.0));
    EXPECT_TRUE(IsValidationRun(name, 1.0));
    const bool q = IsValidationRun(name, 0.25);
    const bool h = IsValidationRun(name, 0.5);
    EXPECT_TRUE(!q || h) << name;  // nested: a larger fraction only adds runs
    quarter += q;
    half += h;
  }
  EXPECT_NEAR(quarter / 2000.0, 0.25, 0.04);
  EXPECT_NEAR(half / 2000.0, 0.5, 0.04);
}

TEST(RunSplit, FoldsPartitionTheRunsAndTheLastOfFourIsTheDefaultSplit) {
  int per_fold[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < 2000; ++i) {
    const std::string name = "door_a" + std::to_string(i) + "_d3_s10002_sensor-kinect_v1";
    int in = 0;
    for (int k = 1; k <= 5; ++k) {
      if (IsValidationFold(name, k, 5)) {
        ++in;
        ++per_fold[k - 1];
      }
    }
    EXPECT_EQ(in, 1) << name;  // every run in exactly one fold
    EXPECT_EQ(IsValidationFold(name, 4, 4), IsValidationRun(name, 0.25)) << name;
    EXPECT_EQ(IsValidationFold(name, 2, 2), IsValidationRun(name, 0.5)) << name;
  }
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(per_fold[k] / 2000.0, 0.2, 0.04) << "fold " << k + 1;
}

TEST(TrackDecisions, CountsAtTheLastStepAndAuc) {
  CrfModel model = DefaultUntrainedModel();
  model.prior = {0.3, 0.7};  // uninformative likelihoods: the prior decides
  model.transition << 0.5, 0.5, 0.5, 0.5;
  std::vector<TrainingSequence> seqs(3);
  seqs[0].observations.resize(2);
  seqs[0].labels = {1, 0};  // said frontier, truth non-frontier: FP
  seqs[1].observations.resize(1);
  seqs[1].labels = {1};  // right
  seqs[2].observations.resize(3);
  seqs[2].labels = {0, 0, 0};  // FP
  const TrackDecisions d = EvaluateDecisions(model, seqs, 0.5);
  EXPECT_EQ(d.false_positives(), 2);
  EXPECT_EQ(d.negatives(), 2);
  EXPECT_EQ(d.false_negatives(), 0);
  EXPECT_EQ(d.positives(), 1);
  EXPECT_EQ(d.Text(), "FP 2/2 (100.0 %), FN 0/1 (0.0 %)");
  EXPECT_DOUBLE_EQ(d.BalancedAccuracy(), 0.5);
  // AUC: floor_spread (cue 0) orders the steps perfectly; ties count half.
  TrainingSequence a;
  for (int t = 0; t < 4; ++t) {
    Observation z;
    z.valid = true;
    z.floor_spread = t;
    z.flow_spread = 1.0;
    a.observations.push_back(z);
    a.labels.push_back(t >= 2 ? 1 : 0);
  }
  long steps = 0;
  EXPECT_DOUBLE_EQ(CueAuc({a}, 0, &steps), 1.0);
  EXPECT_EQ(steps, 4);
  EXPECT_DOUBLE_EQ(CueAuc({a}, 2, &steps), 0.5);  // flow_spread constant
  EXPECT_DOUBLE_EQ(CueAuc({a}, 4, &steps), 0.5);  // parallax never measured
  EXPECT_EQ(steps, 0);
}

}  // namespace
}  // namespace monofrontier::detector
