#pragma once
/// The virtual target: a reference vehicle running along the planned trajectory at the pace set
/// by the virtual time γ ("Following a virtual target", Eqs. 13–15).

#include <optional>
#include <string>

#include <Eigen/Core>

#include "planner/core/trajectory.hpp"
#include "planner/mission/mission.hpp"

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
  TargetMode mode = TargetMode::kHover;
  TargetStatus status = TargetStatus::kOk;
};

struct VirtualTargetParams {
  /// Deceleration of the target after the end of the trajectory [m/s² of planning time], > 0.
  double a_brake = mission::Limits{}.a_d_max;

  /// a_brake = limits.a_d_max: the planner already keeps the vehicle within it.
  static VirtualTargetParams FromLimits(const mission::Limits& limits);
};

/// Evaluates the virtual target for a virtual time state.
///
/// Following (0 ≤ γ < T, T the trajectory duration), with primes the derivatives of p_d with
/// respect to planning time t_d (Eq. 14, chain rule of Eq. 15):
///   p_c = p_d(γ),  v_c = p_d'(γ) γ̇,  a_c = p_d''(γ) γ̇² + p_d'(γ) γ̈.
/// After the end (γ ≥ T) the trajectory is extended by a braking arc q(s), s = γ − T the virtual
/// time since the end: from p_f = p_d(T) along v̂_f = v_f/|v_f| (v_f = p_d'(T)) with
/// q'' = −a_brake v̂_f until it stops at p_f + |v_f|²/(2 a_brake) v̂_f after |v_f|/a_brake, then
/// it holds there. The same chain rule applies, so p_c and v_c are continuous at γ = T (for a
/// continuous γ̇); a_c jumps there. With γ̇ = 1 the target decelerates at exactly a_brake.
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
  double brake_time() const { return brake_time_; }  ///< |v_f|/a_brake [s of virtual time]
  const VirtualTargetParams& params() const { return params_; }

 private:
  VirtualTargetParams params_;
  planner::Trajectory trajectory_;
  bool has_trajectory_ = false;
  std::optional<Eigen::Vector3d> hold_point_W_;
  // The end of the trajectory and its braking arc, computed once in SetTrajectory.
  Eigen::Vector3d p_final_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_final_dir_W_ = Eigen::Vector3d::Zero();  // v̂_f (zero if |v_f| ≈ 0)
  double final_speed_ = 0.0;                                 // |v_f| [m/s]
  Eigen::Vector3d stop_point_W_ = Eigen::Vector3d::Zero();
  double brake_time_ = 0.0;
  Eigen::Vector3d last_p_W_ = Eigen::Vector3d::Zero();       // last valid p_c
  TargetMode last_mode_ = TargetMode::kHover;
};

}  // namespace fleet::vehicle
