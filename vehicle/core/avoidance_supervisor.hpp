#pragma once
/// One vehicle's collision avoidance ("Collision Avoidance Strategies", Eqs. 27–31), without
/// DDS: every tick it files the obstacle tracks the vehicle senses, predicts each obstacle
/// (ObstacleTracker), detects a collision course with the desired trajectory (Eqs. 27–28),
/// analyses it (Eq. 29 and the γ̇, γ̈ limits) and avoids it —
///   by speed adjustment: a pace request of its own, offered to the fleet's shared pace and
///     relayed by the coordination link; or, when another vehicle's request is already in
///     force, by that one if it also separates this vehicle (otherwise the needs conflict);
///   by replanning: a detour job (DetourPlanner), computed off the control path by the edge and
///     applied at a stated tick, k + replan_lead / dt_ctrl, the same in every lockstep run.
/// Static obstacles are always avoided by replanning. Every pace, its own or another vehicle's,
/// is checked against every tracked obstacle by StopGuard::PaceClear before it is relied on, and
/// a pace in force that would take the vehicle into an obstacle starts an episode of its own.
/// Last, every tick, its StopGuard — which nothing here overrides — stops the fleet when flying
/// on would come within d_safe, and releases it once flying on is clear again; while stopped,
/// detours are looked for again. Notices (events for events.csv) are collected for the edge to
/// publish.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vehicle/core/avoidance_settings.hpp"
#include "planner/trajectory/trajectory.hpp"
#include "vehicle/core/collision_detector.hpp"
#include "vehicle/core/detour_planner.hpp"
#include "vehicle/core/obstacle_tracker.hpp"
#include "vehicle/core/shared_pace.hpp"
#include "vehicle/core/speed_adjustment.hpp"
#include "vehicle/core/stop_guard.hpp"

namespace fleet::vehicle {

struct AvoidanceParams {
  bool enabled = AvoidanceSettings{}.enabled;
  CollisionParams collision;
  SpeedAdjustmentParams speed;
  DetourParams detour;
  double replan_lead = AvoidanceSettings{}.replan_lead;  ///< detection → the tick a detour is applied at [s], > 0
  /// The same for an obstacle the StopGuard finds threatening now (flying on comes within
  /// d_safe + margin in its look-ahead) [s], > 0: that one is also acted on before it settles.
  double urgent_replan_lead = 0.05;
  /// A detour planned before the obstacle's track has settled aims for this much more clearance
  /// [m], ≥ 0: its first velocity estimates err by a few cm/s, tenths of a metre seconds ahead,
  /// and a detour once entered cannot be replaced.
  double unsettled_margin = 0.3;
  double dt_ctrl = 0.01;     ///< [s]
  int max_replans_per_obstacle = 3;
  /// This vehicle's own γ̇_max (the speed limits above are the fleet's): how far its target can
  /// run ahead before a detour is applied.
  double own_gamma_dot_max = 1.479;
  /// The last-resort layer (StopGuard): stops the fleet on its paths when flying on would come
  /// within d_safe; the paths are deconflicted at every common γ, so a fleet stopped together
  /// keeps its separation.
  StopGuardParams stop;
  /// While the fleet is stopped for an obstacle with no detour yet, a detour is looked for again
  /// this often [s] (the way on), beyond max_replans_per_obstacle.
  double stopped_retry_period = 1.0;
  /// An obstacle is acted on only once it has been tracked this long [s]: the first tracks give
  /// a noisy velocity, and a static obstacle would be predicted to drift.
  double settle_time = 0.25;
};

enum class AvoidanceMethod { kSpeedAdjustment, kReplanning };
const char* ToString(AvoidanceMethod method);

/// The ticks from the one a change is asked at to the one it is applied at: `lead` [s] rounded up
/// to whole control periods, one at least.
inline std::uint64_t TicksAhead(double lead, double dt_ctrl) {
  return static_cast<std::uint64_t>(std::max(1.0, std::ceil(lead / dt_ctrl - 1e-9)));
}

/// A detour to compute off the control path; the edge applies its result at apply_tick.
struct ReplanJob {
  std::uint64_t apply_tick = 0;
  std::uint16_t obstacle = 0;
  planner::Trajectory trajectory;  ///< the trajectory flown when it was asked (the job owns a copy)
  double gamma_start_min = 0.0;    ///< the detour starts after the target can have got to [s]
  double gamma_now = 0.0;          ///< [s]
  double t_now = 0.0;              ///< [s]
  ObstaclePrediction prediction;
  CollisionPrediction collision;
  DetourParams params;
  std::vector<planner::Trajectory> others;  ///< the other vehicles' plans (empty: unknown)
  /// The pace flown from t_now: the release of this vehicle's stop at the apply tick, or the
  /// request in force (none: γ̇ = 1).
  std::optional<PaceProfile> pace;
  std::vector<ObstaclePrediction> also_clear;  ///< the other obstacles tracked

  DetourPlan Run() const {
    return PlanDetour(trajectory, gamma_start_min, gamma_now, t_now, prediction, collision, params, others,
                      pace ? &*pace : nullptr, also_clear);
  }
};

/// Something worth a line in events.csv.
struct AvoidanceNotice {
  double t = 0.0;
  std::string event;   ///< avoidance_started, avoidance_ended, avoidance_conflict, replan_failed, …
  std::string detail;
};

class AvoidanceSupervisor {
 public:
  AvoidanceSupervisor(std::uint16_t own_id, const AvoidanceParams& params);
  // Not copied or moved: curves_ refers to this object's trajectory_.
  AvoidanceSupervisor(const AvoidanceSupervisor&) = delete;
  AvoidanceSupervisor& operator=(const AvoidanceSupervisor&) = delete;

