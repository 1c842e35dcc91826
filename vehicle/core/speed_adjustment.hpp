#pragma once
/// Collision avoidance by speed adjustment ("Analysis", Eq. 29, and "Avoidance", Eq. 30).
///
/// Eq. (30) drives γ̈_d = −γ̈_max sign((γ_col − γ) − (t_col − t)) until the virtual-time
/// separation at the collision point exceeds t_sep, then k₁(1 − γ̇_d) brings γ̇_d back to 1. Here
/// that is planned up front as a PaceProfile (ramp at ∓accel_fraction·γ̈_max, hold, ramp back):
/// the vehicle, flying γ̇ = γ̇_d from (t_now, γ_now), reaches γ_col at t_arrive, the root of
///   γ_now + (t − t_now) + profile.Offset(t) = γ_col,
/// and the profile is the smallest (a shorter ramp without hold, else the full ramp and the
/// shortest hold) that makes |t_arrive − t_col| ≥ t_sep + margin: in closed form when the
/// profile ends before the vehicle reaches γ_col, else by bisection on the exact arrival time
/// (the separation grows monotonically with the profile's size).
///
/// Feasible: such a profile exists with γ̇_d inside [γ̇_min, γ̇_max] (at most range_fraction of
/// the way from 1) and the separation is accrued by the time the vehicle reaches γ_col; never
/// for a static obstacle (time separation cannot help), nor when the crossing is already t_sep
/// apart but the time-aligned distance is in conflict (an obstacle along or beside the path,
/// which the crossing-point model does not describe). Preferable (Eq. 29): t_sep ≥ Δt_vpref,
/// Δt_vpref = t_sep − s·((γ_col − γ) − (t_col − t)) the change of the vehicle's arrival time
/// the direction s (+1 slow, −1 speed up) must bring — so only the direction given by the sign
/// of Eq. (30) is ever preferable; the other is tried only to report it.

#include <string>

#include "vehicle/core/avoidance_settings.hpp"
#include "vehicle/core/collision_detector.hpp"
#include "vehicle/core/coordination_law.hpp"
#include "vehicle/core/pace_profile.hpp"

namespace fleet::vehicle {

struct SpeedAdjustmentParams {
  VirtualTimeLimits limits;
  /// |γ̈_d| = accel_fraction × γ̈_max ∈ (0, 1]: the coordination law's saturation keeps the
  /// rest for consensus.
  double accel_fraction = AvoidanceSettings{}.pace_accel_fraction;
  /// γ̇_d goes at most this fraction ∈ (0, 1] of the way from 1 to γ̇_min (or γ̇_max).
  double range_fraction = AvoidanceSettings{}.pace_range_fraction;
  double t_sep = AvoidanceSettings{}.t_sep;  ///< t_sep [s], > 0
  double margin = AvoidanceSettings{}.speed_margin;  ///< extra separation aimed for [s], ≥ 0
};

struct SpeedAdjustmentPlan {
  bool feasible = false;
  bool preferable = false;  ///< Eq. (29)
  PaceProfile profile;      ///< starts at t_now; all zero when already separated
  /// Signed change of the vehicle's arrival time at γ_col needed for t_sep [s] (> 0: arrive
  /// later, i.e. slow down); |shift_needed| is Δt_vpref of Eq. (29).
  double shift_needed = 0.0;
  /// |t_arrive − t_col| the profile achieves [s] (≥ t_sep + margin when feasible).
  double separation_after = 0.0;
  double t_arrive = 0.0;  ///< when the vehicle reaches γ_col under the profile [s]
  std::string why;        ///< why not feasible or not preferable (empty otherwise)
};

/// Plans the speed adjustment for the collision `c` (from DetectCollision at t_now, γ_now).
SpeedAdjustmentPlan PlanSpeedAdjustment(const CollisionPrediction& c, double t_now,
                                        double gamma_now, const SpeedAdjustmentParams& p);

/// The clock time at which a vehicle at γ_now at t_now, flying γ̇ = profile.GammaDotD(t) from
/// then on, reaches gamma_target (closed form on each piece of the piecewise-quadratic γ(t));
/// t_now when gamma_target ≤ γ_now; +∞ if never.
double ArrivalTime(const PaceProfile& profile, double t_now, double gamma_now, double gamma_target);

/// Whether a pace request already in force (`active`, perhaps another vehicle's) also gives this
/// vehicle |t_arrive − t_col| ≥ t_sep at its own collision point; never for a static obstacle
/// nor for the non-crossing conflicts PlanSpeedAdjustment refuses.
bool ProfileResolves(const PaceProfile& active, const CollisionPrediction& c, double t_now,
                     double gamma_now, double t_sep);

}  // namespace fleet::vehicle
