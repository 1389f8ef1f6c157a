// CRF inference (detector/crf.h): filtering and smoothing marginals and the
// conditional sequence log-likelihood against brute-force enumeration of all
// 2^T state sequences, long chains with extreme observations, degenerate
// inputs.

#include "detector/crf.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "detector/crf_model.h"
#include "detector/observations.h"

namespace monofrontier::detector {
namespace {

constexpr double kTol = 1e-12;

// A random valid model: random prior, transitions, three features
// (floor_spread, flow_spread and the geometric parallax, in a shuffled
// order) with lambdas in [0, 3] and histograms with random edges and random
// normalised densities; every other model has one or two lambda_steps
// boundaries within the brute force's 8 steps, with their own lambdas.
CrfModel RandomModel(std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(0.02, 0.98);
  std::uniform_real_distribution<double> lambda(0.0, 3.0);
  CrfModel model;
  const double p = unit(*rng);
  model.prior = {1.0 - p, p};
  for (int a = 0; a < 2; ++a) {
    const double q = unit(*rng);
    model.transition(a, 0) = 1.0 - q;
    model.transition(a, 1) = q;
  }
  model.lambda_transition = lambda(*rng);
  std::vector<std::string> names = {"floor_spread", "flow_spread", "parallax"};
  std::shuffle(names.begin(), names.end(), *rng);
  model.features.resize(3);
  for (int k = 0; k < 3; ++k) {
    model.features[k].name = names[k];
    model.features[k].lambda = lambda(*rng);
    CrfModel::Histogram& h = model.features[k].likelihood;
    const int bins = 1 + static_cast<int>((*rng)() % 6);
    double edge = -1.0;
    h.edges.push_back(edge);
    for (int b = 0; b < bins; ++b) {
      edge += 0.1 + unit(*rng);
      h.edges.push_back(edge);
    }
    for (int s = 0; s < 2; ++s) {
      std::vector<double> w(bins);
      double total = 0.0;
      for (double& x : w) total += (x = unit(*rng));
      h.log_prob[s].resize(bins);
      for (int b = 0; b < bins; ++b) {
        h.log_prob[s][b] = std::log(w[b] / total / (h.edges[b + 1] - h.edges[b]));
      }
    }
  }
  if ((*rng)() % 2 == 0) {
    const int boundaries = 1 + static_cast<int>((*rng)() % 2);
    int step = 0;
    for (int j = 0; j < boundaries; ++j) {
      step += 1 + static_cast<int>((*rng)() % 3);
      model.lambda_steps.push_back(step);
    }
    for (CrfModel::Feature& f : model.features) {
      for (int j = 0; j < boundaries; ++j) f.early_lambdas.push_back(lambda(*rng));
    }
  }
  EXPECT_TRUE(model.Check().ok()) << model.Check().error().message;
  return model;
}

std::vector<Observation> RandomObservations(std::mt19937* rng, int n) {
  std::uniform_real_distribution<double> value(-2.0, 6.0);
  std::vector<Observation> zs(n);
  for (Observation& z : zs) {
    z.floor_spread = value(*rng);
    z.flow_spread = value(*rng);
    z.valid = (*rng)() % 4 != 0;
    z.parallax = (*rng)() % 3 != 0 ? value(*rng) : std::numeric_limits<double>::quiet_NaN();
  }
  return zs;
}

// Independent of the library: linear scan over the edges, open-ended ends.
double Density(const CrfModel::Histogram& h, int s, double x) {
  int bin = 0;
  for (size_t i = 1; i + 1 < h.edges.size(); ++i) {
    if (x >= h.edges[i]) bin = static_cast<int>(i);
  }
  return std::exp(h.log_prob[s][bin]);
}

// exp(score) of one state sequence, computed in linear space (T <= 8).
double Potential(const CrfModel& m, const std::vector<Observation>& zs,
                 const std::vector<int>& s) {
  double value = m.prior[s[0]];
  for (size_t t = 0; t < zs.size(); ++t) {
    if (t > 0) value *= std::pow(m.transition(s[t - 1], s[t]), m.lambda_transition);
    // The step's lambda segment: the number of boundaries <= t.
    size_t segment = 0;
    for (const int b : m.lambda_steps) segment += static_cast<int>(t) >= b ? 1 : 0;
    // Each feature's cue by name; NaN (z1, z2 of an invalid observation,
    // an unmeasured parallax) gives no evidence.
    for (const CrfModel::Feature& f : m.features) {
      const double lambda = segment < f.early_lambdas.size() ? f.early_lambdas[segment] : f.lambda;
      double x = std::numeric_limits<double>::quiet_NaN();
      if (f.name == "floor_spread" && zs[t].valid) x = zs[t].floor_spread;
      if (f.name == "flow_spread" && zs[t].valid) x = zs[t].flow_spread;
      if (f.name == "parallax") x = zs[t].parallax;
      if (!std::isnan(x)) value *= std::pow(Density(f.likelihood, s[t], x), lambda);
    }
  }
  return value;
}

std::vector<int> Sequence(unsigned bits, int n) {
  std::vector<int> s(n);
  for (int t = 0; t < n; ++t) s[t] = (bits >> t) & 1u;
  return s;
}

// P(s_t = 1 | z_0..T-1) by enumeration.
std::vector<double> BruteSmooth(const CrfModel& m, const std::vector<Observation>& zs) {
  const int n = static_cast<int>(zs.size());
  double z = 0.0;
  std::vector<double> frontier(n, 0.0);
  for (unsigned bits = 0; bits < (1u << n); ++bits) {
    const std::vector<int> s = Sequence(bits, n);
    const double p = Potential(m, zs, s);
    z += p;
    for (int t = 0; t < n; ++t) {
      if (s[t] == 1) frontier[t] += p;
    }
  }
  for (double& f : frontier) f /= z;
  return frontier;
}

// P(s_t = 1 | z_0..t): the smoothing marginal of the last step of each prefix.
std::vector<double> BruteFilter(const CrfModel& m, const std::vector<Observation>& zs) {
  std::vector<double> out;
  for (size_t t = 1; t <= zs.size(); ++t) {
    out.push_back(BruteSmooth(m, std::vector<Observation>(zs.begin(), zs.begin() + t)).back());
  }
  return out;
}

double BruteLogLikelihood(const CrfModel& m, const std::vector<Observation>& zs,
                          const std::vector<int>& labels) {
  const int n = static_cast<int>(zs.size());
  double z = 0.0;
  for (unsigned bits = 0; bits < (1u << n); ++bits) z += Potential(m, zs, Sequence(bits, n));
  return std::log(Potential(m, zs, labels) / z);
}

TEST(CrfMarginals, FilteringMatchesBruteForce) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const CrfModel model = RandomModel(&rng);
    for (int n = 1; n <= 8; ++n) {
      const std::vector<Observation> zs = RandomObservations(&rng, n);
      const std::vector<double> expected = BruteFilter(model, zs);
      const std::vector<double> got = FilterMarginals(model, zs);
      ASSERT_EQ(got.size(), expected.size());
      for (int t = 0; t < n; ++t) {
        EXPECT_NEAR(got[t], expected[t], kTol) << "trial " << trial << " n " << n << " t " << t;
      }
    }
  }
}

