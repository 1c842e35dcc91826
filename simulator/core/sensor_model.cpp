#include "simulator/core/sensor_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fleet::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

void RequireNonNegative(double value, const std::string& name) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument("simulation." + name + " = " + std::to_string(value) +
                                " (must be >= 0)");
  }
}

std::uint64_t SplitMix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::size_t DelayTicks(double delay, double dt_ctrl) {
  if (!(dt_ctrl > 0.0) || !std::isfinite(dt_ctrl)) {
    throw std::invalid_argument("simulation.dt_ctrl = " + std::to_string(dt_ctrl) + " (must be > 0)");
  }
  RequireNonNegative(delay, "delay");
  return static_cast<std::size_t>(std::llround(delay / dt_ctrl));
}

}  // namespace

std::uint64_t VehicleStreamSeed(std::uint64_t seed, std::uint16_t vehicle_id) {
  return SplitMix64(seed ^ SplitMix64(vehicle_id));
}

SensorModel::SensorModel(const NoiseSpec& noise, double delay, double dt_ctrl,
                         std::uint64_t seed, std::uint16_t vehicle_id)
    : noise_(noise),
      attitude_std_rad_(noise.attitude_deg * kPi / 180.0),
      stream_seed_(VehicleStreamSeed(seed, vehicle_id)),
      generator_(stream_seed_),
      buffer_(DelayTicks(delay, dt_ctrl) + 1) {
  RequireNonNegative(noise.position, "noise.position");
  RequireNonNegative(noise.velocity, "noise.velocity");
  RequireNonNegative(noise.attitude_deg, "noise.attitude_deg");
  RequireNonNegative(noise.rate, "noise.rate");
}

MeasuredState SensorModel::Measure(const RigidBodyState& truth) {
  const auto draw = [this](double sigma) {
    // Drawn one by one: the evaluation order of constructor arguments is unspecified.
    Eigen::Vector3d n;
    for (int k = 0; k < 3; ++k) n[k] = sigma * normal_(generator_);
    return n;
  };
  MeasuredState& m = buffer_[next_];
  m.age_ticks = 0;
  m.p_W = truth.p_W + draw(noise_.position);
  m.v_W = truth.v_W + draw(noise_.velocity);
  const Eigen::Vector3d delta_theta_B = draw(attitude_std_rad_);
  const double angle = delta_theta_B.norm();
  const Eigen::Quaterniond q_true = truth.q_WB.normalized();
  m.q_WB = angle > 0.0 ? (q_true * Eigen::Quaterniond(Eigen::AngleAxisd(angle, delta_theta_B / angle)))
                             .normalized()
                       : q_true;
  m.w_B = truth.w_B + draw(noise_.rate);

  next_ = (next_ + 1) % buffer_.size();
  if (filled_ < buffer_.size()) ++filled_;
  // Until the ring is full, slot 0 holds the first (oldest) measurement; afterwards the slot
  // to be overwritten next is exactly k ticks old.
  MeasuredState& out = filled_ < buffer_.size() ? buffer_[0] : buffer_[next_];
  out.age_ticks = filled_ - 1;  // 0 for the newest slot, k once the ring is full
  return out;
}

}  // namespace fleet::sim
