#pragma once
/// The exact re-check of a fleet plan against its mission's constraints, with certified bounds
/// (never sampling). A plan is only called feasible when this finds nothing.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "config/loader/mission.hpp"
#include "planner/trajectory/trajectory.hpp"
#include "config/loader/plan_file.hpp"

namespace fleet::planner {

/// Tolerances of the re-check (all far above the rounding of the constructions, far below
/// anything a vehicle could notice).
inline constexpr double kSpeedTolerance = 1e-6;        ///< boundary speeds [m/s]
inline constexpr double kDirectionTolerance = 1e-6;    ///< boundary tangent directions [rad]
inline constexpr double kJoinVelocityTolerance = 1e-6; ///< velocity jump at a join, per m/s of speed
/// |a(T_d)| at a goal with zero_acceleration, per m/s² of a_d_max (the solver meets it to rounding).
inline constexpr double kGoalAccelerationTolerance = 1e-6;
/// Certified extrema are computed to this fraction of the limit they are compared with.
inline constexpr double kCheckRelativeTolerance = 1e-9;

/// Certified figures of a plan (over every segment of every vehicle).
struct PlanMeasures {
  /// Lower bound of the minimum separation over all pairs: over time for temporal
  /// deconfliction (Eq. 12), between the whole paths for spatial [m]; +inf for one vehicle.
  double min_separation = std::numeric_limits<double>::infinity();
  std::uint16_t closest_a = 0;   ///< ids of the pair attaining it
  std::uint16_t closest_b = 0;
  double closest_time = 0.0;     ///< temporal: planning time t_d of the closest approach [s]
  std::vector<double> max_speed;         ///< per plan vehicle (plan order), upper bound [m/s]
  std::vector<double> max_acceleration;  ///< per plan vehicle, upper bound [m/s²]
};

/// Certified measures of a plan whose segments pass Trajectory::Check.
PlanMeasures MeasurePlan(const mission::FleetPlan& plan, mission::Deconfliction deconfliction);

/// Certified minimum separation of two vehicles' trajectories over their common time [0, min T]
/// (temporal, Eq. 12; segment boundaries of both are merged), or between their whole paths
/// (spatial). Returns the lower bound [m]; *at_time (if given) receives t_d of the attained
/// minimum (temporal only).
double CertifiedSeparation(const std::vector<Segment>& a, const std::vector<Segment>& b,
                           mission::Deconfliction deconfliction, double tolerance,
                           double* at_time = nullptr);

/// Certified figures of a trajectory (detours included) over [t_a, t_b] of trajectory time, on its
/// exact Bézier pieces (TrajectoryCurves): upper bounds of the speed and the acceleration, and the
/// lower bound of its separation from each of `others` at equal times (temporal, Eq. 12).
struct WindowFigures {
  double max_speed = 0.0;          ///< [m/s]
  double max_acceleration = 0.0;   ///< [m/s²]
  double min_separation = std::numeric_limits<double>::infinity();  ///< [m]
};
WindowFigures CertifyWindow(const Trajectory& trajectory, const std::vector<Trajectory>& others, double t_a,
                            double t_b, double tolerance);

/// Every constraint of the plan that does not hold, each with its numbers (empty: the plan
/// satisfies the mission). Checks CheckPlanAgainstMission (ids, Trajectory::Check: θ_k ≥ 0 and
/// ζ(1) = 1, equal durations, positions at start, goal and route end), then per vehicle the
/// boundary speeds and (where the course is given) directions of Eq. (7), where the goal has
/// zero_acceleration |a| ≤ kGoalAccelerationTolerance · a_d_max at the end of the transition
/// (the first segment, whatever follows it), C¹ joins between
/// segments, the upper bounds of v ≤ v_d_max and a² ≤ a_d_max² (Eqs. 9–11, every segment) and per
/// pair the lower bound of the separation ≥ E_d (Eq. 12 or spatial, per mission.deconfliction),
/// e.g. "vehicles 1-2: separation 1.2 m < E_d 2 m (at t_d = 3.5 s)". A vehicle's detours (an
/// inspection of a point of interest) are checked over their windows with CertifyWindow: speed,
/// acceleration and the separation from every other vehicle (at equal times).
std::vector<std::string> CheckPlanConstraints(const mission::FleetPlan& plan,
                                              const mission::Mission& mission);

}  // namespace fleet::planner