TEST(CrfMarginals, SmoothingMatchesBruteForce) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const CrfModel model = RandomModel(&rng);
    for (int n = 1; n <= 8; ++n) {
      const std::vector<Observation> zs = RandomObservations(&rng, n);
      const std::vector<double> expected = BruteSmooth(model, zs);
      const std::vector<double> got = SmoothMarginals(model, zs);
      ASSERT_EQ(got.size(), expected.size());
      for (int t = 0; t < n; ++t) {
        EXPECT_NEAR(got[t], expected[t], kTol) << "trial " << trial << " n " << n << " t " << t;
      }
      // The last smoothed marginal is the last filtered one (eq. 9: beta_T = 1).
      EXPECT_NEAR(got.back(), FilterMarginals(model, zs).back(), kTol);
    }
  }
}

TEST(CrfSequenceLogLikelihood, MatchesBruteForce) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 20; ++trial) {
    const CrfModel model = RandomModel(&rng);
    for (int n = 1; n <= 8; ++n) {
      const std::vector<Observation> zs = RandomObservations(&rng, n);
      double total = 0.0;
      for (unsigned bits = 0; bits < (1u << n); ++bits) {
        const std::vector<int> labels = Sequence(bits, n);
        const double got = SequenceLogLikelihood(model, zs, labels);
        EXPECT_NEAR(got, BruteLogLikelihood(model, zs, labels), 1e-10)
            << "trial " << trial << " n " << n << " bits " << bits;
        EXPECT_LE(got, 1e-12);
        total += std::exp(got);
      }
      EXPECT_NEAR(total, 1.0, 1e-12);  // a distribution over labelings
    }
  }
}

TEST(CrfSequenceLogLikelihood, EmptySequenceIsZero) {
  EXPECT_EQ(SequenceLogLikelihood(DefaultUntrainedModel(), {}, {}), 0.0);
}

