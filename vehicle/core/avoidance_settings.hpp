#pragma once
/// The vehicle's collision-avoidance settings: the `avoidance:` keys of the mission file that the
/// vehicle flies with (the sensor's range and noise belong to the simulated sensor,
/// simulator/core/obstacle_field.hpp). Their defaults and ranges are defined here only; the avoidance
/// cores' parameter structs take their defaults from these, and the loader fills them
/// (config/loader/vehicle_params.cpp).

#include <optional>

#include "config/parameters/parameter.hpp"

namespace fleet::vehicle {

/// Bounds on how far a replanned detour may deviate from the original trajectory (Eq. 31):
/// |p_new − p_d| < Δp, |v_new − v_d| < Δv, |a_new − a_d| < Δa. Planning with E_d ≥ E + Δp keeps
/// the other vehicles safe without telling them.
struct DeviationLimits {
  double position = 1.0;  ///< Δp [m]: the bound when the other vehicles' plans are unknown
  /// The bound with the others' plans known (temporal deconfliction) [m]: a detour then takes at
  /// most its own side of the free space towards each other vehicle (detour_planner.hpp).
  double position_with_plans = 3.5;
  double velocity = 2.0;      ///< Δv [m/s]
  double acceleration = 2.0;  ///< Δa [m/s²]

  template <class Self, class Visitor>
  static void Parameters(Self& self, Visitor& visit) {
    visit.Number("position", self.position, params::kPositive);
    visit.Number("position_with_plans", self.position_with_plans, params::kPositive);
    visit.Number("velocity", self.velocity, params::kPositive);
    visit.Number("acceleration", self.acceleration, params::kPositive);
  }
  std::optional<params::Violation> Relations() const { return std::nullopt; }
};

/// Collision avoidance ("Collision Avoidance Strategies", Eqs. 27–31).
struct AvoidanceSettings {
  bool enabled = true;     ///< false: no detection (a control run flies into the obstacles)
  double d_safe = 1.0;     ///< clearance required between a vehicle and an obstacle's surface [m]
  double t_sep = 2.0;      ///< desired minimum virtual-time separation at the collision point [s] (Eq. 28)
  double horizon = 20.0;   ///< obstacle prediction horizon [s]
  DeviationLimits max_deviation;  ///< Δp, Δv, Δa of a detour
  /// Speed adjustment flies γ̈_d = ± this fraction of γ̈_max (Eq. 30), so that the consensus term
  /// keeps the rest of the saturation band.
  double pace_accel_fraction = 0.7;
  /// γ̇_d moves at most this fraction of the way from 1 to γ̇_min or γ̇_max.
  double pace_range_fraction = 0.8;
  double replan_lead = 0.5;  ///< a detour is applied this long after its detection [s]
  /// A speed adjustment aims this far beyond t_sep [s]: the predicted t_col of an obstacle moving
  /// at 1 m/s errs by tenths of a second, seconds ahead, and γ̇ follows γ̇_d only approximately.
  double speed_margin = 0.5;
  /// A detour aims this far beyond d_safe [m]: the prediction of a tracked obstacle and the path
  /// following both err by decimetres.
  double detour_margin = 0.3;

  template <class Self, class Visitor>
  static void Parameters(Self& self, Visitor& visit) {
    visit.Bool("enabled", self.enabled);
    visit.Number("d_safe", self.d_safe, params::kPositive);
    visit.Number("t_sep", self.t_sep, params::kPositiveTime);
    visit.Number("horizon", self.horizon, params::kPositiveTime);
    visit.Section("max_deviation", self.max_deviation);
    visit.Number("pace_accel_fraction", self.pace_accel_fraction, params::kPositiveFraction);
    visit.Number("pace_range_fraction", self.pace_range_fraction, params::kOpenUnitInterval);
    visit.Number("replan_lead", self.replan_lead, params::kPositiveTime);
    visit.Number("speed_margin", self.speed_margin, params::Bound{0.0, false, params::kMaxMissionSeconds, false});
    visit.Number("detour_margin", self.detour_margin, params::kNonNegative);
  }
  std::optional<params::Violation> Relations() const { return std::nullopt; }
};

}  // namespace fleet::vehicle