  /// The trajectory the vehicle flies from now: copied, its Bézier pieces composed once for the
  /// per-tick detection. `new_plan`: the planner's (this vehicle's detours are forgotten), not a
  /// detour of its own. Allocates; not every tick.
  void SetTrajectory(const planner::Trajectory& trajectory, bool new_plan = true);

  /// The other vehicles' planned trajectories at common γ (temporal deconfliction), for sizing
  /// detours by the free space (PlanDetour); empty when unknown. Allocates; not every tick.
  void SetFleetPlans(std::vector<planner::Trajectory> others) { fleet_plans_ = std::move(others); }

  /// Files one sensed track of this tick (non-finite ones are ignored by the tracker).
  void Track(const ObstacleTrack& track) { tracker_.Update(track); }

  /// One control tick k at time t with the target at virtual time γ on the trajectory last set:
  /// detection and analysis for every tracked obstacle. A speed adjustment is offered to `pace`;
  /// a replan is returned as a job. Does nothing when disabled or without a trajectory.
  /// `may_act` false (a detour job or a task's leg is being computed on the trajectory flown):
  /// tracking, prediction and the StopGuard run, but no episode acts (no job, no new pace).
  std::optional<ReplanJob> Step(std::uint64_t k, double t, double gamma, SharedPace& pace, bool may_act = true);

  /// The outcome of a replan job at its tick: `applied` (the detour, now part of the trajectory
  /// set next), or why not.
  void ReplanDone(std::uint16_t obstacle, double t, bool applied, const std::string& detail,
                  const planner::Detour* detour = nullptr);

  /// The notices since the last call.
  std::vector<AvoidanceNotice> TakeNotices();

  /// The obstacle this vehicle is avoiding now (the first episode's), 0 when none.
  std::uint16_t avoiding() const { return episodes_.empty() ? 0 : episodes_.front().obstacle; }
  const AvoidanceParams& params() const { return params_; }
  /// The obstacles predicted at the last Step (every one tracked).
  const std::vector<ObstaclePrediction>& predictions() const { return predictions_; }

 private:
  enum class Phase { kSpeedAdjusting, kReplanPending, kReplanned, kGaveUp };
  struct Episode {
    std::uint16_t obstacle = 0;
    AvoidanceMethod method = AvoidanceMethod::kSpeedAdjustment;
    Phase phase = Phase::kSpeedAdjusting;
    PaceRequest relied_on;  ///< speed adjustment: the request (own or another's) that separates it
    int replans = 0;
    double retry_at = 0.0;  ///< gave up: when a stopped fleet looks for a detour again [s]
  };

  Episode* Find(std::uint16_t obstacle);
  /// Whether the obstacle has been tracked for settle_time (first sighting remembered).
  bool Settled(std::uint16_t obstacle, double t);
  /// Starts (or re-starts) avoidance of an obstacle on course; may return a replan job.
  std::optional<ReplanJob> Avoid(Episode& episode, std::uint64_t k, double t, double gamma,
                                 const planner::Trajectory& trajectory, const ObstaclePrediction& prediction,
                                 const CollisionPrediction& collision, SharedPace& pace, bool first);
  /// A detour job, or none when this obstacle has had max_replans_per_obstacle (then it gives up,
  /// with a replan_failed notice).
  std::optional<ReplanJob> MakeReplanJob(Episode& episode, std::uint64_t k, double t, double gamma,
                          const planner::Trajectory& trajectory, const ObstaclePrediction& prediction,
                          const CollisionPrediction& collision, const SharedPace& pace,
                          const std::string& reason, bool stopped_retry = false);
  void Notice(double t, std::string event, std::string detail);
  /// Whether `profile` (nullptr: none) flown from (t, γ) keeps d_safe from the obstacle.
  bool PaceClear(double t, double gamma, const PaceProfile* profile, const ObstaclePrediction& prediction) const {
    return guard_.PaceClear(t, gamma, profile, *curves_, trajectory_, prediction);
  }

  std::uint16_t own_id_;
  AvoidanceParams params_;
  planner::Trajectory trajectory_;                 // the one flown (SetTrajectory)
  std::unique_ptr<TrajectoryCurves> curves_;       // its pieces, composed once (refers to trajectory_)
  ObstacleTracker tracker_;
  std::uint32_t epoch_ = 0;
  StopGuard guard_;  // after epoch_: it shares the counter
  std::vector<ObstaclePrediction> predictions_;  // this tick's, for the guard
  std::vector<planner::Trajectory> fleet_plans_;  // the others' plans (SetFleetPlans)
  std::vector<Episode> episodes_;
  std::vector<std::pair<std::uint16_t, double>> first_seen_;  // obstacle id, time of its first track
  std::vector<std::pair<double, std::uint16_t>> detour_owners_;  // detour start → the obstacle it avoids
  std::vector<std::pair<std::uint16_t, int>> replans_;           // detours asked per obstacle (kept)
  std::vector<std::uint16_t> gave_up_told_;                      // obstacles whose detours ran out (said once)
  int& Replans(std::uint16_t obstacle);
  std::vector<AvoidanceNotice> notices_;
};

}  // namespace fleet::vehicle
