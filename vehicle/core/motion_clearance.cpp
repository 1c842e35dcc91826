#include "vehicle/core/motion_clearance.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "planner/trajectory/min_distance.hpp"

namespace fleet::vehicle {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr int kMaxIntervals = 48;     // open intervals of the halving at once
constexpr int kMaxEvaluations = 240;  // interval bounds per call; past it the bound stands as is
constexpr double kShortestInterval = 1e-3;  // [s]

// Lower bound of the distance between the path piece p_d([g_a, g_b]) and the segment `line`.
double PieceToSegment(const planner::TrajectoryCurves& curves, const planner::Trajectory& trajectory, double g_a,
                      double g_b, const Eigen::Matrix<double, 3, 2>& line, double tolerance) {
  if (!(g_b - g_a > 1e-9)) {
    const Eigen::Vector3d p = trajectory.Evaluate(g_a).p_W;
    return planner::MinDistanceToPoint(line, p, tolerance).distance_lower;
  }
  thread_local std::vector<double> cuts;
  thread_local planner::PieceCurve piece;
  curves.Breakpoints(g_a, g_b, nullptr, cuts);
  double lower = kInfinity;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    if (curves.CurveInto(0, cuts[i], cuts[i + 1], piece)) {
      lower = std::min(lower, planner::MinDistanceBetweenCurves(piece, line, tolerance).distance_lower);
    } else {
      const Eigen::Matrix3Xd curve = curves.Curve(0, cuts[i], cuts[i + 1]);
      lower = std::min(lower, planner::MinDistanceBetweenCurves(curve, line, tolerance).distance_lower);
    }
  }
  return lower;
}

}  // namespace

PaceMotion::PaceMotion(double t, double gamma, const PaceProfile* profile, double t_brake, double g) {
  pieces_[0] = Piece{t, gamma, profile != nullptr ? profile->GammaDotD(t) : 1.0, 0.0};
  count_ = 1;
  // The profile's breaks after t, then the brake.
  std::array<double, 5> breaks{};
  int n = 0;
  if (profile != nullptr) {
    for (const double b : {profile->t0, profile->t0 + profile->ramp, profile->HoldEnd(), profile->End()}) {
      if (b > t && b < t_brake) breaks[n++] = b;
    }
  }
  for (int i = 1; i < n; ++i) {  // at most four: an insertion sort
    for (int j = i; j > 0 && breaks[j] < breaks[j - 1]; --j) std::swap(breaks[j], breaks[j - 1]);
  }
  // γ̈_d on a piece between two breaks (or a break and far beyond: 0 past the profile's end).
  const auto accel_after = [&](double from, double to) {
    return profile != nullptr ? profile->GammaDDotD(0.5 * (from + to)) : 0.0;
  };
  pieces_[0].accel = accel_after(t, n > 0 ? breaks[0] : std::min(t_brake, t + 1e9));
  for (int i = 0; i < n; ++i) {
    const double next = i + 1 < n ? breaks[i + 1] : std::min(t_brake, breaks[i] + 1e9);
    Add(breaks[i], profile->GammaDotD(breaks[i]), accel_after(breaks[i], next));
  }
  if (std::isfinite(t_brake) && g > 0.0) {
    const double start = std::max(t, t_brake);
    const Piece& last = pieces_[count_ - 1];
    const double rate = std::max(0.0, last.rate + last.accel * (start - last.t));
    Add(start, rate, -g);
    Add(start + rate / g, 0.0, 0.0);
  }
}

void PaceMotion::Add(double t, double rate, double accel) {
  const double gamma = GammaAt(t);
  pieces_[count_++] = Piece{t, gamma, std::max(0.0, rate), accel};
}

double PaceMotion::GammaAt(double tau) const {
  int i = count_ - 1;
  while (i > 0 && pieces_[i].t > tau) --i;
  const Piece& p = pieces_[i];
  const double s = std::max(0.0, tau - p.t);
  // γ̇ never goes below 0: a braking piece ends where it reaches 0, and a profile never takes γ̇_d below 0.
  double horizon = s;
  if (p.accel < 0.0) horizon = std::min(s, p.rate / -p.accel);
  return p.gamma + p.rate * horizon + 0.5 * p.accel * horizon * horizon;
}

double MotionClearance(const planner::TrajectoryCurves& curves, const planner::Trajectory& trajectory,
                       const PaceMotion& motion, const ObstaclePrediction& obstacle, double t_a, double t_b,
                       double threshold, double tolerance) {
  if (trajectory.empty() || !(t_b > t_a)) return kInfinity;
  const double duration = trajectory.duration();
  const auto gamma_at = [&](double tau) { return std::clamp(motion.GammaAt(tau), 0.0, duration); };
  const auto bound = [&](double a, double b) {
    Eigen::Matrix<double, 3, 2> line;
    line.col(0) = obstacle.At(a);
    line.col(1) = obstacle.At(b);
    return PieceToSegment(curves, trajectory, gamma_at(a), gamma_at(b), line, tolerance);
  };
  const auto attained = [&](double tau) {
    return (trajectory.Evaluate(gamma_at(tau)).p_W - obstacle.At(tau)).norm();
  };
  struct Interval {
    double a, b, lower;
  };
  std::array<Interval, kMaxIntervals> open{};
  int count = 0;
  double best = attained(t_a);  // a distance attained: the result is within tolerance of it
  double result = kInfinity;    // least bound of the intervals settled
  open[count++] = Interval{t_a, t_b, bound(t_a, t_b)};
  int evaluations = 1;
  while (count > 0) {
    const Interval iv = open[--count];
    if (iv.lower >= threshold || iv.lower >= best - tolerance || iv.b - iv.a < kShortestInterval ||
        evaluations + 2 > kMaxEvaluations || count + 2 > kMaxIntervals) {
      result = std::min(result, iv.lower);
      continue;
    }
    const double m = 0.5 * (iv.a + iv.b);
    best = std::min(best, attained(m));
    const Interval left{iv.a, m, bound(iv.a, m)};
    const Interval right{m, iv.b, bound(m, iv.b)};
    evaluations += 2;
    // The lower of the two is examined first (pushed last).
    if (left.lower < right.lower) {
      open[count++] = right;
      open[count++] = left;
    } else {
      open[count++] = left;
      open[count++] = right;
    }
  }
  return std::min(result, best);
}

}  // namespace fleet::vehicle
