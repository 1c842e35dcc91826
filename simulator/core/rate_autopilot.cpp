#include "simulator/core/rate_autopilot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace fleet::sim {
namespace {

void RequireGains(const Eigen::Vector3d& v, const char* name) {
  for (int k = 0; k < 3; ++k) {
    if (!(v[k] >= 0.0) || !std::isfinite(v[k])) {
      throw std::invalid_argument(std::string("autopilot.") + name + "[" + std::to_string(k) +
                                  "] = " + std::to_string(v[k]) + " (must be >= 0)");
    }
  }
}

}  // namespace

RateAutopilot::RateAutopilot(const AirframeSpec& airframe, const AutopilotSpec& gains)
    : inertia_(airframe.inertia), gains_(gains), mixer_(airframe) {
  RequireGains(gains.rate_kp, "rate_kp");
  RequireGains(gains.rate_ki, "rate_ki");
  RequireGains(gains.rate_kd, "rate_kd");
  RequireGains(gains.integral_limit, "integral_limit");
}

void RateAutopilot::Reset() {
  integral_.setZero();
  w_B_previous_.setZero();
  has_previous_ = false;
}

const RateAutopilotOutput& RateAutopilot::Update(const ThrustRateCommand& command,
                                                 const Eigen::Vector3d& w_B, double dt) {
  if (!std::isfinite(command.thrust) || !command.w_B.allFinite() || !w_B.allFinite() ||
      !(dt > 0.0) || !std::isfinite(dt)) {
    output_.alpha_B.setZero();
    output_.tau_B.setZero();
    output_.mix = mixer_.Mix(std::nan(""), Eigen::Vector3d::Zero());  // minimum speeds, all flags
    return output_;
  }

  const Eigen::Vector3d error = command.w_B - w_B;
  // The first step has no previous sample: no derivative rather than a spike from zero.
  const Eigen::Vector3d w_dot_B = has_previous_ ? Eigen::Vector3d((w_B - w_B_previous_) / dt)
                                                : Eigen::Vector3d::Zero();
  output_.alpha_B = gains_.rate_kp.cwiseProduct(error) + gains_.rate_ki.cwiseProduct(integral_) -
                    gains_.rate_kd.cwiseProduct(w_dot_B);
  output_.tau_B = inertia_.cwiseProduct(output_.alpha_B) + w_B.cross(inertia_.cwiseProduct(w_B));
  output_.mix = mixer_.Mix(command.thrust, output_.tau_B);

  for (int j = 0; j < 3; ++j) {
    const double shortfall = output_.tau_B[j] - output_.mix.tau_B[j];
    // Integrating while the actuator is cut in the direction the error pushes only winds up.
    const bool winding_up = output_.mix.torque_saturated[j] && error[j] * shortfall > 0.0;
    if (!winding_up) {
      integral_[j] += error[j] * dt;
    }
    integral_[j] = std::clamp(integral_[j], -gains_.integral_limit[j], gains_.integral_limit[j]);
  }
  w_B_previous_ = w_B;
  has_previous_ = true;
  return output_;
}

}  // namespace fleet::sim
