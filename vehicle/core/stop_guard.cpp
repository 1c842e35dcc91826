#include "vehicle/core/stop_guard.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace fleet::vehicle {

namespace {

std::string Format(double value) {
  std::ostringstream text;
  text.precision(3);
  text << value;
  return text.str();
}

}  // namespace

StopGuard::StopGuard(std::uint16_t own_id, const StopGuardParams& params, std::uint32_t& epoch)
    : own_id_(own_id), params_(params), epoch_(epoch) {
  notices_.reserve(8);
}

bool StopGuard::Stopping(const SharedPace& pace) const {
  return stop_epoch_ != 0 && pace.held().valid() && pace.held().origin == own_id_ && pace.held().epoch == stop_epoch_;
}

bool StopGuard::PaceClear(double t, double gamma, const PaceProfile* profile, const planner::TrajectoryCurves& curves,
                          const planner::Trajectory& trajectory, const ObstaclePrediction& obstacle) const {
  const PaceMotion motion(t, gamma, profile);
  const double required = Required(obstacle);
  return MotionClearance(curves, trajectory, motion, obstacle, t, t + params_.horizon, required, params_.tolerance) >=
         required;
}

void StopGuard::Step(double t, double gamma, const planner::TrajectoryCurves& curves,
                     const planner::Trajectory& trajectory, const std::vector<ObstaclePrediction>& obstacles,
                     SharedPace& pace) {
  if (trajectory.empty() || !std::isfinite(t) || !std::isfinite(gamma)) return;
  const double g = params_.stop_gamma_ddot;
  const double end = t + params_.horizon;
  const PaceProfile* held = pace.Holds(t) ? &pace.held().profile : nullptr;

  if (Stopping(pace)) {
    // Released once flying on (γ̇_d back to 1 from here) is certified clear of every obstacle.
    PaceRequest release = pace.held();
    release.profile.hold = std::max(0.0, t - (release.profile.t0 + release.profile.ramp));
    const PaceMotion motion(t, gamma, &release.profile);
    for (const ObstaclePrediction& o : obstacles) {
      const double required = Required(o) + params_.release_margin;
      if (MotionClearance(curves, trajectory, motion, o, t, end, required, params_.tolerance) < required) return;
    }
    release.epoch = ++epoch_;
    stop_epoch_ = 0;
    if (pace.Offer(release, t)) {
      notices_.push_back(GuardNotice{t, "avoidance_stop_released",
                                     "vehicle " + std::to_string(own_id_) +
                                         ": flying on is clear of every obstacle tracked; the fleet resumes its pace"});
    }
    return;
  }

  const double end_on = std::min(end, t + params_.reaction + params_.dt_ctrl + 1.0 / g + params_.lookahead);
  threatened_.clear();
  const PaceMotion flying_on(t, gamma, held);
  const PaceMotion stop_later(t, gamma, held, t + params_.reaction + params_.dt_ctrl, g);
  const PaceMotion stop_now(t, gamma, held, t + params_.reaction, g);
  const ObstaclePrediction* reason = nullptr;
  double reason_clearance = 0.0, reason_stop = 0.0;
  for (const ObstaclePrediction& o : obstacles) {
    const double required = Required(o);
    const double on = MotionClearance(curves, trajectory, flying_on, o, t, end_on, required, params_.tolerance);
    if (on >= required) continue;
    threatened_.push_back(o.id);
    if (MotionClearance(curves, trajectory, stop_later, o, t, end, required, params_.tolerance) >= required) {
      continue;  // a stop can still wait a tick (for a detour, or the obstacle to move on)
    }
    const double stopped = MotionClearance(curves, trajectory, stop_now, o, t, end, required, params_.tolerance);
    if (stopped < required && stopped <= on + params_.tolerance) {
      // Stopping would leave it closer than flying on (it comes along the path): not a way out.
      if (std::find(not_safer_noticed_.begin(), not_safer_noticed_.end(), o.id) == not_safer_noticed_.end()) {
        not_safer_noticed_.push_back(o.id);
        notices_.push_back(GuardNotice{t, "avoidance_stop_not_safer",
                                       "obstacle " + std::to_string(o.id) + ": a stop would pass it at " +
                                           Format(stopped - o.radius) + " m of its surface, flying on at " +
                                           Format(on - o.radius) + " m; the detour is the way out"});
      }
      continue;
    }
    reason = &o;
    reason_clearance = on;
    reason_stop = stopped;
    break;
  }
  if (reason == nullptr) return;
  // Begun from the γ̇_d in force: its t0 is put back so that γ̇_d(t) is continuous (≤ 1).
  const double rate_now = std::min(1.0, pace.GammaDotD(t));
  PaceProfile stop{t - (1.0 - rate_now) / g, -g, 1.0 / g, params_.hold};
  const PaceRequest request{own_id_, ++epoch_, stop};
  const bool taken = pace.Offer(request, t);
  if (taken) stop_epoch_ = request.epoch;
  notices_.push_back(GuardNotice{
      t, taken ? "avoidance_stop" : "avoidance_stop_superseded",
      "obstacle " + std::to_string(reason->id) + ": flying on comes within " + Format(reason_clearance - reason->radius) +
          " m of its surface (d_safe " + Format(params_.d_safe) + " m + margin " + Format(params_.margin) +
          " m), a stop a tick later too; vehicle " + std::to_string(own_id_) +
          " stops the fleet on its paths (gamma_ddot_d " + Format(-g) + " 1/s from gamma_dot_d " + Format(rate_now) +
          "), clearance when stopped >= " + Format(reason_stop - reason->radius) + " m" +
          (taken ? "" : "; a stop holding the fleet longer is in force")});
}

}  // namespace fleet::vehicle
