#pragma once
/// Inner-loop angular-rate controller (the vehicle's flight controller), run at physics rate.

#include <Eigen/Core>

#include "simulator/core/sim_specs.hpp"
#include "simulator/core/mixer.hpp"
#include "simulator/core/thrust_rate_command.hpp"

namespace fleet::sim {

/// What one autopilot update produced.
struct RateAutopilotOutput {
  Eigen::Vector3d alpha_B = Eigen::Vector3d::Zero();  ///< commanded angular acceleration [rad/s²]
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();    ///< requested torque [N m]
  MixerOutput mix;                                    ///< rotor speed commands and saturation
};

/// Per body axis j, with e = w_B,cmd − w_B (measured) and I = ∫ e dt:
///   α_j = kp_j e_j + ki_j I_j − kd_j dw_B,j/dt     (derivative on the measurement: no kick
///                                                   when the command steps)
///   τ_B = J α + w_B × J w_B                        (inverts Euler's equation)
/// then the Mixer turns (thrust, τ_B) into rotor speed commands.
/// Anti-windup: I_j is clamped to ±integral_limit_j, and it is not integrated while the mixer
/// cut axis j in the direction e_j pushes (conditional integration); it may still unwind.
/// Gains from AutopilotSpec; J and the rotor model from AirframeSpec.
class RateAutopilot {
 public:
  /// Throws std::invalid_argument on an invalid airframe or negative / non-finite gains.
  RateAutopilot(const AirframeSpec& airframe, const AutopilotSpec& gains);

  /// One controller step of length dt [s] > 0 with the measured body rate w_B [rad/s].
  /// Never throws or allocates. A non-finite command or measurement, or dt ≤ 0, returns the
  /// minimum rotor speeds (all flags set) and leaves the controller state unchanged.
  const RateAutopilotOutput& Update(const ThrustRateCommand& command, const Eigen::Vector3d& w_B,
                                    double dt);

  /// Forgets the integral and the previous measurement.
  void Reset();

  const Eigen::Vector3d& integral() const { return integral_; }  ///< I [rad]
  const RateAutopilotOutput& output() const { return output_; }
  const Mixer& mixer() const { return mixer_; }

 private:
  Eigen::Vector3d inertia_;
  AutopilotSpec gains_;
  Mixer mixer_;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_B_previous_ = Eigen::Vector3d::Zero();
  bool has_previous_ = false;
  RateAutopilotOutput output_;
};

}  // namespace fleet::sim
