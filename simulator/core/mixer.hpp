#pragma once
/// Control allocation of the X quadrotor: (thrust, body torque) → rotor speed commands.

#include <array>

#include <Eigen/Core>

#include "simulator/core/sim_specs.hpp"

namespace fleet::sim {

/// Result of one allocation. "Achieved" values are what the returned speeds produce in
/// steady state (rotor lag aside); they differ from the request only when saturated.
struct MixerOutput {
  Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();  ///< ω_cmd,1..4 [rad/s], within limits
  double thrust = 0.0;                                     ///< achieved total thrust [N]
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();         ///< achieved torque, body frame [N m]
  double roll_pitch_scale = 1.0;  ///< factor applied to the requested roll/pitch torque, (0, 1]
  double yaw_scale = 1.0;         ///< factor applied to the requested yaw torque, [0, 1]
  bool thrust_saturated = false;  ///< the collective was shifted to fit the rotor range
  std::array<bool, 3> torque_saturated{false, false, false};  ///< per body axis x, y, z
};

/// With u_i = ω_i² the rotor wrench is linear, [T; τ_B] = A u, where (d = arm_length/√2,
/// rotor signs from rotor_layout.hpp)
///   T = k_f Σ u_i,  τ_x = k_f d Σ y_i u_i,  τ_y = −k_f d Σ x_i u_i,  τ_z = k_m Σ s_i u_i.
/// The rows of A are orthogonal, so A⁻¹ = Aᵀ diag(1 / |row|²). Each u_i must lie in
/// [ω_min², ω_max²]; when the request does not fit, priorities are
///   1. roll/pitch torque (scaled down uniformly, direction kept, if its spread exceeds the range),
///   2. thrust (the collective is shifted until every rotor fits),
///   3. yaw torque (scaled by the largest factor in [0, 1] that still fits).
class Mixer {
 public:
  /// Throws std::invalid_argument if ValidateAirframe does. With k_m = 0 yaw is uncontrollable
  /// and always reported saturated when requested.
  explicit Mixer(const AirframeSpec& airframe);

  /// Allocates thrust [N] (along +z_B) and torque tau_B [N m]. Never throws or allocates;
  /// non-finite requests give the minimum rotor speeds with every flag set.
  MixerOutput Mix(double thrust, const Eigen::Vector3d& tau_B) const;

  /// A in [T; τ_B] = A [ω_1²; …; ω_4²].
  const Eigen::Matrix4d& allocation() const { return allocation_; }

 private:
  Eigen::Matrix4d allocation_;
  Eigen::Matrix4d allocation_inverse_;  ///< pseudo-inverse when k_m = 0
  double u_min_;                        ///< ω_min² [(rad/s)²]
  double u_max_;                        ///< ω_max² [(rad/s)²]
};

}  // namespace fleet::sim
