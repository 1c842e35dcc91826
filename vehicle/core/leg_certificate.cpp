#include "vehicle/core/leg_certificate.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "planner/trajectory/bernstein_bounds.hpp"
#include "planner/trajectory/bezier.hpp"
#include "planner/trajectory/min_distance.hpp"
#include "vehicle/core/speed_adjustment.hpp"

namespace fleet::vehicle {

double ObstacleClearance::TimeAt(double gamma) const {
  if (pace == nullptr) return t_now + (gamma - gamma_now);
  const double t = ArrivalTime(*pace, t_now, gamma_now, gamma);
  return std::isfinite(t) ? t : t_now + 1e6;
}

double ObstacleClearance::Lower(double a, double b, const planner::Detour* extra, double* gamma_best,
                                Eigen::Vector3d* d_best) const {
  std::vector<double> cuts;
  curves.Breakpoints(a, b, extra, cuts);
  double lower = std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double ta = cuts[i];
    const double tb = cuts[i + 1];
    Eigen::Matrix<double, 3, 2> line;
    line.col(0) = ObstacleAtGamma(ta);
    line.col(1) = ObstacleAtGamma(tb);
    const Eigen::Matrix3Xd relative = planner::SubtractBezier(curves.Curve(0, ta, tb, extra), line);
    const planner::PointDistance d = planner::MinDistanceToPoint(relative, Eigen::Vector3d::Zero(), tolerance);
    lower = std::min(lower, d.distance_lower);
    if (d.distance_upper < upper) {
      upper = d.distance_upper;
      if (gamma_best != nullptr) *gamma_best = ta + d.s * (tb - ta);
      if (d_best != nullptr) *d_best = planner::EvaluateBezier(relative, d.s);
    }
  }
  return lower;
}

double MaxDerivativeNorm(const planner::TrajectoryCurves& curves, int order, double a, double b,
                         const planner::Detour* extra, double limit) {
  std::vector<double> cuts;
  curves.Breakpoints(a, b, extra, cuts);
  double upper = 0.0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const Eigen::Matrix3Xd c = curves.Curve(order, cuts[i], cuts[i + 1], extra);
    const planner::BernsteinPolynomial squared = planner::DotBezier(c, c);
    upper = std::max(upper, planner::MaxBernstein(squared, kLegBoundTolerance * limit * limit).upper);
  }
  return std::sqrt(std::max(upper, 0.0));
}

FleetCheck::FleetCheck(const planner::TrajectoryCurves& own, const std::vector<planner::Trajectory>& others,
                       double kept, double tolerance)
    : own_(own), kept_(kept), tolerance_(tolerance) {
  others_.reserve(others.size());
  for (std::size_t j = 0; j < others.size(); ++j) {
    if (others[j].empty()) continue;
    index_.push_back(j);
    others_.push_back(std::make_unique<planner::TrajectoryCurves>(others[j]));
  }
}

FleetCheck::Result FleetCheck::Check(double a, double b, const planner::Detour& detour) const {
  std::vector<double> own_cuts, other_cuts, cuts;
  own_.Breakpoints(a, b, &detour, own_cuts);
  for (std::size_t j = 0; j < others_.size(); ++j) {
    const planner::TrajectoryCurves& other = *others_[j];
    other.Breakpoints(a, b, nullptr, other_cuts);
    cuts.clear();
    std::merge(own_cuts.begin(), own_cuts.end(), other_cuts.begin(), other_cuts.end(), std::back_inserter(cuts));
    cuts.erase(std::unique(cuts.begin(), cuts.end(), [](double x, double y) { return y - x < 1e-12; }), cuts.end());
    // d_j: the largest plan distance on the window, from the difference curves' control points.
    double widest = 0.0;
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      const Eigen::Matrix3Xd difference =
          planner::SubtractBezier(own_.Curve(0, cuts[i], cuts[i + 1]), other.Curve(0, cuts[i], cuts[i + 1]));
      widest = std::max(widest, difference.colwise().norm().maxCoeff());
    }
    const double required = 0.5 * (kept_ + widest);
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      const Eigen::Matrix3Xd difference = planner::SubtractBezier(own_.Curve(0, cuts[i], cuts[i + 1], &detour),
                                                                  other.Curve(0, cuts[i], cuts[i + 1]));
      const double lower = planner::MinDistanceToPoint(difference, Eigen::Vector3d::Zero(), tolerance_).distance_lower;
      if (lower < required) return Result{false, index_[j], lower, required};
    }
  }
  return Result{};
}

}  // namespace fleet::vehicle
