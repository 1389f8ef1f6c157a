// CRF parameter fitting (detector/crf_training.h): recovery of a known
// generative model from synthetic sequences, held-out filtering accuracy,
// the lambda search, determinism, error messages word for word.

#include "detector/crf_training.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/files.h"
#include "detector/crf.h"
#include "detector/crf_model.h"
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

TEST(CrfFitOptions, DefaultsAreSymmetricAndValid) {
  const CrfFitOptions options;
  EXPECT_TRUE(options.Check().ok());
  ASSERT_EQ(options.bin_edges_z1.size(), 21u);
  ASSERT_EQ(options.bin_edges_z2.size(), 21u);
  EXPECT_EQ(options.bin_edges_z1.front(), -0.5);
  EXPECT_EQ(options.bin_edges_z1.back(), 0.5);
  EXPECT_EQ(options.bin_edges_z1[10], 0.0);
  EXPECT_EQ(options.bin_edges_z2.front(), -5.0);
  EXPECT_EQ(options.bin_edges_z2.back(), 5.0);
  for (size_t i = 0; i < 21; ++i) {
    EXPECT_EQ(options.bin_edges_z1[i], -options.bin_edges_z1[20 - i]);
    EXPECT_EQ(options.bin_edges_z2[i], -options.bin_edges_z2[20 - i]);
  }
  ASSERT_EQ(options.lambda_grid.size(), 13u);
  EXPECT_EQ(options.lambda_grid.front(), 0.0);
  EXPECT_EQ(options.lambda_grid.back(), 3.0);
}

TEST(CrfFitOptions, CheckMessages) {
  CrfFitOptions o;
  o.bin_edges_z1 = {0.0};
  EXPECT_EQ(o.Check().error().message,
            "CrfFitOptions.bin_edges_z1: must have at least 2 edges (1 bin), got 1");
  o = CrfFitOptions();
  o.bin_edges_z2 = {0.0, 1.0, 1.0};
  EXPECT_EQ(o.Check().error().message,
            "CrfFitOptions.bin_edges_z2[2]: must be greater than the previous edge 1, got 1");
  o = CrfFitOptions();
  o.laplace = 0.0;
  EXPECT_EQ(o.Check().error().message, "CrfFitOptions.laplace: must be > 0, got 0");
  o = CrfFitOptions();
  o.lambda_grid = {};
  EXPECT_EQ(o.Check().error().message, "CrfFitOptions.lambda_grid: must not be empty");
  o.lambda_grid = {0.0, -1.0};
  EXPECT_EQ(o.Check().error().message,
            "CrfFitOptions.lambda_grid[1]: must be finite and >= 0, got -1");
  o.lambda_grid = {1.0, 0.5};
  EXPECT_EQ(o.Check().error().message,
            "CrfFitOptions.lambda_grid[1]: must be greater than the previous value 1, got 0.5");
  o = CrfFitOptions();
  o.decision_threshold = 1.0;
  EXPECT_EQ(o.Check().error().message,
            "CrfFitOptions.decision_threshold: must be within (0, 1), got 1");
  o = CrfFitOptions();
  o.max_sweeps = 0;
  EXPECT_EQ(o.Check().error().message, "CrfFitOptions.max_sweeps: must be > 0, got 0");
}

TEST(FitCrf, RecoversTheGenerativeModel) {
  const Generator gen;
  const std::vector<TrainingSequence> train = gen.DrawMany(1, 400, 60);
  const Result<CrfFitReport> report = FitCrf(train, CrfFitOptions());
  ASSERT_TRUE(report.ok()) << Message(report);
  const CrfModel& m = report->model;
  EXPECT_TRUE(m.Check().ok());
  EXPECT_EQ(report->sequences, 400);
  EXPECT_EQ(report->steps, 400 * 60);
  EXPECT_EQ(report->steps_per_state[0] + report->steps_per_state[1], report->steps);
  // ~23600 transitions: the standard error of each entry is < 0.004.
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) {
      EXPECT_NEAR(m.transition(a, b), gen.transition(a, b), 0.03) << a << b;
    }
  }
  // The z1 histograms separate the classes: at 0.2 frontier is far more
  // likely, at 0 non-frontier is.
  const CrfModel::Histogram& h = m.likelihood[0];
  EXPECT_GT(h.LogDensity(1, 0.22) - h.LogDensity(0, 0.22), 3.0);
  EXPECT_LT(h.LogDensity(1, 0.01) - h.LogDensity(0, 0.01), -3.0);
  // The weak z2 cue still points the right way.
  EXPECT_GT(m.likelihood[1].LogDensity(1, 2.2), m.likelihood[1].LogDensity(0, 2.2));
  // Lambdas are grid values.
  const std::vector<double> grid = CrfFitOptions().lambda_grid;
  for (double l : {m.lambda_transition, m.lambda_obs[0], m.lambda_obs[1]}) {
    EXPECT_NE(std::find(grid.begin(), grid.end(), l), grid.end()) << l;
  }
  EXPECT_GT(m.lambda_obs[0], 0.0);
  // The prior is close to the start distribution (400 first labels).
  EXPECT_NEAR(m.prior[1], gen.p_frontier_start, 0.08);
  // The reported log-likelihood is that of the fitted model.
  double total = 0.0;
  for (const TrainingSequence& s : train) {
    total += SequenceLogLikelihood(m, s.observations, s.labels);
  }
  EXPECT_DOUBLE_EQ(report->train_log_likelihood, total);
}

