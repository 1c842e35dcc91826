// Certified minimum distances against dense sampling with local refinement, and degenerate
// geometry with known answers.

#include "planner/trajectory/min_distance.hpp"

#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "bernstein_reference.hpp"
#include "planner/trajectory/bezier.hpp"

namespace fleet::planner {
namespace {

using testing::DenseMinimum1d;
using testing::DenseCurveDistance;
using testing::ExplicitCurve;
using testing::ExplicitBernstein;
using testing::RandomCurve;

constexpr double kTolerance = 1e-6;  // [m], the planner's working tolerance
// Coordinates are O(10 m); the explicit Bernstein sum and the solver's de Casteljau agree to
// ~1e-13 m, so 1e-10 m separates rounding from real errors.
constexpr double kRounding = 1e-10;

// The reference r is attained (r ≥ d*). A correct bracket [lower, upper] ∋ d* with
// upper − lower ≤ tol must satisfy lower ≤ r and upper ≤ r + tol, however good r is.
void ExpectValidPointResult(const Eigen::MatrixXd& curve, const Eigen::Vector3d& q,
                            const PointDistance& result, const std::string& context) {
  const ExplicitCurve c(curve);
  const auto [reference, s_ref] = DenseMinimum1d([&](double s) { return (c(s) - q).norm(); }, 100000);
  EXPECT_TRUE(result.converged) << context;
  EXPECT_LE(result.distance_upper - result.distance_lower, kTolerance) << context;
  EXPECT_LE(result.distance_lower, reference + kRounding) << context << " s_ref " << s_ref;
  EXPECT_LE(result.distance_upper, reference + kTolerance + kRounding) << context;
  EXPECT_GE(result.distance_lower, 0.0);
  EXPECT_NEAR((ExplicitBernstein(curve, result.s) - q).norm(), result.distance_upper, kRounding)
      << context;
}

void ExpectValidCurveResult(const Eigen::MatrixXd& c1, const Eigen::MatrixXd& c2,
                            const CurveDistance& result, const std::string& context) {
  const auto [reference, s_ref, t_ref] = DenseCurveDistance(c1, c2);
  EXPECT_TRUE(result.converged) << context;
  EXPECT_LE(result.distance_upper - result.distance_lower, kTolerance) << context;
  EXPECT_LE(result.distance_lower, reference + kRounding)
      << context << " ref (" << s_ref << ", " << t_ref << ") = " << reference;
  EXPECT_LE(result.distance_upper, reference + kTolerance + kRounding) << context;
  EXPECT_NEAR((ExplicitBernstein(c1, result.s1) - ExplicitBernstein(c2, result.s2)).norm(),
              result.distance_upper, kRounding)
      << context;
}

TEST(MinDistanceTest, RandomDegree15CurvesToAPoint) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> u(-12.0, 12.0);
  for (int trial = 0; trial < 24; ++trial) {
    const Eigen::MatrixXd curve = RandomCurve(rng, 3, 15, 10.0);
    const Eigen::Vector3d q(u(rng), u(rng), u(rng));
    const PointDistance result = MinDistanceToPoint(curve, q, kTolerance);
    ExpectValidPointResult(curve, q, result, "trial " + std::to_string(trial));
  }
}

TEST(MinDistanceTest, OtherDegreesToAPoint) {
  std::mt19937 rng(42);
  for (int degree : {1, 2, 3, 5, 9, 26}) {
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::MatrixXd curve = RandomCurve(rng, 3, degree, 10.0);
      const Eigen::Vector3d q = RandomCurve(rng, 3, 0, 5.0);
      ExpectValidPointResult(curve, q, MinDistanceToPoint(curve, q, kTolerance),
                             "degree " + std::to_string(degree));
    }
  }
}

