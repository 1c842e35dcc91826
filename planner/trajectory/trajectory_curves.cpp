#include "planner/trajectory/trajectory_curves.hpp"

#include <algorithm>
#include <array>

#include "planner/trajectory/timing_law.hpp"

namespace fleet::planner {

Eigen::Vector3d LinearAt(const Eigen::Matrix<double, 3, 2>& curve, double t0, double t1, double t) {
  if (!(t1 > t0)) return curve.col(0);
  const double s = (t - t0) / (t1 - t0);
  return curve.col(0) + s * (curve.col(1) - curve.col(0));
}

void RestrictInto(const Eigen::Ref<const Eigen::Matrix3Xd>& c, double a, double b, PieceCurve& out) {
  const Eigen::Index cols = c.cols();
  out.resize(3, cols);
  out = c;
  const Eigen::Index n = cols - 1;
  if (n <= 0) return;
  if (a >= 1.0) {  // a single point: c(1)
    for (Eigen::Index k = 0; k < n; ++k) out.col(k) = out.col(n);
    return;
  }
  if (a > 0.0) {
    // Right part [a, 1]: after the in-place pass point i holds b_i^{n−i}, the right control points.
    for (Eigen::Index level = 1; level <= n; ++level) {
      for (Eigen::Index k = 0; k + level <= n; ++k) out.col(k) = (1.0 - a) * out.col(k) + a * out.col(k + 1);
    }
  }
  const double split = std::max((b - a) / (1.0 - a), 0.0);
  if (split < 1.0) {
    // Left part [0, split]: run from the back; point i ends as b_0^i, the left control points.
    for (Eigen::Index level = 1; level <= n; ++level) {
      for (Eigen::Index k = n; k >= level; --k) out.col(k) = (1.0 - split) * out.col(k - 1) + split * out.col(k);
    }
  }
}

void ElevateInPlace(PieceCurve& c, int degree) {
  for (auto m = static_cast<int>(c.cols()) - 1; m < degree; ++m) {
    // Q_i = i/(m+1) P_{i−1} + (1 − i/(m+1)) P_i, i = 0..m+1, written from the back.
    c.conservativeResize(3, m + 2);
    c.col(m + 1) = c.col(m);
    for (int i = m; i >= 1; --i) {
      const double w = static_cast<double>(i) / (m + 1);
      c.col(i) = w * c.col(i - 1) + (1.0 - w) * c.col(i);
    }
  }
}

TrajectoryCurves::TrajectoryCurves(const Trajectory& trajectory) : trajectory_(trajectory) {
  double t = 0.0;
  for (const Segment& segment : trajectory_.segments()) {
    start_times_.push_back(t);
    t += segment.duration;
  }
  for (auto& cache : cache_) cache.resize(trajectory_.segments().size());
  // Positions composed now: the per-tick detection reaches every segment in turn and must not
  // compose (allocate) when a new one enters its horizon. Derivatives stay lazy (detours only).
  for (std::size_t i = 0; i < trajectory_.segments().size(); ++i) SegmentCurve(i, 0);
  for (const Detour& d : trajectory_.detours()) {
    std::array<Eigen::Matrix3Xd, 3> curves;
    curves[0] = d.offset;
    for (int k = 1; k < 3; ++k) {
      curves[static_cast<std::size_t>(k)] =
          curves[static_cast<std::size_t>(k - 1)].cols() > 1
              ? Eigen::Matrix3Xd(DerivativeBezier(curves[static_cast<std::size_t>(k - 1)]) / d.duration)
              : Eigen::Matrix3Xd(Eigen::Matrix3Xd::Zero(3, 1));
    }
    detour_curves_.push_back(std::move(curves));
  }
}

bool TrajectoryCurves::CurveInto(int order, double t_a, double t_b, PieceCurve& out) const {
  const std::size_t index = SegmentAt(0.5 * (t_a + t_b));
  const double T = trajectory_.segments()[index].duration;
  const double start = start_times_[index];
  const Eigen::Matrix3Xd& segment = SegmentCurve(index, order);
  if (segment.cols() > kMaxPieceColumns) return false;
  RestrictInto(segment, std::clamp((t_a - start) / T, 0.0, 1.0), std::clamp((t_b - start) / T, 0.0, 1.0), out);
  const double mid = 0.5 * (t_a + t_b);
  for (std::size_t i = 0; i < trajectory_.detours().size(); ++i) {
    const Detour& d = trajectory_.detours()[i];
    if (d.offset.cols() == 0 || !(d.duration > 0.0) || mid <= d.start || mid >= d.start + d.duration) continue;
    const Eigen::Matrix3Xd& delta = detour_curves_[i][static_cast<std::size_t>(order)];
    if (delta.cols() > kMaxPieceColumns) return false;
    PieceCurve piece;
    RestrictInto(delta, (t_a - d.start) / d.duration, (t_b - d.start) / d.duration, piece);
    const auto degree = static_cast<int>(std::max(out.cols(), piece.cols())) - 1;
    if (degree + 1 > kMaxPieceColumns) return false;
    ElevateInPlace(out, degree);
    ElevateInPlace(piece, degree);
    out += piece;
  }
  return true;
}

std::size_t TrajectoryCurves::SegmentAt(double t) const {
  const auto it = std::upper_bound(start_times_.begin(), start_times_.end(), t);
  return static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - start_times_.begin()) - 1));
}

