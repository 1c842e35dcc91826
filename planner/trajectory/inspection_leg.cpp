#include "planner/trajectory/inspection_leg.hpp"

#include <cmath>

#include "planner/trajectory/bezier.hpp"

namespace fleet::planner {

namespace {

constexpr int kDegree = 10;  // the bump's degree: 5 equal interior control points

// Σ_{k=3}^{n−3} b^n_k(s): the bump's shape.
double Bump(double s) {
  double sum = 0.0;
  for (int k = 3; k <= kDegree - 3; ++k) sum += Binomial(kDegree, k) * std::pow(s, k) * std::pow(1.0 - s, kDegree - k);
  return sum;
}

}  // namespace

std::optional<Detour> InspectionLeg(const Trajectory& lane, double begin, double window, double t_star,
                                    const Eigen::Vector3d& point) {
  const double bump = Bump((t_star - begin) / window);
  if (!(bump > 0.05)) return std::nullopt;
  const Eigen::Vector3d reach = point - lane.Evaluate(t_star).p_W;
  Detour detour;
  detour.start = begin;
  detour.duration = window;
  detour.leg = true;
  detour.offset = Eigen::Matrix3Xd::Zero(3, kDegree + 1);
  for (int k = 3; k <= kDegree - 3; ++k) detour.offset.col(k) = reach / bump;
  return detour;
}

}  // namespace fleet::planner
