#include "vehicle/core/virtual_target.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace fleet::vehicle {

namespace {

// Below this final speed [m/s] the trajectory ends at rest: no braking arc, hold p_f at once
// (v̂_f would be noise).
constexpr double kAtRestSpeed = 1e-9;

}  // namespace

VirtualTargetParams VirtualTargetParams::FromLimits(const mission::Limits& limits) {
  VirtualTargetParams params;
  params.a_brake = limits.a_d_max;
  return params;
}

VirtualTarget::VirtualTarget(const VirtualTargetParams& params) : params_(params) {
  if (!std::isfinite(params_.a_brake) || params_.a_brake <= 0.0) {
    throw std::invalid_argument("VirtualTarget: a_brake = " + std::to_string(params_.a_brake) +
                                " (must be finite and > 0)");
  }
}

bool VirtualTarget::SetHoldPoint(const Eigen::Vector3d& p_W) {
  if (!p_W.allFinite()) return false;
  hold_point_W_ = p_W;
  if (last_mode_ == TargetMode::kHover) last_p_W_ = p_W;
  return true;
}

std::optional<std::string> VirtualTarget::SetTrajectory(planner::Trajectory trajectory) {
  if (auto why = trajectory.Check()) return why;
  trajectory_ = std::move(trajectory);
  has_trajectory_ = true;

  const planner::TrajectoryPoint end = trajectory_.Evaluate(trajectory_.duration());
  p_final_W_ = end.p_W;
  final_speed_ = end.v_W.norm();
  if (final_speed_ > kAtRestSpeed) {
    v_final_dir_W_ = end.v_W / final_speed_;
    brake_time_ = final_speed_ / params_.a_brake;
  } else {
    final_speed_ = 0.0;
    v_final_dir_W_.setZero();
    brake_time_ = 0.0;
  }
  stop_point_W_ =
      p_final_W_ + (final_speed_ * final_speed_ / (2.0 * params_.a_brake)) * v_final_dir_W_;
  return std::nullopt;
}

void VirtualTarget::ClearTrajectory() {
  trajectory_ = planner::Trajectory();
  has_trajectory_ = false;
}

TargetCommand VirtualTarget::Evaluate(const VirtualTime& time, bool mission_started) {
  TargetCommand command;
  if (!mission_started || !has_trajectory_) {
    command.mode = TargetMode::kHover;
    if (hold_point_W_) {
      command.p_W = *hold_point_W_;
    } else {
      command.status = TargetStatus::kNoHoldPoint;
    }
    if (command.status == TargetStatus::kOk) {
      last_p_W_ = command.p_W;
      last_mode_ = command.mode;
    }
    return command;
  }

  if (!std::isfinite(time.gamma) || !std::isfinite(time.gamma_dot) ||
      !std::isfinite(time.gamma_ddot)) {
    // Stopping where the target last was is the least surprising fallback in flight.
    command.p_W = last_p_W_;
    command.mode = last_mode_;
    command.status = TargetStatus::kNotFinite;
    return command;
  }

  const double gamma_dot_sq = time.gamma_dot * time.gamma_dot;
  const double T = trajectory_.duration();
  if (time.gamma < T) {
    const planner::TrajectoryPoint d = trajectory_.Evaluate(time.gamma);
    command.mode = TargetMode::kFollowing;
    command.p_W = d.p_W;                                                // Eq. (14)
    command.v_W = d.v_W * time.gamma_dot;                               // Eq. (14), (15)
    command.a_W = d.a_W * gamma_dot_sq + d.v_W * time.gamma_ddot;       // Eq. (14)
  } else {
    const double s = time.gamma - T;
    if (s < brake_time_) {
      // Braking arc q(s) = p_f + (|v_f| s − a_brake s²/2) v̂_f, flown with the same chain rule.
      const double a = params_.a_brake;
      const double q_speed = final_speed_ - a * s;
      command.mode = TargetMode::kBraking;
      command.p_W = p_final_W_ + (final_speed_ * s - 0.5 * a * s * s) * v_final_dir_W_;
      command.v_W = (q_speed * time.gamma_dot) * v_final_dir_W_;
      command.a_W = (-a * gamma_dot_sq + q_speed * time.gamma_ddot) * v_final_dir_W_;
    } else {
      command.mode = TargetMode::kHolding;
      command.p_W = stop_point_W_;
    }
  }
  last_p_W_ = command.p_W;
  last_mode_ = command.mode;
  return command;
}

}  // namespace fleet::vehicle
