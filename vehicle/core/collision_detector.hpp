#pragma once
/// Collision detection against one predicted obstacle ("Detection", Eqs. 27–28).
///
///   in range:   |p_c(t) − p_o(t)| = |p_d(γ(t)) − p_o(t)| ≤ d_s                         (Eq. 27)
///   on course:  min_{γ,t} |p_d(γ) − p_o(t)| ≤ d_safe + radius, attained at (γ_col, t_col)
///   Δt_v = |(γ_col − γ(t)) − (t_col − t)|,  must avoid when Δt_v < t_sep               (Eq. 28)
///
/// γ and t are independent: (γ_col, t_col) locate the point where the two PATHS meet; Δt_v is
/// how far apart in time (at γ̇ = 1) the vehicle and the obstacle pass it. The minimum is over
/// the remaining path γ ∈ [γ_now, min(γ_now + horizon, duration)] and t ∈ [t_now, t_now +
/// horizon], certified per piece (segment ∩ detours) by MinDistanceSolver::BetweenCurves of the
/// degree-15 trajectory curve and the degree-1 obstacle line (ToPoint for a static obstacle);
/// nothing is sampled.
///
/// Besides the article's crossing test, the time-aligned closest approach
/// min_t |p_d(γ_now + t − t_now) − p_o(t)| (Eq. 31 at γ̇ = 1) is certified too: an obstacle
/// moving along the path meets the vehicle although the crossing point the minimum happens to
/// pick may be far apart in time; then `time_aligned_conflict` makes it must_avoid as well.

#include <limits>

#include <Eigen/Core>

#include "vehicle/core/avoidance_settings.hpp"
#include "planner/trajectory/trajectory.hpp"
#include "planner/trajectory/trajectory_curves.hpp"
#include "vehicle/core/obstacle_tracker.hpp"

namespace fleet::vehicle {

// The exact Bézier pieces of a trajectory (planner/trajectory/trajectory_curves.hpp): the vehicle's
// detection, analysis and replanning all work on them.
using planner::DetourCurve;
using planner::ElevateInPlace;
using planner::PieceCurve;
using planner::RestrictBezier;
using planner::RestrictInto;
using planner::TrajectoryCurves;
using planner::kMaxPieceColumns;


struct CollisionParams {
  /// d_s [m] (Eq. 27), > 0: the range of the vehicle's sensor (a parameter of the simulated
  /// sensor, told by the loader); ∞, the default: every sensed obstacle is in range.
  double detection_range = std::numeric_limits<double>::infinity();
  double d_safe = AvoidanceSettings{}.d_safe;    ///< d_safe [m]: clearance required to the obstacle's surface
  double t_sep = AvoidanceSettings{}.t_sep;      ///< t_sep [s] (Eq. 28), > 0
  double horizon = AvoidanceSettings{}.horizon;  ///< look-ahead in γ and in t [s], > 0
  double tolerance = 0.01;        ///< of the certified minimum distances [m], > 0
};

struct CollisionPrediction {
  bool in_range = false;   ///< Eq. (27): |p_d(γ_now) − p_o(t_now)| ≤ d_s
  bool on_course = false;  ///< certified min over (γ, t) ≤ d_safe + radius (the lower bound is used)
  /// in_range ∧ on_course ∧ (Δt_v < t_sep ∨ time_aligned_conflict) for a moving obstacle;
  /// in_range ∧ on_course for a static one.
  bool must_avoid = false;
  double gamma_col = 0.0;       ///< γ_col [s of trajectory time], where the minimum is attained
  double t_col = 0.0;           ///< t_col [s]; static obstacle: t_now + (γ_col − γ_now)
  double distance_lower = 0.0;  ///< certified bracket of min_{γ,t} |p_d(γ) − p_o(t)| [m]
  double distance_upper = 0.0;  ///< (centre to centre; ∞ when no path remains)
  double delta_t_v = 0.0;       ///< Δt_v [s] (Eq. 28); 0 for a static obstacle
  /// sign((γ_col − γ) − (t_col − t)), ties +1: +1 the obstacle reaches p_col first, so the
  /// mission must SLOW down (Eq. 30: γ̈_d = −γ̈_max · sign); −1 the vehicle gets there first and
  /// must speed up. 0 for a static obstacle.
  int sign = 0;
  bool is_static = false;
  /// Certified lower bound of the time-aligned distance min_t |p_d(γ_now + t − t_now) − p_o(t)|
  /// over the horizon [m], at γ = gamma_time_aligned.
  double time_aligned_distance_lower = 0.0;
  double gamma_time_aligned = 0.0;
  bool time_aligned_conflict = false;  ///< time_aligned_distance_lower ≤ d_safe + radius
};

/// Detection for `obstacle` at clock time t_now with the vehicle's virtual time γ_now.
/// Returns all-false for an empty trajectory or non-finite inputs.
CollisionPrediction DetectCollision(const planner::Trajectory& desired, double gamma_now,
                                    double t_now, const ObstaclePrediction& obstacle,
                                    const CollisionParams& params);

/// The same with the trajectory's Bézier pieces composed once and kept (`curves` of `desired`):
/// what the control tick calls, so the segments are not composed again every tick.
CollisionPrediction DetectCollision(const TrajectoryCurves& curves, const planner::Trajectory& desired,
                                    double gamma_now, double t_now, const ObstaclePrediction& obstacle,
                                    const CollisionParams& params);

}  // namespace fleet::vehicle
