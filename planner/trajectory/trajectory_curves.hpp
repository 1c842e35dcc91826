#pragma once
/// A planned trajectory (segments + additive detours) over an interval of trajectory time as
/// exact Bézier pieces, for the certified bounds of collision avoidance (Eqs. 27–31).
///
/// A segment's position is a degree-15 Bézier in τ = t_d / T (Eq. 12), its velocity and
/// acceleration (derivatives with respect to t_d) degree 14 and 13 (Eqs. 9–10); a detour's
/// Δ(s), s = (t_d − start)/duration, is a Bézier in s. Both are polynomials of t_d, so on an
/// interval [t_a, t_b] that lies inside one segment and does not cross a detour boundary the
/// trajectory is one Bézier in u = (t_d − t_a)/(t_b − t_a) ∈ [0, 1]: the segment's curve
/// restricted to [t_a, t_b] (de Casteljau) plus each covering detour's, elevated to a common
/// degree. Breakpoints() lists where the pieces must be cut.
///
/// The segment curves are composed lazily and cached, so a caller that only looks at a short
/// window pays for the segments in it. Curve() allocates (Bézier algebra); CurveInto() works in
/// a fixed buffer and does not, once a segment's curve is composed: the per-tick detection.

#include <algorithm>
#include <cstddef>
#include <array>
#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/bezier.hpp"
#include "planner/trajectory/trajectory.hpp"

namespace fleet::planner {

/// The Bézier curve c restricted to [a, b] ⊆ [0, 1], reparametrised to [0, 1]. Allocates.
template <typename Derived>
detail::CurveOf<Derived> RestrictBezier(const Eigen::MatrixBase<Derived>& c, double a,
                                                 double b) {
  using Curve = detail::CurveOf<Derived>;
  Curve right = c;
  if (a > 0.0) {
    if (a >= 1.0) {  // a single point: c(1)
      const auto end = c.col(c.cols() - 1).eval();
      for (Eigen::Index k = 0; k < right.cols(); ++k) right.col(k) = end;
      return right;
    }
    right = SubdivideBezier(c, a).second;
  }
  const double split = (b - a) / (1.0 - a);  // b in the parameter of [a, 1]
  if (split < 1.0) right = SubdivideBezier(right, std::max(split, 0.0)).first;
  return right;
}

/// A Bézier piece of bounded degree in a fixed buffer (no heap): what the per-tick detection works on.
inline constexpr int kMaxPieceColumns = 40;
using PieceCurve = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxPieceColumns>;

/// `out` = c restricted to [a, b] ⊆ [0, 1] and reparametrised, by de Casteljau in place (the
/// right part at a, then the left part of that at (b − a)/(1 − a)). Does not allocate.
/// Precondition: c has at most kMaxPieceColumns columns.
void RestrictInto(const Eigen::Ref<const Eigen::Matrix3Xd>& c, double a, double b, PieceCurve& out);

/// Raises c's degree to `degree` (≥ its own) in place, one degree at a time. Does not allocate.
/// Precondition: degree < kMaxPieceColumns.
void ElevateInPlace(PieceCurve& c, int degree);

/// Position p_d(t_d) of a degree-1 Bézier obstacle prediction `curve` over [t0, t1] at time t,
/// extrapolated linearly outside (constant velocity); a constant when t1 ≤ t0.
Eigen::Vector3d LinearAt(const Eigen::Matrix<double, 3, 2>& curve, double t0, double t1, double t);

class TrajectoryCurves {
 public:
  /// Keeps a reference to `trajectory`: it must outlive this object. Composes every segment's
  /// position curve at once (allocates).
  explicit TrajectoryCurves(const Trajectory& trajectory);
  TrajectoryCurves(Trajectory&&) = delete;  // a temporary would dangle

  /// Sorted cut points in (t_a, t_b) — segment starts and the boundaries of the trajectory's
  /// detours and of `extra` (if not null) — framed by t_a and t_b. Preconditions: t_a < t_b.
  void Breakpoints(double t_a, double t_b, const Detour* extra,
                   std::vector<double>& out) const;

  /// The `order`-th derivative (0: position [m], 1: velocity [m/s], 2: acceleration [m/s²],
  /// derivatives with respect to t_d) of the trajectory plus `extra` (if not null) on
  /// [t_a, t_b], as a Bézier in u = (t_d − t_a)/(t_b − t_a). Precondition: [t_a, t_b] lies
  /// between two consecutive Breakpoints (with the same `extra`).
  Eigen::Matrix3Xd Curve(int order, double t_a, double t_b,
                         const Detour* extra = nullptr) const;

  /// Curve(order, t_a, t_b) into a fixed buffer: no allocation once the segment's curve is
  /// composed (the first call for it). Returns false, leaving `out` unspecified, when the piece
  /// would exceed kMaxPieceColumns (then use Curve).
  bool CurveInto(int order, double t_a, double t_b, PieceCurve& out) const;

  /// Index of the segment that holds trajectory time t (the last one whose start is ≤ t).
  std::size_t SegmentAt(double t) const;

 private:
  const Eigen::Matrix3Xd& SegmentCurve(std::size_t segment, int order) const;

  const Trajectory& trajectory_;
  std::vector<double> start_times_;
  mutable std::vector<Eigen::Matrix3Xd> cache_[3];  // per order, per segment; empty until used
  std::vector<std::array<Eigen::Matrix3Xd, 3>> detour_curves_;  // per detour: Δ, Δ', Δ'' in s (t_d-scaled)
};

/// The `order`-th t_d-derivative of a detour's Δ on [t_a, t_b] (inside the detour) as a
/// Bézier in u = (t_d − t_a)/(t_b − t_a).
Eigen::Matrix3Xd DetourCurve(const Detour& detour, int order, double t_a, double t_b);

}  // namespace fleet::planner