TEST(MinDistanceTest, CurveThroughThePoint) {
  std::mt19937 rng(43);
  for (double s0 : {0.0, 0.123, 0.5, 0.91, 1.0}) {
    const Eigen::MatrixXd curve = RandomCurve(rng, 3, 15, 10.0);
    const Eigen::Vector3d q = ExplicitBernstein(curve, s0);
    const PointDistance result = MinDistanceToPoint(curve, q, kTolerance);
    EXPECT_TRUE(result.converged);
    EXPECT_EQ(result.distance_lower, 0.0);
    EXPECT_LE(result.distance_upper, kTolerance);
    // The curve may pass near q elsewhere too; the found point must be on the curve near q.
    EXPECT_NEAR((ExplicitBernstein(curve, result.s) - q).norm(), result.distance_upper, kRounding);
  }
}

TEST(MinDistanceTest, DegreeZeroCurveIsExact) {
  Eigen::Matrix3Xd point(3, 1);
  point << 1.0, 2.0, 3.0;
  const Eigen::Vector3d q(4.0, 6.0, 3.0);
  const PointDistance result = MinDistanceToPoint(point, q, kTolerance);
  EXPECT_TRUE(result.converged);
  EXPECT_DOUBLE_EQ(result.distance_upper, 5.0);
  // Exact but for the rounding slack (1024 ulps of the coordinates' scale, ~1.4e-12 m).
  EXPECT_NEAR(result.distance_lower, 5.0, 1e-11);
  EXPECT_EQ(result.expansions, 0);
  // A degree-15 curve with all control points equal behaves the same.
  const Eigen::Matrix3Xd repeated = point.replicate(1, 16);
  const PointDistance same = MinDistanceToPoint(repeated, q, kTolerance);
  EXPECT_DOUBLE_EQ(same.distance_upper, 5.0);
  EXPECT_EQ(same.expansions, 0);
}

// A straight segment from a to b written as a degree-15 curve with a non-uniform
// parameterisation (the line composed with a monotone cubic, elevated).
Eigen::MatrixXd NonUniformLine(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  Eigen::Matrix<double, 3, 2> line;
  line << a, b;
  BernsteinPolynomial zeta(1, 4);
  zeta << 0.0, 0.6, 0.7, 1.0;
  return ElevateBezier(ComposeBezier(line, zeta), 12);
}

TEST(MinDistanceTest, StraightLineToAPointHasTheClosedFormDistance) {
  const Eigen::Vector3d a(-5.0, 1.0, 2.0);
  const Eigen::Vector3d b(7.0, 4.0, -1.0);
  const Eigen::MatrixXd line = NonUniformLine(a, b);
  ASSERT_EQ(line.cols(), 16);
  for (const Eigen::Vector3d& q : {Eigen::Vector3d(0.0, 10.0, 0.0), Eigen::Vector3d(20.0, 0.0, 0.0),
                                   Eigen::Vector3d(1.0, 2.5, 0.5)}) {
    const double t = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    const double expected = (a + t * (b - a) - q).norm();
    const PointDistance result = MinDistanceToPoint(line, q, kTolerance);
    EXPECT_TRUE(result.converged);
    EXPECT_LE(result.distance_lower, expected + kRounding);
    EXPECT_LE(result.distance_upper, expected + kTolerance);
    EXPECT_LT(result.expansions, 200) << "a line needs little subdivision";
  }
}

TEST(MinDistanceTest, RandomDegree15CurvePairs) {
  std::mt19937 rng(44);
  for (int trial = 0; trial < 8; ++trial) {
    const Eigen::MatrixXd c1 = RandomCurve(rng, 3, 15, 10.0);
    Eigen::MatrixXd c2 = RandomCurve(rng, 3, 15, 10.0);
    c2.row(0).array() += 8.0;  // not always intersecting
    ExpectValidCurveResult(c1, c2, MinDistanceBetweenCurves(c1, c2, kTolerance),
                           "trial " + std::to_string(trial));
  }
}

TEST(MinDistanceTest, CurvePairsOfDifferentDegrees) {
  std::mt19937 rng(45);
  for (auto [d1, d2] : {std::pair{5, 15}, std::pair{1, 5}, std::pair{0, 15}, std::pair{3, 2}}) {
    const Eigen::MatrixXd c1 = RandomCurve(rng, 3, d1, 10.0);
    Eigen::MatrixXd c2 = RandomCurve(rng, 3, d2, 10.0);
    c2.row(2).array() += 5.0;
    ExpectValidCurveResult(c1, c2, MinDistanceBetweenCurves(c1, c2, kTolerance),
                           std::to_string(d1) + " vs " + std::to_string(d2));
  }
}

