#include "planner/trajectory/trajectory_limits.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "planner/trajectory/bernstein_bounds.hpp"
#include "planner/trajectory/bezier.hpp"
#include "planner/trajectory/trajectory_curves.hpp"

namespace fleet::planner {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Subdivision budget per piece: a bracket that has not converged by then is still valid (its
// lower end is attained), it only decides less.
constexpr int kMaxExpansions = 2000;

bool Within(const Eigen::Vector3d& p) { return p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxTrajectoryCoordinate; }

// The largest value of the squared norm of the Bézier `curve` over its piece that is certainly
// attained (+inf when that is not a finite number), decided against `limit_squared`: exact enough
// to tell whether it exceeds it.
double AttainedSquaredNormMax(const Eigen::Matrix3Xd& curve, double limit_squared, BernsteinBounder& bounder) {
  const BernsteinPolynomial f = DotBezier(curve, curve);
  if (!f.allFinite()) return kInf;
  // The end coefficients are the values at the piece's ends; the largest coefficient bounds it.
  const double ends = std::max(f(0, 0), f(0, f.cols() - 1));
  if (f.maxCoeff() <= limit_squared || ends > limit_squared) return ends;
  // In between: subdivide, to a tolerance the coefficients' rounding allows.
  const double tolerance = std::max(1e-6 * limit_squared, 1e-12 * f.cwiseAbs().maxCoeff());
  const BernsteinExtremum m = bounder.Max(f, tolerance);
  return std::isfinite(m.lower) ? std::max(ends, m.lower) : kInf;
}

}  // namespace

std::optional<std::string> CheckReceivedTrajectory(const Trajectory& trajectory, double v_d_max, double a_d_max) {
  if (!(std::isfinite(v_d_max) && v_d_max > 0.0 && std::isfinite(a_d_max) && a_d_max > 0.0)) {
    return std::string("limits v_d_max/a_d_max must be finite and > 0");
  }
  if (auto why = trajectory.Check()) return why;
  std::ostringstream why;
  if (!(trajectory.duration() <= kMaxTrajectoryDuration)) {
    why << "duration " << trajectory.duration() << " s (at most " << kMaxTrajectoryDuration << " s)";
    return why.str();
  }
  for (std::size_t i = 0; i < trajectory.segments().size(); ++i) {
    for (std::size_t k = 0; k < 6; ++k) {
      if (!Within(trajectory.segments()[i].spatial[k])) {
        why << "segment " << i << ": spatial[" << k << "] farther than " << kMaxTrajectoryCoordinate
            << " m from the origin";
        return why.str();
      }
    }
  }
  for (std::size_t i = 0; i < trajectory.detours().size(); ++i) {
    const Eigen::Matrix3Xd& offset = trajectory.detours()[i].offset;
    for (Eigen::Index k = 0; k < offset.cols(); ++k) {
      if (!Within(offset.col(k))) {
        why << "detour " << i << ": offset[" << k << "] larger than " << kMaxTrajectoryCoordinate << " m";
        return why.str();
      }
    }
  }

  const double v_limit = v_d_max * (1.0 + kLimitRelativeSlack);
  const double a_limit = a_d_max * (1.0 + kLimitRelativeSlack);
  const TrajectoryCurves curves(trajectory);
  std::vector<double> cuts;
  curves.Breakpoints(0.0, trajectory.duration(), nullptr, cuts);
  BernsteinBounder bounder(kMaxExpansions);
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    if (!(cuts[k + 1] > cuts[k])) continue;
    const double speed2 = AttainedSquaredNormMax(curves.Curve(1, cuts[k], cuts[k + 1]), v_limit * v_limit, bounder);
    if (!(speed2 <= v_limit * v_limit)) {
      why << "speed " << std::sqrt(speed2) << " m/s > v_d_max " << v_d_max << " m/s over t_d in [" << cuts[k]
          << ", " << cuts[k + 1] << "] s";
      return why.str();
    }
    const double acceleration2 =
        AttainedSquaredNormMax(curves.Curve(2, cuts[k], cuts[k + 1]), a_limit * a_limit, bounder);
    if (!(acceleration2 <= a_limit * a_limit)) {
      why << "acceleration " << std::sqrt(acceleration2) << " m/s^2 > a_d_max " << a_d_max
          << " m/s^2 over t_d in [" << cuts[k] << ", " << cuts[k + 1] << "] s";
      return why.str();
    }
  }
  return std::nullopt;
}

}  // namespace fleet::planner
