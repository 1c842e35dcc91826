#pragma once
/// Path-following controller: drives the errors of Eq. (20) to zero with total thrust and body
/// rates, the inputs of an inner-loop angular-rate autopilot. A geometric controller on SO(3)
/// (Lee, Leok, McClamroch 2010) whose attitude loop ends in a rate command.

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "config/parameters/parameter.hpp"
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
  Eigen::Vector3d integral_W = Eigen::Vector3d::Zero();  ///< ki ∫e_p as applied [m/s²]
  bool vertical_limited = false;  ///< F_z raised to the minimum vertical thrust
  bool tilt_limited = false;      ///< horizontal force scaled to the tilt limit
  bool thrust_limited = false;    ///< thrust clamped to [0, thrust_max]
  bool rate_limited = false;      ///< the rate vector was scaled to max_rate
  bool velocity_limited = false;  ///< the velocity reference was scaled to v_max
};

/// The controller's gains and limits: the mission file's `path_following:` section (its keys,
/// defaults and ranges are defined here only).
struct PathFollowingGains {
  double kp = 4.0;            ///< position gain [1/s²], > 0
  double kv = 3.5;            ///< velocity gain [1/s], > 0
  double ki = 2.0;            ///< integral gain on e_p [1/s³], in [0, kp kv) (Routh–Hurwitz)
  double k_R = 8.0;           ///< attitude → rate gain [1/s], > 0
  double yaw_deg = 0.0;       ///< constant heading [deg]
  double max_tilt_deg = 45.0; ///< (0, 90) [deg]
  double max_rate = 6.0;      ///< magnitude of the body-rate command [rad/s], > 0
  double integral_limit = 5.0;  ///< |ki ∫e_p| ≤ this [m/s²], ≥ 0 (anti-windup; a 30 % wrong mass needs ~4)
  double integral_zone = 1.0;   ///< ∫e_p runs only while |e_p| < this [m], ≥ 0 (anti-windup)

  template <class Self, class Visitor>
  static void Parameters(Self& self, Visitor& visit) {
    visit.Number("kp", self.kp, params::kPositive);
    visit.Number("kv", self.kv, params::kPositive);
    visit.Number("k_R", self.k_R, params::kPositive);
    visit.Number("yaw_deg", self.yaw_deg, params::kAnyFinite);
    visit.Number("max_tilt_deg", self.max_tilt_deg, params::kAcuteAngleDeg);
    visit.Number("max_rate", self.max_rate, params::kPositive);
    visit.Number("ki", self.ki, params::kNonNegative);
    visit.Number("integral_limit", self.integral_limit, params::kNonNegative);
    visit.Number("integral_zone", self.integral_zone, params::kNonNegative);
  }
  /// Routh–Hurwitz of s³ + kv s² + kp s + ki: the loop with integral action is stable iff ki < kp kv.
  std::optional<params::Violation> Relations() const {
    if (ki < kp * kv) return std::nullopt;
    return params::Violation{"ki", " = " + params::FormatNumber(ki) + " (must be < kp kv = " +
                                       params::FormatNumber(kp * kv) + ")"};
  }
};

/// Gains, limits and the vehicle's belief of its own airframe. The believed airframe defaults to
/// a 1.5 kg quadrotor for the unit tests; a vehicle always flies with the mission's
/// (`vehicle_model:`, `limits.v_max`; config/loader/vehicle_params.cpp).
struct PathFollowingParams : PathFollowingGains {
  double mass = 1.5;          ///< believed m [kg], > 0
  double v_max = 10.0;        ///< magnitude of the velocity reference [m/s], > 0 (limits.v_max)
  /// Believed body-frame linear drag c, F_drag = −c ⊙ v_B [N s/m], ≥ 0: fed forward.
  Eigen::Vector3d linear_drag{0.10, 0.10, 0.15};
  /// Believed largest total thrust [N]: 4 k_f ω_max² of the default airframe.
  double thrust_max = 4.0 * 8.5e-6 * 1100.0 * 1100.0;
  /// Smallest vertical force, as a fraction of m g, (0, 1]: the thrust vector never points
  /// below the horizon and the tilt limit stays meaningful when a large descent is commanded.
  double min_vertical_fraction = 0.3;
};

