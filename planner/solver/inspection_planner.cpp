#include "planner/solver/inspection_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "planner/trajectory/bernstein_bounds.hpp"
#include "planner/trajectory/bezier.hpp"
#include "planner/trajectory/inspection_leg.hpp"
#include "planner/trajectory/min_distance.hpp"
#include "planner/trajectory/timing_law.hpp"
#include "planner/solver/plan_check.hpp"

namespace fleet::planner {

namespace {

constexpr double kDistanceTolerance = 1e-4;  // [m]

std::string Num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", value);
  return buffer;
}

}  // namespace

InspectionPlan PlanInspection(const Trajectory& own, double sweep_start, const std::vector<Trajectory>& others,
                              const Eigen::Vector3d& point, double radius, const Limits& limits, double E_d,
                              double margin) {
  InspectionPlan plan;
  if (own.empty() || !(sweep_start < own.duration()) || !point.allFinite()) {
    plan.why = "no sweep to leave (or a point that is not finite)";
    return plan;
  }
  // t*: the certified closest approach of the lane (from the sweep's start on) to the point.
  double start = 0.0;
  plan.lane_distance = std::numeric_limits<double>::infinity();
  for (const Segment& segment : own.segments()) {
    const double end = start + segment.duration;
    if (end > sweep_start + 1e-9) {
      const PointDistance d = MinDistanceToPoint(TrajectoryCurve(segment), point, kDistanceTolerance);
      const double t = start + d.s * segment.duration;
      if (t >= sweep_start && d.distance_upper < plan.lane_distance) {
        plan.lane_distance = d.distance_upper;
        plan.closest_time = t;
      }
    }
    start = end;
  }
  if (!std::isfinite(plan.lane_distance)) {
    plan.why = "the point is nearest to the lane before the sweep begins";
    return plan;
  }
  const double t_star = plan.closest_time;
  const Eigen::Vector3d reach = point - own.Evaluate(t_star).p_W;
  std::string last = "no window fits inside the sweep";
  for (const double window : kInspectionWindows) {
    const double room = own.duration() - sweep_start;
    if (window > room) break;
    const double begin = std::clamp(t_star - 0.5 * window, sweep_start, own.duration() - window);
    const std::optional<Detour> leg = InspectionLeg(own, begin, window, t_star, point);
    if (!leg) continue;  // t* too near an end of the window
    const Detour& detour = *leg;
    const Trajectory flown = own.WithDetour(detour);
    if (const auto why = flown.Check()) {
      last = "window " + Num(window) + " s: " + *why;
      continue;
    }
    const WindowFigures peaks = CertifyWindow(flown, others, begin, begin + window, kDistanceTolerance);
    const double pass = (flown.Evaluate(t_star).p_W - point).norm();
    if (peaks.max_speed <= (1.0 - margin) * limits.v_d_max && peaks.max_acceleration <= (1.0 - margin) * limits.a_d_max &&
        peaks.min_separation >= (1.0 + margin) * E_d && pass <= radius) {
      plan.detour = detour;
      plan.pass_distance = pass;
      plan.peak_speed = peaks.max_speed;
      plan.peak_acceleration = peaks.max_acceleration;
      plan.min_separation = peaks.min_separation;
      return plan;
    }
    last = "window " + Num(window) + " s: peak speed " + Num(peaks.max_speed) + " m/s (v_d_max " + Num(limits.v_d_max) +
           "), acceleration " + Num(peaks.max_acceleration) + " m/s² (a_d_max " + Num(limits.a_d_max) +
           "), separation " + Num(peaks.min_separation) + " m (E_d " + Num(E_d) + ")";
  }
  plan.why = "point " + Num(reach.norm()) + " m off the lane at t = " + Num(t_star) + " s: no detour; last " + last;
  return plan;
}

}  // namespace fleet::planner
