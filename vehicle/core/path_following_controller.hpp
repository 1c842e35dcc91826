#pragma once
/// Path-following controller: drives the errors of Eq. (20) to zero with total thrust and body
/// rates, the inputs of an inner-loop angular-rate autopilot. A geometric controller on SO(3)
/// (Lee, Leok, McClamroch 2010) whose attitude loop ends in a rate command.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "planner/mission/mission.hpp"
#include "vehicle/core/virtual_target.hpp"

namespace fleet::vehicle {

inline constexpr double kGravity = 9.81;  ///< [m/s²], along −z of the world frame (z up)

/// Measured state of the vehicle. B is the body frame (z along the thrust), W the world frame.
struct VehicleState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();              ///< position [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();              ///< velocity [m/s]
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();   ///< attitude (need not be unit)
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();              ///< body rates [rad/s] (unused)
};

/// Command for the inner-loop rate autopilot.
struct ThrustRateCommand {
  double thrust = 0.0;                            ///< total thrust along body z [N], ≥ 0
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();  ///< body-rate command [rad/s]
};

enum class ControllerStatus {
  kOk,
  kNotFinite,  ///< a non-finite (or zero-quaternion) input: the output is hover thrust, zero rates
};

struct PathFollowingOutput {
  ThrustRateCommand command;
  ControllerStatus status = ControllerStatus::kOk;
  Eigen::Vector3d e_p_W = Eigen::Vector3d::Zero();  ///< e_p = p_c − p [m]     (Eq. 20)
  Eigen::Vector3d e_v_W = Eigen::Vector3d::Zero();  ///< e_v = v_c − v [m/s]   (Eq. 20)
  Eigen::Vector3d F_W = Eigen::Vector3d::Zero();    ///< desired force after the limits [N]
  Eigen::Vector3d e_R = Eigen::Vector3d::Zero();    ///< attitude error vee(R_cᵀR − RᵀR_c)/2 [-]
  bool vertical_limited = false;  ///< F_z raised to the minimum vertical thrust
  bool tilt_limited = false;      ///< horizontal force scaled to the tilt limit
  bool thrust_limited = false;    ///< thrust clamped to [0, thrust_max]
  bool rate_limited = false;      ///< at least one rate axis saturated
};

struct PathFollowingParams {
  double mass = mission::AirframeSpec{}.mass;          ///< m [kg], > 0
  double kp = mission::PathFollowingSpec{}.kp;         ///< position gain [1/s²], > 0
  double kv = mission::PathFollowingSpec{}.kv;         ///< velocity gain [1/s], > 0
  double k_R = mission::PathFollowingSpec{}.k_R;       ///< attitude → rate gain [1/s], > 0
  double yaw_deg = mission::PathFollowingSpec{}.yaw_deg;            ///< constant heading [deg]
  double max_tilt_deg = mission::PathFollowingSpec{}.max_tilt_deg;  ///< (0, 90) [deg]
  double max_rate = mission::PathFollowingSpec{}.max_rate;          ///< per axis [rad/s], > 0
  /// Largest total thrust [N]: 4 k_f ω_max² of the default airframe.
  double thrust_max = 4.0 * mission::AirframeSpec{}.thrust_coefficient *
                      mission::AirframeSpec{}.rotor_speed_max *
                      mission::AirframeSpec{}.rotor_speed_max;
  /// Smallest vertical force, as a fraction of m g, (0, 1]: the thrust vector never points
  /// below the horizon and the tilt limit stays meaningful when a large descent is commanded.
  double min_vertical_fraction = 0.3;

  /// Gains and limits from the mission file; mass and thrust_max (4 rotors at ω_max) from the
  /// airframe.
  static PathFollowingParams FromSpecs(const mission::PathFollowingSpec& spec,
                                       const mission::AirframeSpec& airframe);
};

/// Geometric path-following controller. Per tick, with e_z = (0, 0, 1):
///   e_p = p_c − p,  e_v = v_c − v                                           (Eq. 20)
///   F = m (a_c + kp e_p + kv e_v + g e_z), F_z ≥ min_vertical_fraction m g, and the
///       horizontal part scaled so that the tilt of F is at most max_tilt (F_z kept);
///   b3_c = F/|F|, heading b1_d = (cos ψ, sin ψ, 0), b2_c = b3_c × b1_d / |·|, b1_c = b2_c × b3_c,
///   R_c = [b1_c b2_c b3_c];
///   thrust = F · (R e_z) clamped to [0, thrust_max];
///   e_R = vee(R_cᵀR − RᵀR_c)/2,  w_c = −k_R e_R, each axis clamped to ±max_rate.
/// With Ṙ = R [w]×, R = R_c exp([δ]×) gives e_R ≈ δ and δ̇ ≈ w, so w_c = −k_R e_R makes δ decay
/// at the rate k_R. No feed-forward of the desired rate (it would need the jerk).
/// Stateless; does not allocate; never throws after construction.
class PathFollowingController {
 public:
  /// Throws std::invalid_argument naming the parameter if a value is out of range.
  explicit PathFollowingController(const PathFollowingParams& params = {});

  PathFollowingOutput Compute(const VehicleState& state, const TargetCommand& target) const;

  /// The safe output: hover thrust m g, zero rates.
  ThrustRateCommand HoverCommand() const;

  const PathFollowingParams& params() const { return params_; }

 private:
  PathFollowingParams params_;
  double tan_max_tilt_ = 1.0;
  Eigen::Vector3d b1_d_W_ = Eigen::Vector3d::UnitX();
};

}  // namespace fleet::vehicle