/// Geometric path-following controller with integral action. Per tick, with e_z = (0, 0, 1):
///   e_p = p_c − p,  e_v = v_c − v                                           (Eq. 20)
///   v_ref = v_c + (kp/kv) e_p, scaled to |v_ref| ≤ v_max;
///   I = ki ∫e_p,  s = (g + I_z)/g clamped to [0.5, 2] (the mass the hover integral finds,
///   relative to the believed one),
///   F = m s (a_c + kv (v_ref − v) + g e_z) + m (I_x, I_y, 0) + R (c ⊙ Rᵀ v_c)
///       (unlimited and s = 1: m (a_c + kp e_p + kv e_v + g e_z) plus the drag the vehicle
///       believes it meets at the target's velocity; at hover F_z = m (g + I_z)),
///       F_z ≥ min_vertical_fraction m g, and the horizontal part scaled so that the tilt of F
///       is at most max_tilt (F_z kept);
///   b3_c = F/|F|, heading b1_d = (cos ψ, sin ψ, 0), b2_c = b3_c × b1_d / |·|, b1_c = b2_c × b3_c,
///   R_c = [b1_c b2_c b3_c];
///   thrust = F · (R e_z) clamped to [0, thrust_max];
///   e_R = vee(R_cᵀR − RᵀR_c)/2,  w_c = −k_R e_R + Rᵀ w_d (w_d = target.w_W, the rate of the
///   desired thrust direction: without it the attitude lags a turning thrust by |w_d|/k_R),
///   scaled to |w_c| ≤ max_rate (the axis of the rotation is kept; per-axis clamps would turn it).
/// With Ṙ = R [w]×, R = R_c exp([δ]×) gives e_R ≈ δ and δ̇ ≈ w, so w_c = −k_R e_R makes δ decay
/// at the rate k_R. The integral removes the steady along-track error that drag, motor lag and
/// a wrong belief of mass or drag leave (s³ + kv s² + kp s + ki); it runs only while |e_p| <
/// integral_zone and no limit is active, and ki ∫e_p is clamped to integral_limit. Reading I_z
/// as a mass error is exact for a wrong mass and a wrong thrust belief; a steady vertical push
/// (a vertical disturbance or drag error) is read as mass too, and then scales the horizontal
/// feed-forward by s as well — the integral still removes the steady error, the transients of
/// horizontal manoeuvres are then off by (s − 1).
/// Compute is const (with the integral as it stands); Integrate advances it after the tick.
/// Does not allocate; never throws after construction.
class PathFollowingController {
 public:
  /// Throws std::invalid_argument naming the parameter if a value is out of range.
  explicit PathFollowingController(const PathFollowingParams& params = {});

  PathFollowingOutput Compute(const VehicleState& state, const TargetCommand& target) const;

  /// Advances ∫e_p over the tick of length dt [s] whose output was `out`. Anti-windup: nothing
  /// while a limit was active, |e_p| ≥ integral_zone, the output was not kOk, or dt ≤ 0.
  void Integrate(const PathFollowingOutput& out, double dt);
  void ResetIntegral() { integral_W_.setZero(); }
  /// ki ∫e_p [m/s²].
  const Eigen::Vector3d& integral_W() const { return integral_W_; }

  /// The safe output: hover thrust (m g, with the mass the hover integral found), zero rates.
  ThrustRateCommand HoverCommand() const;

  const PathFollowingParams& params() const { return params_; }

 private:
  PathFollowingParams params_;
  double tan_max_tilt_ = 1.0;
  Eigen::Vector3d b1_d_W_ = Eigen::Vector3d::UnitX();
  Eigen::Vector3d integral_W_ = Eigen::Vector3d::Zero();  // ki ∫e_p [m/s²]
};

}  // namespace fleet::vehicle
