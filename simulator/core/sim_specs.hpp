#pragma once
/// The simulated world's parameters: airframe, rate autopilot, sensor noise, external
/// disturbances. Plain data owned by the simulator's cores; the mission loader fills them from
/// `airframe:`, `autopilot:`, `simulation.noise` and `disturbances:`.

#include <cstdint>

#include <Eigen/Core>

namespace fleet::sim {

/// The largest total thrust of four rotors of thrust coefficient k_f at ω_max [N]: 4 k_f ω_max².
inline double QuadrotorMaxThrust(double thrust_coefficient, double rotor_speed_max) {
  return 4.0 * thrust_coefficient * rotor_speed_max * rotor_speed_max;
}

/// Rigid-body quadrotor ("+"/"x" layout: x), defaults for a ~1.5 kg airframe.
struct AirframeSpec {
  double mass = 1.5;                                    ///< [kg]
  Eigen::Vector3d inertia{0.029, 0.029, 0.055};         ///< principal moments [kg m²]
  double arm_length = 0.23;                             ///< centre to rotor [m]
  double thrust_coefficient = 8.5e-6;                   ///< k_f: rotor thrust = k_f ω² [N/(rad/s)²]
  double drag_torque_coefficient = 1.36e-7;             ///< k_m: rotor torque = k_m ω² [N m/(rad/s)²]
  double motor_time_constant = 0.02;                    ///< first-order rotor speed lag [s]
  double rotor_speed_min = 100.0;                       ///< [rad/s]
  double rotor_speed_max = 1100.0;                      ///< [rad/s]
  Eigen::Vector3d linear_drag{0.10, 0.10, 0.15};        ///< body-frame drag, F = −c ⊙ v_B [N s/m]

  double MaxThrust() const { return QuadrotorMaxThrust(thrust_coefficient, rotor_speed_max); }
};

/// Inner-loop angular-rate PID (per body axis), running at physics rate.
struct AutopilotSpec {
  Eigen::Vector3d rate_kp{20.0, 20.0, 10.0};        ///< [1/s] on rate error → angular acceleration
  Eigen::Vector3d rate_ki{5.0, 5.0, 2.0};           ///< [1/s²]
  Eigen::Vector3d rate_kd{0.2, 0.2, 0.0};           ///< [-]
  Eigen::Vector3d integral_limit{2.0, 2.0, 1.0};    ///< anti-windup clamp on ∫e [rad]
};

/// Standard deviations of the sensor noise.
struct NoiseSpec {
  double position = 0.0;      ///< [m]
  double velocity = 0.0;      ///< [m/s]
  double attitude_deg = 0.0;  ///< [deg], a random small rotation
  double rate = 0.0;          ///< [rad/s]
};

/// An external force on one simulated vehicle for a while (a gust, a tether, a push): the
/// world's doing, unknown to the vehicle. Simulation time, world frame.
struct DisturbanceSpec {
  std::uint16_t vehicle = 0;                        ///< a mission vehicle's id
  double at = 0.0;                                  ///< start [s], ≥ 0
  double duration = 0.0;                            ///< [s], > 0
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();  ///< [N]
};

}  // namespace fleet::sim
