#pragma once
/// A planned trajectory: PH quintic spatial paths with quadratic Bézier timing laws.
///
/// Segment (Eqs. 2–5; docs/equations.md): p(ζ) = Σ_k P_k b⁵_k(ζ), ζ ∈ [0, 1];
/// timing law θ(τ) = dζ/dt_d = Σ_k θ_k b²_k(τ) [1/s] with τ = t_d / T (T the segment duration),
/// so ζ(τ) = T ∫₀^τ θ(s) ds and ζ(1) = T (θ₀ + θ₁ + θ₂) / 3 must equal 1.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace fleet::planner {

struct Segment {
  double duration = 0.0;                    ///< T [s], > 0
  std::array<Eigen::Vector3d, 6> spatial;   ///< control points P_0..P_5, world frame [m]
  std::array<double, 3> timing{};           ///< θ_0..θ_2 [1/s], ≥ 0
};

/// Desired state at planning time t_d (derivatives with respect to t_d).
struct TrajectoryPoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();   ///< p_d(t_d) [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();   ///< dp_d/dt_d [m/s]
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();   ///< d²p_d/dt_d² [m/s²]
  double zeta = 0.0;                               ///< path parameter in the segment
  std::size_t segment = 0;                         ///< index of the segment evaluated
};

/// Evaluates one segment at local time t ∈ [0, T] (clamped).
TrajectoryPoint EvaluateSegment(const Segment& segment, double t);

/// Why a segment is unusable, or nullopt: finite values, T > 0, θ_k ≥ 0, ζ(1) = 1 within
/// kZetaEndTolerance.
std::optional<std::string> CheckSegment(const Segment& segment);
inline constexpr double kZetaEndTolerance = 1e-6;

/// An additive detour (Eq. 31, trajectory replanning): over [start, start + duration] of
/// trajectory time the desired position is p_d(t_d) + Δ(s), s = (t_d − start) / duration, with
/// Δ(s) = Σ_k D_k b^n_k(s). The first three and the last three control points are zero, so
/// position, velocity and acceleration are unchanged at both joins (C²); the base segments are
/// untouched, so a detour is exactly a sum of Bézier curves.
struct Detour {
  double start = 0.0;       ///< [s], trajectory time
  double duration = 0.0;    ///< [s], > 0
  Eigen::Matrix3Xd offset;  ///< 3 × (n + 1) control points of Δ [m], n ≥ 5
  /// A leg away from the lane on purpose (a point of interest, a task given in flight), not an
  /// avoidance detour: the road sweep's footprint overlap excuses its window.
  bool leg = false;
};

/// At most this many control points in a detour (the IDL's bound).
inline constexpr int kMaxDetourPoints = 32;

/// Δ, dΔ/dt_d and d²Δ/dt_d² of one detour at trajectory time t_d (zero outside it).
/// Adds Δ, dΔ/dt_d and d²Δ/dt_d² of one detour at trajectory time t_d (nothing outside it) to
/// p, v and a. Does not allocate.
void AddDetour(const Detour& detour, double t_d, Eigen::Vector3d& p, Eigen::Vector3d& v, Eigen::Vector3d& a);

/// Segments flown one after the other; the trajectory's time runs from 0 to duration(), with
/// the detours (in order, not overlapping) added on top.
class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(std::vector<Segment> segments, std::vector<Detour> detours = {});

  /// Sum of the segment durations [s].
  double duration() const { return duration_; }
  bool empty() const { return segments_.empty(); }
  const std::vector<Segment>& segments() const { return segments_; }
  const std::vector<Detour>& detours() const { return detours_; }
  /// This trajectory with one more detour (kept in start order; not checked: see Check).
  Trajectory WithDetour(Detour detour) const;

  /// Desired state at t_d, clamped to [0, duration()]. Precondition: !empty().
  TrajectoryPoint Evaluate(double t_d) const;

  /// How smooth the joins between segments must be for Check.
  enum class Continuity { kC0, kC1, kC2 };

  /// Why the trajectory is unusable, or nullopt: a bad segment; at a join between segments a
  /// position jump of more than kJoinTolerance, from kC1 on a velocity jump of more than
  /// kVelocityJoinTolerance, with kC2 an acceleration jump of more than
  /// kAccelerationJoinTolerance; a detour that is not finite, has fewer than 6 control points,
  /// is not inside [0, duration], overlaps the next, or whose first or last three control points
  /// are not zero (its joins are C² by construction, always checked). Received plans are checked
  /// at kC0 (the plan check reports velocity jumps with its own figures); a replan at kC2.
  std::optional<std::string> Check(Continuity joins = Continuity::kC0) const;
  static constexpr double kJoinTolerance = 1e-6;              // [m]
  static constexpr double kVelocityJoinTolerance = 1e-3;      // [m/s]
  static constexpr double kAccelerationJoinTolerance = 1e-2;  // [m/s²]
  static constexpr double kDetourEndTolerance = 1e-9;         // [m], |D_k| at the joins

 private:
  std::vector<Segment> segments_;
  std::vector<Detour> detours_;
  std::vector<double> start_times_;  // start time of each segment [s]
  double duration_ = 0.0;
};

}  // namespace fleet::planner
