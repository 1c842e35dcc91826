// Timing-law polynomials against Trajectory::Evaluate and finite differences of p(ζ(t)).

#include "planner/trajectory/timing_law.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "bernstein_reference.hpp"
#include "planner/trajectory/bernstein_bounds.hpp"
#include "planner/trajectory/min_distance.hpp"

namespace fleet::planner {
namespace {

using testing::ExplicitBernstein;
using testing::ExplicitScalar;

// Positions O(100 m), speeds O(10 m/s): the polynomial forms and the direct evaluation agree
// to rounding (~1e-12 relative); kAgreement leaves a margin for the degree-26 explicit sum.
constexpr double kAgreement = 1e-9;

struct Case {
  PhQuintic path;
  TimingCoefficients theta;
  double duration;
};

// A curved PH path over ~60 m flown in T with a non-uniform timing law that ends at ζ = 1.
Case MakeCase(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d p_i(0.0, 2.5, 1.0);
  const Eigen::Vector3d p_f = Eigen::Vector3d(45.0, 40.0, 10.0) + 5.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  const Eigen::Vector3d d_i = 40.0 * Eigen::Vector3d(1.0, 0.6 * u(rng), 0.1 * u(rng)).normalized();
  const Eigen::Vector3d d_f = 70.0 * Eigen::Vector3d(0.5 * u(rng), 1.0, 0.0).normalized();
  Case c{PhQuinticHermite(p_i, p_f, d_i, d_f, 0.5 * u(rng), 0.5 * u(rng)), {}, 18.0 + 4.0 * u(rng)};
  // θ_0 : θ_1 : θ_2 with ζ(1) = T (θ_0 + θ_1 + θ_2)/3 = 1.
  const double w0 = 0.6 + 0.3 * u(rng), w1 = 1.2 + 0.3 * u(rng), w2 = 0.9 + 0.3 * u(rng);
  const double scale = 3.0 / (c.duration * (w0 + w1 + w2));
  c.theta = {w0 * scale, w1 * scale, w2 * scale};
  return c;
}

TEST(TimingLawTest, ZetaIsTheIntegralOfThetaAndEndsAtOne) {
  std::mt19937 rng(71);
  for (int trial = 0; trial < 10; ++trial) {
    const Case c = MakeCase(rng);
    const BernsteinPolynomial zeta = ZetaPolynomial(c.theta, c.duration);
    ASSERT_EQ(zeta.cols(), 4);
    EXPECT_EQ(zeta(0, 0), 0.0);
    EXPECT_NEAR(zeta(0, 3), 1.0, 1e-15);  // T (θ0 + θ1 + θ2)/3 = 1
    EXPECT_FALSE(CheckSegment(MakeSegment(c.path, c.theta, c.duration)).has_value());
    // dζ/dt = θ: central differences of ζ(τ) in t = τ T.
    constexpr double kStep = 1e-6;  // [s]; error ~ h² ζ''' ≪ 1e-9
    for (double tau : {0.1, 0.5, 0.93}) {
      const double t = tau * c.duration;
      const double derivative = (ExplicitScalar(zeta, (t + kStep) / c.duration) -
                                 ExplicitScalar(zeta, (t - kStep) / c.duration)) / (2 * kStep);
      EXPECT_NEAR(derivative, ExplicitScalar(ThetaPolynomial(c.theta), tau), 1e-8);
    }
  }
}

TEST(TimingLawTest, TrajectoryCurveMatchesEvaluatePosition) {
  std::mt19937 rng(72);
  for (int trial = 0; trial < 5; ++trial) {
    const Case c = MakeCase(rng);
    const Segment segment = MakeSegment(c.path, c.theta, c.duration);
    const Trajectory trajectory({segment});
    const ControlPoints<3> curve = TrajectoryCurve(segment);
    ASSERT_EQ(curve.cols(), 16);  // degree 15 (Eq. 12)
    EXPECT_LT((curve - TrajectoryCurve(c.path.control_points, c.theta, c.duration)).norm(), 1e-12);
    for (int i = 0; i <= 400; ++i) {
      const double t = c.duration * i / 400.0;
      EXPECT_LT((ExplicitBernstein(curve, t / c.duration) - trajectory.Evaluate(t).p_W).norm(), kAgreement)
          << "t " << t;
    }
  }
}

TEST(TimingLawTest, SpeedPolynomialMatchesFiniteDifferencesAndEvaluate) {
  std::mt19937 rng(73);
  for (int trial = 0; trial < 5; ++trial) {
    const Case c = MakeCase(rng);
    const Trajectory trajectory({MakeSegment(c.path, c.theta, c.duration)});
    const BernsteinPolynomial speed = SpeedPolynomial(c.path, c.theta, c.duration);
    ASSERT_EQ(speed.cols(), 15);  // degree 14 (Eq. 9)
    const ControlPoints<3> velocity = VelocityCurve(c.path.control_points, c.theta, c.duration);
    ASSERT_EQ(velocity.cols(), 15);
    constexpr double kStep = 1e-5;  // [s]; central-difference error ~ h² |p'''|/6 ≪ 1e-7 m/s
    for (int i = 1; i < 200; ++i) {
      const double t = c.duration * i / 200.0;
      const double v = ExplicitScalar(speed, t / c.duration);
      const TrajectoryPoint point = trajectory.Evaluate(t);
      EXPECT_NEAR(v, point.v_W.norm(), kAgreement) << "t " << t;
      const Eigen::Vector3d fd = (trajectory.Evaluate(t + kStep).p_W - trajectory.Evaluate(t - kStep).p_W) / (2 * kStep);
      EXPECT_NEAR(v, fd.norm(), 1e-6) << "t " << t;
      EXPECT_LT((ExplicitBernstein(velocity, t / c.duration) - point.v_W).norm(), kAgreement);
    }
    // End speeds: v(0) = |d_i| θ_0, v(1) = |d_f| θ_2 (Eq. 7 boundary speeds).
    EXPECT_NEAR(speed(0, 0), c.path.sigma(0) * c.theta[0], 1e-12);
    EXPECT_NEAR(speed(0, 14), c.path.sigma(4) * c.theta[2], 1e-12);
  }
}

TEST(TimingLawTest, AccelerationPolynomialsMatchEvaluate) {
  std::mt19937 rng(74);
  for (int trial = 0; trial < 5; ++trial) {
    const Case c = MakeCase(rng);
    const Trajectory trajectory({MakeSegment(c.path, c.theta, c.duration)});
    const ControlPoints<3> acceleration = AccelerationCurve(c.path.control_points, c.theta, c.duration);
    ASSERT_EQ(acceleration.cols(), 14);  // degree 13
    const BernsteinPolynomial squared =
        AccelerationSquaredPolynomial(c.path.control_points, c.theta, c.duration);
    ASSERT_EQ(squared.cols(), 27);  // degree 26 (Eq. 11)
    constexpr double kStep = 1e-4;  // [s]; second difference error ~ h² |p⁗|/12 + rounding/h²
    for (int i = 1; i < 200; ++i) {
      const double t = c.duration * i / 200.0;
      const double tau = t / c.duration;
      const TrajectoryPoint point = trajectory.Evaluate(t);
      EXPECT_LT((ExplicitBernstein(acceleration, tau) - point.a_W).norm(), kAgreement) << "t " << t;
      EXPECT_NEAR(ExplicitScalar(squared, tau), point.a_W.squaredNorm(), kAgreement) << "t " << t;
      const Eigen::Vector3d fd = (trajectory.Evaluate(t + kStep).p_W - 2.0 * point.p_W +
                                  trajectory.Evaluate(t - kStep).p_W) / (kStep * kStep);
      EXPECT_LT((fd - point.a_W).norm(), 1e-4) << "t " << t;
    }
  }
}

TEST(TimingLawTest, CertifiedSpeedAndAccelerationLimitsMatchSampling) {
  std::mt19937 rng(75);
  const Case c = MakeCase(rng);
  const Trajectory trajectory({MakeSegment(c.path, c.theta, c.duration)});
  double v_max = 0.0, a2_max = 0.0;
  for (int i = 0; i <= 20000; ++i) {
    const TrajectoryPoint p = trajectory.Evaluate(c.duration * i / 20000.0);
    v_max = std::max(v_max, p.v_W.norm());
    a2_max = std::max(a2_max, p.a_W.squaredNorm());
  }
  constexpr double kTolerance = 1e-6;
  const BernsteinExtremum v = MaxBernstein(SpeedPolynomial(c.path, c.theta, c.duration), kTolerance);
  const BernsteinExtremum a2 = MaxBernstein(
      AccelerationSquaredPolynomial(c.path.control_points, c.theta, c.duration), kTolerance);
  EXPECT_TRUE(v.converged);
  EXPECT_TRUE(a2.converged);
  // Sampled maxima are attained: the certified upper bounds are above them; the certified
  // lower bounds are attained values, so sampling within 1e-5 of the maximiser comes close.
  EXPECT_GE(v.upper, v_max - kAgreement);
  EXPECT_GE(a2.upper, a2_max - kAgreement);
  EXPECT_LE(v.lower - v_max, 1e-5);
  EXPECT_LE(a2.lower - a2_max, 1e-4);
}

TEST(TimingLawTest, RelativeTrajectoryGivesTheSeparation) {
  std::mt19937 rng(76);
  const Case a = MakeCase(rng);
  Case b = MakeCase(rng);
  b.duration = a.duration;  // temporal deconfliction compares trajectories on one τ
  const double sum = b.theta[0] + b.theta[1] + b.theta[2];
  for (double& th : b.theta) th *= 3.0 / (b.duration * sum);
  const Trajectory ta({MakeSegment(a.path, a.theta, a.duration)});
  const Trajectory tb({MakeSegment(b.path, b.theta, b.duration)});
  const ControlPoints<3> relative = RelativeTrajectory(TrajectoryCurve(a.path.control_points, a.theta, a.duration),
                                                       TrajectoryCurve(b.path.control_points, b.theta, b.duration));
  ASSERT_EQ(relative.cols(), 16);
  double sampled_min = 1e300;
  for (int i = 0; i <= 100000; ++i) {
    const double t = a.duration * i / 100000.0;
    const Eigen::Vector3d d = ta.Evaluate(t).p_W - tb.Evaluate(t).p_W;
    EXPECT_LT((ExplicitBernstein(relative, t / a.duration) - d).norm(), kAgreement) << t;
    sampled_min = std::min(sampled_min, d.norm());
  }
  constexpr double kTolerance = 1e-6;
  const PointDistance separation = MinDistanceToPoint(relative, Eigen::Vector3d::Zero(), kTolerance);
  EXPECT_TRUE(separation.converged);
  EXPECT_LE(separation.distance_lower, sampled_min + kAgreement);
  EXPECT_LE(separation.distance_upper, sampled_min + kTolerance);
  // Different degrees are elevated: a hovering vehicle (degree 0) against a degree-15 one.
  Eigen::Matrix3Xd hover(3, 1);
  hover << 20.0, 20.0, 5.0;
  const ControlPoints<3> against_hover = RelativeTrajectory(relative, hover);
  ASSERT_EQ(against_hover.cols(), 16);
  for (double tau : {0.0, 0.3, 1.0}) {
    EXPECT_LT((ExplicitBernstein(against_hover, tau) - ExplicitBernstein(relative, tau) + hover.col(0)).norm(), 1e-10);
  }
}

}  // namespace
}  // namespace fleet::planner