// A sharply discriminative model: densities differing by ~1e30 per feature.
CrfModel ExtremeModel() {
  CrfModel model;
  model.prior = {0.5, 0.5};
  model.transition << 1.0 - 1e-9, 1e-9, 1e-9, 1.0 - 1e-9;
  model.lambda_transition = 3.0;
  model.features.resize(2);
  model.features[0].name = "floor_spread";
  model.features[1].name = "flow_spread";
  for (int k = 0; k < 2; ++k) {
    model.features[k].lambda = 3.0;
    CrfModel::Histogram& h = model.features[k].likelihood;
    h.edges = {-1.0, 0.0, 1.0};
    const double tiny = 1e-30;
    h.log_prob[0] = {std::log(1.0 - tiny), std::log(tiny)};
    h.log_prob[1] = {std::log(tiny), std::log(1.0 - tiny)};
  }
  EXPECT_TRUE(model.Check().ok()) << model.Check().error().message;
  return model;
}

TEST(CrfFilter, NoUnderflowOverLongChainWithExtremeObservations) {
  const CrfModel model = ExtremeModel();
  constexpr int kSteps = 100000;
  std::vector<Observation> zs(kSteps);
  const double inf = std::numeric_limits<double>::infinity();
  const double extremes[] = {-1e300, 1e300, -inf, inf, 0.5, -0.5,
                             std::numeric_limits<double>::quiet_NaN()};
  for (int t = 0; t < kSteps; ++t) {
    // Long runs of one state's evidence, then abrupt switches.
    zs[t].floor_spread = extremes[(t / 1000) % 7];
    zs[t].flow_spread = extremes[(t / 777) % 7];
    zs[t].valid = t % 13 != 0;
  }
  CrfFilter filter(model);
  for (int t = 0; t < kSteps; ++t) {
    const double p = filter.Step(zs[t]);
    ASSERT_TRUE(std::isfinite(p)) << "t " << t;
    ASSERT_GE(p, 0.0);
    ASSERT_LE(p, 1.0);
  }
  EXPECT_EQ(filter.steps(), kSteps);
  EXPECT_TRUE(std::isfinite(filter.log_partition()));
  const std::vector<double> smooth = SmoothMarginals(model, zs);
  ASSERT_EQ(smooth.size(), zs.size());
  for (double p : smooth) {
    ASSERT_TRUE(std::isfinite(p));
    ASSERT_GE(p, 0.0);
    ASSERT_LE(p, 1.0);
  }
  std::vector<int> labels(kSteps, 1);
  const double ll = SequenceLogLikelihood(model, zs, labels);
  EXPECT_TRUE(std::isfinite(ll));
  EXPECT_LT(ll, 0.0);
  // The evidence of the first block (z1 = -1e300: non-frontier) wins.
  EXPECT_LT(smooth[500], 1e-6);
}

TEST(CrfFilter, ProbabilityBeforeFirstStepIsThePrior) {
  CrfModel model = DefaultUntrainedModel();
  model.prior = {0.7, 0.3};
  CrfFilter filter(model);
  EXPECT_EQ(filter.steps(), 0);
  EXPECT_NEAR(filter.probability(), 0.3, 1e-15);
  EXPECT_EQ(filter.log_partition(), 0.0);
}

TEST(CrfFilter, StepMatchesFilterMarginals) {
  std::mt19937 rng(17);
  const CrfModel model = RandomModel(&rng);
  const std::vector<Observation> zs = RandomObservations(&rng, 50);
  const std::vector<double> batch = FilterMarginals(model, zs);
  CrfFilter filter(model);
  for (size_t t = 0; t < zs.size(); ++t) {
    EXPECT_EQ(filter.Step(zs[t]), batch[t]);
    EXPECT_EQ(filter.probability(), batch[t]);
    EXPECT_EQ(filter.steps(), static_cast<int>(t) + 1);
  }
}

TEST(CrfMarginals, EmptySequenceGivesEmptyResult) {
  const CrfModel model = DefaultUntrainedModel();
  EXPECT_TRUE(FilterMarginals(model, {}).empty());
  EXPECT_TRUE(SmoothMarginals(model, {}).empty());
}