TEST(FitCrf, HeldOutFilteringAccuracyIsHigh) {
  const Generator gen;
  const Result<CrfFitReport> report = FitCrf(gen.DrawMany(2, 300, 50), CrfFitOptions());
  ASSERT_TRUE(report.ok()) << Message(report);
  const std::vector<TrainingSequence> test = gen.DrawMany(3, 1000, 30);
  int correct_last = 0;
  int correct_all = 0;
  int steps = 0;
  for (const TrainingSequence& s : test) {
    const std::vector<double> p = FilterMarginals(report->model, s.observations);
    correct_last += (p.back() > 0.5 ? 1 : 0) == s.labels.back();
    for (size_t t = 0; t < p.size(); ++t) {
      correct_all += (p[t] > 0.5 ? 1 : 0) == s.labels[t];
      ++steps;
    }
  }
  EXPECT_GT(correct_last / 1000.0, 0.95);
  EXPECT_GT(correct_all / static_cast<double>(steps), 0.95);
}

TEST(FitCrf, LambdaSearchFindsAGridOptimum) {
  const Generator gen;
  const std::vector<TrainingSequence> train = gen.DrawMany(4, 100, 40);
  CrfFitOptions options;
  options.lambda_grid = {0.0, 0.5, 1.0, 1.5, 2.0, 2.5};
  const Result<CrfFitReport> ascent = FitCrf(train, options);
  options.exhaustive_search = true;
  const Result<CrfFitReport> exhaustive = FitCrf(train, options);
  ASSERT_TRUE(ascent.ok() && exhaustive.ok());
  EXPECT_EQ(exhaustive->lambda_evaluations, 6 * 6 * 6);
  EXPECT_LT(ascent->lambda_evaluations, 6 * 6 * 6);
  EXPECT_GE(exhaustive->train_log_likelihood, ascent->train_log_likelihood - 1e-9);
  // Concave objective: coordinate ascent lands within 0.1 % of the optimum.
  EXPECT_NEAR(ascent->train_log_likelihood, exhaustive->train_log_likelihood,
              1e-3 * std::abs(exhaustive->train_log_likelihood));
  // The exhaustive optimum beats every other grid point (checked through
  // the public SequenceLogLikelihood, independent of the search's cache).
  for (double lp : options.lambda_grid) {
    for (double l1 : options.lambda_grid) {
      for (double l2 : {0.0, 2.5}) {
        CrfModel m = exhaustive->model;
        m.lambda_transition = lp;
        m.lambda_obs = {l1, l2};
        double total = 0.0;
        for (const TrainingSequence& s : train) {
          total += SequenceLogLikelihood(m, s.observations, s.labels);
        }
        EXPECT_LE(total, exhaustive->train_log_likelihood + 1e-9) << lp << " " << l1 << " " << l2;
      }
    }
  }
}

TEST(FitCrf, BalancedTrackAccuracyObjectiveBeatsTheDegenerateAnswer) {
  const Generator gen;
  const std::vector<TrainingSequence> train = gen.DrawMany(6, 200, 30);
  CrfFitOptions options;
  options.lambda_grid = {0.0, 0.5, 1.0, 2.0};
  options.exhaustive_search = true;
  const Result<CrfFitReport> ml = FitCrf(train, options);
  options.objective = CrfFitObjective::kBalancedTrackAccuracy;
  const Result<CrfFitReport> balanced = FitCrf(train, options);
  options.objective = CrfFitObjective::kClassWeightedLogLikelihood;
  const Result<CrfFitReport> weighted = FitCrf(train, options);
  ASSERT_TRUE(ml.ok() && balanced.ok() && weighted.ok());
  // The decisions cover every track; the balanced objective is at least as
  // good on its own metric as the ML fit, and far above the 0.5 of a
  // constant answer.
  const auto& d = balanced->train_decisions;
  EXPECT_EQ(d[0][0] + d[0][1] + d[1][0] + d[1][1], 200);
  EXPECT_GE(balanced->train_balanced_accuracy, ml->train_balanced_accuracy);
  EXPECT_GT(balanced->train_balanced_accuracy, 0.9);
  EXPECT_GT(balanced->model.lambda_obs[0], 0.0);
  EXPECT_GT(weighted->model.lambda_obs[0], 0.0);
  // The ML fit maximises the plain log-likelihood over the same grid.
  EXPECT_GE(ml->train_log_likelihood, balanced->train_log_likelihood - 1e-9);
}

