#include "vehicle/core/collision_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "planner/trajectory/min_distance.hpp"
#include "planner/trajectory/trajectory_curves.hpp"

namespace fleet::vehicle {

CollisionPrediction DetectCollision(const planner::Trajectory& desired, double gamma_now,
                                    double t_now, const ObstaclePrediction& obstacle,
                                    const CollisionParams& params) {
  const TrajectoryCurves curves(desired);
  return DetectCollision(curves, desired, gamma_now, t_now, obstacle, params);
}

CollisionPrediction DetectCollision(const TrajectoryCurves& curves, const planner::Trajectory& desired,
                                    double gamma_now, double t_now, const ObstaclePrediction& obstacle,
                                    const CollisionParams& params) {
  CollisionPrediction out;
  out.is_static = obstacle.is_static;
  if (desired.empty() || !std::isfinite(gamma_now) || !std::isfinite(t_now) ||
      !obstacle.curve.allFinite() || !(params.horizon > 0.0) || !(params.tolerance > 0.0)) {
    return out;
  }
  const double duration = desired.duration();
  const double gamma_0 = std::clamp(gamma_now, 0.0, duration);
  const double gamma_1 = std::min(gamma_0 + params.horizon, duration);
  const Eigen::Vector3d p_o_now = obstacle.At(t_now);
  out.in_range = (desired.Evaluate(gamma_0).p_W - p_o_now).norm() <= params.detection_range;  // Eq. (27)

  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  out.distance_lower = out.distance_upper = kInfinity;
  out.time_aligned_distance_lower = kInfinity;
  if (!(gamma_1 > gamma_0)) return out;  // nothing of the path remains

  // The obstacle over t ∈ [t_now, t_now + horizon], a degree-1 Bézier.
  Eigen::Matrix<double, 3, 2> obstacle_line;
  obstacle_line.col(0) = p_o_now;
  obstacle_line.col(1) = obstacle.At(t_now + params.horizon);
  const double collision_distance = params.d_safe + obstacle.radius;

  thread_local std::vector<double> cuts;  // reused: no allocation once grown
  curves.Breakpoints(gamma_0, gamma_1, nullptr, cuts);
  double best_time_aligned_upper = kInfinity;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double a = cuts[i];
    const double b = cuts[i + 1];
    thread_local PieceCurve piece;  // fixed buffers: the per-tick detection does not allocate
    thread_local PieceCurve relative;
    thread_local Eigen::Matrix3Xd fallback;
    const bool bounded = curves.CurveInto(0, a, b, piece);
    if (!bounded) fallback = curves.Curve(0, a, b);
    const Eigen::Ref<const Eigen::Matrix3Xd> path = bounded ? Eigen::Ref<const Eigen::Matrix3Xd>(piece)
                                                            : Eigen::Ref<const Eigen::Matrix3Xd>(fallback);
    if (obstacle.is_static) {
      const planner::PointDistance d = planner::MinDistanceToPoint(path, p_o_now, params.tolerance);
      out.distance_lower = std::min(out.distance_lower, d.distance_lower);
      if (d.distance_upper < out.distance_upper) {
        out.distance_upper = d.distance_upper;
        out.gamma_col = a + d.s * (b - a);
      }
    } else {
      const planner::CurveDistance d =
          planner::MinDistanceBetweenCurves(path, obstacle_line, params.tolerance);
      out.distance_lower = std::min(out.distance_lower, d.distance_lower);
      if (d.distance_upper < out.distance_upper) {
        out.distance_upper = d.distance_upper;
        out.gamma_col = a + d.s1 * (b - a);
        out.t_col = t_now + d.s2 * params.horizon;
      }
    }
    // Time-aligned: at γ̇ = 1 the vehicle is at γ when the clock reads t_now + (γ − γ_now).
    Eigen::Matrix<double, 3, 2> aligned;
    aligned.col(0) = obstacle.At(t_now + (a - gamma_0));
    aligned.col(1) = obstacle.At(t_now + (b - gamma_0));
    // p_d − p_o on the piece: the obstacle's line elevated to the path's degree, Q_k = P_0 + (k/n)(P_1 − P_0).
    // (In the fixed buffer when the piece fits it; the rare larger piece takes a dynamic one.)
    thread_local Eigen::Matrix3Xd relative_fallback;
    const Eigen::Index n = std::max<Eigen::Index>(path.cols() - 1, 1);
    const auto fill = [&](auto& out) {
      out.resize(3, path.cols());
      for (Eigen::Index k = 0; k < path.cols(); ++k) {
        const double w = static_cast<double>(k) / static_cast<double>(n);
        out.col(k) = path.col(k) - ((1.0 - w) * aligned.col(0) + w * aligned.col(1));
      }
    };
    if (bounded) fill(relative);
    else fill(relative_fallback);
    const planner::PointDistance d = planner::MinDistanceToPoint(
        bounded ? Eigen::Ref<const Eigen::Matrix3Xd>(relative) : Eigen::Ref<const Eigen::Matrix3Xd>(relative_fallback),
        Eigen::Vector3d::Zero(), params.tolerance);
    out.time_aligned_distance_lower = std::min(out.time_aligned_distance_lower, d.distance_lower);
    if (d.distance_upper < best_time_aligned_upper) {
      best_time_aligned_upper = d.distance_upper;
      out.gamma_time_aligned = a + d.s * (b - a);
    }
  }
  out.on_course = out.distance_lower <= collision_distance;
  out.time_aligned_conflict = out.time_aligned_distance_lower <= collision_distance;
  if (obstacle.is_static) {
    out.t_col = t_now + (out.gamma_col - gamma_0);  // it is there whenever the vehicle arrives
    out.delta_t_v = 0.0;
    out.sign = 0;
    out.must_avoid = out.in_range && out.on_course;
    return out;
  }
  const double separation = (out.gamma_col - gamma_0) - (out.t_col - t_now);
  out.delta_t_v = std::abs(separation);  // Eq. (28)
  out.sign = separation >= 0.0 ? 1 : -1;
  out.must_avoid = out.in_range && out.on_course &&
                   (out.delta_t_v < params.t_sep || out.time_aligned_conflict);  // Eqs. (27), (28)
  return out;
}

}  // namespace fleet::vehicle
