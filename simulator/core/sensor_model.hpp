#pragma once
/// What a vehicle is told about itself: the true state plus seeded noise, delayed.

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "simulator/core/sim_specs.hpp"
#include "simulator/core/rigid_body.hpp"

namespace fleet::sim {

/// A measurement of the rigid-body state (no rotor speeds).
struct MeasuredState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();             ///< [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();             ///< [m/s], world frame
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< unit, body → world
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();             ///< [rad/s], body frame
  std::size_t age_ticks = 0;  ///< how many control ticks ago it was taken (the sensor delay)
};

/// Per control tick: m = truth + noise, where p, v, w_B get independent N(0, σ²) per
/// component and q_WB becomes q_WB ⊗ Exp(δθ_B), δθ_B ~ N(0, σ_att²) per body axis
/// (σ_att = attitude_deg in rad). The measurement is then delayed by
/// k = round(delay / dt_ctrl) ticks: Measure at tick n returns the measurement of tick n − k
/// (of tick 0 while n < k).
/// Randomness: one std::mt19937_64 per vehicle seeded from (seed, vehicle_id) through a
/// SplitMix64 mix, so vehicles get independent streams and a run is reproducible. Every tick
/// draws the same 12 normals in the order p, v, attitude, rate (x, y, z), also for σ = 0.
class SensorModel {
 public:
  /// Throws std::invalid_argument if a noise σ or the delay is negative / non-finite or
  /// dt_ctrl ≤ 0 (start-up). The delay buffer (k + 1 states) is allocated here.
  SensorModel(const NoiseSpec& noise, double delay, double dt_ctrl, std::uint64_t seed,
              std::uint16_t vehicle_id);

  /// Call exactly once per control tick. Never throws or allocates.
  MeasuredState Measure(const RigidBodyState& truth);

  /// Delay in control ticks, k.
  std::size_t delay_ticks() const { return buffer_.size() - 1; }

  /// The seed the vehicle's generator was started with (for logs).
  std::uint64_t stream_seed() const { return stream_seed_; }

 private:
  NoiseSpec noise_;
  double attitude_std_rad_;
  std::uint64_t stream_seed_;
  std::mt19937_64 generator_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::vector<MeasuredState> buffer_;  ///< ring of the last k + 1 measurements
  std::size_t next_ = 0;               ///< slot the next measurement goes into
  std::size_t filled_ = 0;             ///< measurements stored so far, ≤ buffer_.size()
};

/// SplitMix64 finaliser of seed and vehicle id: distinct ids give unrelated streams.
std::uint64_t VehicleStreamSeed(std::uint64_t seed, std::uint16_t vehicle_id);

}  // namespace fleet::sim
