// Bernstein / Bézier algebra against the explicit Bernstein sum and pointwise arithmetic.

#include "planner/trajectory/bezier.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "bernstein_reference.hpp"

namespace fleet::planner {
namespace {

using testing::ExplicitBernstein;
using testing::ExplicitScalar;
using testing::RandomCurve;

// Coefficients are O(10); de Casteljau and the explicit sum agree to a few hundred ulps of that
// scale for the degrees used (≤ 30). The explicit sum itself loses accuracy at high degree
// (binomials ~1e8 times tiny powers), hence the scale-relative bound.
constexpr double kAgreement = 1e-11;
constexpr int kSamples = 257;

double SampleS(int i) { return static_cast<double>(i) / (kSamples - 1); }

TEST(BezierTest, BinomialTableIsExact) {
  for (int n = 0; n <= 56; ++n) {
    for (int k = 0; k <= n; ++k) {
      ASSERT_EQ(Binomial(n, k), testing::ReferenceBinomial(n, k)) << "C(" << n << "," << k << ")";
    }
  }
  EXPECT_EQ(Binomial(5, -1), 0.0);
  EXPECT_EQ(Binomial(5, 6), 0.0);
  EXPECT_NEAR(Binomial(70, 35) / testing::ReferenceBinomial(70, 35), 1.0, 1e-14);
}

TEST(BezierTest, DeCasteljauMatchesExplicitBernsteinSum) {
  std::mt19937 rng(11);
  for (int degree = 0; degree <= 30; ++degree) {
    const Eigen::MatrixXd curve = RandomCurve(rng, 3, degree, 10.0);
    for (int i = 0; i < kSamples; ++i) {
      const double s = SampleS(i);
      const Eigen::Vector3d fast = EvaluateBezier(curve, s);
      const Eigen::Vector3d slow = ExplicitBernstein(curve, s);
      ASSERT_LT((fast - slow).norm(), kAgreement * 10.0) << "degree " << degree << " s " << s;
    }
  }
  // Fixed-size and row inputs and the end points.
  Eigen::Matrix<double, 1, 4> row(1.0, -2.0, 3.0, 5.0);
  EXPECT_DOUBLE_EQ(EvaluateBezier(row, 0.0)(0), 1.0);
  EXPECT_DOUBLE_EQ(EvaluateBezier(row, 1.0)(0), 5.0);
  EXPECT_NEAR(EvaluateBezier(row, 0.3)(0), ExplicitScalar(row, 0.3), 1e-14);
}

TEST(BezierTest, DerivativeMatchesCentralDifference) {
  std::mt19937 rng(12);
  constexpr double kStep = 1e-5;
  // Central difference error h² |p'''| / 6 with |p'''| ≲ 1e4 for these curves, plus rounding.
  constexpr double kFdTolerance = 1e-5;
  for (int degree = 1; degree <= 15; ++degree) {
    const Eigen::MatrixXd curve = RandomCurve(rng, 3, degree, 1.0);
    const Eigen::MatrixXd hodograph = DerivativeBezier(curve);
    ASSERT_EQ(hodograph.cols(), degree);
    for (double s : {0.1, 0.37, 0.5, 0.81, 0.9}) {
      const Eigen::Vector3d fd =
          (ExplicitBernstein(curve, s + kStep) - ExplicitBernstein(curve, s - kStep)) / (2 * kStep);
      EXPECT_LT((EvaluateBezier(hodograph, s) - fd).norm(), kFdTolerance) << degree;
    }
  }
}

TEST(BezierTest, ElevationPreservesValues) {
  std::mt19937 rng(13);
  for (int degree = 0; degree <= 12; ++degree) {
    const Eigen::MatrixXd curve = RandomCurve(rng, 3, degree, 10.0);
    for (int r : {0, 1, 2, 5, 10}) {
      const Eigen::MatrixXd elevated = ElevateBezier(curve, r);
      ASSERT_EQ(elevated.cols(), degree + r + 1);
      for (int i = 0; i < kSamples; ++i) {
        const double s = SampleS(i);
        ASSERT_LT((ExplicitBernstein(elevated, s) - ExplicitBernstein(curve, s)).norm(), kAgreement * 10)
            << degree << "+" << r;
      }
    }
  }
}

TEST(BezierTest, ScalarProductMatchesPointwiseProduct) {
  std::mt19937 rng(14);
  for (int m = 0; m <= 8; ++m) {
    for (int n = 0; n <= 14; n += 2) {
      const BernsteinPolynomial f = RandomCurve(rng, 1, m, 3.0);
      const BernsteinPolynomial g = RandomCurve(rng, 1, n, 3.0);
      const BernsteinPolynomial h = MultiplyBezier(f, g);
      ASSERT_EQ(h.cols(), m + n + 1);
      for (int i = 0; i < kSamples; ++i) {
        const double s = SampleS(i);
        ASSERT_NEAR(ExplicitScalar(h, s), ExplicitScalar(f, s) * ExplicitScalar(g, s), kAgreement * 10);
      }
    }
  }
}

TEST(BezierTest, ScalarTimesCurveMatchesPointwiseProduct) {
  std::mt19937 rng(15);
  const BernsteinPolynomial f = RandomCurve(rng, 1, 4, 2.0);
  const Eigen::MatrixXd c = RandomCurve(rng, 3, 9, 5.0);
  const Eigen::MatrixXd h = MultiplyBezier(f, c);
  ASSERT_EQ(h.cols(), 14);
  for (int i = 0; i < kSamples; ++i) {
    const double s = SampleS(i);
    EXPECT_LT((ExplicitBernstein(h, s) - ExplicitScalar(f, s) * ExplicitBernstein(c, s)).norm(), kAgreement * 10);
  }
}

TEST(BezierTest, DotProductMatchesPointwiseDot) {
  std::mt19937 rng(16);
  const Eigen::MatrixXd p = RandomCurve(rng, 3, 5, 10.0);
  const Eigen::MatrixXd hodograph = DerivativeBezier(p);
  const BernsteinPolynomial speed_squared = DotBezier(hodograph, hodograph);  // |p'|², degree 8
  ASSERT_EQ(speed_squared.cols(), 9);
  const Eigen::MatrixXd q = RandomCurve(rng, 3, 7, 10.0);
  const BernsteinPolynomial pq = DotBezier(p, q);
  ASSERT_EQ(pq.cols(), 13);
  for (int i = 0; i < kSamples; ++i) {
    const double s = SampleS(i);
    const Eigen::VectorXd d = ExplicitBernstein(hodograph, s);
    EXPECT_NEAR(ExplicitScalar(speed_squared, s), d.squaredNorm(), 1e-9 * (1.0 + d.squaredNorm()));
    EXPECT_NEAR(ExplicitScalar(pq, s), ExplicitBernstein(p, s).dot(ExplicitBernstein(q, s)), 1e-9);
  }
}

TEST(BezierTest, AddAndSubtractElevateToTheCommonDegree) {
  std::mt19937 rng(17);
  const Eigen::MatrixXd a = RandomCurve(rng, 3, 15, 10.0);
  const Eigen::MatrixXd b = RandomCurve(rng, 3, 5, 10.0);
  const Eigen::MatrixXd sum = AddBezier(a, b);
  const Eigen::MatrixXd difference = SubtractBezier(b, a);
  ASSERT_EQ(sum.cols(), 16);
  ASSERT_EQ(difference.cols(), 16);
  for (int i = 0; i < kSamples; ++i) {
    const double s = SampleS(i);
    EXPECT_LT((ExplicitBernstein(sum, s) - ExplicitBernstein(a, s) - ExplicitBernstein(b, s)).norm(), kAgreement * 10);
    EXPECT_LT((ExplicitBernstein(difference, s) - ExplicitBernstein(b, s) + ExplicitBernstein(a, s)).norm(),
              kAgreement * 10);
  }
}

// A monotone cubic mapping [0, 1] onto [0, 1], like a timing law's ζ(τ).
BernsteinPolynomial MonotoneCubic() {
  BernsteinPolynomial zeta(1, 4);
  zeta << 0.0, 0.15, 0.8, 1.0;
  return zeta;
}

TEST(BezierTest, CompositionMatchesEvaluationAtZeta) {
  std::mt19937 rng(18);
  const Eigen::MatrixXd quintic = RandomCurve(rng, 3, 5, 20.0);
  const BernsteinPolynomial zeta = MonotoneCubic();
  const Eigen::MatrixXd composed = ComposeBezier(quintic, zeta);
  ASSERT_EQ(composed.cols(), 16);  // degree 15 (Eq. 12)
  for (int i = 0; i <= 2000; ++i) {
    const double tau = i / 2000.0;
    const double z = ExplicitScalar(zeta, tau);
    ASSERT_LT((ExplicitBernstein(composed, tau) - ExplicitBernstein(quintic, z)).norm(), 1e-10) << tau;
  }
  // Same end points: a composition with ζ(0) = 0, ζ(1) = 1 keeps them exactly up to rounding.
  EXPECT_LT((composed.col(0) - quintic.col(0)).norm(), 1e-13);
  EXPECT_LT((composed.col(15) - quintic.col(5)).norm(), 1e-12);
}

TEST(BezierTest, CompositionIsAnIdentityForAnyInnerPolynomial) {
  std::mt19937 rng(19);
  for (int n = 0; n <= 6; ++n) {
    for (int m = 0; m <= 4; ++m) {
      const Eigen::MatrixXd outer = RandomCurve(rng, 2, n, 2.0);
      const BernsteinPolynomial inner = RandomCurve(rng, 1, m, 1.5);  // leaves [0, 1]
      const Eigen::MatrixXd composed = ComposeBezier(outer, inner);
      ASSERT_EQ(composed.cols(), n * m + 1);
      for (int i = 0; i < kSamples; ++i) {
        const double tau = SampleS(i);
        const double z = ExplicitScalar(inner, tau);
        ASSERT_LT((ExplicitBernstein(composed, tau) - ExplicitBernstein(outer, z)).norm(), 1e-9)
            << "n " << n << " m " << m;
      }
    }
  }
}

TEST(BezierTest, SubdivisionHalvesReproduceTheCurve) {
  std::mt19937 rng(20);
  for (int degree : {0, 1, 2, 5, 15, 26}) {
    const Eigen::MatrixXd curve = RandomCurve(rng, 3, degree, 10.0);
    for (double split : {0.0, 0.25, 0.5, 0.77, 1.0}) {
      const auto [left, right] = SubdivideBezier(curve, split);
      ASSERT_EQ(left.cols(), degree + 1);
      for (int i = 0; i < kSamples; ++i) {
        const double u = SampleS(i);
        ASSERT_LT((ExplicitBernstein(left, u) - ExplicitBernstein(curve, split * u)).norm(), kAgreement * 10);
        ASSERT_LT((ExplicitBernstein(right, u) - ExplicitBernstein(curve, split + (1 - split) * u)).norm(),
                  kAgreement * 10);
      }
    }
  }
}

TEST(BezierTest, IntegralIsAnAntiderivative) {
  std::mt19937 rng(21);
  for (int degree = 0; degree <= 10; ++degree) {
    const Eigen::MatrixXd c = RandomCurve(rng, 3, degree, 5.0);
    const Eigen::MatrixXd integral = IntegrateBezier(c);
    ASSERT_EQ(integral.cols(), degree + 2);
    EXPECT_EQ(integral.col(0).norm(), 0.0);
    EXPECT_LT((DerivativeBezier(integral) - c).norm(), 1e-12);
    // F(s) against composite Simpson quadrature of c on [0, s].
    for (double s : {0.3, 1.0}) {
      constexpr int kIntervals = 4000;  // Simpson error h⁴ |c⁗|/180 ≲ 1e-12 for |c⁗| ≲ 1e6
      Eigen::Vector3d quadrature = Eigen::Vector3d::Zero();
      const double h = s / kIntervals;
      for (int i = 0; i <= kIntervals; ++i) {
        const double w = (i == 0 || i == kIntervals) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        quadrature += w * ExplicitBernstein(c, i * h);
      }
      quadrature *= h / 3.0;
      EXPECT_LT((ExplicitBernstein(integral, s) - quadrature).norm(), 1e-9) << degree;
    }
  }
}

}  // namespace
}  // namespace fleet::planner
