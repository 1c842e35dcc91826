#pragma once
/// A task given in flight by the ground station (the article's motivating example: "new points
/// of interest appear that need to be inspected … UAV3 is required to deviate and inspect a
/// secondary road … then re-converges to the original road search path synchronizing with the
/// rest of the fleet"), planned onboard as a leg: one additive Bézier detour (planner::Detour)
/// over [γ_a, γ_b] of trajectory time, whose first and last three control points are zero, so the
/// vehicle leaves its lane and rejoins it C² at the same virtual time it would have been there.
///
/// Coordination: the vehicle keeps its γ and flies a faster leg (p_d + Δ, certified within the
/// speed and acceleration limits), so the fleet neither waits for it nor is pulled by it, the
/// consensus runs on unchanged, and the rejoin is synchronised by construction; the price is that
/// a leg must fit within v_d_max and a_d_max at γ̇ = 1, which bounds how far off a task may lie.
///
///   inspect: Δ(s) = h Σ_{k=3}^{n−3} b^n_k(s) (a plateau, n = 10) centred on t*, the certified
///     closest approach of the lane to the point after the leg can begin, with h such that the
///     leg passes through the point at t* exactly; windows W from 4 s up to 27 s are tried.
///   road: the leg follows the secondary road's polyline at a constant speed u from the lane
///     (entered a few seconds before the lane's closest approach to the road's first point) to
///     its last point and returns to the lane at γ_b, where it gets back on the lane at speed u;
///     Δ's interior control points are the least-squares fit (with a little smoothing) of that
///     path minus the lane, and u and the entry are searched.
///
/// Each candidate is certified before it is returned, nothing sampled to bound a maximum:
///   speed ≤ f v_d_max and acceleration ≤ f a_d_max on the window (MaxDerivativeNorm, Bernstein
///     bounds of the squared norms, per piece), f = speed_fraction;
///   the other vehicles' plans: FleetCheck's midway rule (E + fleet_margin kept even if another
///     vehicle changes its trajectory against this one's plan at the same time);
///   every obstacle tracked: clear of it by d_safe + margin on the window, or no closer than the
///     lane was (ObstacleClearance);
///   no overlap with a detour the trajectory carries, and Trajectory::Check (C² when the lane is);
///   inspect: |p_new(t*) − point| ≤ radius (evaluated: an upper bound of the closest approach);
///   road: the fraction of the centreline within (footprint_width/2 − track_margin) of the leg's
///     ground track is ≥ coverage. Certified by points q_i every `spacing` along the road, each
///     with a witness time t_i (its time on the leg's path): a horizontal distance
///     |p_new(t_i) − q_i| ≤ r − spacing/2 covers every road point within spacing/2 of q_i.
/// Plain C++, no DDS.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/trajectory.hpp"
#include "vehicle/core/obstacle_tracker.hpp"
#include "vehicle/core/pace_profile.hpp"
#include "vehicle/core/task_settings.hpp"

namespace fleet::vehicle {

enum class TaskKind { kInspect, kRoad };
const char* ToString(TaskKind kind);

/// A task as the vehicle receives it (fleet/task, task.idl).
struct Task {
  std::uint32_t id = 0;
  std::uint16_t vehicle = 0;
  TaskKind kind = TaskKind::kInspect;
  double apply_at = -1.0;  ///< simulation time of the tick it is planned at [s]; < 0: the next tick
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< inspect: the point [m]
  double radius = 1.0;                              ///< inspect: pass at most this far from it [m]
  std::vector<Eigen::Vector2d> road;                ///< road: the secondary road's centreline [m]
};

struct TaskLegParams {
  TaskSettings settings;
  double v_limit = 6.76;          ///< v_d_max [m/s]
  double a_limit = 4.28;          ///< a_d_max [m/s²]
  double E = 1.0;                 ///< inter-vehicle distance to keep [m]
  double fleet_margin = 0.6;      ///< kept beyond E from the others' plans [m] (DetourParams)
  double d_safe = 1.0;            ///< clearance to an obstacle's surface [m]
  double obstacle_margin = 0.3;   ///< aimed for beyond d_safe [m]
  /// The camera's ground footprint across the track [m] (the mission's road.footprint_width; 0:
  /// no road, road tasks are refused).
  double footprint_width = 0.0;
  double tolerance = 0.01;        ///< of the certified distances [m]
};

struct TaskLeg {
  std::optional<planner::Trajectory> trajectory;  ///< the lane with the leg, or empty (see why)
  planner::Detour detour;                         ///< the leg
  double speed_bound = 0.0;                       ///< certified max |p_new'| on the leg [m/s]
  double acceleration_bound = 0.0;                ///< certified max |p_new''| on the leg [m/s²]
  /// Certified least clearance to the tracked obstacles' surfaces on the leg [m] (∞: none tracked).
  double obstacle_clearance = std::numeric_limits<double>::infinity();
  double pass_distance = 0.0;  ///< inspect: |p_new(t*) − point| [m]
  double closest_time = 0.0;   ///< inspect: t* [s]
  double coverage = 0.0;       ///< road: certified fraction of the centreline covered
  double max_offset = 0.0;     ///< max |Δ| by its control points (convex hull) [m]
  int candidates = 0;
  std::string why;  ///< why none, when trajectory is empty
};

/// Plans `task`'s leg on `flown` (the trajectory the vehicle flies, its detours included); the
/// leg begins no earlier than gamma_low (it is applied at a later tick). `others`: the other
/// vehicles' plans at common γ (all of them: the caller refuses a task when some are unknown);
/// `obstacles`: the obstacles tracked, met at t(γ) of `pace` (nullptr: γ̇ = 1) from (t_now,
/// γ_now); `other_ids` name the others in the reasons. Never throws; allocates (tens of µs to a few ms: tests/bench/task_leg_bench.cpp).
TaskLeg PlanTaskLeg(const planner::Trajectory& flown, double gamma_low, double gamma_now, double t_now,
                    const Task& task, const TaskLegParams& params, const std::vector<planner::Trajectory>& others,
                    const std::vector<ObstaclePrediction>& obstacles = {}, const PaceProfile* pace = nullptr,
                    const std::vector<std::uint16_t>& other_ids = {});

}  // namespace fleet::vehicle
