#pragma once
/// The virtual target: a reference vehicle running along the planned trajectory at the pace set
/// by the virtual time γ ("Following a virtual target", Eqs. 13–15).

#include <optional>
#include <string>

#include <Eigen/Core>

#include "planner/trajectory/limits.hpp"
#include "planner/trajectory/trajectory.hpp"

namespace fleet::vehicle {

/// Virtual time state (Eq. 13): γ maps clock time to planning time t_d.
struct VirtualTime {
  double gamma = 0.0;       ///< γ [s of planning time], ≥ 0
  double gamma_dot = 1.0;   ///< γ̇ [-]; 1: the planned pace
  double gamma_ddot = 0.0;  ///< γ̈ [1/s]
};

/// What the virtual target is doing.
enum class TargetMode {
  kHover,      ///< no trajectory yet or mission not started: hold the hold point
  kFollowing,  ///< 0 ≤ γ < duration: on the planned trajectory (Eq. 14)
  kBraking,    ///< past the end: decelerating along the final velocity direction
  kHolding,    ///< past the end and stopped: holding the stop point
};

enum class TargetStatus {
  kOk,
  kNotFinite,   ///< γ, γ̇ or γ̈ not finite: the target stops where it last was (v = a = 0)
  kNoHoldPoint, ///< hover requested before SetHoldPoint: the command (origin, at rest) is unusable
};

/// The commands to be tracked by the vehicle (Eq. 14): position, velocity and acceleration of
/// the virtual target, world frame, derivatives with respect to clock time t.
struct TargetCommand {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< p_c [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  ///< v_c [m/s]
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();  ///< a_c [m/s²]
  /// ∂p_c/∂γ [m/s]: the path's derivative in virtual time, so that a γ̈ found after the
  /// evaluation enters as a_c += tangent γ̈ (Eq. 14) without evaluating again.
  Eigen::Vector3d tangent_W = Eigen::Vector3d::Zero();
  /// Angular velocity of the target's thrust direction [rad/s], world frame: the attitude
  /// loop's feed-forward (0: none). Not the virtual target's: the guidance core fills it.
  Eigen::Vector3d w_W = Eigen::Vector3d::Zero();
  TargetMode mode = TargetMode::kHover;
  TargetStatus status = TargetStatus::kOk;
};

struct VirtualTargetParams {
  /// The stop after the plan's end is not time-critical: half the planning acceleration (plus
  /// what the plan ends with, see VirtualTarget) keeps its jerk low, so the vehicle stays on its
  /// target through its lags.
  static constexpr double kBrakeFraction = 0.5;

  /// Peak deceleration of the target after the end of the trajectory [m/s² of planning time], > 0.
  double a_brake = kBrakeFraction * planner::Limits{}.a_d_max;

  /// a_brake = kBrakeFraction · limits.a_d_max.
  static VirtualTargetParams FromLimits(const planner::Limits& limits);
};

/// Evaluates the virtual target for a virtual time state.
///
/// Following (0 ≤ γ < T, T the trajectory duration), with primes the derivatives of p_d with
/// respect to planning time t_d (Eq. 14, chain rule of Eq. 15):
///   p_c = p_d(γ),  v_c = p_d'(γ) γ̇,  a_c = p_d''(γ) γ̇² + p_d'(γ) γ̈.
/// After the end (γ ≥ T) the trajectory is extended by a braking arc q(s), s = γ − T the virtual
/// time since the end, that starts with the plan's final state (p_f, v_f, a_f = p_d(T), p_d'(T),
/// p_d''(T)) and stops with zero acceleration after t_b = 1.5 |v_f| / a_brake (at most
/// |v_f| / |a_f| when the plan ends speeding up along v_f, so the speed overshoots |v_f| by
/// 5.4 % at most): with σ = s/t_b and
/// the cubic Hermite basis H00 = 2σ³ − 3σ² + 1, H10 = σ³ − 2σ² + σ,
///   q'(s) = v_f H00(σ) + a_f t_b H10(σ),   q''(s) = v_f H00'(σ)/t_b + a_f H10'(σ),
/// so q'' = a_f at the start (a plan that ends in a turn does not drop its lateral acceleration
/// in one tick) and 0 at the stop; |q''| ≤ a_brake + |a_f|. It stops at
/// p_f + t_b v_f/2 + t_b² a_f/12, then holds there. The same chain rule applies, so p_c, v_c and
/// a_c are continuous at γ = T (for continuous γ̇, γ̈).
/// Before the mission starts, or without a trajectory, the target holds the hold point.
class VirtualTarget {
 public:
  /// Throws std::invalid_argument if a_brake is not finite and > 0.
  explicit VirtualTarget(const VirtualTargetParams& params = {});

  /// The point held before the mission starts, usually where the vehicle is at start-up [m].
  /// Returns false (and keeps the previous point) if p_W is not finite.
  bool SetHoldPoint(const Eigen::Vector3d& p_W);

  /// Replaces the trajectory. Returns why it is unusable (Trajectory::Check) and keeps the
  /// previous one in that case, else nullopt. Allocates; not for the control tick.
  std::optional<std::string> SetTrajectory(planner::Trajectory trajectory);
  void ClearTrajectory();

  /// The command at virtual time `time` (Eq. 14). `mission_started` false → kHover.
  /// Never throws; remembers the last valid position for the kNotFinite fallback.
  /// Precondition for following: γ ≥ 0 (a negative γ is evaluated at t_d = 0).
  TargetCommand Evaluate(const VirtualTime& time, bool mission_started);

  bool has_trajectory() const { return has_trajectory_; }
  const planner::Trajectory& trajectory() const { return trajectory_; }
  double duration() const { return trajectory_.duration(); }   ///< T [s]
  const std::optional<Eigen::Vector3d>& hold_point_W() const { return hold_point_W_; }
  const Eigen::Vector3d& stop_point_W() const { return stop_point_W_; }  ///< end of braking [m]
  double brake_time() const { return brake_time_; }  ///< t_b [s of virtual time]
  const VirtualTargetParams& params() const { return params_; }

 private:
  VirtualTargetParams params_;
  planner::Trajectory trajectory_;
  bool has_trajectory_ = false;
  std::optional<Eigen::Vector3d> hold_point_W_;
  // The end of the trajectory and its braking arc, computed once in SetTrajectory.
  Eigen::Vector3d p_final_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_final_W_ = Eigen::Vector3d::Zero();  // v_f (zero if |v_f| ≈ 0)
  Eigen::Vector3d a_final_W_ = Eigen::Vector3d::Zero();  // a_f
  Eigen::Vector3d stop_point_W_ = Eigen::Vector3d::Zero();
  double brake_time_ = 0.0;
  Eigen::Vector3d last_p_W_ = Eigen::Vector3d::Zero();       // last valid p_c
  TargetMode last_mode_ = TargetMode::kHover;
};

}  // namespace fleet::vehicle
