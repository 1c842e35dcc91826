#include "vehicle/core/avoidance_supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

namespace fleet::vehicle {

namespace {

std::string Describe(const CollisionPrediction& c) {
  std::ostringstream text;
  text.precision(3);
  text << "collision point at gamma " << c.gamma_col << " s, obstacle there at t " << c.t_col << " s, distance "
       << c.distance_upper << " m, virtual-time separation " << c.delta_t_v << " s";
  return text.str();
}

}  // namespace

const char* ToString(AvoidanceMethod method) {
  return method == AvoidanceMethod::kSpeedAdjustment ? "speed_adjustment" : "replanning";
}

AvoidanceSupervisor::AvoidanceSupervisor(std::uint16_t own_id, const AvoidanceParams& params)
    : own_id_(own_id), params_(params), guard_(own_id, params.stop, epoch_) {
  episodes_.reserve(8);
  predictions_.reserve(ObstacleTracker::kDefaultCapacity);
  notices_.reserve(8);
}

AvoidanceSupervisor::Episode* AvoidanceSupervisor::Find(std::uint16_t obstacle) {
  for (Episode& e : episodes_) {
    if (e.obstacle == obstacle) return &e;
  }
  return nullptr;
}

void AvoidanceSupervisor::Notice(double t, std::string event, std::string detail) {
  notices_.push_back(AvoidanceNotice{t, std::move(event), std::move(detail)});
}

std::vector<AvoidanceNotice> AvoidanceSupervisor::TakeNotices() {
  if (notices_.empty()) return {};  // the usual tick: nothing, and no allocation
  std::vector<AvoidanceNotice> out;
  out.swap(notices_);
  notices_.reserve(8);
  return out;
}

bool AvoidanceSupervisor::Settled(std::uint16_t obstacle, double t) {
  for (const auto& [id, since] : first_seen_) {
    if (id == obstacle) return t - since >= params_.settle_time - 1e-9;
  }
  first_seen_.emplace_back(obstacle, t);
  return params_.settle_time <= 0.0;
}

int& AvoidanceSupervisor::Replans(std::uint16_t obstacle) {
  for (auto& [id, count] : replans_) {
    if (id == obstacle) return count;
  }
  replans_.emplace_back(obstacle, 0);
  return replans_.back().second;
}

void AvoidanceSupervisor::SetTrajectory(const planner::Trajectory& trajectory, bool new_plan) {
  if (new_plan) detour_owners_.clear();
  curves_.reset();
  trajectory_ = trajectory;
  curves_ = std::make_unique<TrajectoryCurves>(trajectory_);
}

std::optional<ReplanJob> AvoidanceSupervisor::Step(std::uint64_t k, double t, double gamma, SharedPace& pace,
                                                   bool may_act) {
  const planner::Trajectory& trajectory = trajectory_;
  if (!params_.enabled || trajectory.empty() || !curves_) return std::nullopt;
  tracker_.Forget(t);
  // Obstacles forgotten by the tracker are sighted afresh when they come back.
  first_seen_.erase(std::remove_if(first_seen_.begin(), first_seen_.end(),
                                   [&](const auto& seen) {
                                     const auto& ids = tracker_.ids();
                                     return std::find(ids.begin(), ids.end(), seen.first) == ids.end();
                                   }),
                    first_seen_.end());
  std::optional<ReplanJob> job;
  predictions_.clear();
  for (const std::uint16_t id : tracker_.ids()) {
    const std::optional<ObstaclePrediction> prediction = tracker_.Predict(id, t, params_.collision.horizon);
    if (!prediction) continue;
    predictions_.push_back(*prediction);  // the guard acts on every track, settled or not
    if (!Settled(id, t) && !guard_.Threatened(id)) continue;
    const CollisionPrediction collision =
        DetectCollision(*curves_, trajectory, gamma, t, *prediction, params_.collision);
    Episode* episode = Find(id);
    // Once a detour is flown, the paths may still cross (a moving obstacle's line crosses the
    // detour too); what counts then is whether they meet in time (γ̇ = 1), the detour's criterion.
    bool conflict = episode != nullptr && episode->phase == Phase::kReplanned ? collision.time_aligned_conflict
                                                                              : collision.must_avoid;
    // A moving obstacle whose closest crossing lies at now (the start of its prediction) has
    // crossed the path already: only meeting it in time still counts.
    if (!collision.is_static && collision.t_col <= t + params_.dt_ctrl && !collision.time_aligned_conflict) {
      conflict = false;
    }
    // Detection assumes γ̇ = 1; a pace in force (another vehicle's, or this one's for another
    // obstacle) that would take this vehicle into it is a conflict of its own.
    if (!conflict && collision.in_range && pace.Holds(t) &&
        (episode == nullptr || episode->phase == Phase::kSpeedAdjusting || episode->phase == Phase::kGaveUp) &&
        !(episode != nullptr && episode->relied_on.valid() && SameRequest(pace.held(), episode->relied_on)) &&
        !PaceClear(t, gamma, &pace.held().profile, *prediction)) {
      conflict = true;
    }
    if (!conflict) {
      // A speed adjustment lasts as long as its request is in force (its ramp back still adds
      // separation); then, or once a detour is flown, the episode ends.
      const bool adjusting = episode != nullptr && episode->phase == Phase::kSpeedAdjusting &&
                             episode->relied_on.valid() && pace.Holds(t) &&
                             SameRequest(pace.held(), episode->relied_on);
      if (episode != nullptr && episode->phase != Phase::kReplanPending && !adjusting) {
        Notice(t, "avoidance_ended",
               "obstacle " + std::to_string(id) + " (" + ToString(episode->method) + "): no collision course any more; " +
                   Describe(collision));
        episodes_.erase(episodes_.begin() + (episode - episodes_.data()));
      }
      continue;
    }
    if (job || !may_act) continue;  // one replan job per tick; the next tick looks again
    if (episode == nullptr) {
      Episode fresh;
      fresh.obstacle = id;
      episodes_.push_back(fresh);
      job = Avoid(episodes_.back(), k, t, gamma, trajectory, *prediction, collision, pace, true);
    } else {
      job = Avoid(*episode, k, t, gamma, trajectory, *prediction, collision, pace, false);
    }
  }
  // Episodes of obstacles no longer tracked (out of range, forgotten) end too.
  for (auto it = episodes_.begin(); it != episodes_.end();) {
    const auto& ids = tracker_.ids();
    if (it->phase != Phase::kReplanPending && std::find(ids.begin(), ids.end(), it->obstacle) == ids.end()) {
      Notice(t, "avoidance_ended", "obstacle " + std::to_string(it->obstacle) + " no longer sensed");
      it = episodes_.erase(it);
    } else {
      ++it;
    }
  }
  // The last word: the stop, or its release.
  guard_.Step(t, gamma, *curves_, trajectory, predictions_, pace);
  for (GuardNotice& n : guard_.notices()) Notice(n.t, std::move(n.event), std::move(n.detail));
  guard_.notices().clear();
  return job;
}

std::optional<ReplanJob> AvoidanceSupervisor::Avoid(Episode& episode, std::uint64_t k, double t, double gamma,
                                                    const planner::Trajectory& trajectory,
                                                    const ObstaclePrediction& prediction,
                                                    const CollisionPrediction& collision, SharedPace& pace,
                                                    bool first) {
  const std::string obstacle = "obstacle " + std::to_string(episode.obstacle);
  switch (episode.phase) {
    case Phase::kReplanPending:
      return std::nullopt;  // the job is out
    case Phase::kGaveUp: {
      // No detour: the StopGuard stops the fleet before the obstacle; stopped, look for a way on.
      if (!pace.Stopped(t) || t < episode.retry_at) return std::nullopt;
      episode.retry_at = t + params_.stopped_retry_period;
      return MakeReplanJob(episode, k, t, gamma, trajectory, prediction, collision, pace,
                           "the fleet is stopped before it: looking for a way on", true);
    }
    case Phase::kReplanned:
      // The detour flown still meets the obstacle (it moved, or its track changed): once more.
      return MakeReplanJob(episode, k, t, gamma, trajectory, prediction, collision, pace,
                           "the detour flown still meets it");
    case Phase::kSpeedAdjusting:
      break;
  }

  if (collision.is_static) {
    return MakeReplanJob(episode, k, t, gamma, trajectory, prediction, collision, pace,
                         "static: speed adjustment cannot separate it");
  }
  // A request in force that this episode does not rely on — another vehicle's, or this vehicle's
  // own for another obstacle: it is the fleet's pace until it ends (a second one of ours would
  // lose to it everywhere).
  const bool other_in_force =
      pace.Holds(t) && !SameRequest(pace.held(), episode.relied_on);
  if (!first && episode.relied_on.valid() && !episode.relied_on.profile.IsStop()) {
    const PaceRequest& held = pace.held();
    const bool same = SameRequest(held, episode.relied_on);
    if (same && pace.Holds(t)) return std::nullopt;  // the adjustment is under way
    if (!pace.Holds(t) && ProfileResolves(episode.relied_on.profile, collision, t, gamma, params_.speed.t_sep) &&
        PaceClear(t, gamma, nullptr, prediction)) {
      return std::nullopt;  // its shift is flown; Δt_v grows past t_sep as the obstacle goes by
    }
  }
  if (other_in_force) {
    // Another vehicle's request is in force: it is the fleet's pace until it ends.
    const PaceRequest& held = pace.held();
    // A stop is not a way on (the mission cannot go on stopped): it never stands for a detour.
    if (!held.profile.IsStop() && ProfileResolves(held.profile, collision, t, gamma, params_.speed.t_sep) &&
        PaceClear(t, gamma, &held.profile, prediction)) {
      const bool news = !SameRequest(episode.relied_on, held);
      episode.method = AvoidanceMethod::kSpeedAdjustment;
      episode.relied_on = held;
      if (news) {
        Notice(t, first ? "avoidance_started" : "avoidance_update",
               obstacle + ": speed_adjustment by the request of vehicle " + std::to_string(held.origin) +
                   " (epoch " + std::to_string(held.epoch) + "), which separates this vehicle too; " +
                   Describe(collision));
      }
      return std::nullopt;
    }
    if (held.profile.IsStop()) {
      return MakeReplanJob(episode, k, t, gamma, trajectory, prediction, collision, pace,
                           "the fleet is stopped by vehicle " + std::to_string(held.origin) + ": a detour is the way on");
    }
    Notice(t, "avoidance_conflict",
           obstacle + ": the request of vehicle " + std::to_string(held.origin) + " in force does not separate it (" +
               // This vehicle needs γ̈_d of sign −sign (Eq. 30): the same sign as the request's is opposite needs.
               (held.profile.accel * collision.sign > 0.0 ? "opposite needs" : "not enough") + "); replanning");
    return MakeReplanJob(episode, k, t, gamma, trajectory, prediction, collision, pace,
                         "conflicting speed adjustment of vehicle " + std::to_string(held.origin));
  }

  const SpeedAdjustmentPlan plan = PlanSpeedAdjustment(collision, t, gamma, params_.speed);
  if (plan.feasible && plan.preferable && plan.profile.ramp <= 0.0 && plan.profile.hold <= 0.0) {
    // Already t_sep apart at the crossing, yet on course (e.g. beside the path at the same time):
    // a change of pace cannot help.
    return MakeReplanJob(episode, k, t, gamma, trajectory, prediction, collision, pace,
                         "on course although the crossing is t_sep apart: speed adjustment cannot separate it");
  }
  if (!plan.feasible || !plan.preferable) {
    return MakeReplanJob(episode, k, t, gamma, trajectory, prediction, collision, pace,
                         "speed adjustment " + std::string(plan.feasible ? "not preferable" : "infeasible") + ": " +
                             plan.why);
  }
  if (!PaceClear(t, gamma, &plan.profile, prediction)) {
    // The crossing is t_sep apart under it, yet the obstacle still comes within d_safe (it moves
    // along or beside the path): not a separation.
    return MakeReplanJob(episode, k, t, gamma, trajectory, prediction, collision, pace,
                         "the speed adjustment would still pass within d_safe + margin (the obstacle moves along "
                         "or beside the path)");
  }
  PaceRequest request{own_id_, ++epoch_, plan.profile};
  if (!pace.Offer(request, t)) {
    return MakeReplanJob(episode, k, t, gamma, trajectory, prediction, collision, pace,
                         "the speed adjustment was not taken up by the shared pace");
  }
  episode.method = AvoidanceMethod::kSpeedAdjustment;
  episode.relied_on = request;
  std::ostringstream detail;
  detail.precision(3);
  detail << obstacle << ": speed_adjustment asked by vehicle " << own_id_ << " (epoch " << request.epoch
         << "): gamma_dot_d to " << 1.0 + plan.profile.accel * plan.profile.ramp << " (ramp " << plan.profile.ramp
         << " s, hold " << plan.profile.hold << " s), separation at the collision point " << plan.separation_after
         << " s; " << Describe(collision);
  Notice(t, first ? "avoidance_started" : "avoidance_update", detail.str());
  return std::nullopt;
}

std::optional<ReplanJob> AvoidanceSupervisor::MakeReplanJob(Episode& episode, std::uint64_t k, double t, double gamma,
                                             const planner::Trajectory& trajectory,
                                             const ObstaclePrediction& prediction,
                                             const CollisionPrediction& collision, const SharedPace& pace,
                                             const std::string& reason, bool stopped_retry) {
  if (!stopped_retry && Replans(episode.obstacle) >= params_.max_replans_per_obstacle) {
    // Said once per obstacle, however often its episode ends and starts again.
    const bool told = std::find(gave_up_told_.begin(), gave_up_told_.end(), episode.obstacle) != gave_up_told_.end();
    if (!told) {
      gave_up_told_.push_back(episode.obstacle);
      Notice(t, "replan_failed", "obstacle " + std::to_string(episode.obstacle) + ": " +
                                     std::to_string(Replans(episode.obstacle)) + " detours asked already (" + reason +
                                     "); " + Describe(collision));
    }
    episode.phase = Phase::kGaveUp;
    return std::nullopt;
  }
  const double lead = guard_.Threatened(episode.obstacle) ? params_.urgent_replan_lead : params_.replan_lead;
  const std::uint64_t lead_ticks = TicksAhead(lead, params_.dt_ctrl);
  ReplanJob job;
  job.apply_tick = k + lead_ticks;
  job.obstacle = episode.obstacle;
  // By the apply tick the target can have advanced at most γ̇_max per second (a stopped one, as
  // far as the stop lets it); a small margin on top.
  const double gamma_dot_bound = std::max(params_.own_gamma_dot_max, params_.speed.limits.gamma_dot_max);
  const double lead_time = (static_cast<double>(lead_ticks) + 2.0) * params_.dt_ctrl;
  job.gamma_start_min = gamma + lead_time * gamma_dot_bound;
  if (pace.Stopped(t)) {
    job.gamma_start_min = gamma + 2.0 * params_.dt_ctrl * gamma_dot_bound;  // held: it does not advance
  }
  // A detour for this same obstacle that the target has not entered yet is replaced, not
  // stacked; detours around other obstacles stay.
  std::vector<planner::Detour> kept;
  for (const planner::Detour& d : trajectory.detours()) {
    const auto owner = std::find_if(detour_owners_.begin(), detour_owners_.end(),
                                    [&](const auto& o) { return o.first == d.start; });
    const bool same_obstacle = owner != detour_owners_.end() && owner->second == episode.obstacle;
    if (!(same_obstacle && d.start >= job.gamma_start_min)) kept.push_back(d);
  }
  job.trajectory = planner::Trajectory(trajectory.segments(), std::move(kept));
  job.gamma_now = gamma;
  job.t_now = t;
  job.prediction = prediction;
  job.collision = collision;
  job.params = params_.detour;
  if (!Settled(episode.obstacle, t)) job.params.margin += params_.unsettled_margin;
  job.others = fleet_plans_;
  for (const std::uint16_t id : tracker_.ids()) {
    if (id == episode.obstacle) continue;
    if (std::optional<ObstaclePrediction> other = tracker_.Predict(id, t, params_.collision.horizon)) {
      job.also_clear.push_back(*other);
    }
  }
  if (guard_.Stopping(pace)) {
    // Its own stop is released at the apply tick once the detour clears the way (StopGuard).
    PaceProfile release = pace.held().profile;
    const double t_apply = t + static_cast<double>(lead_ticks) * params_.dt_ctrl;
    release.hold = std::max(0.0, t_apply - (release.t0 + release.ramp));
    job.pace = release;
  } else if (pace.Holds(t)) {
    job.pace = pace.held().profile;
  }
  const bool first = episode.replans == 0 && episode.phase == Phase::kSpeedAdjusting;
  episode.method = AvoidanceMethod::kReplanning;
  episode.phase = Phase::kReplanPending;
  ++episode.replans;
  ++Replans(episode.obstacle);
  Notice(t, first ? "avoidance_started" : "avoidance_update",
         "obstacle " + std::to_string(episode.obstacle) + ": replanning asked by vehicle " + std::to_string(own_id_) +
             " (" + reason + "), detour applied at tick " + std::to_string(job.apply_tick) + "; " + Describe(collision));
  return job;
}

void AvoidanceSupervisor::ReplanDone(std::uint16_t obstacle, double t, bool applied, const std::string& detail,
                                     const planner::Detour* detour) {
  if (applied && detour != nullptr) detour_owners_.emplace_back(detour->start, obstacle);
  Episode* episode = Find(obstacle);
  if (!applied) Notice(t, "replan_failed", "obstacle " + std::to_string(obstacle) + ": " + detail);
  if (episode == nullptr) return;
  episode->phase = applied ? Phase::kReplanned : Phase::kGaveUp;
}

}  // namespace fleet::vehicle
