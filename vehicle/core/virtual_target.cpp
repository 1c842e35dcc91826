#include "vehicle/core/virtual_target.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace fleet::vehicle {

namespace {

// Below this final speed [m/s] the trajectory ends at rest: no braking arc, hold p_f at once
// (v̂_f would be noise).
constexpr double kAtRestSpeed = 1e-9;
// max |H00'(σ)| = 1.5 at σ = 1/2: t_b = 1.5 |v_f| / a_brake caps the v_f part of q'' at a_brake.
constexpr double kPeakOfH00Slope = 1.5;

}  // namespace

VirtualTargetParams VirtualTargetParams::FromLimits(const planner::Limits& limits) {
  VirtualTargetParams params;
  params.a_brake = kBrakeFraction * limits.a_d_max;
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
  const double final_speed = end.v_W.norm();
  if (final_speed > kAtRestSpeed) {
    v_final_W_ = end.v_W;
    a_final_W_ = end.a_W;
    brake_time_ = kPeakOfH00Slope * final_speed / params_.a_brake;
    // A plan that ends speeding up along v_f: with c = |a_f| t_b / |v_f| the speed first grows,
    // to at most max_σ (H00 + c H10) |v_f| = max_σ (1−σ)²(1 + (2 + c)σ) |v_f|; c ≤ 1 keeps that
    // within 5.4 % of |v_f|, at the price of a shorter, firmer stop.
    if (end.a_W.dot(end.v_W) > 0.0 && end.a_W.norm() > 0.0) {
      brake_time_ = std::min(brake_time_, final_speed / end.a_W.norm());
    }
  } else {
    v_final_W_.setZero();
    a_final_W_.setZero();
    brake_time_ = 0.0;
  }
  stop_point_W_ = p_final_W_ + (0.5 * brake_time_) * v_final_W_ + (brake_time_ * brake_time_ / 12.0) * a_final_W_;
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
    command.tangent_W = d.v_W;
  } else {
    const double s = time.gamma - T;
    if (s < brake_time_) {
      // Braking arc (cubic Hermite in σ = s/t_b), flown with the same chain rule.
      const double tb = brake_time_;
      const double sg = s / tb;
      const double h00 = (2.0 * sg - 3.0) * sg * sg + 1.0;
      const double h10 = ((sg - 2.0) * sg + 1.0) * sg;
      const double dh00 = (6.0 * sg - 6.0) * sg;           // dH00/dσ
      const double dh10 = (3.0 * sg - 4.0) * sg + 1.0;     // dH10/dσ
      const double ih00 = ((0.5 * sg - 1.0) * sg * sg + 1.0) * sg;                 // ∫_0^σ H00
      const double ih10 = ((0.25 * sg - 2.0 / 3.0) * sg + 0.5) * sg * sg;          // ∫_0^σ H10
      const Eigen::Vector3d q_v = v_final_W_ * h00 + a_final_W_ * (tb * h10);
      const Eigen::Vector3d q_a = v_final_W_ * (dh00 / tb) + a_final_W_ * dh10;
      command.mode = TargetMode::kBraking;
      command.p_W = p_final_W_ + v_final_W_ * (tb * ih00) + a_final_W_ * (tb * tb * ih10);
      command.v_W = q_v * time.gamma_dot;
      command.a_W = q_a * gamma_dot_sq + q_v * time.gamma_ddot;
      command.tangent_W = q_v;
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
