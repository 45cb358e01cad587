// Replicates by precision (analysis/replicates.hpp): when a point has run enough seeds, and how
// many more it asks for. The expected half-widths are worked by hand from t(0.975, 1) = 12.7062
// and t(0.975, 3) = 3.18245 (any table of Student's t).
#include "analysis/replicates.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "standard_normal.hpp"

namespace {

using analysis::ReplicateOutcome;
using analysis::review_replicates;

// Two rates 1% apart: s = 0.01 / sqrt(2), the mean 1.005.
TEST(Replicates, TwoRatesGiveTheStudentHalfWidth) {
  const std::vector<double> rates = {1.0, 1.01};
  const auto review = review_replicates(rates, 2, {0.05, 2, 10});
  ASSERT_TRUE(review.relative_half_width);
  const double deviation = 0.01 / std::sqrt(2.0);
  EXPECT_NEAR(*review.relative_half_width, 12.7062 * deviation / std::sqrt(2.0) / 1.005, 1e-5);
  EXPECT_DOUBLE_EQ(*review.mean_kg_s, 1.005);
  EXPECT_EQ(review.outcome, ReplicateOutcome::more);
  // Stein's estimate: (12.7062 * 0.00707 / 1.005 / 0.05)^2 = 3.2, so 4 rates in all: 2 more.
  EXPECT_EQ(review.more_runs, 2);
}

TEST(Replicates, NarrowEnoughAfterTheMinimumIsReached) {
  const std::vector<double> rates = {1.0, 1.01, 1.0, 1.01};
  const auto review = review_replicates(rates, 4, {0.05, 3, 10});
  // 3.18245 * 0.005774 / 2 / 1.005 = 0.914%.
  ASSERT_TRUE(review.relative_half_width);
  EXPECT_NEAR(*review.relative_half_width, 3.18245 * 0.0057735 / 2 / 1.005, 1e-5);
  EXPECT_EQ(review.outcome, ReplicateOutcome::reached);
  EXPECT_EQ(review.more_runs, 0);
}

// Equal rates have a zero-width interval, but a point still runs its minimum.
TEST(Replicates, TheMinimumRunsWhateverTheInterval) {
  const std::vector<double> rates = {1.0, 1.0};
  const auto early = review_replicates(rates, 2, {0.05, 3, 10});
  EXPECT_EQ(early.outcome, ReplicateOutcome::more);
  EXPECT_EQ(early.more_runs, 1);
  EXPECT_EQ(review_replicates(rates, 3, {0.05, 3, 10}).outcome, ReplicateOutcome::reached);
}

TEST(Replicates, TheMaximumEndsAPointShortOfItsTarget) {
  const std::vector<double> rates = {1.0, 1.2, 0.9, 1.1};
  const auto review = review_replicates(rates, 4, {0.01, 2, 4});
  EXPECT_EQ(review.outcome, ReplicateOutcome::max_reached);
  ASSERT_TRUE(review.relative_half_width);
  EXPECT_GT(*review.relative_half_width, 0.01);
}

// A point whose minimum of seeds all ended without a rate is done: it does not flow. One rate
// among them keeps it going.
TEST(Replicates, AMinimumWithoutARateEndsThePoint) {
  EXPECT_EQ(review_replicates({}, 3, {0.05, 3, 24}).outcome, ReplicateOutcome::no_rate);
  EXPECT_EQ(review_replicates({}, 2, {0.05, 3, 24}).outcome, ReplicateOutcome::more);
  const std::vector<double> one = {1.0};
  EXPECT_EQ(review_replicates(one, 3, {0.05, 3, 24}).outcome, ReplicateOutcome::more);
}

// A wide interval asks for at most as many seeds as have ended (doubling), and never past max.
TEST(Replicates, MoreSeedsAtMostDoubleAndStopAtTheMaximum) {
  const std::vector<double> rates = {1.0, 1.5, 0.7};
  EXPECT_EQ(review_replicates(rates, 3, {0.01, 3, 100}).more_runs, 3);
  EXPECT_EQ(review_replicates(rates, 3, {0.01, 3, 5}).more_runs, 2);
}

// A jammed run spends a seed without giving a rate: with fewer than two rates there is no interval
// and the point asks for one more seed at a time.
TEST(Replicates, RunsWithoutARateCountAsSeedsSpent) {
  const std::vector<double> one = {1.0};
  const auto review = review_replicates(one, 3, {0.05, 3, 6});
  EXPECT_FALSE(review.relative_half_width);
  EXPECT_EQ(review.outcome, ReplicateOutcome::more);
  EXPECT_EQ(review.more_runs, 1);
  EXPECT_EQ(review_replicates(one, 6, {0.05, 3, 6}).outcome, ReplicateOutcome::max_reached);
  EXPECT_EQ(review_replicates({}, 2, {0.05, 3, 6}).more_runs, 1);
}

// The rule's purpose, simulated: normal rates with a 6% coefficient of variation (the study's
// wet-bed scatter) reach a 2% target, and the interval of the reached points covers the true mean
// nearly as often as a 95% interval should. A rule that stops when the interval is narrow is exact
// only as the target shrinks (Chow and Robbins 1965): a point whose first seeds happen to agree
// stops early with too narrow an interval, so the coverage falls short of 95% by a few points
// (docs/sweeps.md measures 90-95% over scatter and minimum seeds). 2000 points measure it to
// +-0.5% (one binomial SD).
TEST(Replicates, ReachedIntervalsCoverTheTrueMean) {
  std::mt19937_64 random(20261218);
  const analysis::ReplicateTarget target{0.02, 3, 200};
  constexpr int kPoints = 2000;
  int covered = 0;
  int reached = 0;
  double seeds = 0;
  for (int point = 0; point < kPoints; ++point) {
    std::vector<double> rates;
    for (;;) {
      const auto review = review_replicates(rates, static_cast<int>(rates.size()), target);
      if (review.outcome != ReplicateOutcome::more) {
        if (review.outcome == ReplicateOutcome::reached) {
          ++reached;
          const double half = *review.relative_half_width * *review.mean_kg_s;
          covered += std::abs(*review.mean_kg_s - 1.0) <= half;
        }
        break;
      }
      for (int k = 0; k < review.more_runs; ++k)
        rates.push_back(1.0 + 0.06 * test_noise::standard_normal(random));
    }
    seeds += static_cast<double>(rates.size());
  }
  EXPECT_EQ(reached, kPoints);
  const double coverage = static_cast<double>(covered) / reached;
  // An oracle that knew the scatter would run n = (1.96 * 6 / 2)^2 = 35 seeds. The rule may
  // overshoot (a batch at most doubles a point) but should not need half as many again.
  EXPECT_GT(seeds / kPoints, 0.8 * 35);
  EXPECT_LT(seeds / kPoints, 1.5 * 35);
  // Short of the nominal 95% by at most 5 points, and not above it.
  EXPECT_GT(coverage, 0.90);
  EXPECT_LT(coverage, 0.96);
}

}  // namespace
