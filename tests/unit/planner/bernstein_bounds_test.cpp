// Certified Bernstein extrema against dense sampling with local refinement.

#include "planner/trajectory/bernstein_bounds.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "bernstein_reference.hpp"

namespace fleet::planner {
namespace {

using testing::DenseMinimum1d;
using testing::ExplicitScalar;
using testing::RandomCurve;

// The reference maximum r is attained, so r ≤ M*. A correct bracket [lower, upper] ∋ M* with
// upper − lower ≤ tol therefore satisfies upper ≥ r and lower ≥ r − tol, however good r is;
// kRounding covers the explicit sum's rounding at these coefficient sizes.
constexpr double kRounding = 1e-11;
// Samples before golden-section refinement of every sampled local extremum: a polynomial of
// degree ≤ 26 has at most 25 extrema, far apart compared with 1/20000.
constexpr int kSamples = 20000;

// Reference maximum of f: {value, argument}.
std::pair<double, double> ReferenceMaximum(const BernsteinPolynomial& f) {
  const testing::ExplicitPolynomial e(f);
  const auto [negative_max, argmax] = DenseMinimum1d([&](double s) { return -e(s); }, kSamples);
  return {-negative_max, argmax};
}

void ExpectValidMaximum(const BernsteinPolynomial& f, double reference,
                        const BernsteinExtremum& result, double tolerance,
                        const std::string& context) {
  EXPECT_TRUE(result.converged) << context;
  EXPECT_LE(result.upper - result.lower, tolerance) << context;
  EXPECT_GE(result.upper, reference - kRounding) << context;
  EXPECT_GE(result.lower, reference - tolerance - kRounding) << context;
  // The reference found the maximum to well within the tolerance (a check on the test itself).
  EXPECT_LE(result.lower, reference + kRounding) << context;
  // lower is attained at s.
  EXPECT_NEAR(ExplicitScalar(f, result.s), result.lower, kRounding) << context;
}

TEST(BernsteinBoundsTest, MaxOfRandomPolynomialsMatchesDenseSampling) {
  std::mt19937 rng(31);
  for (int degree : {0, 1, 2, 3, 4, 7, 14, 26}) {
    for (int trial = 0; trial < 4; ++trial) {
      const BernsteinPolynomial f = RandomCurve(rng, 1, degree, 5.0);
      const double reference = ReferenceMaximum(f).first;
      for (double tolerance : {1e-3, 1e-6, 1e-9}) {
        const BernsteinExtremum result = MaxBernstein(f, tolerance);
        ExpectValidMaximum(f, reference, result, tolerance,
                           "degree " + std::to_string(degree) + " trial " + std::to_string(trial) +
                               " tol " + std::to_string(tolerance));
      }
    }
  }
}

TEST(BernsteinBoundsTest, MinOfRandomPolynomialsMatchesDenseSampling) {
  std::mt19937 rng(32);
  for (int degree : {0, 1, 5, 14, 26}) {
    for (int trial = 0; trial < 4; ++trial) {
      const BernsteinPolynomial f = RandomCurve(rng, 1, degree, 5.0);
      constexpr double kTolerance = 1e-6;
      const BernsteinExtremum result = MinBernstein(f, kTolerance);
      const testing::ExplicitPolynomial e(f);
      const auto [reference, argmin] = DenseMinimum1d([&](double s) { return e(s); }, kSamples);
      EXPECT_TRUE(result.converged);
      EXPECT_LE(result.upper - result.lower, kTolerance);
      EXPECT_LE(result.lower, reference + kRounding) << degree << " argmin " << argmin;
      EXPECT_LE(result.upper, reference + kTolerance + kRounding);
      EXPECT_NEAR(ExplicitScalar(f, result.s), result.upper, kRounding);
    }
  }
}

TEST(BernsteinBoundsTest, RangeBracketsBothExtrema) {
  BernsteinPolynomial f(1, 6);
  f << 0.0, 3.0, -2.0, 4.0, -1.0, 0.5;
  const BernsteinRangeResult range = BernsteinRange(f, 1e-8);
  double lo = 1e300, hi = -1e300;
  for (int i = 0; i <= 100000; ++i) {
    const double v = ExplicitScalar(f, i / 100000.0);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_LE(range.minimum.lower, lo + kRounding);
  EXPECT_GE(range.minimum.upper, range.minimum.lower);
  EXPECT_LE(range.minimum.upper, lo + 1e-8 + kRounding);
  EXPECT_GE(range.maximum.upper, hi - kRounding);
  EXPECT_GE(range.maximum.lower, hi - 1e-8 - kRounding);
}

TEST(BernsteinBoundsTest, ConstantAndLinearPolynomialsAreExactAtTheRoot) {
  BernsteinPolynomial constant = BernsteinPolynomial::Constant(1, 9, 2.5);
  const BernsteinExtremum c = MaxBernstein(constant, 1e-12);
  EXPECT_EQ(c.lower, 2.5);
  EXPECT_NEAR(c.upper, 2.5, 1e-12);
  EXPECT_EQ(c.expansions, 0);

  BernsteinPolynomial line(1, 2);
  line << -1.0, 3.0;
  const BernsteinExtremum l = MaxBernstein(line, 1e-12);
  EXPECT_EQ(l.lower, 3.0);
  EXPECT_EQ(l.s, 1.0);
  EXPECT_EQ(l.expansions, 0);
  const BernsteinExtremum m = MinBernstein(line, 1e-12);
  EXPECT_EQ(m.upper, -1.0);
  EXPECT_EQ(m.s, 0.0);
}

TEST(BernsteinBoundsTest, TwoEqualInteriorMaxima) {
  // f(s) = −(s − 1/4)² (s − 3/4)² has two maxima of exactly 0, at 1/4 and 3/4: quartic
  // Bernstein coefficients of −(s² − s + 3/16)² computed from the power form
  // −(9/256 − (3/8) s + (11/8) s² − 2 s³ + s⁴).
  BernsteinPolynomial f(1, 5);
  const double a0 = -9.0 / 256, a1 = 3.0 / 8, a2 = -11.0 / 8, a3 = 2.0, a4 = -1.0;
  // Power → Bernstein: b_k = Σ_{j ≤ k} C(k,j)/C(4,j) a_j.
  const double a[5] = {a0, a1, a2, a3, a4};
  for (int k = 0; k <= 4; ++k) {
    double b = 0.0;
    for (int j = 0; j <= k; ++j) b += testing::ReferenceBinomial(k, j) / testing::ReferenceBinomial(4, j) * a[j];
    f(0, k) = b;
  }
  ASSERT_NEAR(ExplicitScalar(f, 0.25), 0.0, 1e-15);
  constexpr double kTolerance = 1e-9;
  const BernsteinExtremum result = MaxBernstein(f, kTolerance);
  EXPECT_TRUE(result.converged);
  EXPECT_GE(result.upper, 0.0);
  EXPECT_LE(result.upper, kTolerance + 1e-15);
  EXPECT_GE(result.lower, -kTolerance);
  EXPECT_TRUE(std::abs(result.s - 0.25) < 1e-3 || std::abs(result.s - 0.75) < 1e-3) << result.s;
}

TEST(BernsteinBoundsTest, BudgetExhaustedStillBrackets) {
  std::mt19937 rng(33);
  const BernsteinPolynomial f = RandomCurve(rng, 1, 26, 5.0);
  BernsteinBounder bounder(/*max_expansions=*/2);
  const BernsteinExtremum result = bounder.Max(f, 1e-14);
  const double reference = ReferenceMaximum(f).first;
  EXPECT_LE(result.expansions, 2);
  EXPECT_GE(result.upper, reference - kRounding);
  EXPECT_LE(result.lower, reference + kRounding);
  if (!result.converged) {
    EXPECT_GT(result.upper - result.lower, 1e-14);
  }
}

TEST(BernsteinBoundsTest, ReusedWorkspaceGivesIdenticalResults) {
  std::mt19937 rng(34);
  BernsteinBounder bounder;
  const BernsteinPolynomial big = RandomCurve(rng, 1, 26, 5.0);
  const BernsteinPolynomial small = RandomCurve(rng, 1, 4, 5.0);
  const BernsteinExtremum first = bounder.Max(small, 1e-9);
  bounder.Max(big, 1e-9);
  const BernsteinExtremum again = bounder.Max(small, 1e-9);
  EXPECT_EQ(first.upper, again.upper);
  EXPECT_EQ(first.lower, again.lower);
  EXPECT_EQ(first.s, again.s);
}

TEST(BernsteinBoundsTest, EmptyInputIsNotConverged) {
  const BernsteinExtremum result = MaxBernstein(BernsteinPolynomial(1, 0), 1e-6);
  EXPECT_FALSE(result.converged);
  EXPECT_TRUE(std::isinf(result.upper));
}

}  // namespace
}  // namespace fleet::planner
