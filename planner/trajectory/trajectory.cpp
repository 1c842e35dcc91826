#include "planner/trajectory/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "planner/trajectory/bezier.hpp"

namespace fleet::planner {

namespace {

Eigen::Matrix<double, 3, 6> ToMatrix(const std::array<Eigen::Vector3d, 6>& points) {
  Eigen::Matrix<double, 3, 6> m;
  for (int k = 0; k < 6; ++k) m.col(k) = points[static_cast<std::size_t>(k)];
  return m;
}

}  // namespace

TrajectoryPoint EvaluateSegment(const Segment& segment, double t) {
  const double T = segment.duration;
  const double tau = std::clamp(t / T, 0.0, 1.0);
  const auto& th = segment.timing;

  // ζ(τ) = (T/3) Σ_j c_j b³_j(τ), c = (0, θ₀, θ₀+θ₁, θ₀+θ₁+θ₂): the integral of θ in Bernstein form.
  Eigen::Matrix<double, 1, 4> zeta_coefficients;
  zeta_coefficients << 0.0, th[0], th[0] + th[1], th[0] + th[1] + th[2];
  zeta_coefficients *= T / 3.0;
  Eigen::Matrix<double, 1, 3> theta_coefficients(th[0], th[1], th[2]);

  const double zeta = std::clamp(EvaluateBezier(zeta_coefficients, tau)(0), 0.0, 1.0);
  const double theta = EvaluateBezier(theta_coefficients, tau)(0);                     // dζ/dt
  const double theta_dot = EvaluateBezier(DerivativeBezier(theta_coefficients), tau)(0) / T;  // d²ζ/dt²

  const Eigen::Matrix<double, 3, 6> P = ToMatrix(segment.spatial);
  const auto dP = DerivativeBezier(P);
  const auto ddP = DerivativeBezier(dP);
  const Eigen::Vector3d p_zeta = EvaluateBezier(dP, zeta);
  const Eigen::Vector3d p_zeta_zeta = EvaluateBezier(ddP, zeta);

  TrajectoryPoint point;
  point.p_W = EvaluateBezier(P, zeta);
  point.v_W = p_zeta * theta;                                       // Eq. (9), vector form
  point.a_W = p_zeta_zeta * theta * theta + p_zeta * theta_dot;     // Eq. (10), vector form
  point.zeta = zeta;
  return point;
}

std::optional<std::string> CheckSegment(const Segment& segment) {
  std::ostringstream why;
  if (!std::isfinite(segment.duration) || segment.duration <= 0.0) {
    why << "duration " << segment.duration << " (must be finite and > 0)";
    return why.str();
  }
  for (std::size_t k = 0; k < 6; ++k) {
    if (!segment.spatial[k].allFinite()) {
      why << "spatial[" << k << "] is not finite";
      return why.str();
    }
  }
  for (std::size_t k = 0; k < 3; ++k) {
    if (!std::isfinite(segment.timing[k]) || segment.timing[k] < 0.0) {
      why << "timing[" << k << "] = " << segment.timing[k] << " (must be finite and >= 0)";
      return why.str();
    }
  }
  const double zeta_end =
      segment.duration * (segment.timing[0] + segment.timing[1] + segment.timing[2]) / 3.0;
  if (std::abs(zeta_end - 1.0) > kZetaEndTolerance) {
    why << "timing law reaches zeta = " << zeta_end << " at the end (must be 1: T (t0+t1+t2)/3 = 1)";
    return why.str();
  }
  return std::nullopt;
}

void AddDetour(const Detour& detour, double t_d, Eigen::Vector3d& p, Eigen::Vector3d& v, Eigen::Vector3d& a) {
  const int cols = static_cast<int>(detour.offset.cols());
  if (cols == 0 || !(detour.duration > 0.0) || t_d <= detour.start || t_d >= detour.start + detour.duration) return;
  if (cols > kMaxDetourPoints) return;  // Check refuses it
  const double T = detour.duration;
  const double s = (t_d - detour.start) / T;
  std::array<double, kMaxDetourPoints> row{};
  std::array<double, kMaxDetourPoints> scratch{};
  for (int axis = 0; axis < 3; ++axis) {
    for (int k = 0; k < cols; ++k) row[static_cast<std::size_t>(k)] = detour.offset(axis, k);
    double f = 0.0, f1 = 0.0, f2 = 0.0;
    detail::EvaluateBernsteinDerivatives(row.data(), cols, s, scratch.data(), &f, &f1, &f2);
    p[axis] += f;
    v[axis] += f1 / T;
    a[axis] += f2 / (T * T);
  }
}

Trajectory::Trajectory(std::vector<Segment> segments, std::vector<Detour> detours)
    : segments_(std::move(segments)), detours_(std::move(detours)) {
  start_times_.reserve(segments_.size());
  for (const Segment& s : segments_) {
    start_times_.push_back(duration_);
    duration_ += s.duration;
  }
  std::stable_sort(detours_.begin(), detours_.end(), [](const Detour& x, const Detour& y) { return x.start < y.start; });
}

Trajectory Trajectory::WithDetour(Detour detour) const {
  std::vector<Detour> detours = detours_;
  detours.push_back(std::move(detour));
  return Trajectory(segments_, std::move(detours));
}

TrajectoryPoint Trajectory::Evaluate(double t_d) const {
  const double t = std::clamp(t_d, 0.0, duration_);
  // Last segment whose start time is ≤ t.
  const auto it = std::upper_bound(start_times_.begin(), start_times_.end(), t);
  const std::size_t index = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - start_times_.begin()) - 1));
  TrajectoryPoint point = EvaluateSegment(segments_[index], t - start_times_[index]);
  point.segment = index;
  for (const Detour& detour : detours_) AddDetour(detour, t, point.p_W, point.v_W, point.a_W);
  return point;
}

