#pragma once
/// Collision avoidance by trajectory replanning ("Avoidance", Eq. 31): an additive Bézier
/// detour p_new(t_d) = p_d(t_d) + Δ(s), s = (t_d − γ_a)/(γ_b − γ_a), over a window [γ_a, γ_b].
///
/// Δ(s) = h n̂ Σ_{k=3}^{n−3} b^n_k(s): a bump whose first and last three control points are
/// zero (position, velocity and acceleration unchanged at both joins: C²) and whose interior
/// points are equal (a plateau at h n̂). n̂ ⟂ the path's tangent at the time-aligned closest
/// approach γ*, pointing away from the obstacle (or, when the path runs through it, a
/// horizontal perpendicular, or the perpendicular to both the tangent and the relative
/// velocity). With the time map γ = γ_now + (t − t_now) (γ̇ = 1, as the article assumes), the
/// separation curve d(t_d) = p_new(t_d) − p_o(t_d) (Eq. 31) must leave the disc of radius
/// d_safe + radius + margin.
///
/// The search: first a coarse grid over h ≤ Δp, n̂, the window width and the bump degree; when
/// none of it passes, a continuous pattern search (Hooke–Jeeves, at most 64 candidates) from the
/// grid's best-cleared candidate over the plateau's offset in the plane across the path (any
/// direction, any size within the bound), the window's centre and width (never narrower than
/// Δv, Δa allow), maximising the certified clearance. Each candidate is certified before it is
/// returned, nothing sampled:
///   |Δ| ≤ Δp, |Δ'| ≤ Δv, |Δ''| ≤ Δa — h/Tⁱ × the certified max of |b⁽ⁱ⁾| (Bernstein bounds);
///   |p_new'| ≤ v_d_max, |p_new''| ≤ a_d_max on the window — MaxBernstein of the squared norm
///     of (segment velocity/acceleration curve + Δ's derivative), per piece;
///   clearance ≥ d_safe + margin to the surface on [γ_now, max(γ_b, γ_now + horizon)] —
///     MinDistanceSolver::ToPoint of the relative curve to the origin, per piece;
///   the other vehicles: with their planned trajectories known (temporal deconfliction: they
///     are where their plans put them at the same γ), every other vehicle j is certified on the
///     window to stay on its side of the surface midway between the two plans by
///     (E + fleet_margin)/2 (FleetCheck, leg_certificate.hpp), so two detours planned at once,
///     each against the other's plan, keep E + fleet_margin between them; the deviation may then reach
///     max_position_with_plans. Without the plans, the fallback: |Δ| ≤ Δp with E_d ≥ E + Δp;
///   the other obstacles tracked: on the window, clear of each by d_safe + margin, or no closer
///     than the original was;
///   the new trajectory passes Trajectory::Check (at kC2 if the original does).

#include <optional>
#include <string>
#include <vector>

#include "vehicle/core/avoidance_settings.hpp"
#include "planner/trajectory/trajectory.hpp"
#include "vehicle/core/collision_detector.hpp"
#include "vehicle/core/obstacle_tracker.hpp"
#include "vehicle/core/pace_profile.hpp"

namespace fleet::vehicle {

struct DetourParams {
  double max_position = AvoidanceSettings{}.max_deviation.position;  ///< Δp [m], > 0
  double max_velocity = AvoidanceSettings{}.max_deviation.velocity;  ///< Δv [m/s], > 0
  double max_acceleration = AvoidanceSettings{}.max_deviation.acceleration;  ///< Δa [m/s²], > 0
  double d_safe = AvoidanceSettings{}.d_safe;  ///< clearance required to the obstacle's surface [m]
  double v_limit = 6.76;          ///< v_d,max [m/s] the new trajectory must respect
  double a_limit = 4.28;          ///< a_d,max [m/s²]
  double tolerance = 0.01;        ///< of the certified distances [m]
  double E_d = 2.0;               ///< inter-vehicle distance the plan was made with [m]
  double E = 1.0;                 ///< inter-vehicle distance to keep [m]: E_d ≥ E + Δp
  double margin = AvoidanceSettings{}.detour_margin;  ///< clearance aimed for beyond d_safe [m], ≥ 0
  /// A vehicle already closer than d_safe + margin (stopped before the obstacle) aims for what it
  /// has, but never below d_safe + floor_margin [m], ≤ margin: the StopGuard's margin plus its
  /// release margin, so that a detour accepted here also releases the stop.
  double floor_margin = 0.0;
  double horizon = 20.0;          ///< clearance certified at least this far past γ_now [s]
  /// With the others' plans: kept beyond E [m], ≥ 0 — both vehicles' path-following errors and
  /// the coordination error (|γ_i − γ_j| at the speed flown).
  double fleet_margin = 0.6;
  /// After the grid, the continuous search (false: the grid alone — the baseline it is measured
  /// against in tests/bench/collision_avoidance_bench.cpp).
  bool continuous_search = true;
  /// With the others' plans: the largest deviation searched [m] (the mission's
  /// max_deviation.position_with_plans).
  double max_position_with_plans = AvoidanceSettings{}.max_deviation.position_with_plans;
};

struct DetourPlan {
  std::optional<planner::Trajectory> trajectory;  ///< original + detour, or empty (see why)
  planner::Detour detour;
  /// Certified lower bound of the new trajectory's clearance to the obstacle's surface over
  /// [γ_now, max(γ_b, γ_now + horizon)] at γ̇ = 1 [m].
  double clearance_lower = 0.0;
  double deviation_bound = 0.0;               ///< certified max |Δ| [m]
  double velocity_deviation_bound = 0.0;      ///< certified max |dΔ/dt_d| [m/s]
  double acceleration_deviation_bound = 0.0;  ///< certified max |d²Δ/dt_d²| [m/s²]
  double speed_bound = 0.0;                   ///< certified max |p_new'| on the window [m/s]
  double acceleration_bound = 0.0;            ///< certified max |p_new''| on the window [m/s²]
  double gamma_closest = 0.0;  ///< γ* the detour was centred on [s]
  int candidates_tried = 0;
  std::string why;  ///< why none, when trajectory is empty
};

/// Plans a detour of `original` around `obstacle`. The detour begins no earlier than
/// gamma_start_min (it is applied at a later tick) nor than γ_now; `collision` supplies the
/// fallback centre γ_col. A detour is returned even if the original already clears the obstacle
/// at γ̇ = 1 (it then only widens the margin); the clearance assumes γ̇ = 1 from (t_now, γ_now).
/// Refuses when the original trajectory already carries a detour overlapping the window.
/// Allocates; meant for the replanning step (tens of µs to ~1 ms), not every tick.
/// `others`: the other vehicles' planned trajectories at common γ (empty: unknown, the fallback Δp).
/// `pace`: the pace the vehicle will fly from t_now (a stop's release, another vehicle's speed
/// adjustment; nullptr: γ̇ = 1). With one, the obstacle is met at t(γ) = ArrivalTime of the pace,
/// and the detour's clearance is certified once more against that motion (MotionClearance).
/// `also_clear`: the other obstacles tracked — on its window the detour keeps d_safe + margin
/// from each of them, or at least the clearance the original had there (one detour for all).
DetourPlan PlanDetour(const planner::Trajectory& original, double gamma_start_min,
                      double gamma_now, double t_now, const ObstaclePrediction& obstacle,
                      const CollisionPrediction& collision, const DetourParams& params,
                      const std::vector<planner::Trajectory>& others = {}, const PaceProfile* pace = nullptr,
                      const std::vector<ObstaclePrediction>& also_clear = {});

}  // namespace fleet::vehicle
