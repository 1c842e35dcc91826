#include "vehicle/core/virtual_target.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "curved_trajectory.hpp"

namespace fleet::vehicle {
namespace {

using test::CurvedTrajectory;
using test::kCurveDuration;

// γ̇ = 1 multiplies by exactly 1 and γ̈ = 0 adds exactly 0: only the last bit may differ.
constexpr double kExact = 1e-12;
// Central differences with step kFdStep: truncation ~ h² |p'''| ≈ 1e-8 · 10, rounding
// ~ 1e-15 · 10 m / 1e-4 s ≈ 1e-10.
constexpr double kFdStep = 1e-4;       // [s]
constexpr double kFdTolerance = 1e-6;  // [m/s], [m/s²]
constexpr int kDenseSamples = 2000;

// A varying pace: γ(t) = t + 0.3 sin(0.8 t), γ̇ = 1 + 0.24 cos(0.8 t) ∈ [0.76, 1.24] > 0.
VirtualTime VaryingPace(double t) {
  VirtualTime time;
  time.gamma = t + 0.3 * std::sin(0.8 * t);
  time.gamma_dot = 1.0 + 0.24 * std::cos(0.8 * t);
  time.gamma_ddot = -0.192 * std::sin(0.8 * t);
  return time;
}

VirtualTarget MakeTarget(const planner::Trajectory& trajectory, double a_brake = 4.28) {
  VirtualTargetParams params;
  params.a_brake = a_brake;
  VirtualTarget target(params);
  EXPECT_TRUE(target.SetHoldPoint(Eigen::Vector3d(-1.0, 2.0, 0.5)));
  EXPECT_FALSE(target.SetTrajectory(trajectory).has_value());
  return target;
}

TEST(VirtualTargetTest, PlannedPaceReproducesTrajectory) {
  const planner::Trajectory trajectory = CurvedTrajectory();
  VirtualTarget target = MakeTarget(trajectory);
  for (int i = 0; i < kDenseSamples; ++i) {
    const double t = kCurveDuration * i / kDenseSamples;  // [0, T)
    VirtualTime time;
    time.gamma = t;
    const TargetCommand c = target.Evaluate(time, true);
    const planner::TrajectoryPoint d = trajectory.Evaluate(t);
    ASSERT_EQ(c.mode, TargetMode::kFollowing) << "t = " << t;
    ASSERT_EQ(c.status, TargetStatus::kOk);
    EXPECT_LT((c.p_W - d.p_W).norm(), kExact) << "t = " << t;
    EXPECT_LT((c.v_W - d.v_W).norm(), kExact) << "t = " << t;
    EXPECT_LT((c.a_W - d.a_W).norm(), kExact) << "t = " << t;
  }
}

// v_c and a_c are d/dt of p_c and v_c along a γ(t) with varying γ̇: the chain rule of Eq. (14)
// against finite differences, through following, braking and holding.
TEST(VirtualTargetTest, ChainRuleMatchesFiniteDifferences) {
  VirtualTarget target = MakeTarget(CurvedTrajectory());
  int checked = 0;
  for (double t = 2 * kFdStep; t < kCurveDuration + 3.0; t += 0.01) {
    const TargetCommand before = target.Evaluate(VaryingPace(t - kFdStep), true);
    const TargetCommand after = target.Evaluate(VaryingPace(t + kFdStep), true);
    const TargetCommand c = target.Evaluate(VaryingPace(t), true);
    // a_c jumps where the mode changes: differences across it mean nothing.
    if (before.mode != c.mode || after.mode != c.mode) continue;
    const Eigen::Vector3d v_fd = (after.p_W - before.p_W) / (2 * kFdStep);
    const Eigen::Vector3d a_fd = (after.v_W - before.v_W) / (2 * kFdStep);
    EXPECT_LT((c.v_W - v_fd).norm(), kFdTolerance)
        << "t = " << t << " mode " << static_cast<int>(c.mode) << " v_c " << c.v_W.transpose()
        << " fd " << v_fd.transpose();
    EXPECT_LT((c.a_W - a_fd).norm(), kFdTolerance)
        << "t = " << t << " mode " << static_cast<int>(c.mode) << " a_c " << c.a_W.transpose()
        << " fd " << a_fd.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 800);  // the whole run apart from the two mode switches
}

TEST(VirtualTargetTest, BrakingIsContinuousAtTheEnd) {
  const planner::Trajectory trajectory = CurvedTrajectory();
  VirtualTarget target = MakeTarget(trajectory);
  const double T = trajectory.duration();
  const planner::TrajectoryPoint end = trajectory.Evaluate(T);
  ASSERT_GT(end.v_W.norm(), 1.0);  // the test trajectory ends moving, so there is a brake arc

  constexpr double kEps = 1e-9;  // [s] either side of the end
  // Over 2 kEps p_c moves ≈ 5 m/s · 2e-9 s; v_c changes by |a| · 2e-9.
  constexpr double kJoinTolerance = 1e-7;
  for (double gamma_dot : {0.7, 1.0, 1.3}) {
    VirtualTime left{T - kEps, gamma_dot, 0.2};
    VirtualTime right{T + kEps, gamma_dot, 0.2};
    const TargetCommand a = target.Evaluate(left, true);
    const TargetCommand b = target.Evaluate(right, true);
    EXPECT_EQ(a.mode, TargetMode::kFollowing);
    EXPECT_EQ(b.mode, TargetMode::kBraking);
    EXPECT_LT((a.p_W - b.p_W).norm(), kJoinTolerance) << "gamma_dot " << gamma_dot;
    EXPECT_LT((a.v_W - b.v_W).norm(), kJoinTolerance) << "gamma_dot " << gamma_dot;
    EXPECT_LT((b.v_W - end.v_W * gamma_dot).norm(), kJoinTolerance);
    // The braking arc starts with the plan's own acceleration: a_c is continuous too.
    EXPECT_LT((a.a_W - b.a_W).norm(), 1e-6) << "gamma_dot " << gamma_dot;  // |jerk| · 2e-9 and rounding
    EXPECT_LT((b.a_W - (end.a_W * gamma_dot * gamma_dot + 0.2 * end.v_W)).norm(), 1e-6);
  }
}

TEST(VirtualTargetTest, BrakingStopsAtTheClosedFormPoint) {
  const planner::Trajectory trajectory = CurvedTrajectory();
  constexpr double kBrake = 3.0;  // [m/s²], not the default, to see the parameter act
  VirtualTarget target = MakeTarget(trajectory, kBrake);
  const double T = trajectory.duration();
  const planner::TrajectoryPoint end = trajectory.Evaluate(T);
  const double u = end.v_W.norm();
  const double t_stop = 1.5 * u / kBrake;
  const Eigen::Vector3d stop = end.p_W + t_stop / 2 * end.v_W + t_stop * t_stop / 12 * end.a_W;
  constexpr double kClosedForm = 1e-12;
  EXPECT_LT((target.stop_point_W() - stop).norm(), kClosedForm);
  EXPECT_NEAR(target.brake_time(), t_stop, kClosedForm);

  // Integrate the commanded velocity and acceleration over the braking arc (γ̇ = 1, trapezoid):
  // they must carry the target from p_f to the stop point and from v_f to rest, with
  // |a_c| ≤ a_brake + |a_f| throughout.
  constexpr int kSteps = 20000;
  const double dt = t_stop / kSteps;
  Eigen::Vector3d p = end.p_W;
  Eigen::Vector3d v = end.v_W;
  for (int k = 0; k < kSteps; ++k) {
    const TargetCommand c0 = target.Evaluate(VirtualTime{T + k * dt, 1.0, 0.0}, true);
    const TargetCommand c1 = target.Evaluate(VirtualTime{T + (k + 1) * dt, 1.0, 0.0}, true);
    ASSERT_EQ(c0.mode, TargetMode::kBraking) << "k = " << k;
    EXPECT_LE(c0.a_W.norm(), kBrake + end.a_W.norm() + kClosedForm);
    p += 0.5 * dt * (c0.v_W + c1.v_W);
    v += 0.5 * dt * (c0.a_W + c1.a_W);
  }
  // Trapezoid error t_b h² max|v''| / 12 ≈ 2 · (1e-4)² · 10 / 12 ≈ 2e-8, plus rounding.
  constexpr double kIntegration = 1e-7;  // [m], [m/s]
  EXPECT_LT((p - stop).norm(), kIntegration);
  EXPECT_LT(v.norm(), kIntegration);

  // Continuity at the stop, then holding.
  const TargetCommand just_before = target.Evaluate(VirtualTime{T + t_stop - 1e-9, 1.0, 0.0}, true);
  EXPECT_LT((just_before.p_W - stop).norm(), 1e-9);
  EXPECT_LT(just_before.v_W.norm(), 1e-8);
  for (double s : {t_stop, t_stop + 1e-6, t_stop + 10.0, 1e6}) {
    const TargetCommand c = target.Evaluate(VirtualTime{T + s, 1.2, 0.5}, true);
    EXPECT_EQ(c.mode, TargetMode::kHolding) << "s = " << s;
    EXPECT_LT((c.p_W - stop).norm(), kClosedForm);
    EXPECT_EQ(c.v_W, Eigen::Vector3d::Zero());
    EXPECT_EQ(c.a_W, Eigen::Vector3d::Zero());
  }
}

// A plan that ends speeding up: the arc starts with that acceleration (continuity) but its
// length is capped so the speed overshoots the final speed by 5.4 % at most, then stops.
TEST(VirtualTargetTest, BrakingAfterAPlanThatEndsSpeedingUpBarelyOvershoots) {
  planner::Segment segment = test::CurvedSegment();
  const double T = segment.duration;
  segment.timing = {0.5 / T, 1.0 / T, 1.5 / T};  // θ grows to the end: accelerating along v_f
  const planner::Trajectory trajectory(std::vector<planner::Segment>{segment});
  constexpr double kGentle = 0.5;  // [m/s²]: a long stop, which the cap then shortens
  VirtualTarget target = MakeTarget(trajectory, kGentle);
  const planner::TrajectoryPoint end = trajectory.Evaluate(T);
  const double u = end.v_W.norm();
  const double a_t = end.a_W.dot(end.v_W) / u;
  ASSERT_GT(a_t, 0.0);
  ASSERT_GT(end.a_W.norm() * 1.5 * u / kGentle / u, 1.0);  // uncapped, c > 1: a larger overshoot
  EXPECT_NEAR(target.brake_time(), u / end.a_W.norm(), 1e-12);
  double fastest = 0.0;
  for (double s = 0.0; s <= target.brake_time(); s += 1e-3) {
    fastest = std::max(fastest, target.Evaluate(VirtualTime{T + s, 1.0, 0.0}, true).v_W.norm());
  }
  EXPECT_LE(fastest, 1.054 * u);
  const TargetCommand held = target.Evaluate(VirtualTime{T + target.brake_time() + 0.1, 1.0, 0.0}, true);
  EXPECT_EQ(held.mode, TargetMode::kHolding);
  EXPECT_LT((held.p_W - target.stop_point_W()).norm(), 1e-12);
}

TEST(VirtualTargetTest, TrajectoryEndingAtRestHoldsItsEndAtOnce) {
  planner::Segment segment = test::CurvedSegment();
  const double T = segment.duration;
  segment.timing = {1.5 / T, 1.5 / T, 0.0};  // θ(1) = 0: arrives at rest
  const planner::Trajectory trajectory(std::vector<planner::Segment>{segment});
  VirtualTarget target = MakeTarget(trajectory);
  EXPECT_EQ(target.brake_time(), 0.0);
  const TargetCommand c = target.Evaluate(VirtualTime{T, 1.0, 0.0}, true);
  EXPECT_EQ(c.mode, TargetMode::kHolding);
  EXPECT_LT((c.p_W - trajectory.Evaluate(T).p_W).norm(), kExact);
  EXPECT_EQ(c.v_W, Eigen::Vector3d::Zero());
}

TEST(VirtualTargetTest, HoversAtTheHoldPointBeforeTheMission) {
  VirtualTarget target;
  // No hold point yet: the status says the command is unusable.
  EXPECT_EQ(target.Evaluate(VirtualTime{}, false).status, TargetStatus::kNoHoldPoint);
  EXPECT_FALSE(target.SetHoldPoint(Eigen::Vector3d(std::nan(""), 0, 0)));
  EXPECT_FALSE(target.hold_point_W().has_value());

  const Eigen::Vector3d hold(3.0, -4.0, 1.5);
  ASSERT_TRUE(target.SetHoldPoint(hold));
  for (bool started : {false, true}) {  // no trajectory: hover whether started or not
    const TargetCommand c = target.Evaluate(VirtualTime{2.0, 1.0, 0.3}, started);
    EXPECT_EQ(c.mode, TargetMode::kHover);
    EXPECT_EQ(c.status, TargetStatus::kOk);
    EXPECT_EQ(c.p_W, hold);
    EXPECT_EQ(c.v_W, Eigen::Vector3d::Zero());
    EXPECT_EQ(c.a_W, Eigen::Vector3d::Zero());
  }

  ASSERT_FALSE(target.SetTrajectory(CurvedTrajectory()).has_value());
  const TargetCommand waiting = target.Evaluate(VirtualTime{2.0, 1.0, 0.0}, false);
  EXPECT_EQ(waiting.mode, TargetMode::kHover);
  EXPECT_EQ(waiting.p_W, hold);
  const TargetCommand flying = target.Evaluate(VirtualTime{2.0, 1.0, 0.0}, true);
  EXPECT_EQ(flying.mode, TargetMode::kFollowing);

  target.ClearTrajectory();
  EXPECT_EQ(target.Evaluate(VirtualTime{2.0, 1.0, 0.0}, true).mode, TargetMode::kHover);
}

TEST(VirtualTargetTest, NonFiniteVirtualTimeStopsAtTheLastPosition) {
  VirtualTarget target = MakeTarget(CurvedTrajectory());
  const TargetCommand good = target.Evaluate(VirtualTime{2.5, 1.1, 0.1}, true);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const VirtualTime& bad : {VirtualTime{nan, 1, 0}, VirtualTime{2, nan, 0},
                                 VirtualTime{2, 1, nan}, VirtualTime{inf, 1, 0},
                                 VirtualTime{2, -inf, 0}}) {
    const TargetCommand c = target.Evaluate(bad, true);
    EXPECT_EQ(c.status, TargetStatus::kNotFinite);
    EXPECT_EQ(c.mode, TargetMode::kFollowing);
    EXPECT_EQ(c.p_W, good.p_W);
    EXPECT_EQ(c.v_W, Eigen::Vector3d::Zero());
    EXPECT_EQ(c.a_W, Eigen::Vector3d::Zero());
  }
}

TEST(VirtualTargetTest, RejectsBadInputsAtSetUp) {
  VirtualTargetParams params;
  params.a_brake = 0.0;
  EXPECT_THROW(VirtualTarget{params}, std::invalid_argument);
  params.a_brake = std::nan("");
  EXPECT_THROW(VirtualTarget{params}, std::invalid_argument);

  VirtualTarget target = MakeTarget(CurvedTrajectory());
  planner::Segment broken = test::CurvedSegment();
  broken.timing = {1.0, 1.0, 1.0};  // ζ(1) = T ≠ 1
  EXPECT_TRUE(target.SetTrajectory(planner::Trajectory({broken})).has_value());
  EXPECT_TRUE(target.SetTrajectory(planner::Trajectory()).has_value());
  // The good trajectory stays in use.
  EXPECT_TRUE(target.has_trajectory());
  EXPECT_DOUBLE_EQ(target.duration(), kCurveDuration);
}

TEST(VirtualTargetTest, BrakeDefaultsToThePlanningAccelerationLimit) {
  planner::Limits limits;
  EXPECT_EQ(VirtualTargetParams{}.a_brake, 0.5 * limits.a_d_max);
  limits.a_d_max = 2.5;
  EXPECT_EQ(VirtualTargetParams::FromLimits(limits).a_brake, 1.25);
}

// Hover, braking and holding touch no heap. (Following calls Trajectory::Evaluate, whose
// allocations belong to the planner room.)
TEST(VirtualTargetTest, NonFollowingModesDoNotAllocate) {
  VirtualTarget target = MakeTarget(CurvedTrajectory());
  const double T = target.duration();
  // Results are checked after the counted window: a failing EXPECT may allocate.
  const std::size_t before = test::AllocationCount();
  const TargetCommand hover = target.Evaluate(VirtualTime{0.0, 1.0, 0.0}, false);
  const TargetCommand braking = target.Evaluate(VirtualTime{T + 0.1, 1.0, 0.0}, true);
  const TargetCommand holding = target.Evaluate(VirtualTime{T + 100.0, 1.0, 0.0}, true);
  const TargetCommand bad = target.Evaluate(VirtualTime{std::nan(""), 1.0, 0.0}, true);
  const std::size_t after = test::AllocationCount();
  EXPECT_EQ(after, before);
  EXPECT_EQ(hover.mode, TargetMode::kHover);
  EXPECT_EQ(braking.mode, TargetMode::kBraking);
  EXPECT_EQ(holding.mode, TargetMode::kHolding);
  EXPECT_EQ(bad.status, TargetStatus::kNotFinite);
}

}  // namespace
}  // namespace fleet::vehicle
