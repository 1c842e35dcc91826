#include "vehicle/core/path_following_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fleet::vehicle {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
// A measured quaternion shorter than this cannot be normalised meaningfully.
constexpr double kMinQuaternionNorm = 1e-6;

void RequirePositive(const char* name, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("PathFollowingController: ") + name + " = " +
                                std::to_string(value) + " (must be finite and > 0)");
  }
}

void RequireNonNegative(const char* name, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    throw std::invalid_argument(std::string("PathFollowingController: ") + name + " = " +
                                std::to_string(value) + " (must be finite and >= 0)");
  }
}

// m_true / m_believed as the hover integral tells it, (g + ki ∫e_z)/g, kept within a factor 2.
double MassScale(const Eigen::Vector3d& integral_W) {
  return std::clamp(1.0 + integral_W.z() / kGravity, 0.5, 2.0);
}

Eigen::Vector3d Vee(const Eigen::Matrix3d& S) { return {S(2, 1), S(0, 2), S(1, 0)}; }

bool AllFinite(const VehicleState& state) {
  return state.p_W.allFinite() && state.v_W.allFinite() && state.q_WB.coeffs().allFinite() &&
         state.w_B.allFinite();
}

bool AllFinite(const TargetCommand& target) {
  return target.p_W.allFinite() && target.v_W.allFinite() && target.a_W.allFinite() && target.w_W.allFinite();
}

}  // namespace

PathFollowingController::PathFollowingController(const PathFollowingParams& params)
    : params_(params) {
  // The gains against the ranges PathFollowingGains declares (the loader applies the same):
  // kp, kv, k_R, max_rate > 0; ki, integral_limit, integral_zone >= 0; ki < kp kv (Routh–Hurwitz);
  // max_tilt_deg in (0, 90), below which the heading construction b3_c × b1_d never degenerates;
  // a finite yaw_deg.
  if (const std::optional<params::Violation> bad = params::Check(static_cast<const PathFollowingGains&>(params_))) {
    throw std::invalid_argument("PathFollowingController: " + bad->key + bad->what);
  }
  RequirePositive("mass", params_.mass);
  RequirePositive("v_max", params_.v_max);
  RequireNonNegative("linear_drag x", params_.linear_drag.x());
  RequireNonNegative("linear_drag y", params_.linear_drag.y());
  RequireNonNegative("linear_drag z", params_.linear_drag.z());
  RequirePositive("min_vertical_fraction", params_.min_vertical_fraction);
  if (params_.min_vertical_fraction > 1.0) {
    throw std::invalid_argument("PathFollowingController: min_vertical_fraction = " +
                                std::to_string(params_.min_vertical_fraction) +
                                " (must be in (0, 1])");
  }
  const double hover_thrust = params_.mass * kGravity;
  if (!std::isfinite(params_.thrust_max) || params_.thrust_max <= hover_thrust) {
    throw std::invalid_argument("PathFollowingController: thrust_max = " +
                                std::to_string(params_.thrust_max) + " N (must exceed m g = " +
                                std::to_string(hover_thrust) + " N)");
  }
  tan_max_tilt_ = std::tan(params_.max_tilt_deg * kDegToRad);
  const double yaw = params_.yaw_deg * kDegToRad;
  b1_d_W_ = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
}

ThrustRateCommand PathFollowingController::HoverCommand() const {
  ThrustRateCommand command;
  command.thrust = params_.mass * MassScale(integral_W_) * kGravity;  // the weight as the integral found it
  command.w_B.setZero();
  return command;
}

