#pragma once
/// A planned trajectory: PH quintic spatial paths with quadratic Bézier timing laws.
///
/// Segment (DESIGN.md, Eqs. 2–5): p(ζ) = Σ_k P_k b⁵_k(ζ), ζ ∈ [0, 1];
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

/// Segments flown one after the other; the trajectory's time runs from 0 to duration().
class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(std::vector<Segment> segments);

  /// Sum of the segment durations [s].
  double duration() const { return duration_; }
  bool empty() const { return segments_.empty(); }
  const std::vector<Segment>& segments() const { return segments_; }

  /// Desired state at t_d, clamped to [0, duration()]. Precondition: !empty().
  TrajectoryPoint Evaluate(double t_d) const;

  /// Why the trajectory is unusable (a bad segment, or a position jump of more than
  /// kJoinTolerance at a join), or nullopt.
  std::optional<std::string> Check() const;
  static constexpr double kJoinTolerance = 1e-6;  // [m]

 private:
  std::vector<Segment> segments_;
  std::vector<double> start_times_;  // start time of each segment [s]
  double duration_ = 0.0;
};

}  // namespace fleet::planner
