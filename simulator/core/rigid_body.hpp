#pragma once
/// 6DOF rigid-body quadrotor with first-order rotor dynamics. Only derivatives: the
/// integrator (integrator.hpp) is separate.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "simulator/core/sim_specs.hpp"

namespace fleet::sim {

/// Standard gravity [m/s²]; world z is up, so gravity is −kGravity ẑ_W.
inline constexpr double kGravity = 9.81;

/// Full simulated state of one vehicle. World frame W: z up. Body frame B: see rotor_layout.hpp.
struct RigidBodyState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();             ///< position of the centre of mass [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();             ///< velocity [m/s], world frame
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< unit quaternion, body → world
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();             ///< angular velocity of B in W, body frame [rad/s]
  Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();    ///< ω_1..4 [rad/s], ≥ 0
};

/// Time derivative of a RigidBodyState.
struct RigidBodyDerivative {
  Eigen::Vector3d p_dot_W = Eigen::Vector3d::Zero();      ///< [m/s]
  Eigen::Vector3d v_dot_W = Eigen::Vector3d::Zero();      ///< [m/s²]
  Eigen::Quaterniond q_dot_WB{0.0, 0.0, 0.0, 0.0};        ///< q̇ (not a unit quaternion) [1/s]
  Eigen::Vector3d w_dot_B = Eigen::Vector3d::Zero();      ///< [rad/s²], body frame
  Eigen::Vector4d rotor_speeds_dot = Eigen::Vector4d::Zero();  ///< [rad/s²]
};

/// x + h ẋ, component by component (the quaternion is NOT renormalised: integrator stages).
RigidBodyState AddScaled(const RigidBodyState& x, const RigidBodyDerivative& x_dot, double h);

/// Total rotor thrust along +z_B [N] and rotor torque about the centre of mass [N m], body frame.
struct RotorWrench {
  double thrust = 0.0;
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();
};

/// Throws std::invalid_argument naming the field unless: mass, inertia, arm_length,
/// thrust_coefficient, motor_time_constant > 0; drag_torque_coefficient, linear_drag ≥ 0;
/// 0 ≤ rotor_speed_min < rotor_speed_max; all finite. Start-up validation only.
void ValidateAirframe(const AirframeSpec& airframe);

/// Quadrotor dynamics (parameters from AirframeSpec):
///   ṗ_W = v_W
///   m v̇_W = R_WB (Σ k_f ω_i²) ẑ − R_WB (c ⊙ (R_WBᵀ v_W)) − m g ẑ + f_ext_W
///   q̇_WB = ½ q_WB ⊗ (0, w_B)
///   J ẇ_B = τ_rotors + τ_ext_B − w_B × J w_B        (Euler's equation)
///   ω̇_i = (sat(ω_cmd,i) − ω_i) / motor_time_constant, sat to [rotor_speed_min, rotor_speed_max]
/// with τ_rotors = Σ r_i × (0, 0, k_f ω_i²) + Σ s_i k_m ω_i² ẑ (geometry in rotor_layout.hpp).
class RigidBody {
 public:
  /// Throws std::invalid_argument if ValidateAirframe does.
  explicit RigidBody(const AirframeSpec& airframe);

  /// ẋ = f(x, u) for the state x and rotor speed commands u [rad/s] (saturated here).
  /// The rotor forces use the rotor speeds of x, the commands only drive the motor lag.
  /// x.q_WB need not be exactly unit (RK4 stages); it is normalised for the rotation.
  RigidBodyDerivative Derivative(const RigidBodyState& x,
                                 const Eigen::Vector4d& rotor_speed_commands) const;

  /// Thrust and torque of the rotors at these speeds [rad/s] (independent of the mixer).
  RotorWrench RotorWrenchAt(const Eigen::Vector4d& rotor_speeds) const;

  /// A constant disturbance applied until changed: force in W [N], torque in B [N m]
  /// (wind, centre-of-mass offset, a test's step). Zero by default.
  void set_external_wrench(const Eigen::Vector3d& f_ext_W, const Eigen::Vector3d& tau_ext_B);

  /// Rotor speed [rad/s] whose total thrust equals m g.
  double HoverRotorSpeed() const;

  const AirframeSpec& airframe() const { return airframe_; }
  const Eigen::Vector3d& f_ext_W() const { return f_ext_W_; }
  const Eigen::Vector3d& tau_ext_B() const { return tau_ext_B_; }

 private:
  AirframeSpec airframe_;
  Eigen::Vector3d inertia_inv_;
  double arm_component_;  ///< arm_length / √2: |x_B| = |y_B| of every rotor [m]
  Eigen::Vector3d f_ext_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d tau_ext_B_ = Eigen::Vector3d::Zero();
};

}  // namespace fleet::sim