TEST(MinDistanceTest, DegreeZeroCurveMatchesDistanceToPoint) {
  std::mt19937 rng(46);
  const Eigen::MatrixXd curve = RandomCurve(rng, 3, 15, 10.0);
  const Eigen::Vector3d q(3.0, -20.0, 1.0);
  const CurveDistance pair = MinDistanceBetweenCurves(curve, Eigen::Matrix3Xd(q), kTolerance);
  const PointDistance point = MinDistanceToPoint(curve, q, kTolerance);
  EXPECT_TRUE(pair.converged);
  EXPECT_LE(pair.distance_lower, point.distance_upper + kRounding);
  EXPECT_LE(point.distance_lower, pair.distance_upper + kRounding);
}

TEST(MinDistanceTest, CoincidentCurvesAreAtDistanceZero) {
  std::mt19937 rng(47);
  const Eigen::MatrixXd c = RandomCurve(rng, 3, 15, 10.0);
  const CurveDistance same = MinDistanceBetweenCurves(c, c, kTolerance);
  EXPECT_TRUE(same.converged);
  EXPECT_EQ(same.distance_upper, 0.0);
  EXPECT_EQ(same.distance_lower, 0.0);
  // The same curve reversed and written with a higher degree.
  const Eigen::MatrixXd reversed = ElevateBezier(c.rowwise().reverse(), 3);
  const CurveDistance other = MinDistanceBetweenCurves(c, reversed, kTolerance);
  EXPECT_TRUE(other.converged);
  EXPECT_LE(other.distance_upper, kTolerance);
  EXPECT_EQ(other.distance_lower, 0.0);
}

TEST(MinDistanceTest, TouchingCurves) {
  std::mt19937 rng(48);
  const Eigen::MatrixXd c1 = RandomCurve(rng, 3, 5, 10.0);
  const double s0 = 0.4;
  const Eigen::Vector3d p0 = ExplicitBernstein(c1, s0);
  const Eigen::Vector3d tangent = EvaluateBezier(DerivativeBezier(c1), s0);
  // A parabola tangent to c1 at p0, bending away from it: touches at exactly one point.
  const Eigen::Vector3d away = tangent.unitOrthogonal();
  Eigen::Matrix<double, 3, 3> parabola;  // q(t) = p0 + (t − ½) T + 4 (t − ½)² N, over t ∈ [0, 1]
  parabola.col(0) = p0 - 0.5 * tangent + away;
  parabola.col(1) = p0 - away;
  parabola.col(2) = p0 + 0.5 * tangent + away;
  ASSERT_LT((ExplicitBernstein(parabola, 0.5) - p0).norm(), 1e-12);
  const CurveDistance result = MinDistanceBetweenCurves(c1, parabola, kTolerance);
  EXPECT_TRUE(result.converged);
  EXPECT_LE(result.distance_upper, kTolerance);
  EXPECT_EQ(result.distance_lower, 0.0);
  // Transversal crossing: a line through p0 along another direction.
  Eigen::Matrix<double, 3, 2> crossing;
  crossing << p0 - 3.0 * away, p0 + 7.0 * away;
  const CurveDistance cross = MinDistanceBetweenCurves(c1, crossing, kTolerance);
  EXPECT_TRUE(cross.converged);
  EXPECT_LE(cross.distance_upper, kTolerance);
}