PathFollowingOutput PathFollowingController::Compute(const VehicleState& state,
                                                     const TargetCommand& target) const {
  PathFollowingOutput out;
  out.command = HoverCommand();
  const double q_norm = state.q_WB.coeffs().norm();
  if (!AllFinite(state) || !AllFinite(target) || !(q_norm > kMinQuaternionNorm)) {
    out.status = ControllerStatus::kNotFinite;
    return out;
  }
  const Eigen::Matrix3d R_WB = Eigen::Quaterniond(state.q_WB.coeffs() / q_norm).toRotationMatrix();
  const double m = params_.mass;

  const Eigen::Vector3d e_p_W = target.p_W - state.p_W;  // Eq. (20)
  const Eigen::Vector3d e_v_W = target.v_W - state.v_W;  // Eq. (20)
  // kv (v_ref − v) = kp e_p + kv e_v while v_ref is inside the limit: a far-off vehicle closes
  // in at v_max instead of accelerating without bound.
  Eigen::Vector3d v_ref_W = target.v_W + (params_.kp / params_.kv) * e_p_W;
  const double v_ref = v_ref_W.norm();
  if (v_ref > params_.v_max) {
    v_ref_W *= params_.v_max / v_ref;
    out.velocity_limited = true;
  }
  const Eigen::Vector3d drag_W =
      R_WB * params_.linear_drag.cwiseProduct(R_WB.transpose() * target.v_W);  // what the air takes
  // The vertical integral is what the believed mass misses of the weight, so it also scales
  // the feed-forward and the gains: a 30 % wrong mass would otherwise leave 30 % of every
  // planned acceleration unflown (the horizontal integral only catches slow errors).
  const double mass_scale = MassScale(integral_W_);
  Eigen::Vector3d F_W = m * mass_scale *
                            (target.a_W + params_.kv * (v_ref_W - state.v_W) + kGravity * Eigen::Vector3d::UnitZ()) +
                        m * Eigen::Vector3d(integral_W_.x(), integral_W_.y(), 0.0) + drag_W;

  const double F_z_min = params_.min_vertical_fraction * m * kGravity;
  if (!(F_W.z() >= F_z_min)) {
    F_W.z() = F_z_min;
    out.vertical_limited = true;
  }
  // Keeping F_z and shortening the horizontal part protects altitude when the tilt saturates.
  const double F_xy = F_W.head<2>().norm();
  const double F_xy_max = F_W.z() * tan_max_tilt_;
  if (F_xy > F_xy_max) {
    F_W.head<2>() *= F_xy_max / F_xy;
    out.tilt_limited = true;
  }

  const Eigen::Vector3d b3_c = F_W.normalized();
  const Eigen::Vector3d b2_c = b3_c.cross(b1_d_W_).normalized();
  const Eigen::Vector3d b1_c = b2_c.cross(b3_c);
  Eigen::Matrix3d R_WC;
  R_WC.col(0) = b1_c;
  R_WC.col(1) = b2_c;
  R_WC.col(2) = b3_c;

  const Eigen::Vector3d e_R =
      0.5 * Vee(R_WC.transpose() * R_WB - R_WB.transpose() * R_WC);
  Eigen::Vector3d w_B = -params_.k_R * e_R + R_WB.transpose() * target.w_W;
  const double rate = w_B.norm();
  if (rate > params_.max_rate) {
    w_B *= params_.max_rate / rate;  // same axis, shorter: per-axis clamps would turn it
    out.rate_limited = true;
  }

  double thrust = F_W.dot(R_WB.col(2));
  if (thrust < 0.0 || thrust > params_.thrust_max) {
    thrust = std::clamp(thrust, 0.0, params_.thrust_max);
    out.thrust_limited = true;
  }

  // Huge but finite inputs can still overflow on the way.
  if (!std::isfinite(thrust) || !w_B.allFinite()) {
    PathFollowingOutput safe;
    safe.command = HoverCommand();
    safe.status = ControllerStatus::kNotFinite;
    return safe;
  }
  out.command.thrust = thrust;
  out.command.w_B = w_B;
  out.e_p_W = e_p_W;
  out.e_v_W = e_v_W;
  out.F_W = F_W;
  out.e_R = e_R;
  out.integral_W = integral_W_;
  return out;
}

void PathFollowingController::Integrate(const PathFollowingOutput& out, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt) || out.status != ControllerStatus::kOk) return;
  if (out.vertical_limited || out.tilt_limited || out.thrust_limited || out.velocity_limited) return;
  if (!(out.e_p_W.norm() < params_.integral_zone)) return;
  integral_W_ += (params_.ki * dt) * out.e_p_W;
  const double size = integral_W_.norm();
  if (size > params_.integral_limit) integral_W_ *= params_.integral_limit / size;
}

}  // namespace fleet::vehicle
