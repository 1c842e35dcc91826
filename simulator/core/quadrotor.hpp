#pragma once
/// One simulated vehicle: rigid-body model, rate autopilot and the true state.

#include <cstdint>

#include <Eigen/Core>

#include "simulator/core/sim_specs.hpp"
#include "simulator/core/rate_autopilot.hpp"
#include "simulator/core/rigid_body.hpp"
#include "simulator/core/thrust_rate_command.hpp"

namespace fleet::sim {

/// Advances one vehicle through a control period: the command is held, the autopilot and an
/// RK4 step of the RigidBody run every physics step. The autopilot measures the true w_B.
class Quadrotor {
 public:
  /// Starts in hover equilibrium at p_W [m]: level, at rest, rotors at HoverRotorSpeed(), last
  /// command = {HoverThrust(), 0}. Throws std::invalid_argument on invalid specs (start-up).
  Quadrotor(const AirframeSpec& airframe, const AutopilotSpec& autopilot,
            const Eigen::Vector3d& p_W);

  /// Runs n = round(dt_ctrl / dt_phys) ≥ 1 physics steps of dt_phys [s] each (the simulated
  /// time is n · dt_phys). Never throws or allocates. A non-finite command is replaced by the
  /// last valid one (counted in rejected_commands()); non-finite or non-positive dt does nothing.
  void Advance(const ThrustRateCommand& command, double dt_ctrl, double dt_phys);

  const RigidBodyState& state() const { return state_; }
  /// Replaces the true state (teleport, test set-up) and resets the autopilot memory.
  /// q_WB is normalised.
  void set_state(const RigidBodyState& state);

  /// A constant disturbance (see RigidBody::set_external_wrench).
  void set_external_wrench(const Eigen::Vector3d& f_ext_W, const Eigen::Vector3d& tau_ext_B) {
    model_.set_external_wrench(f_ext_W, tau_ext_B);
  }

  /// m g [N]: the thrust that balances gravity.
  double HoverThrust() const;
  double HoverRotorSpeed() const { return model_.HoverRotorSpeed(); }

  const RigidBody& model() const { return model_; }
  const RateAutopilot& autopilot() const { return autopilot_; }
  const ThrustRateCommand& last_command() const { return last_command_; }
  std::uint64_t rejected_commands() const { return rejected_commands_; }

 private:
  RigidBody model_;
  RateAutopilot autopilot_;
  RigidBodyState state_;
  ThrustRateCommand last_command_;
  std::uint64_t rejected_commands_ = 0;
};

}  // namespace fleet::sim
