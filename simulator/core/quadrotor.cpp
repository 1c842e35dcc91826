#include "simulator/core/quadrotor.hpp"

#include <algorithm>
#include <cmath>

#include "simulator/core/integrator.hpp"

namespace fleet::sim {

Quadrotor::Quadrotor(const AirframeSpec& airframe, const AutopilotSpec& autopilot,
                     const Eigen::Vector3d& p_W)
    : model_(airframe), autopilot_(airframe, autopilot) {
  state_.p_W = p_W;
  state_.rotor_speeds.setConstant(model_.HoverRotorSpeed());
  last_command_.thrust = HoverThrust();
}

double Quadrotor::HoverThrust() const { return model_.airframe().mass * kGravity; }

void Quadrotor::set_state(const RigidBodyState& state) {
  state_ = state;
  state_.q_WB.normalize();
  autopilot_.Reset();
}

void Quadrotor::Advance(const ThrustRateCommand& command, double dt_ctrl, double dt_phys) {
  if (!(dt_ctrl > 0.0) || !(dt_phys > 0.0) || !std::isfinite(dt_ctrl) || !std::isfinite(dt_phys)) {
    return;
  }
  if (std::isfinite(command.thrust) && command.w_B.allFinite()) {
    last_command_ = command;
  } else {
    ++rejected_commands_;
  }
  const long steps = std::max(1L, std::lround(dt_ctrl / dt_phys));
  for (long k = 0; k < steps; ++k) {
    const RateAutopilotOutput& out = autopilot_.Update(last_command_, state_.w_B, dt_phys);
    state_ = Rk4Step(model_, state_, out.mix.rotor_speeds, dt_phys);
  }
}

}  // namespace fleet::sim