TEST(CrfMarginals, OneFrameTrackIsPriorTimesMeasurement) {
  CrfModel model = ExtremeModel();
  model.features[0].likelihood.log_prob[0] = {std::log(0.2), std::log(0.8)};
  model.features[0].likelihood.log_prob[1] = {std::log(0.6), std::log(0.4)};
  model.features[0].lambda = 2.0;
  model.features[1].lambda = 0.0;
  model.prior = {0.25, 0.75};
  Observation z;
  z.valid = true;
  z.floor_spread = -0.5;  // bin 0
  z.flow_spread = 0.5;    // lambda 0: ignored
  const double nf = 0.25 * 0.2 * 0.2;
  const double fr = 0.75 * 0.6 * 0.6;
  const double expected = fr / (fr + nf);
  EXPECT_NEAR(FilterMarginals(model, {z})[0], expected, 1e-15);
  EXPECT_NEAR(SmoothMarginals(model, {z})[0], expected, 1e-15);
  EXPECT_NEAR(SequenceLogLikelihood(model, {z}, {1}), std::log(expected), 1e-15);
}

TEST(CrfMarginals, AllInvalidObservationsPropagateThePrior) {
  CrfModel model = DefaultUntrainedModel();
  model.features[0] = ExtremeModel().features[0];  // would be decisive if used
  model.prior = {0.9, 0.1};
  model.transition << 0.8, 0.2, 0.3, 0.7;
  std::vector<Observation> zs(30);
  for (Observation& z : zs) {
    z.valid = false;
    z.floor_spread = 0.9;
  }
  // With lambda_p = 1 (normalised rows) the backward messages are all 1, so
  // smoothing equals filtering equals prior * T^t.
  const std::vector<double> filtered = FilterMarginals(model, zs);
  const std::vector<double> smoothed = SmoothMarginals(model, zs);
  Eigen::RowVector2d p(0.9, 0.1);
  for (size_t t = 0; t < zs.size(); ++t) {
    if (t > 0) p = p * model.transition;
    EXPECT_NEAR(filtered[t], p(1), 1e-14) << t;
    EXPECT_NEAR(smoothed[t], p(1), 1e-14) << t;
  }
  // Stationary distribution of T: p1 = 0.2 / (0.2 + 0.3).
  EXPECT_NEAR(filtered.back(), 0.4, 1e-6);
}

TEST(CrfMarginals, ConstantObservationsConverge) {
  std::mt19937 rng(19);
  const CrfModel model = RandomModel(&rng);
  Observation z;
  z.valid = true;
  z.floor_spread = 0.3;
  z.flow_spread = -0.2;
  const std::vector<Observation> zs(2000, z);
  const std::vector<double> filtered = FilterMarginals(model, zs);
  const std::vector<double> smoothed = SmoothMarginals(model, zs);
  // The filter reaches a fixed point; in the middle of a long constant
  // chain smoothing is stationary too.
  EXPECT_NEAR(filtered[1999], filtered[1998], 1e-12);
  EXPECT_NEAR(smoothed[1000], smoothed[1001], 1e-12);
  // Short constant chains still match brute force.
  const std::vector<Observation> short_zs(8, z);
  const std::vector<double> brute = BruteSmooth(model, short_zs);
  const std::vector<double> got = SmoothMarginals(model, short_zs);
  for (int t = 0; t < 8; ++t) EXPECT_NEAR(got[t], brute[t], kTol);
}

TEST(CrfMeasurement, InvalidAndNanGiveNoEvidence) {
  const CrfModel model = ExtremeModel();
  Observation z;
  z.valid = false;
  z.floor_spread = 0.5;
  z.flow_spread = 0.5;
  EXPECT_EQ(MeasurementLogPotential(model, z, 0)[0], 0.0);
  EXPECT_EQ(MeasurementLogPotential(model, z, 0)[1], 0.0);
  z.valid = true;
  z.floor_spread = std::numeric_limits<double>::quiet_NaN();
  const std::array<double, 2> m = MeasurementLogPotential(model, z, 0);
  EXPECT_DOUBLE_EQ(m[0], 3.0 * std::log(1e-30));
  EXPECT_DOUBLE_EQ(m[1], 3.0 * std::log(1.0 - 1e-30));
}

TEST(CrfMeasurement, FeaturesReadTheirCueByName) {
  // One feature on floor_beyond, nothing else: z1/z2 are ignored, and the
  // resolved-index overload gives the same as the by-name one.
  CrfModel model = ExtremeModel();
  model.features.resize(1);
  model.features[0].name = "floor_beyond";
  model.features[0].lambda = 0.5;
  model.features[0].likelihood.edges = {0.0, 0.5, 1.0};
  model.features[0].likelihood.log_prob[0] = {std::log(1.6), std::log(0.4)};
  model.features[0].likelihood.log_prob[1] = {std::log(0.4), std::log(1.6)};
  ASSERT_TRUE(model.Check().ok()) << model.Check().error().message;
  const std::vector<int> index = model.CueIndices();
  ASSERT_EQ(index.size(), 1u);
  EXPECT_EQ(std::string(ObservationCues()[index[0]].name), "floor_beyond");
  Observation z;
  z.valid = true;
  z.floor_spread = -0.5;
  z.flow_spread = -0.5;
  z.floor_beyond = 0.75;
  const std::array<double, 2> m = MeasurementLogPotential(model, z, 0);
  EXPECT_DOUBLE_EQ(m[0], 0.5 * std::log(0.4));
  EXPECT_DOUBLE_EQ(m[1], 0.5 * std::log(1.6));
  EXPECT_EQ(MeasurementLogPotential(model, index, CueValues(z), 0), m);
  z.floor_beyond = std::numeric_limits<double>::quiet_NaN();  // not measured
  EXPECT_EQ(MeasurementLogPotential(model, z, 0), (std::array<double, 2>{0.0, 0.0}));
}

