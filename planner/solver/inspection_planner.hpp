#pragma once
/// A point of interest inspected during a road sweep (the article's UAV 3 leaving its lane to
/// inspect a secondary road): an additive Bézier detour (planner::Detour) on the inspecting
/// vehicle's trajectory that passes through the point at the time its lane comes closest to
/// it, and re-converges to the lane C² (first and last three control points zero) in time with
/// the fleet, which flies on untouched.
///
/// Δ(s) = h Σ_{k=3}^{n−3} b^n_k(s) on [t* − W/2, t* + W/2] (clamped inside the sweep), with h
/// chosen so that p(t*) + Δ(s*) is the point exactly; t* is the certified closest approach
/// of the lane to the point (MinDistanceToPoint of each sweep segment's trajectory curve). The
/// window W grows from a few seconds until the detoured trajectory is certified, piece by piece
/// on its exact Bézier pieces (TrajectoryCurves, Bernstein bounds and subdivision): speed
/// ≤ (1 − margin) v_d_max, acceleration ≤ (1 − margin) a_d_max, and separation from every other
/// vehicle's trajectory ≥ (1 + margin) E_d (so a runtime avoidance detour of Δp ≤ E_d − E by anyone
/// still keeps E).

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/limits.hpp"
#include "planner/trajectory/trajectory.hpp"

namespace fleet::planner {

struct InspectionPlan {
  std::optional<Detour> detour;  ///< empty: none found (see why)
  double closest_time = 0.0;     ///< t* on the lane [s], trajectory time
  double lane_distance = 0.0;    ///< the lane's certified closest approach to the point [m]
  double pass_distance = 0.0;    ///< |p_new(t*) − point| [m]
  double peak_speed = 0.0;       ///< certified over the window [m/s]
  double peak_acceleration = 0.0;  ///< certified over the window [m/s²]
  double min_separation = 0.0;   ///< certified, from the others over the window [m]
  std::string why;
};

/// Plans the inspection of `point` by the vehicle flying `own`, between trajectory times
/// sweep_start and own.duration(). `others` are the other vehicles' trajectories (detours
/// included). Never throws.
InspectionPlan PlanInspection(const Trajectory& own, double sweep_start, const std::vector<Trajectory>& others,
                              const Eigen::Vector3d& point, double radius, const Limits& limits, double E_d,
                              double margin = 1e-3);

}  // namespace fleet::planner
