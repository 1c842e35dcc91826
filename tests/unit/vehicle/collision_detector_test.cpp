#include "vehicle/core/collision_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "avoidance_scenes.hpp"
#include "curved_trajectory.hpp"

namespace fleet::vehicle {
namespace {

using test::MovingObstacle;
using test::StaticObstacle;
using test::StraightTrajectory;

constexpr double kStep = 1e-3;  // [s] of trajectory time between dense samples
// A dense minimum overestimates the true one by at most (speed ≤ 5 m/s) × kStep / 2.
constexpr double kSamplingError = 5.0 * kStep;
constexpr double kTimeTolerance = 0.01;  // [s] of γ_col, t_col on transversal crossings

// Independent evaluation: min over a dense γ grid of the closed-form distance from p_d(γ) to
// the obstacle's segment p_o([t_now, t_now + horizon]) (point to line segment).
struct Sampled {
  double distance = std::numeric_limits<double>::infinity();
  double gamma = 0.0;
  double t = 0.0;
  double time_aligned = std::numeric_limits<double>::infinity();
};

Sampled DenseMinimum(const planner::Trajectory& trajectory, double gamma_now, double t_now,
                     const ObstaclePrediction& o, const CollisionParams& params) {
  Sampled out;
  const double gamma_end = std::min(gamma_now + params.horizon, trajectory.duration());
  const Eigen::Vector3d a = o.curve.col(0) + (t_now - o.t0) * o.v_W;
  for (double gamma = gamma_now; gamma <= gamma_end + 1e-12; gamma += kStep) {
    const Eigen::Vector3d q = trajectory.Evaluate(gamma).p_W;
    double dt = 0.0;
    if (o.v_W.squaredNorm() > 0.0) dt = std::clamp((q - a).dot(o.v_W) / o.v_W.squaredNorm(), 0.0, params.horizon);
    const double d = (q - (a + dt * o.v_W)).norm();
    if (d < out.distance) out = Sampled{d, gamma, t_now + dt, out.time_aligned};
    out.time_aligned = std::min(out.time_aligned, (q - (a + (gamma - gamma_now) * o.v_W)).norm());
  }
  return out;
}

// The certified bracket contains the dense minimum (up to sampling), and is tight.
void ExpectMatchesDense(const CollisionPrediction& c, const Sampled& s, const CollisionParams& params) {
  EXPECT_LE(c.distance_lower, s.distance + 1e-12);
  EXPECT_LE(c.distance_upper - c.distance_lower, params.tolerance + 1e-12);
  EXPECT_GE(c.distance_upper, s.distance - kSamplingError);
  EXPECT_LE(c.time_aligned_distance_lower, s.time_aligned + 1e-12);
  EXPECT_GE(c.time_aligned_distance_lower, s.time_aligned - params.tolerance - kSamplingError);
}

TEST(CollisionDetectorTest, CrossingAtTheSameTimeMustBeAvoided) {
  // The vehicle passes x = 50 (the segment join) at γ = 10; the obstacle crosses there at t = 10.
  const planner::Trajectory trajectory = StraightTrajectory();
  const CollisionParams params;
  const double t_now = 8.0, gamma_now = 8.0;
  const ObstaclePrediction o = MovingObstacle({50, 0, 2}, 10.0, {0, 2, 0}, t_now, params.horizon, 0.5);
  const CollisionPrediction c = DetectCollision(trajectory, gamma_now, t_now, o, params);
  const Sampled s = DenseMinimum(trajectory, gamma_now, t_now, o, params);
  ExpectMatchesDense(c, s, params);
  EXPECT_TRUE(c.in_range);
  EXPECT_TRUE(c.on_course);
  EXPECT_TRUE(c.must_avoid);
  EXPECT_FALSE(c.is_static);
  EXPECT_NEAR(c.gamma_col, 10.0, kTimeTolerance);
  EXPECT_NEAR(c.t_col, 10.0, kTimeTolerance);
  EXPECT_NEAR(c.delta_t_v, 0.0, 2 * kTimeTolerance);
  EXPECT_TRUE(c.time_aligned_conflict);
}

TEST(CollisionDetectorTest, DeltaTvAndSignMatchTheDenseCollisionPoint) {
  const planner::Trajectory trajectory = StraightTrajectory();
  const CollisionParams params;
  const double t_now = 8.0, gamma_now = 8.0;
  // Obstacle at the crossing 1 s before the vehicle: it gets there first, the mission must slow (+1).
  // 1 s after: the vehicle is first and must speed up (−1). 3 s after: Δt_v ≥ t_sep, no action.
  struct Case { double t_obstacle; int sign; bool must_avoid; };
  for (const Case& k : {Case{9.0, +1, true}, Case{11.0, -1, true}, Case{13.0, -1, false}}) {
    SCOPED_TRACE(k.t_obstacle);
    const ObstaclePrediction o = MovingObstacle({50, 0, 2}, k.t_obstacle, {0, 2, 0}, t_now, params.horizon, 0.5);
    const CollisionPrediction c = DetectCollision(trajectory, gamma_now, t_now, o, params);
    const Sampled s = DenseMinimum(trajectory, gamma_now, t_now, o, params);
    ExpectMatchesDense(c, s, params);
    const double dense_delta = (s.gamma - gamma_now) - (s.t - t_now);
    EXPECT_NEAR(c.gamma_col, s.gamma, kTimeTolerance);
    EXPECT_NEAR(c.t_col, s.t, kTimeTolerance);
    EXPECT_NEAR(c.delta_t_v, std::abs(dense_delta), 2 * kTimeTolerance);
    EXPECT_NEAR(c.delta_t_v, std::abs(10.0 - k.t_obstacle), 2 * kTimeTolerance);
    EXPECT_EQ(c.sign, k.sign);
    EXPECT_EQ(c.must_avoid, k.must_avoid);
    EXPECT_TRUE(c.on_course);
  }
}

TEST(CollisionDetectorTest, HeadOnAlongThePathIsCaughtByTheTimeAlignedDistance) {
  // The obstacle flies down the path towards the vehicle: the paths coincide, so the crossing
  // point the minimum picks is arbitrary; the time-aligned distance sees the meeting.
  const planner::Trajectory trajectory = StraightTrajectory();
  const CollisionParams params;
  const ObstaclePrediction o = MovingObstacle({52, 0, 2}, 8.0, {-3, 0, 0}, 8.0, params.horizon, 0.5);
  const CollisionPrediction c = DetectCollision(trajectory, 8.0, 8.0, o, params);
  ExpectMatchesDense(c, DenseMinimum(trajectory, 8.0, 8.0, o, params), params);
  EXPECT_TRUE(c.in_range);
  EXPECT_TRUE(c.on_course);
  EXPECT_TRUE(c.time_aligned_conflict);
  EXPECT_TRUE(c.must_avoid);
}

TEST(CollisionDetectorTest, SlowObstacleBesideThePathIsCaughtByTheTimeAlignedDistance) {
  // It creeps across 7 s after the vehicle passes the crossing (Δt_v ≥ t_sep), but when the
  // vehicle passes it is only 1.4 m from the path (< d_safe + radius = 1.5 m).
  const planner::Trajectory trajectory = StraightTrajectory();
  const CollisionParams params;
  const ObstaclePrediction o = MovingObstacle({50, -1.4, 2}, 10.0, {0, 0.2, 0}, 8.0, params.horizon, 0.5);
  const CollisionPrediction c = DetectCollision(trajectory, 8.0, 8.0, o, params);
  const Sampled s = DenseMinimum(trajectory, 8.0, 8.0, o, params);
  ExpectMatchesDense(c, s, params);
  EXPECT_NEAR(c.delta_t_v, 7.0, 2 * kTimeTolerance);
  EXPECT_NEAR(s.time_aligned, 1.4, kSamplingError);
  EXPECT_TRUE(c.time_aligned_conflict);
  EXPECT_TRUE(c.must_avoid);
}

TEST(CollisionDetectorTest, ObstaclePassingAboveIsAMiss) {
  const planner::Trajectory trajectory = StraightTrajectory();
  const CollisionParams params;
  const ObstaclePrediction o = MovingObstacle({50, 0, 7}, 10.0, {0, 2, 0}, 8.0, params.horizon, 0.5);
  const CollisionPrediction c = DetectCollision(trajectory, 8.0, 8.0, o, params);
  ExpectMatchesDense(c, DenseMinimum(trajectory, 8.0, 8.0, o, params), params);
  EXPECT_NEAR(c.distance_upper, 5.0, params.tolerance);
  EXPECT_TRUE(c.in_range);
  EXPECT_FALSE(c.on_course);
  EXPECT_FALSE(c.must_avoid);
}

TEST(CollisionDetectorTest, StaticObstacleOnThePath) {
  const planner::Trajectory trajectory = StraightTrajectory();
  const CollisionParams params;
  const double t_now = 10.0, gamma_now = 10.0;  // vehicle at x = 50, obstacle 10 m ahead
  const ObstaclePrediction o = StaticObstacle({60, 0.5, 2}, t_now, params.horizon, 0.5);
  const CollisionPrediction c = DetectCollision(trajectory, gamma_now, t_now, o, params);
  ExpectMatchesDense(c, DenseMinimum(trajectory, gamma_now, t_now, o, params), params);
  EXPECT_TRUE(c.is_static);
  EXPECT_TRUE(c.in_range);
  EXPECT_TRUE(c.on_course);
  EXPECT_TRUE(c.must_avoid);
  EXPECT_NEAR(c.distance_upper, 0.5, params.tolerance);
  EXPECT_NEAR(c.gamma_col, 12.0, kTimeTolerance);
  EXPECT_NEAR(c.t_col, t_now + 2.0, kTimeTolerance);
  EXPECT_EQ(c.sign, 0);
}

TEST(CollisionDetectorTest, ObstacleBehindIsNotOnCourse) {
  const planner::Trajectory trajectory = StraightTrajectory();
  const CollisionParams params;
  // Vehicle at x = 40 (γ = 8): a static obstacle at x = 30 on the flown part, and one that
  // follows the path behind it more slowly.
  for (const ObstaclePrediction& o : {StaticObstacle({30, 0, 2}, 8.0, params.horizon, 0.5),
                                      MovingObstacle({32, 0, 2}, 8.0, {2, 0, 0}, 8.0, params.horizon, 0.5)}) {
    const CollisionPrediction c = DetectCollision(trajectory, 8.0, 8.0, o, params);
    ExpectMatchesDense(c, DenseMinimum(trajectory, 8.0, 8.0, o, params), params);
    EXPECT_TRUE(c.in_range);
    EXPECT_GT(c.time_aligned_distance_lower, 8.0 - params.tolerance);
    EXPECT_FALSE(c.must_avoid) << "distance " << c.distance_lower;
  }
  // The static one is 10 m from the remaining path: not on course at all.
  EXPECT_FALSE(DetectCollision(trajectory, 8.0, 8.0, StaticObstacle({30, 0, 2}, 8.0, 20, 0.5), params).on_course);
}

TEST(CollisionDetectorTest, OutOfRangeIsNotAvoidedYet) {
  const planner::Trajectory trajectory = StraightTrajectory();
  CollisionParams params;
  params.detection_range = 15.0;  // the sensor's range (the default, ∞, gates nothing)
  const ObstaclePrediction o = MovingObstacle({50, 0, 2}, 10.0, {0, 2, 0}, 0.0, params.horizon, 0.5);
  const CollisionPrediction c = DetectCollision(trajectory, 0.0, 0.0, o, params);  // 54 m apart
  EXPECT_FALSE(c.in_range);
  EXPECT_TRUE(c.on_course);
  EXPECT_FALSE(c.must_avoid);
  CollisionParams wide = params;
  wide.detection_range = 60.0;
  EXPECT_TRUE(DetectCollision(trajectory, 0.0, 0.0, o, wide).must_avoid);
}

TEST(CollisionDetectorTest, CurvedTrajectoryRandomObstaclesMatchDenseSampling) {
  const planner::Trajectory trajectory = test::CurvedTrajectory();
  CollisionParams params;
  params.horizon = 6.0;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 12; ++i) {
    SCOPED_TRACE(i);
    const Eigen::Vector3d p(6 + 6 * u(rng), 6 + 6 * u(rng), 2.5 + u(rng));
    const Eigen::Vector3d v(2 * u(rng), 2 * u(rng), 0.3 * u(rng));
    const double gamma_now = 1.0 + u(rng);
    const ObstaclePrediction o = MovingObstacle(p, gamma_now, v, gamma_now, params.horizon, 0.3);
    const CollisionPrediction c = DetectCollision(trajectory, gamma_now, gamma_now, o, params);
    ExpectMatchesDense(c, DenseMinimum(trajectory, gamma_now, gamma_now, o, params), params);
  }
}

TEST(CollisionDetectorTest, DetoursOfTheDesiredTrajectoryAreIncluded) {
  // A detour lifting the path 3 m around x = 50: the crossing obstacle at z = 2 then misses.
  planner::Detour lift;
  lift.start = 5.0;
  lift.duration = 10.0;
  lift.offset = Eigen::Matrix3Xd::Zero(3, 12);
  for (int k = 3; k <= 8; ++k) lift.offset(2, k) = 3.0;
  const planner::Trajectory trajectory = StraightTrajectory().WithDetour(lift);
  ASSERT_FALSE(trajectory.Check().has_value());
  const CollisionParams params;
  const ObstaclePrediction o = MovingObstacle({50, 0, 2}, 10.0, {0, 2, 0}, 8.0, params.horizon, 0.5);
  const CollisionPrediction c = DetectCollision(trajectory, 8.0, 8.0, o, params);
  ExpectMatchesDense(c, DenseMinimum(trajectory, 8.0, 8.0, o, params), params);
  EXPECT_GT(c.distance_lower, 2.0);
  EXPECT_FALSE(c.must_avoid);
}

TEST(CollisionDetectorTest, NoPathLeftOrEmptyTrajectoryIsNoCollision) {
  const CollisionParams params;
  const ObstaclePrediction o = StaticObstacle({100, 0, 2}, 20.0, params.horizon, 0.5);
  EXPECT_FALSE(DetectCollision(StraightTrajectory(), 25.0, 25.0, o, params).must_avoid);
  EXPECT_FALSE(DetectCollision(planner::Trajectory(), 0.0, 0.0, o, params).must_avoid);
}

}  // namespace
}  // namespace fleet::vehicle