void TrajectoryCurves::Breakpoints(double t_a, double t_b, const Detour* extra,
                                   std::vector<double>& out) const {
  out.clear();
  out.push_back(t_a);
  const auto add = [&](double t) {
    if (t > t_a && t < t_b) out.push_back(t);
  };
  for (const double t : start_times_) add(t);
  for (const Detour& d : trajectory_.detours()) {
    add(d.start);
    add(d.start + d.duration);
  }
  if (extra != nullptr) {
    add(extra->start);
    add(extra->start + extra->duration);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  out.push_back(t_b);
}

const Eigen::Matrix3Xd& TrajectoryCurves::SegmentCurve(std::size_t segment, int order) const {
  Eigen::Matrix3Xd& cached = cache_[order][segment];
  if (cached.cols() == 0) {
    const Segment& s = trajectory_.segments()[segment];
    Eigen::Matrix<double, 3, 6> spatial;
    for (int k = 0; k < 6; ++k) spatial.col(k) = s.spatial[static_cast<std::size_t>(k)];
    if (order == 0) cached = TrajectoryCurve(spatial, s.timing, s.duration);
    if (order == 1) cached = VelocityCurve(spatial, s.timing, s.duration);
    if (order == 2) cached = AccelerationCurve(spatial, s.timing, s.duration);
  }
  return cached;
}

Eigen::Matrix3Xd DetourCurve(const Detour& detour, int order, double t_a, double t_b) {
  Eigen::Matrix3Xd c = detour.offset;
  for (int k = 0; k < order; ++k) c = DerivativeBezier(c) / detour.duration;  // d/dt_d = (1/T) d/ds
  return RestrictBezier(c, (t_a - detour.start) / detour.duration, (t_b - detour.start) / detour.duration);
}

Eigen::Matrix3Xd TrajectoryCurves::Curve(int order, double t_a, double t_b, const Detour* extra) const {
  const std::size_t index = SegmentAt(0.5 * (t_a + t_b));
  const double T = trajectory_.segments()[index].duration;
  const double start = start_times_[index];
  Eigen::Matrix3Xd curve =
      RestrictBezier(SegmentCurve(index, order), std::clamp((t_a - start) / T, 0.0, 1.0),
                     std::clamp((t_b - start) / T, 0.0, 1.0));
  const double mid = 0.5 * (t_a + t_b);
  const auto add_detour = [&](const Detour& d) {
    if (d.offset.cols() == 0 || !(d.duration > 0.0) || mid <= d.start || mid >= d.start + d.duration) return;
    curve = AddBezier(curve, DetourCurve(d, order, t_a, t_b));
  };
  for (const Detour& d : trajectory_.detours()) add_detour(d);
  if (extra != nullptr) add_detour(*extra);
  return curve;
}

}  // namespace fleet::planner
