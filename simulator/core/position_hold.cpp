#include "simulator/core/position_hold.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace fleet::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMinQuaternionNorm = 1e-6;  // shorter: no attitude to read
constexpr double kMinHeading = 1e-9;         // |horizontal part of R e_x| below this: nose straight up or down

void RequirePositive(const char* name, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("PositionHold: ") + name + " = " + std::to_string(value) +
                                " (must be finite and > 0)");
  }
}

Eigen::Vector3d Vee(const Eigen::Matrix3d& S) { return {S(2, 1), S(0, 2), S(1, 0)}; }

bool AllFinite(const RigidBodyState& x, const Eigen::Vector3d& p_hold_W) {
  return x.p_W.allFinite() && x.v_W.allFinite() && x.q_WB.coeffs().allFinite() && p_hold_W.allFinite();
}

}  // namespace

PositionHold::PositionHold(const AirframeSpec& airframe, const PositionHoldGains& gains)
    : gains_(gains),
      mass_(airframe.mass),
      linear_drag_(airframe.linear_drag),
      thrust_max_(airframe.MaxThrust()),
      tan_max_tilt_(0.0) {
  ValidateAirframe(airframe);
  RequirePositive("kp", gains_.kp);
  RequirePositive("kv", gains_.kv);
  RequirePositive("k_R", gains_.k_R);
  RequirePositive("max_speed", gains_.max_speed);
  RequirePositive("max_rate", gains_.max_rate);
  RequirePositive("min_vertical_fraction", gains_.min_vertical_fraction);
  if (gains_.min_vertical_fraction > 1.0) {
    throw std::invalid_argument("PositionHold: min_vertical_fraction = " +
                                std::to_string(gains_.min_vertical_fraction) + " (must be in (0, 1])");
  }
  if (!std::isfinite(gains_.max_tilt_deg) || gains_.max_tilt_deg <= 0.0 || gains_.max_tilt_deg >= 90.0) {
    throw std::invalid_argument("PositionHold: max_tilt_deg = " + std::to_string(gains_.max_tilt_deg) +
                                " (must be in (0, 90))");
  }
  if (!(thrust_max_ > HoverThrust())) {
    throw std::invalid_argument("PositionHold: the airframe's largest thrust " + std::to_string(thrust_max_) +
                                " N does not exceed its weight m g = " + std::to_string(HoverThrust()) + " N");
  }
  tan_max_tilt_ = std::tan(gains_.max_tilt_deg * kPi / 180.0);
}

double PositionHold::Heading(const Eigen::Quaterniond& q_WB) {
  const Eigen::Vector3d b1 = q_WB.normalized() * Eigen::Vector3d::UnitX();
  return std::hypot(b1.x(), b1.y()) > kMinHeading ? std::atan2(b1.y(), b1.x()) : 0.0;
}

PositionHoldOutput PositionHold::Compute(const RigidBodyState& x, const Eigen::Vector3d& p_hold_W,
                                         double yaw_hold) const {
  PositionHoldOutput out;
  out.command = ThrustRateCommand{HoverThrust(), Eigen::Vector3d::Zero()};  // the safe answer
  const double q_norm = x.q_WB.coeffs().norm();
  if (!AllFinite(x, p_hold_W) || !std::isfinite(yaw_hold) || !(q_norm > kMinQuaternionNorm)) {
    out.not_finite = true;
    return out;
  }
  const Eigen::Matrix3d R = Eigen::Quaterniond(x.q_WB.coeffs() / q_norm).toRotationMatrix();

  // 1–2. Position → velocity reference → acceleration: a far hold point is approached at
  // max_speed instead of with an acceleration growing with the distance.
  Eigen::Vector3d v_ref_W = (gains_.kp / gains_.kv) * (p_hold_W - x.p_W);
  if (const double speed = v_ref_W.norm(); speed > gains_.max_speed) {
    v_ref_W *= gains_.max_speed / speed;
    out.speed_limited = true;
  }
  const Eigen::Vector3d a_W = gains_.kv * (v_ref_W - x.v_W);

  // 3. The thrust vector: the acceleration, the weight, and the airframe's drag given back.
  const Eigen::Vector3d drag_W = R * linear_drag_.cwiseProduct(R.transpose() * x.v_W);
  Eigen::Vector3d F_W = mass_ * (a_W + kGravity * Eigen::Vector3d::UnitZ()) + drag_W;
  if (const double F_z_min = gains_.min_vertical_fraction * HoverThrust(); !(F_W.z() >= F_z_min)) {
    F_W.z() = F_z_min;
    out.vertical_limited = true;
  }
  if (const double F_xy = F_W.head<2>().norm(), F_xy_max = F_W.z() * tan_max_tilt_; F_xy > F_xy_max) {
    F_W.head<2>() *= F_xy_max / F_xy;
    out.tilt_limited = true;
  }

  // 4. The attitude that points the thrust along F, at the hold heading.
  const Eigen::Vector3d b1_d(std::cos(yaw_hold), std::sin(yaw_hold), 0.0);
  Eigen::Matrix3d R_c;
  R_c.col(2) = F_W.normalized();
  R_c.col(1) = R_c.col(2).cross(b1_d).normalized();  // never degenerate: b3_c is within 90° of e_z
  R_c.col(0) = R_c.col(1).cross(R_c.col(2));

  // 5. Thrust along the body's z as it is now, and the rates that turn it towards R_c.
  double thrust = F_W.dot(R.col(2));
  if (thrust < 0.0 || thrust > thrust_max_) {
    thrust = std::clamp(thrust, 0.0, thrust_max_);
    out.thrust_limited = true;
  }
  const Eigen::Vector3d e_R = 0.5 * Vee(R_c.transpose() * R - R.transpose() * R_c);
  Eigen::Vector3d w_B = -gains_.k_R * e_R;
  if (const double rate = w_B.norm(); rate > gains_.max_rate) {
    w_B *= gains_.max_rate / rate;  // same axis, shorter: per-axis clamps would turn it
    out.rate_limited = true;
  }
  if (!std::isfinite(thrust) || !w_B.allFinite()) {  // huge but finite inputs can still overflow
    out.not_finite = true;
    return out;
  }
  out.command = ThrustRateCommand{thrust, w_B};
  out.F_W = F_W;
  return out;
}

}  // namespace fleet::sim
