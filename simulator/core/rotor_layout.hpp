#pragma once
/// Geometry of the X-configuration quadrotor shared by the model (RigidBody) and the
/// allocation (Mixer). Body frame B: x forward, y left, z up (along the rotor thrust).
///
/// Rotor i (i = 0..3 here, "rotor 1..4" in text) sits at azimuth 45° + 90° i from +x_B,
/// counter-clockwise seen from above, at distance arm_length from the centre:
///   rotor 1 front-left (+x, +y), 2 rear-left (−x, +y), 3 rear-right (−x, −y), 4 front-right (+x, −y).
/// Spin directions alternate around the frame (diagonal pairs spin alike); the yaw reaction
/// torque of rotor i on the body is kRotorYawSign[i] · k_m ω_i² about +z_B.

#include <array>

namespace fleet::sim {

inline constexpr int kRotorCount = 4;

/// cos and sin of the rotor azimuths are ±1/√2; these are their signs (x_B, y_B).
inline constexpr std::array<double, kRotorCount> kRotorXSign{+1.0, -1.0, -1.0, +1.0};
inline constexpr std::array<double, kRotorCount> kRotorYSign{+1.0, +1.0, -1.0, -1.0};

/// +1: the rotor spins clockwise seen from above, so its drag torque on the body is +z_B.
inline constexpr std::array<double, kRotorCount> kRotorYawSign{+1.0, -1.0, +1.0, -1.0};

}  // namespace fleet::sim
