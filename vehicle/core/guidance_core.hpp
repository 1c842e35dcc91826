#pragma once
/// The whole per-tick guidance of one vehicle, without DDS: hold at the spawn point before the
/// mission starts, the virtual target (Eq. 14), the path-following controller (Eq. 20), the
/// coordination law (Eq. 24), braking and holding after the plan's end, arrival. fleet_vehicle
/// wires DDS to it; the unit tests and the test fleets drive this same class.

#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "planner/trajectory/trajectory.hpp"
#include "vehicle/core/coordination_law.hpp"
#include "vehicle/core/path_following_controller.hpp"
#include "vehicle/core/virtual_target.hpp"

namespace fleet::vehicle {

/// What the guidance is doing (VehicleMode at the DDS edge).
enum class GuidanceMode {
  kWaiting,    ///< before the mission starts, or no trajectory: hold the hold point
  kFollowing,  ///< on the trajectory
  kBraking,    ///< past the plan's end, stopping along the final velocity
  kHolding,    ///< stopped at the stop point
  kFailsafe,   ///< no usable measurement or an invalid input: hover thrust, level rates
};

struct GuidanceParams {
  VirtualTargetParams target;
  PathFollowingParams path_following;
  CoordinationParams coordination;
  double dt_ctrl = 0.01;  ///< control period [s], > 0
  /// This vehicle sets off this long after the mission start [s], ≥ 0: until then it holds
  /// and its γ stays 0 (Eq. 25), as before the start.
  double start_delay = 0.0;
};

/// One tick's inputs.
struct GuidanceInput {
  double t = 0.0;              ///< simulation time of this tick [s]
  double mission_start = 0.0;  ///< simulation time at which γ = 0 [s] (plus params' start_delay)
  /// The measured state, or nullptr when there is none this tick.
  const VehicleState* state = nullptr;
  /// How old the measurement is [s], ≥ 0 (sensor delay): it is predicted forward by this much.
  double state_age = 0.0;
  /// γ_j of the neighbours usable at this tick (CoordinationReceiver::Usable) [s].
  GammaSpan neighbours;
  double gamma_dot_d = 1.0;   ///< γ̇_d [-], the shared desired pace
  double gamma_ddot_d = 0.0;  ///< γ̈_d [1/s]
  double gamma_ddot_bound = 0.0;  ///< a stop's |γ̈| while one is in force (CoordinationInput)
};

struct GuidanceOutput {
  ThrustRateCommand command;
  GuidanceMode mode = GuidanceMode::kWaiting;
  /// γ_k, γ̇_k of this tick and the γ̈_k applied over it: the vehicle's own coordination state
  /// of tick k, and what the command was computed with.
  VirtualTime time;
  TargetCommand target;   ///< p_c, v_c and a_c with this tick's γ̈ (Eq. 14)
  Eigen::Vector3d e_p_W = Eigen::Vector3d::Zero();  ///< p_c − p on the predicted state [m]
  double path_error = 0.0;           ///< |e_p| [m]; 0 without a measurement
  bool started = false;              ///< the mission has started (t ≥ mission_start)
  bool missing_trajectory = false;   ///< started, but no valid trajectory: holding
  bool missing_state = false;        ///< no measured state this tick: failsafe hover
  bool arrived = false;              ///< the target has reached the plan's end (latched)
  bool arrived_now = false;          ///< ... at this tick
  CoordinationOutput coordination;   ///< the law's diagnostics (default when not started)
  PathFollowingOutput control;       ///< the controller's diagnostics
};

/// Whether a vehicle that sets off start_delay [s] after the mission start has set off at tick
/// time t [s] (to the rounding of t = k dt_ctrl). The one rule: the guidance core starts by it,
/// and a neighbour's link expects γ from that vehicle by it.
bool HasSetOff(double t, double mission_start, double start_delay);

/// Per tick k (Step):
///   before the start γ = 0, γ̇ = 1 (Eq. 25) and the target holds the hold point;
///   the measurement is predicted over its age: p += v age + a_c age²/2, v += a_c age (a_c of
///   the last tick), q ⊗= Exp(w_B age);
///   target at (γ_k, γ̇_k) → e_p; the law (Eq. 24) gives γ̈_k from e_p, v_c and the neighbours;
///   a_c += p_d'(γ_k) γ̈_k, so the feed-forward uses this tick's γ̈ (Eq. 14);
///   the attitude feed-forward w_d = b̂_{k−1} × b̂_k / dt_ctrl, b̂ the direction of a_c + g e_z
///   without the γ̈ term (γ̈ carries the measurement noise through ᾱ; p_d'' γ̇² is smooth), none
///   across a jump of more than kMaxFeedForwardTurn (a mode change);
///   the controller computes the command, then its integral advances by dt_ctrl;
///   (γ, γ̇) of tick k + 1 is the law's state after dt_ctrl.
/// Without coordination (params.coordination.enabled false) the law still tracks γ̇_d.
/// Step never throws and does not allocate.
class GuidanceCore {
 public:
  /// Throws std::invalid_argument naming the parameter out of range (from the cores).
  explicit GuidanceCore(const GuidanceParams& params = {});

  /// The point held before the mission starts (the spawn point) [m]. False if not finite.
  bool SetHoldPoint(const Eigen::Vector3d& p_W) { return target_.SetHoldPoint(p_W); }
  /// Replaces the trajectory; returns why it is unusable (and keeps the old one), else nullopt.
  /// Allocates: not for the control tick's hot path.
  std::optional<std::string> SetTrajectory(planner::Trajectory trajectory);
  bool has_trajectory() const { return target_.has_trajectory(); }
  const VirtualTarget& target() const { return target_; }

  GuidanceOutput Step(const GuidanceInput& input);

  /// Whether tick time t [s] is at or after this vehicle's start, mission_start + start_delay
  /// (the rule Step uses; the edge asks it too, to know whether to exchange γ).
  bool Started(double t, double mission_start) const;

  /// (γ, γ̇) the next tick starts from.
  const VirtualTime& virtual_time() const { return time_; }
  /// Sets it (tests; a later resynchronisation). Non-finite values are refused (false).
  bool SetVirtualTime(const VirtualTime& time);

  const GuidanceParams& params() const { return params_; }
  const PathFollowingController& controller() const { return controller_; }

 private:
  GuidanceParams params_;
  VirtualTarget target_;
  PathFollowingController controller_;
  CoordinationLaw law_;
  VirtualTime time_ = CoordinationLaw::InitialTime();
  Eigen::Vector3d last_a_c_W_ = Eigen::Vector3d::Zero();  // for the prediction over the age
  std::optional<Eigen::Vector3d> last_thrust_dir_W_;      // b̂ of the last tick
  bool arrived_ = false;
};

}  // namespace fleet::vehicle
