#pragma once
/// The command a vehicle sends the simulator every control tick.

#include <Eigen/Core>

namespace fleet::sim {

/// Collective thrust and desired body rates, tracked by the RateAutopilot.
struct ThrustRateCommand {
  double thrust = 0.0;                            ///< total thrust along +z_B [N]
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();  ///< desired angular velocity, body frame [rad/s]
};

}  // namespace fleet::sim