TEST(MinDistanceTest, ParallelLines) {
  const Eigen::Vector3d direction = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
  const Eigen::Vector3d offset = direction.unitOrthogonal() * 2.0;  // separation 2 m
  const Eigen::Vector3d a(1.0, -3.0, 4.0);
  // Overlapping, same and opposite orientation, non-uniform parameterisations.
  const Eigen::MatrixXd l1 = NonUniformLine(a, a + 30.0 * direction);
  const Eigen::MatrixXd l2 = NonUniformLine(a + offset + 10.0 * direction, a + offset + 50.0 * direction);
  const Eigen::MatrixXd l3 = NonUniformLine(a + offset + 25.0 * direction, a + offset - 5.0 * direction);
  for (const Eigen::MatrixXd* other : {&l2, &l3}) {
    const CurveDistance result = MinDistanceBetweenCurves(l1, *other, kTolerance);
    EXPECT_TRUE(result.converged);
    EXPECT_LE(result.distance_lower, 2.0 + kRounding);
    EXPECT_LE(result.distance_upper, 2.0 + kTolerance);
    EXPECT_LT(result.expansions, 200);
  }
  // Collinear, end to end with a 3 m gap.
  const Eigen::MatrixXd l4 = NonUniformLine(a + 33.0 * direction, a + 40.0 * direction);
  const CurveDistance gap = MinDistanceBetweenCurves(l1, l4, kTolerance);
  EXPECT_TRUE(gap.converged);
  EXPECT_NEAR(gap.distance_upper, 3.0, 1e-9);
  EXPECT_LE(gap.distance_lower, 3.0 + kRounding);
  // Degree-1 parallel segments (exact at the root).
  Eigen::Matrix<double, 3, 2> s1, s2;
  s1 << a, a + 30.0 * direction;
  s2 << a + offset, a + offset + 30.0 * direction;
  const CurveDistance exact = MinDistanceBetweenCurves(s1, s2, kTolerance);
  EXPECT_NEAR(exact.distance_upper, 2.0, 1e-12);
  EXPECT_EQ(exact.expansions, 0);
}

TEST(MinDistanceTest, OffsetCopiesOfACurvedPath) {
  // Two vehicles on the same planar curve, one 3 m above the other in the curve plane's normal
  // direction: the distance is 3 m along the whole diagonal s1 = s2, the hardest case for
  // branch and bound (every diagonal pair is nearly optimal).
  std::mt19937 rng(49);
  Eigen::MatrixXd planar = RandomCurve(rng, 3, 5, 20.0);
  const Eigen::Vector3d normal = Eigen::Vector3d(0.3, -0.4, 1.0).normalized();
  for (int k = 0; k < planar.cols(); ++k) planar.col(k) -= normal.dot(planar.col(k)) * normal;
  const Eigen::MatrixXd lifted = planar.colwise() + 3.0 * normal;
  const CurveDistance result = MinDistanceBetweenCurves(planar, lifted, kTolerance);
  EXPECT_TRUE(result.converged) << result.expansions << " expansions";
  EXPECT_LE(result.distance_lower, 3.0 + kRounding);
  ExpectValidCurveResult(planar, lifted, result, "offset copies");
}

TEST(MinDistanceTest, BudgetExhaustedStillBrackets) {
  std::mt19937 rng(50);
  const Eigen::MatrixXd c1 = RandomCurve(rng, 3, 15, 10.0);
  const Eigen::MatrixXd c2 = RandomCurve(rng, 3, 15, 10.0);
  MinDistanceSolver solver(/*max_expansions=*/3);
  const CurveDistance result = solver.BetweenCurves(c1, c2, 1e-12);
  const auto [reference, s_ref, t_ref] = DenseCurveDistance(c1, c2, 500);
  EXPECT_LE(result.expansions, 3);
  EXPECT_LE(result.distance_lower, reference + kRounding);
  EXPECT_GE(result.distance_upper, result.distance_lower);
}

TEST(MinDistanceTest, ReusedSolverGivesIdenticalResults) {
  std::mt19937 rng(51);
  MinDistanceSolver solver;
  const Eigen::MatrixXd c = RandomCurve(rng, 3, 15, 10.0);
  const Eigen::Vector3d q(1.0, 2.0, 3.0);
  const PointDistance first = solver.ToPoint(c, q, kTolerance);
  solver.BetweenCurves(c, RandomCurve(rng, 3, 26, 10.0), kTolerance);
  const PointDistance again = solver.ToPoint(c, q, kTolerance);
  EXPECT_EQ(first.distance_upper, again.distance_upper);
  EXPECT_EQ(first.distance_lower, again.distance_lower);
  EXPECT_EQ(first.s, again.s);
}

}  // namespace
}  // namespace fleet::planner
