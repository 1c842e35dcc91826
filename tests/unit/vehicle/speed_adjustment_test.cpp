#include "vehicle/core/speed_adjustment.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "avoidance_scenes.hpp"

namespace fleet::vehicle {
namespace {

using test::MovingObstacle;
using test::StraightTrajectory;

constexpr double kIntegrationStep = 1e-4;  // [s]; trapezoid rule, exact but at the kinks
constexpr double kArrivalTolerance = 1e-4;  // [s] between closed form and integration
constexpr double kRounding = 1e-9;

// Independent evaluation: integrate γ̇ = γ̇_d(t) from (t_now, γ_now) until γ reaches the target.
double IntegratedArrival(const PaceProfile& profile, double t_now, double gamma_now, double gamma_target) {
  double t = t_now, gamma = gamma_now;
  while (t < t_now + 1e3) {
    const double next = gamma + 0.5 * kIntegrationStep * (profile.GammaDotD(t) + profile.GammaDotD(t + kIntegrationStep));
    if (next >= gamma_target) return t + kIntegrationStep * (gamma_target - gamma) / (next - gamma);
    gamma = next;
    t += kIntegrationStep;
  }
  return std::numeric_limits<double>::infinity();
}

// The vehicle passes x = 50 at γ = 10 (γ̇ = 1); the obstacle crosses there at t_obstacle.
CollisionPrediction Crossing(double t_now, double t_obstacle) {
  CollisionParams params;
  params.detection_range = 200.0;
  const ObstaclePrediction o = MovingObstacle({50, 0, 2}, t_obstacle, {0, 2, 0}, t_now, params.horizon, 0.5);
  return DetectCollision(StraightTrajectory(), t_now, t_now, o, params);
}

// The plan's achieved separation, checked by integration, and its pace within the limits.
void ExpectProfileSeparates(const SpeedAdjustmentPlan& plan, const CollisionPrediction& c, double t_now,
                            double gamma_now, const SpeedAdjustmentParams& p) {
  ASSERT_TRUE(plan.feasible) << plan.why;
  const double t_arrive = IntegratedArrival(plan.profile, t_now, gamma_now, c.gamma_col);
  EXPECT_NEAR(plan.t_arrive, t_arrive, kArrivalTolerance);
  EXPECT_NEAR(plan.separation_after, std::abs(t_arrive - c.t_col), kArrivalTolerance);
  EXPECT_GE(std::abs(t_arrive - c.t_col), p.t_sep + p.margin - kArrivalTolerance)
      << "arrives " << t_arrive << " s, obstacle " << c.t_col << " s";
  const double accel = p.accel_fraction * p.limits.gamma_ddot_max;
  const double low = 1.0 - p.range_fraction * (1.0 - p.limits.gamma_dot_min);
  const double high = 1.0 + p.range_fraction * (p.limits.gamma_dot_max - 1.0);
  for (double t = plan.profile.t0; t <= plan.profile.End() + 0.1; t += 0.01) {
    EXPECT_GE(plan.profile.GammaDotD(t), low - kRounding) << t;
    EXPECT_LE(plan.profile.GammaDotD(t), high + kRounding) << t;
    EXPECT_LE(std::abs(plan.profile.GammaDDotD(t)), accel + kRounding) << t;
  }
  EXPECT_DOUBLE_EQ(plan.profile.t0, t_now);
}

TEST(SpeedAdjustmentTest, ObstacleFirstSlowsDownAndSeparates) {
  const CollisionPrediction c = Crossing(5.0, 9.5);  // the obstacle is 0.5 s ahead of the vehicle
  ASSERT_TRUE(c.must_avoid);
  ASSERT_EQ(c.sign, 1);
  const SpeedAdjustmentParams p;
  const SpeedAdjustmentPlan plan = PlanSpeedAdjustment(c, 5.0, 5.0, p);
  ExpectProfileSeparates(plan, c, 5.0, 5.0, p);
  EXPECT_TRUE(plan.preferable) << plan.why;
  EXPECT_LT(plan.profile.accel, 0.0);
  EXPECT_NEAR(plan.shift_needed, p.t_sep - c.delta_t_v, kRounding);  // Eq. (29): arrive later by this
  // Shortest: exactly t_sep + margin, not more.
  EXPECT_NEAR(plan.separation_after, p.t_sep + p.margin, kArrivalTolerance);
}

TEST(SpeedAdjustmentTest, VehicleFirstSpeedsUpAndSeparates) {
  const CollisionPrediction c = Crossing(0.0, 10.5);  // the vehicle is 0.5 s ahead
  ASSERT_TRUE(c.must_avoid);
  ASSERT_EQ(c.sign, -1);
  const SpeedAdjustmentParams p;
  const SpeedAdjustmentPlan plan = PlanSpeedAdjustment(c, 0.0, 0.0, p);
  ExpectProfileSeparates(plan, c, 0.0, 0.0, p);
  EXPECT_TRUE(plan.preferable) << plan.why;
  EXPECT_GT(plan.profile.accel, 0.0);
  EXPECT_GT(plan.profile.hold, 0.0);  // the short ramp to γ̇_max is not enough
  EXPECT_LT(plan.shift_needed, 0.0);
  EXPECT_NEAR(plan.separation_after, p.t_sep + p.margin, kArrivalTolerance);
}

TEST(SpeedAdjustmentTest, CloseCollisionHoldsUntilTheVehicleArrives) {
  // 3 s before the crossing: the profile cannot end before the vehicle gets there; the hold is
  // found by bisection on the exact arrival time.
  const CollisionPrediction c = Crossing(7.0, 9.5);
  const SpeedAdjustmentParams p;
  const SpeedAdjustmentPlan plan = PlanSpeedAdjustment(c, 7.0, 7.0, p);
  ExpectProfileSeparates(plan, c, 7.0, 7.0, p);
  EXPECT_LT(plan.t_arrive, plan.profile.End());
  EXPECT_NEAR(plan.separation_after, p.t_sep + p.margin, 1e-3);
}

TEST(SpeedAdjustmentTest, WhenTheShortDirectionCannotMakeItTheOtherIsFeasibleButNotPreferable) {
  // 5 s before the crossing the vehicle, 0.5 s ahead, cannot speed up by 1.7 s (γ̇_max limits
  // it); slowing down by 2.7 s works but needs more than t_sep (Eq. 29).
  const CollisionPrediction c = Crossing(5.0, 10.5);
  ASSERT_EQ(c.sign, -1);
  const SpeedAdjustmentParams p;
  const SpeedAdjustmentPlan plan = PlanSpeedAdjustment(c, 5.0, 5.0, p);
  ExpectProfileSeparates(plan, c, 5.0, 5.0, p);
  EXPECT_LT(plan.profile.accel, 0.0);
  EXPECT_FALSE(plan.preferable);
  EXPECT_NE(plan.why.find("speeding up"), std::string::npos) << plan.why;
  EXPECT_NE(plan.why.find("Eq. 29"), std::string::npos) << plan.why;
}

TEST(SpeedAdjustmentTest, StaticObstacleIsNeverFeasible) {
  CollisionPrediction c = Crossing(5.0, 9.5);
  c.is_static = true;
  c.sign = 0;
  const SpeedAdjustmentPlan plan = PlanSpeedAdjustment(c, 5.0, 5.0, SpeedAdjustmentParams{});
  EXPECT_FALSE(plan.feasible);
  EXPECT_FALSE(plan.preferable);
  EXPECT_NE(plan.why.find("static"), std::string::npos) << plan.why;
}

TEST(SpeedAdjustmentTest, ObstacleBesideThePathIsNotASpeedAdjustmentCase) {
  // It creeps across 7 s after the vehicle passes the crossing, but is 1.4 m from the path
  // when the vehicle goes by (collision_detector_test: SlowObstacleBeside...).
  CollisionParams params;
  const ObstaclePrediction o = MovingObstacle({50, -1.4, 2}, 10.0, {0, 0.2, 0}, 8.0, params.horizon, 0.5);
  const CollisionPrediction c = DetectCollision(StraightTrajectory(), 8.0, 8.0, o, params);
  ASSERT_TRUE(c.must_avoid);
  ASSERT_GE(c.delta_t_v, 2.2);
  const SpeedAdjustmentPlan plan = PlanSpeedAdjustment(c, 8.0, 8.0, SpeedAdjustmentParams{});
  EXPECT_FALSE(plan.feasible);
  EXPECT_NE(plan.why.find("replan"), std::string::npos) << plan.why;
  EXPECT_FALSE(ProfileResolves(PaceProfile{}, c, 8.0, 8.0, 2.0));
}

TEST(SpeedAdjustmentTest, TightLimitsAreInfeasible) {
  const CollisionPrediction c = Crossing(7.0, 9.5);
  SpeedAdjustmentParams p;
  p.limits.gamma_dot_min = 0.95;
  p.limits.gamma_dot_max = 1.05;
  p.limits.gamma_ddot_max = 0.02;
  const SpeedAdjustmentPlan plan = PlanSpeedAdjustment(c, 7.0, 7.0, p);
  EXPECT_FALSE(plan.feasible);
  EXPECT_NE(plan.why.find("slowing down"), std::string::npos) << plan.why;
  EXPECT_NE(plan.why.find("speeding up"), std::string::npos) << plan.why;
  // With the default limits the same collision is feasible: it is the limits that refuse.
  EXPECT_TRUE(PlanSpeedAdjustment(c, 7.0, 7.0, SpeedAdjustmentParams{}).feasible);
  // No room at all above 1.
  p.limits = VirtualTimeLimits{};
  p.limits.gamma_dot_max = 1.0;
  const CollisionPrediction first = Crossing(0.0, 10.5);
  const SpeedAdjustmentPlan up = PlanSpeedAdjustment(first, 0.0, 0.0, p);
  EXPECT_NE(up.why.find("no room"), std::string::npos) << up.why;
}

TEST(SpeedAdjustmentTest, AlreadySeparatedNeedsNoProfile) {
  const CollisionPrediction c = Crossing(5.0, 13.0);  // Δt_v = 3 s ≥ t_sep + margin
  const SpeedAdjustmentPlan plan = PlanSpeedAdjustment(c, 5.0, 5.0, SpeedAdjustmentParams{});
  EXPECT_TRUE(plan.feasible);
  EXPECT_DOUBLE_EQ(plan.profile.ramp, 0.0);
  EXPECT_DOUBLE_EQ(plan.profile.TotalShift(), 0.0);
  EXPECT_NEAR(plan.separation_after, 3.0, 0.02);
}

TEST(SpeedAdjustmentTest, ArrivalTimeMatchesIntegrationForAnyProfilePhase) {
  const PaceProfile profile{2.0, -0.25, 2.0, 1.5};
  for (const double t_now : {0.0, 2.5, 4.0, 5.2, 7.0}) {
    for (const double distance : {0.3, 2.0, 6.0}) {
      const double gamma_now = 3.0;
      EXPECT_NEAR(ArrivalTime(profile, t_now, gamma_now, gamma_now + distance),
                  IntegratedArrival(profile, t_now, gamma_now, gamma_now + distance), kArrivalTolerance)
          << "t_now " << t_now << " distance " << distance;
    }
  }
  EXPECT_DOUBLE_EQ(ArrivalTime(profile, 1.0, 5.0, 4.0), 1.0);  // already past
}

TEST(SpeedAdjustmentTest, ProfileResolvesAnotherVehiclesCollisionOnlyIfItSeparatesIt) {
  // Vehicle A plans a slow-down of about 1.7 s; does it also clear vehicle B?
  const SpeedAdjustmentParams p;
  const SpeedAdjustmentPlan a = PlanSpeedAdjustment(Crossing(5.0, 9.5), 5.0, 5.0, p);
  ASSERT_TRUE(a.feasible);
  const CollisionPrediction behind = Crossing(5.0, 9.0);  // B is 1 s behind its obstacle: 2.7 s after
  const CollisionPrediction ahead = Crossing(5.0, 10.5);  // B is 0.5 s ahead: slowing makes it 1.2 s
  for (const CollisionPrediction* c : {&behind, &ahead}) {
    const double t_arrive = IntegratedArrival(a.profile, 5.0, 5.0, c->gamma_col);
    EXPECT_EQ(ProfileResolves(a.profile, *c, 5.0, 5.0, p.t_sep), std::abs(t_arrive - c->t_col) >= p.t_sep);
  }
  EXPECT_TRUE(ProfileResolves(a.profile, behind, 5.0, 5.0, p.t_sep));
  EXPECT_FALSE(ProfileResolves(a.profile, ahead, 5.0, 5.0, p.t_sep));
  CollisionPrediction static_one = behind;
  static_one.is_static = true;
  EXPECT_FALSE(ProfileResolves(a.profile, static_one, 5.0, 5.0, p.t_sep));
}

}  // namespace
}  // namespace fleet::vehicle
