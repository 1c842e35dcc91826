#pragma once
/// The follow-on segments of a multi-segment mission (docs/mission_file.md, `route`): after its transition
/// each vehicle flies PH quintic segments through its route points.
///
/// Per vehicle and join: the tangent at the goal is the transition's end direction, at an
/// interior route point the bisector of the two adjacent chords, at the last point the last
/// chord's direction; the speed at every join (and at the end) is the goal speed, so the
/// trajectory is C¹ in position and velocity. Route segment k has one duration T_k common to all
/// vehicles (so every vehicle's segments cover the same total time and line up in time): the
/// largest over vehicles of the shortest duration each can fly within its limits. Each vehicle's
/// segment is chosen (end-derivative magnitude and free angles, shortest arc first) so that the
/// certified max speed and acceleration (Eqs. 9–11) at T_k stay within the limits tightened by
/// `margin`, with θ_1 ≥ 0 and ζ(1) = 1.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/trajectory.hpp"
#include "config/loader/mission.hpp"

namespace fleet::planner {

struct RouteVehicle {
  std::uint16_t id = 0;
  /// The goal, then the route points after it (at least two points), world frame [m].
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d t_goal = Eigen::Vector3d::UnitX();  ///< unit tangent at the goal
  double speed = 0.0;   ///< the goal speed: speed at every join and at the end [m/s]
  mission::Limits limits;
};

struct RoutePlan {
  std::vector<std::vector<Segment>> segments;  ///< per vehicle (input order), one per route leg
  std::optional<std::string> error;            ///< why no plan, with numbers
};

/// Plans the route legs of all vehicles (each must have the same number of points).
RoutePlan PlanRoutes(const std::vector<RouteVehicle>& vehicles, double margin = 1e-3);

/// Unit tangents at each of `points` (size ≥ 2): t_first at the first, chord bisectors inside,
/// the last chord's direction at the end.
std::vector<Eigen::Vector3d> RouteTangents(const std::vector<Eigen::Vector3d>& points,
                                           const Eigen::Vector3d& t_first);

}  // namespace fleet::planner