std::optional<std::string> Trajectory::Check(Continuity joins) const {
  if (segments_.empty()) return std::string("no segments");
  for (std::size_t i = 0; i < segments_.size(); ++i) {
    if (auto why = CheckSegment(segments_[i])) {
      return "segment " + std::to_string(i) + ": " + *why;
    }
    if (i == 0) continue;
    std::ostringstream why;
    const double jump = (segments_[i].spatial[0] - segments_[i - 1].spatial[5]).norm();
    if (jump > kJoinTolerance) {
      why << "segment " << i << " starts " << jump << " m from the end of segment " << i - 1;
      return why.str();
    }
    const TrajectoryPoint end = EvaluateSegment(segments_[i - 1], segments_[i - 1].duration);
    const TrajectoryPoint begin = EvaluateSegment(segments_[i], 0.0);
    const double v_jump = (begin.v_W - end.v_W).norm();
    if (joins != Continuity::kC0 && v_jump > kVelocityJoinTolerance) {
      why << "segment " << i << " starts with a velocity " << v_jump << " m/s from the end of segment " << i - 1
          << " (not C1)";
      return why.str();
    }
    const double a_jump = (begin.a_W - end.a_W).norm();
    if (joins == Continuity::kC2 && a_jump > kAccelerationJoinTolerance) {
      why << "segment " << i << " starts with an acceleration " << a_jump << " m/s^2 from the end of segment "
          << i - 1 << " (not C2)";
      return why.str();
    }
  }
  for (std::size_t i = 0; i < detours_.size(); ++i) {
    const Detour& d = detours_[i];
    std::ostringstream why;
    why << "detour " << i << ": ";
    const auto cols = d.offset.cols();
    if (cols < 6 || cols > kMaxDetourPoints) {
      why << cols << " control points (must be 6 to " << kMaxDetourPoints << ")";
      return why.str();
    }
    if (!std::isfinite(d.start) || !std::isfinite(d.duration) || !d.offset.allFinite()) {
      why << "not finite";
      return why.str();
    }
    if (d.duration <= 0.0 || d.start < 0.0 || d.start + d.duration > duration_ + 1e-9) {
      why << "[" << d.start << ", " << d.start + d.duration << "] s is not a non-empty interval inside [0, "
          << duration_ << "] s";
      return why.str();
    }
    if (i + 1 < detours_.size() && detours_[i + 1].start < d.start + d.duration) {
      why << "overlaps detour " << i + 1;
      return why.str();
    }
    for (const Eigen::Index k : {Eigen::Index{0}, Eigen::Index{1}, Eigen::Index{2}, cols - 3, cols - 2, cols - 1}) {
      if (d.offset.col(k).norm() > kDetourEndTolerance) {
        why << "control point " << k << " is " << d.offset.col(k).norm()
            << " m from zero (the first and last three must be 0: C2 joins)";
        return why.str();
      }
    }
  }
  return std::nullopt;
}

}  // namespace fleet::planner
