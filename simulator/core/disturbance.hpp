#pragma once
/// External forces the world puts on the vehicles (mission `disturbances:`).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "simulator/core/sim_specs.hpp"

namespace fleet::sim {

/// The sum of the disturbance forces on vehicle `id` active at simulation time t [s]
/// (at ≤ t < at + duration), world frame [N]. Does not allocate.
inline Eigen::Vector3d DisturbanceForce(const std::vector<DisturbanceSpec>& disturbances,
                                        std::uint16_t id, double t) {
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();
  for (const DisturbanceSpec& d : disturbances) {
    if (d.vehicle == id && t >= d.at && t < d.at + d.duration) f_W += d.force_W;
  }
  return f_W;
}

}  // namespace fleet::sim