TEST(CrfMeasurement, LambdaStepsWeighEachStepByItsSegment) {
  // lambda_steps [2, 5]: steps 0-1 weigh 2, steps 2-4 weigh 0.25, steps 5 on
  // weigh 0.5 (the feature's lambda).
  CrfModel model = ExtremeModel();
  model.features.resize(1);
  model.features[0].name = "floor_beyond";
  model.features[0].lambda = 0.5;
  model.features[0].early_lambdas = {2.0, 0.25};
  model.features[0].likelihood.edges = {0.0, 0.5, 1.0};
  model.features[0].likelihood.log_prob[0] = {std::log(1.6), std::log(0.4)};
  model.features[0].likelihood.log_prob[1] = {std::log(0.4), std::log(1.6)};
  model.lambda_steps = {2, 5};
  ASSERT_TRUE(model.Check().ok()) << model.Check().error().message;
  EXPECT_EQ(model.SegmentOfStep(0), 0u);
  EXPECT_EQ(model.SegmentOfStep(1), 0u);
  EXPECT_EQ(model.SegmentOfStep(2), 1u);
  EXPECT_EQ(model.SegmentOfStep(4), 1u);
  EXPECT_EQ(model.SegmentOfStep(5), 2u);
  EXPECT_EQ(model.SegmentOfStep(1000000), 2u);
  Observation z;
  z.floor_beyond = 0.75;
  const double expected[7] = {2.0, 2.0, 0.25, 0.25, 0.25, 0.5, 0.5};
  for (int t = 0; t < 7; ++t) {
    const std::array<double, 2> m = MeasurementLogPotential(model, z, t);
    EXPECT_DOUBLE_EQ(m[0], expected[t] * std::log(0.4)) << "step " << t;
    EXPECT_DOUBLE_EQ(m[1], expected[t] * std::log(1.6)) << "step " << t;
  }
  // The filter counts its steps: with lambda_p 0 the steps are independent,
  // so its posterior log-odds at step t are step t's weight times the log
  // density ratio.
  model.lambda_transition = 0.0;
  model.prior = {0.5, 0.5};
  CrfFilter filter(model);
  for (int t = 0; t < 7; ++t) {
    const double p = filter.Step(z);
    const double log_odds = expected[t] * std::log(1.6 / 0.4);
    EXPECT_NEAR(p, 1.0 / (1.0 + std::exp(-log_odds)), 1e-15) << "step " << t;
  }
  // Switching the feature off zeroes every segment.
  model.features[0].SwitchOff();
  for (int t = 0; t < 7; ++t) {
    EXPECT_EQ(MeasurementLogPotential(model, z, t), (std::array<double, 2>{0.0, 0.0}));
  }
}

TEST(CrfHistogram, EndBinsAreOpenAndBinsHalfOpen) {
  CrfModel::Histogram h;
  h.edges = {-1.0, 0.0, 1.0, 2.0};
  EXPECT_EQ(h.bins(), 3);
  EXPECT_EQ(h.Bin(-1e300), 0);
  EXPECT_EQ(h.Bin(-std::numeric_limits<double>::infinity()), 0);
  EXPECT_EQ(h.Bin(-0.5), 0);
  EXPECT_EQ(h.Bin(0.0), 1);  // [0, 1)
  EXPECT_EQ(h.Bin(0.999), 1);
  EXPECT_EQ(h.Bin(1.0), 2);
  EXPECT_EQ(h.Bin(2.0), 2);
  EXPECT_EQ(h.Bin(1e300), 2);
  CrfModel::Histogram one;
  one.edges = {0.0, 1.0};
  EXPECT_EQ(one.Bin(-5.0), 0);
  EXPECT_EQ(one.Bin(5.0), 0);
}

}  // namespace
}  // namespace monofrontier::detector
