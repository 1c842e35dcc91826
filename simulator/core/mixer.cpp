#include "simulator/core/mixer.hpp"

#include <algorithm>
#include <cmath>

#include "simulator/core/rigid_body.hpp"
#include "simulator/core/rotor_layout.hpp"

namespace fleet::sim {
namespace {

// Relative round-off allowance when deciding whether a request was cut: a scale factor this
// close to 1 is "not saturated" (the arithmetic is a handful of operations on ~1e6 values).
constexpr double kScaleTolerance = 1e-12;

}  // namespace

Mixer::Mixer(const AirframeSpec& airframe) {
  ValidateAirframe(airframe);
  const double k_f = airframe.thrust_coefficient;
  const double k_m = airframe.drag_torque_coefficient;
  const double d = airframe.arm_length / std::sqrt(2.0);
  for (int i = 0; i < kRotorCount; ++i) {
    allocation_(0, i) = k_f;
    allocation_(1, i) = k_f * d * kRotorYSign[i];
    allocation_(2, i) = -k_f * d * kRotorXSign[i];
    allocation_(3, i) = k_m * kRotorYawSign[i];
  }
  for (int r = 0; r < 4; ++r) {
    const double norm2 = allocation_.row(r).squaredNorm();
    allocation_inverse_.col(r) =
        norm2 > 0.0 ? Eigen::Vector4d(allocation_.row(r).transpose() / norm2) : Eigen::Vector4d::Zero();
  }
  u_min_ = airframe.rotor_speed_min * airframe.rotor_speed_min;
  u_max_ = airframe.rotor_speed_max * airframe.rotor_speed_max;
}

MixerOutput Mixer::Mix(double thrust, const Eigen::Vector3d& tau_B) const {
  MixerOutput out;
  if (!std::isfinite(thrust) || !tau_B.allFinite()) {
    out.rotor_speeds.setConstant(std::sqrt(u_min_));
    out.thrust_saturated = true;
    out.torque_saturated = {true, true, true};
    out.roll_pitch_scale = 0.0;
    out.yaw_scale = 0.0;
    const Eigen::Vector4d wrench = allocation_ * Eigen::Vector4d::Constant(u_min_);
    out.thrust = wrench[0];
    out.tau_B = wrench.tail<3>();
    return out;
  }

  const double range = u_max_ - u_min_;
  const Eigen::Vector4d u_collective = allocation_inverse_.col(0) * thrust;
  Eigen::Vector4d u_roll_pitch = allocation_inverse_.col(1) * tau_B.x() + allocation_inverse_.col(2) * tau_B.y();
  const Eigen::Vector4d u_yaw = allocation_inverse_.col(3) * tau_B.z();

  // 1. Roll/pitch: the only thing that cannot be fixed by a collective shift is the spread.
  const double spread = u_roll_pitch.maxCoeff() - u_roll_pitch.minCoeff();
  if (spread > range) {
    out.roll_pitch_scale = range / spread;
    u_roll_pitch *= out.roll_pitch_scale;
  }

  // 2. Thrust: shift the collective until all rotors fit (possible after step 1).
  Eigen::Vector4d u = u_collective + u_roll_pitch;
  const double high = u.maxCoeff();
  const double low = u.minCoeff();
  double shift = 0.0;
  if (high > u_max_) {
    shift = u_max_ - high;
  } else if (low < u_min_) {
    shift = u_min_ - low;
  }
  u.array() += shift;

  // 3. Yaw: the largest fraction of the request that keeps every rotor in range.
  double yaw_scale = 1.0;
  for (int i = 0; i < kRotorCount; ++i) {
    if (u_yaw[i] > 0.0) {
      yaw_scale = std::min(yaw_scale, std::max(0.0, u_max_ - u[i]) / u_yaw[i]);
    } else if (u_yaw[i] < 0.0) {
      yaw_scale = std::min(yaw_scale, std::max(0.0, u[i] - u_min_) / -u_yaw[i]);
    }
  }
  u += yaw_scale * u_yaw;
  u = u.cwiseMax(u_min_).cwiseMin(u_max_);  // round-off only
  out.yaw_scale = yaw_scale;

  out.rotor_speeds = u.cwiseSqrt();
  const Eigen::Vector4d wrench = allocation_ * u;
  out.thrust = wrench[0];
  out.tau_B = wrench.tail<3>();

  out.thrust_saturated = shift != 0.0;
  const bool roll_pitch_cut = out.roll_pitch_scale < 1.0 - kScaleTolerance;
  out.torque_saturated[0] = roll_pitch_cut && tau_B.x() != 0.0;
  out.torque_saturated[1] = roll_pitch_cut && tau_B.y() != 0.0;
  // k_m = 0: a yaw request cannot be met at all.
  const bool yaw_uncontrollable = allocation_(3, 0) == 0.0 && tau_B.z() != 0.0;
  out.torque_saturated[2] = (yaw_scale < 1.0 - kScaleTolerance && tau_B.z() != 0.0) || yaw_uncontrollable;
  if (yaw_uncontrollable) out.yaw_scale = 0.0;
  return out;
}

}  // namespace fleet::sim
