#include "simulator/core/rigid_body.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "simulator/core/rotor_layout.hpp"

namespace fleet::sim {
namespace {

void Require(bool ok, const std::string& field, double value, const char* range) {
  if (!ok) {
    throw std::invalid_argument("airframe." + field + " = " + std::to_string(value) + " (must be " +
                                range + ")");
  }
}

}  // namespace

void ValidateAirframe(const AirframeSpec& a) {
  // !(x > 0) rather than x <= 0 so that NaN is rejected too.
  Require(a.mass > 0.0 && std::isfinite(a.mass), "mass", a.mass, "> 0");
  for (int k = 0; k < 3; ++k) {
    Require(a.inertia[k] > 0.0 && std::isfinite(a.inertia[k]), "inertia[" + std::to_string(k) + "]",
            a.inertia[k], "> 0");
    Require(a.linear_drag[k] >= 0.0 && std::isfinite(a.linear_drag[k]),
            "linear_drag[" + std::to_string(k) + "]", a.linear_drag[k], ">= 0");
  }
  Require(a.arm_length > 0.0 && std::isfinite(a.arm_length), "arm_length", a.arm_length, "> 0");
  Require(a.thrust_coefficient > 0.0 && std::isfinite(a.thrust_coefficient), "thrust_coefficient",
          a.thrust_coefficient, "> 0");
  Require(a.drag_torque_coefficient >= 0.0 && std::isfinite(a.drag_torque_coefficient),
          "drag_torque_coefficient", a.drag_torque_coefficient, ">= 0");
  Require(a.motor_time_constant > 0.0 && std::isfinite(a.motor_time_constant),
          "motor_time_constant", a.motor_time_constant, "> 0");
  Require(a.rotor_speed_min >= 0.0, "rotor_speed_min", a.rotor_speed_min, ">= 0");
  Require(a.rotor_speed_max > a.rotor_speed_min && std::isfinite(a.rotor_speed_max),
          "rotor_speed_max", a.rotor_speed_max, "> rotor_speed_min");
}

RigidBodyState AddScaled(const RigidBodyState& x, const RigidBodyDerivative& x_dot, double h) {
  RigidBodyState y;
  y.p_W = x.p_W + h * x_dot.p_dot_W;
  y.v_W = x.v_W + h * x_dot.v_dot_W;
  y.q_WB.coeffs() = x.q_WB.coeffs() + h * x_dot.q_dot_WB.coeffs();
  y.w_B = x.w_B + h * x_dot.w_dot_B;
  y.rotor_speeds = x.rotor_speeds + h * x_dot.rotor_speeds_dot;
  return y;
}

RigidBody::RigidBody(const AirframeSpec& airframe) : airframe_(airframe) {
  ValidateAirframe(airframe_);
  inertia_inv_ = airframe_.inertia.cwiseInverse();
  arm_component_ = airframe_.arm_length / std::sqrt(2.0);
}

RotorWrench RigidBody::RotorWrenchAt(const Eigen::Vector4d& rotor_speeds) const {
  RotorWrench wrench;
  for (int i = 0; i < kRotorCount; ++i) {
    const double w2 = rotor_speeds[i] * rotor_speeds[i];
    const double f = airframe_.thrust_coefficient * w2;
    const Eigen::Vector3d r_B(kRotorXSign[i] * arm_component_, kRotorYSign[i] * arm_component_, 0.0);
    wrench.thrust += f;
    wrench.tau_B += r_B.cross(Eigen::Vector3d(0.0, 0.0, f));
    wrench.tau_B.z() += kRotorYawSign[i] * airframe_.drag_torque_coefficient * w2;
  }
  return wrench;
}

RigidBodyDerivative RigidBody::Derivative(const RigidBodyState& x,
                                          const Eigen::Vector4d& rotor_speed_commands) const {
  RigidBodyDerivative d;
  const Eigen::Matrix3d R_WB = x.q_WB.normalized().toRotationMatrix();
  const RotorWrench rotors = RotorWrenchAt(x.rotor_speeds);

  const Eigen::Vector3d v_B = R_WB.transpose() * x.v_W;
  const Eigen::Vector3d f_B = Eigen::Vector3d(0.0, 0.0, rotors.thrust) - airframe_.linear_drag.cwiseProduct(v_B);
  d.p_dot_W = x.v_W;
  d.v_dot_W = (R_WB * f_B + f_ext_W_) / airframe_.mass - Eigen::Vector3d(0.0, 0.0, kGravity);

  // q̇ = ½ q ⊗ (0, w_B): body rates act on the right of a body→world quaternion.
  const Eigen::Quaterniond w_quat(0.0, x.w_B.x(), x.w_B.y(), x.w_B.z());
  d.q_dot_WB.coeffs() = 0.5 * (x.q_WB * w_quat).coeffs();

  const Eigen::Vector3d J_w = airframe_.inertia.cwiseProduct(x.w_B);
  d.w_dot_B = inertia_inv_.cwiseProduct(rotors.tau_B + tau_ext_B_ - x.w_B.cross(J_w));

  for (int i = 0; i < kRotorCount; ++i) {
    // std::clamp passes NaN through and would poison the state; a NaN command spins the
    // rotor down to the minimum instead (a dead motor controller).
    const double cmd = std::isnan(rotor_speed_commands[i])
                           ? airframe_.rotor_speed_min
                           : std::clamp(rotor_speed_commands[i], airframe_.rotor_speed_min,
                                        airframe_.rotor_speed_max);
    d.rotor_speeds_dot[i] = (cmd - x.rotor_speeds[i]) / airframe_.motor_time_constant;
  }
  return d;
}

void RigidBody::set_external_wrench(const Eigen::Vector3d& f_ext_W, const Eigen::Vector3d& tau_ext_B) {
  f_ext_W_ = f_ext_W;
  tau_ext_B_ = tau_ext_B;
}

double RigidBody::HoverRotorSpeed() const {
  return std::sqrt(airframe_.mass * kGravity / (kRotorCount * airframe_.thrust_coefficient));
}

}  // namespace fleet::sim
