#pragma once
/// The simulated autopilot's own failsafe position hold. A real flight controller holds
/// position by itself when its offboard (companion-computer) commands stop or go stale,
/// independently of the companion's guidance; so does the simulated one, here, on the simulated
/// airframe's own parameters (it knows the airframe it flies; the vehicle's guidance only
/// believes one). The World flies it for a live vehicle whose newest command is older than the
/// overrun budget, and for a late vehicle until it joins (world.hpp). Plain C++ with Eigen.

#include <Eigen/Core>

#include "simulator/core/rigid_body.hpp"
#include "simulator/core/sim_specs.hpp"
#include "simulator/core/thrust_rate_command.hpp"

namespace fleet::sim {

/// Gains and limits of the hold. The position loop is a damped second-order system,
/// s² + kv s + kp: ω_n = √kp = 2 rad/s and ζ = kv / (2 √kp) ≈ 0.88 by default — slow enough to
/// stay well inside the attitude loop (k_R = 8 /s) and the rate autopilot, damped enough not to
/// overshoot the hold point by more than a few centimetres from a stop of ~1 m/s.
struct PositionHoldGains {
  double kp = 4.0;              ///< position gain [1/s²], > 0
  double kv = 3.5;              ///< velocity gain [1/s], > 0
  double k_R = 8.0;             ///< attitude error → body-rate gain [1/s], > 0
  double max_speed = 3.0;       ///< fastest approach to the hold point [m/s], > 0
  double max_tilt_deg = 35.0;   ///< largest tilt of the desired thrust vector, (0, 90) [deg]
  double max_rate = 6.0;        ///< |w_B| of the command [rad/s], > 0
  /// Smallest vertical force as a fraction of m g, (0, 1]: the thrust never points below the
  /// horizon, and the tilt limit stays meaningful when the hold point is far below.
  double min_vertical_fraction = 0.3;
};

/// What one Compute produced, with the limits that acted (for tests and logs).
struct PositionHoldOutput {
  ThrustRateCommand command;                      ///< for the rate autopilot
  Eigen::Vector3d F_W = Eigen::Vector3d::Zero();  ///< desired thrust vector after the limits [N]
  bool speed_limited = false;     ///< the velocity reference was shortened to max_speed
  bool vertical_limited = false;  ///< F_z raised to min_vertical_fraction m g
  bool tilt_limited = false;      ///< the horizontal part of F shortened to the tilt limit
  bool thrust_limited = false;    ///< thrust clamped to [0, thrust_max]
  bool rate_limited = false;      ///< the rate vector shortened to max_rate
  bool not_finite = false;        ///< a non-finite input: hover thrust, zero rates
};

/// A cascaded position hold, from the true state x (p, v, R = R_WB, w) and the hold point p_h:
///
///   1. position → velocity reference:  v_ref = (kp / kv)(p_h − p), shortened to |v_ref| ≤ max_speed
///      (inside the limit the next line is the PD  kp (p_h − p) − kv v);
///   2. velocity → acceleration:        a = kv (v_ref − v);
///   3. desired thrust vector, with gravity and drag fed forward on the airframe's own mass m and
///      body drag c (the air takes −R (c ⊙ Rᵀ v); the thrust gives it back, so the loop above is
///      the whole dynamics):
///                                      F = m (a + g e_z) + R (c ⊙ Rᵀ v);
///      F_z ≥ min_vertical_fraction m g, then |F_xy| ≤ F_z tan(max_tilt) (F_z kept: altitude
///      comes first when the tilt saturates);
///   4. desired attitude: b3_c = F / |F|, at the hold heading ψ_h (b1_d = (cos ψ_h, sin ψ_h, 0):
///      the World holds the heading the vehicle had when the hold began, so the failsafe does not
///      turn it), b2_c = b3_c × b1_d / |·|, b1_c = b2_c × b3_c;
///   5. thrust = F · R e_z, clamped to [0, 4 k_f ω_max²]: the part of F the body can give now;
///      rates  w_c = −k_R e_R with e_R = ½ vee(R_cᵀ R − Rᵀ R_c), shortened to max_rate (the axis kept).
///
/// No integral: a steady push f leaves a steady offset f / (m kp) (0.17 m per newton on the
/// default 1.5 kg airframe), which is what a failsafe hold may leave. Compute is const, does not
/// allocate and never throws after construction.
class PositionHold {
 public:
  /// Throws std::invalid_argument naming the value if the airframe (ValidateAirframe) or a gain
  /// is out of range, or the airframe cannot lift its own weight.
  PositionHold(const AirframeSpec& airframe, const PositionHoldGains& gains = {});

  /// The command that holds p_hold_W [m] at heading yaw_hold [rad] (CCW from +x), from the true state x.
  PositionHoldOutput Compute(const RigidBodyState& x, const Eigen::Vector3d& p_hold_W, double yaw_hold) const;

  /// The heading of the attitude q_WB [rad]: the direction of the horizontal part of its body x
  /// axis (0 when that axis points straight up or down).
  static double Heading(const Eigen::Quaterniond& q_WB);

  /// m g [N].
  double HoverThrust() const { return mass_ * kGravity; }
  double thrust_max() const { return thrust_max_; }
  const PositionHoldGains& gains() const { return gains_; }

 private:
  PositionHoldGains gains_;
  double mass_;
  Eigen::Vector3d linear_drag_;
  double thrust_max_;
  double tan_max_tilt_;
};

}  // namespace fleet::sim