TEST(FitCrf, IsDeterministicAndRoundTripsExactly) {
  TempDir dir;
  const Generator gen;
  const std::vector<TrainingSequence> train = gen.DrawMany(5, 80, 30);
  const Result<CrfFitReport> a = FitCrf(train, CrfFitOptions());
  const Result<CrfFitReport> b = FitCrf(train, CrfFitOptions());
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
  EXPECT_EQ(loaded->likelihood[0].log_prob, a->model.likelihood[0].log_prob);
  EXPECT_EQ(a->Full(), b->Full());
}

TEST(FitCrf, CountsWithLaplaceSmoothing) {
  // Two sequences, hand countable: labels 0 0 1 and 1 1.
  std::vector<TrainingSequence> train(2);
  Observation z;
  z.valid = true;
  for (int label : {0, 0, 1}) {
    z.floor_spread = label ? 0.3 : -0.3;
    z.flow_spread = 7.0;  // beyond the last edge: the open last bin
    train[0].observations.push_back(z);
    train[0].labels.push_back(label);
  }
  for (int label : {1, 1}) {
    z.floor_spread = 0.3;
    train[1].observations.push_back(z);
    train[1].labels.push_back(label);
  }
  train[1].observations[1].valid = false;
  CrfFitOptions options;
  options.bin_edges_z1 = {-1.0, 0.0, 1.0};
  options.bin_edges_z2 = {-5.0, 0.0, 5.0};
  options.laplace = 1.0;
  const Result<CrfFitReport> r = FitCrf(train, options);
  ASSERT_TRUE(r.ok()) << Message(r);
  // Transitions: 0->0 once, 0->1 once, 1->1 once.
  EXPECT_DOUBLE_EQ(r->model.transition(0, 0), 2.0 / 4.0);
  EXPECT_DOUBLE_EQ(r->model.transition(0, 1), 2.0 / 4.0);
  EXPECT_DOUBLE_EQ(r->model.transition(1, 0), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(r->model.transition(1, 1), 2.0 / 3.0);
  // First labels 0 and 1.
  EXPECT_DOUBLE_EQ(r->model.prior[0], 0.5);
  // z1, frontier: 2 valid steps, both in bin 1: (0+1)/4, (2+1)/4 over width 1.
  EXPECT_DOUBLE_EQ(r->model.likelihood[0].log_prob[1][0], std::log(0.25));
  EXPECT_DOUBLE_EQ(r->model.likelihood[0].log_prob[1][1], std::log(0.75));
  // z2, non-frontier: 2 steps in the open last bin: 3/4 over width 5.
  EXPECT_DOUBLE_EQ(r->model.likelihood[1].log_prob[0][1], std::log(0.75 / 5.0));
  EXPECT_EQ(r->steps_per_state[0], 2);
  EXPECT_EQ(r->steps_per_state[1], 3);
  EXPECT_EQ(r->valid_steps_per_state[1], 2);
  EXPECT_EQ(r->transition_counts[0][1], 1);
  EXPECT_EQ(r->bin_counts[1][0][1], 2);
  // fit_prior = false keeps the paper's 0.5 / 0.5.
  options.fit_prior = false;
  train[1].labels = {1, 1};
  train[0].labels = {1, 0, 1};
  const Result<CrfFitReport> r2 = FitCrf(train, options);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->model.prior[1], 0.5);
}

TEST(FitCrf, ReportsAreReadable) {
  const Generator gen;
  const Result<CrfFitReport> r = FitCrf(gen.DrawMany(6, 20, 20), CrfFitOptions());
  ASSERT_TRUE(r.ok());
  const std::string brief = r->Brief();
  EXPECT_EQ(brief.rfind("CRF fit: 20 sequences, 400 steps (", 0), 0u) << brief;
  EXPECT_EQ(brief.find('\n'), std::string::npos);
  const std::string full = r->Full();
  for (const char* part : {"CRF fit report", "transition p(s_t | s_{t-1})", "lambda_transition",
                           "likelihood floor_spread z1", "likelihood flow_spread z2",
                           "[-inf, -0.45)", "[0.45, inf)", "train log-likelihood"}) {
    EXPECT_NE(full.find(part), std::string::npos) << part << "\n" << full;
  }
}

TEST(FitCrf, ErrorsWordForWord) {
  const CrfFitOptions options;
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
  CrfFitOptions bad;
  bad.laplace = -1.0;
  s.labels = {0, 1, 0};
  EXPECT_EQ(Message(FitCrf({s}, bad)), "CRF training: CrfFitOptions.laplace: must be > 0, got -1");
}

TEST(FitCrf, AllInvalidObservationsGiveUniformLikelihoods) {
  TrainingSequence s;
  s.observations.resize(10);  // valid = false
  s.labels = {0, 0, 0, 1, 1, 1, 1, 0, 0, 0};
  const Result<CrfFitReport> r = FitCrf({s}, CrfFitOptions());
  ASSERT_TRUE(r.ok()) << Message(r);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(r->model.likelihood[k].log_prob[0], r->model.likelihood[k].log_prob[1]);
  }
  EXPECT_TRUE(std::isfinite(r->train_log_likelihood));
}

}  // namespace
}  // namespace monofrontier::detector
