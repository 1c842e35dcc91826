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
  plans_.reserve(others.size());  // never reallocated: the curves refer to its elements
  others_.reserve(others.size());
  for (std::size_t j = 0; j < others.size(); ++j) {
    if (others[j].empty()) continue;
    index_.push_back(j);
    plans_.push_back(others[j]);
    others_.push_back(std::make_unique<planner::TrajectoryCurves>(plans_.back()));
  }
}

namespace {

// Whether (p_new − m)·v ≥ (kept/2)·max|v| on a piece, rel = p_new − m and v = p_i − p_j as Bézier
// curves of the piece's parameter; where the bound fails the piece is halved (max|v| is then
// closer to |v| there), down to kMaxHalvings. `lower` gets the certified least (p_new − m)·v̂ [m]
// where it fails.
constexpr int kMaxHalvings = 8;

bool HalfSpaceClear(const Eigen::Matrix3Xd& rel, const Eigen::Matrix3Xd& v, double kept, double tolerance, int depth,
                    double& lower) {
  const double widest = v.colwise().norm().maxCoeff();
  const planner::BernsteinPolynomial f = planner::DotBezier(rel, v);
  const double least = planner::MinBernstein(f, tolerance * std::max(widest, 1e-9)).lower;
  if (least >= 0.5 * kept * widest) return true;
  if (depth >= kMaxHalvings) {
    lower = widest > 0.0 ? least / widest : -std::numeric_limits<double>::infinity();
    return false;
  }
  const auto [rel_a, rel_b] = planner::SubdivideBezier(rel, 0.5);
  const auto [v_a, v_b] = planner::SubdivideBezier(v, 0.5);
  return HalfSpaceClear(rel_a, v_a, kept, tolerance, depth + 1, lower) &&
         HalfSpaceClear(rel_b, v_b, kept, tolerance, depth + 1, lower);
}

}  // namespace

FleetCheck::Result FleetCheck::Check(double a, double b, const planner::Detour& detour) const {
  std::vector<double> own_cuts, other_cuts, cuts;
  own_.Breakpoints(a, b, &detour, own_cuts);
  for (std::size_t j = 0; j < others_.size(); ++j) {
    const planner::TrajectoryCurves& other = *others_[j];
    other.Breakpoints(a, b, nullptr, other_cuts);
    cuts.clear();
    std::merge(own_cuts.begin(), own_cuts.end(), other_cuts.begin(), other_cuts.end(), std::back_inserter(cuts));
    cuts.erase(std::unique(cuts.begin(), cuts.end(), [](double x, double y) { return y - x < 1e-12; }), cuts.end());
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      const Eigen::Matrix3Xd plan_i = own_.Curve(0, cuts[i], cuts[i + 1]);
      const Eigen::Matrix3Xd v = planner::SubtractBezier(plan_i, other.Curve(0, cuts[i], cuts[i + 1]));
      // p_new − m = (p_new − p_i) + v/2, m the point midway between the two plans.
      const Eigen::Matrix3Xd rel =
          planner::AddBezier(planner::SubtractBezier(own_.Curve(0, cuts[i], cuts[i + 1], &detour), plan_i),
                             Eigen::Matrix3Xd(0.5 * v));
      double lower = 0.0;
      if (!HalfSpaceClear(rel, v, kept_, tolerance_, 0, lower)) return Result{false, index_[j], lower, 0.5 * kept_};
    }
  }
  return Result{};
}

}  // namespace fleet::vehicle
