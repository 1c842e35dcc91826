#pragma once
/// Test trajectories and obstacles shared by the collision-avoidance tests.

#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/trajectory.hpp"
#include "vehicle/core/obstacle_tracker.hpp"

namespace fleet::vehicle::test {

/// A straight segment from `from` to `to` in T seconds at constant speed (θ = 1/T: ζ = τ).
inline planner::Segment StraightSegment(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double T) {
  planner::Segment segment;
  segment.duration = T;
  for (int k = 0; k < 6; ++k) segment.spatial[static_cast<std::size_t>(k)] = from + (to - from) * (k / 5.0);
  segment.timing = {1.0 / T, 1.0 / T, 1.0 / T};
  return segment;
}

/// Along x at 5 m/s and z = 2 from x = 0 to x = 100 (20 s), as two 10 s segments.
inline planner::Trajectory StraightTrajectory() {
  return planner::Trajectory(std::vector<planner::Segment>{
      StraightSegment(Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(50, 0, 2), 10.0),
      StraightSegment(Eigen::Vector3d(50, 0, 2), Eigen::Vector3d(100, 0, 2), 10.0)});
}

/// An obstacle moving with constant velocity v that is at `p_at` at time `t_at`, predicted
/// over [t0, t0 + horizon].
inline ObstaclePrediction MovingObstacle(const Eigen::Vector3d& p_at, double t_at, const Eigen::Vector3d& v,
                                         double t0, double horizon, double radius) {
  ObstaclePrediction o;
  o.id = 1;
  o.t0 = t0;
  o.t1 = t0 + horizon;
  o.p_W = p_at + (t0 - t_at) * v;
  o.v_W = v;
  o.curve.col(0) = o.p_W;
  o.curve.col(1) = o.p_W + horizon * v;
  o.radius = radius;
  return o;
}

inline ObstaclePrediction StaticObstacle(const Eigen::Vector3d& p, double t0, double horizon, double radius) {
  ObstaclePrediction o = MovingObstacle(p, t0, Eigen::Vector3d::Zero(), t0, horizon, radius);
  o.is_static = true;
  return o;
}

}  // namespace fleet::vehicle::test
