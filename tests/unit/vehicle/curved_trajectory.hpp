#pragma once
/// A curved test trajectory shared by the vehicle tests: one quintic Bézier segment with the
/// timing law θ = [0, 1.5/T, 1.5/T] (starts at rest, ζ(1) = T·3/T/3 = 1).

#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/trajectory.hpp"

namespace fleet::vehicle::test {

inline constexpr double kCurveDuration = 6.0;  // T [s]; peak speed ≈ 5 m/s, peak |a| ≈ 2 m/s²

inline planner::Segment CurvedSegment(double T = kCurveDuration) {
  planner::Segment segment;
  segment.duration = T;
  segment.spatial = {Eigen::Vector3d(0, 0, 2),   Eigen::Vector3d(4, 0, 2),
                     Eigen::Vector3d(8, 1, 2.5), Eigen::Vector3d(11, 4, 3),
                     Eigen::Vector3d(12, 8, 3),  Eigen::Vector3d(12, 12, 3)};
  segment.timing = {0.0, 1.5 / T, 1.5 / T};
  return segment;
}

inline planner::Trajectory CurvedTrajectory(double T = kCurveDuration) {
  return planner::Trajectory(std::vector<planner::Segment>{CurvedSegment(T)});
}

}  // namespace fleet::vehicle::test
