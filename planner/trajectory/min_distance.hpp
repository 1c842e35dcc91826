#pragma once
/// Certified minimum distances of Bézier curves by best-first branch and bound.
///
/// Temporal deconfliction (Eq. 12) needs min_τ |p_i(τ) − p_j(τ)|: the distance from the relative
/// degree-15 curve to the origin (MinDistanceToPoint). Spatial deconfliction needs
/// min_{s,t} |p_i(s) − p_j(t)| (MinDistanceBetweenCurves). Neither samples: each sub-curve lies
/// in the convex hull of its control points, so
///   lower bounds (valid for any sub-curve, in floating point — see below):
///     • the distance from the point to the axis-aligned box of the control points (between the
///       two boxes for a pair), and
///     • a separating-direction bound min_k u·(P_k − q) (min_l u·Q_l − max_k u·P_k for a pair),
///       with u the unit direction between the closest points of the end-point chords. Any unit
///       u gives a valid bound, so the chord computation only affects tightness; near the
///       minimum it is within O(h²) of the true distance for a sub-curve of parameter width h;
///   upper bounds: distances actually attained — the sub-curves' end points (exact values of
///     the curve) and a Newton/Levenberg–Marquardt polish of the best pair found so far.
/// The node with the smallest lower bound is split at its middle (for a pair: the sub-curve
/// with the larger extent) until upper − lower ≤ tolerance. Nodes whose lower bound is within
/// tolerance of the best upper bound are dropped, and the smallest dropped bound is kept, so the
/// returned bracket stays valid. Lower bounds are reduced by 1024 ulps of the largest coordinate
/// to cover the rounding of repeated subdivision, so a tolerance below ~1e-12 × the largest
/// coordinate cannot converge (the call then spends its budget and reports converged = false).
/// For the relative trajectory of Eq. 12 the returned parameter s is τ = t_d / T.
///
/// Degenerate inputs are exact cases of the same bounds: a degree-0 curve or a sub-curve that
/// has collapsed to a point gives an exact bound; straight lines (collinear control points)
/// give exact chord bounds; coincident curves and a curve through the point give an attained
/// distance of 0.

#include <cstddef>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace fleet::planner {

/// min_s |c(s) − q|: the true minimum is in [distance_lower, distance_upper]; distance_upper is
/// attained at s. `converged`: distance_upper − distance_lower ≤ tolerance.
struct PointDistance {
  double distance_upper = 0.0;  ///< [m]
  double distance_lower = 0.0;  ///< [m]
  double s = 0.0;               ///< curve parameter of the attained distance
  bool converged = false;
  int expansions = 0;           ///< nodes split
};

/// min_{s1,s2} |c1(s1) − c2(s2)|, bracketed as in PointDistance; attained at (s1, s2).
struct CurveDistance {
  double distance_upper = 0.0;  ///< [m]
  double distance_lower = 0.0;  ///< [m]
  double s1 = 0.0;
  double s2 = 0.0;
  bool converged = false;
  int expansions = 0;
};

/// Reusable workspace for the branch and bound. After its buffers have grown for the largest
/// problem seen, a call does not allocate. Not thread-safe (one instance per thread).
class MinDistanceSolver {
 public:
  /// Budget of node splits per call; when it runs out the bracket is returned unconverged.
  static constexpr int kDefaultMaxExpansions = 20000;

  explicit MinDistanceSolver(int max_expansions = kDefaultMaxExpansions);

  /// Room for `nodes` open nodes of curves of up to `columns` control points in all (both
  /// curves' together), so that searches that stay within it do not allocate.
  void Reserve(std::size_t nodes, std::size_t columns);

  /// Minimum over s ∈ [0, 1] of |c(s) − point| to the absolute `tolerance` [m] (> 0).
  /// `curve`: 3 × (n+1) control points, n ≥ 0, world frame [m].
  PointDistance ToPoint(const Eigen::Ref<const Eigen::Matrix3Xd>& curve,
                        const Eigen::Vector3d& point, double tolerance);

  /// Minimum over (s1, s2) ∈ [0, 1]² of |c1(s1) − c2(s2)| to the absolute `tolerance` [m].
  /// Degrees may differ (each ≥ 0).
  CurveDistance BetweenCurves(const Eigen::Ref<const Eigen::Matrix3Xd>& curve_1,
                              const Eigen::Ref<const Eigen::Matrix3Xd>& curve_2,
                              double tolerance);

 private:
  struct Node {
    double a1 = 0.0, b1 = 1.0;  // parameter interval of sub-curve 1
    double a2 = 0.0, b2 = 1.0;  // of sub-curve 2 (pairs only)
    double extent1 = 0.0, extent2 = 0.0;  // largest box side of each sub-curve [m]
  };
  using HeapEntry = std::pair<double, int>;  // (lower bound, slot)

  void Reset(std::size_t stride);
  int AllocateSlot();
  double* Slot(int slot) { return pool_.data() + static_cast<std::size_t>(slot) * stride_; }
  void PushOrDrop(double lower, int slot, double tolerance);
  void Drop(double lower, int slot);
  void PolishPoint(double* s);
  void PolishPair(double* s1, double* s2);
  void OfferPoint(double distance, double s);
  void OfferPair(double distance, double s1, double s2);

  int max_expansions_;
  std::size_t stride_ = 0;
  int cols1_ = 0;
  int cols2_ = 0;
  std::vector<double> curve1_;   // original curve 1 (minus the point), x-row, y-row, z-row
  std::vector<double> curve2_;   // original curve 2
  std::vector<double> scratch_;  // evaluation workspace
  std::vector<double> pool_;     // node slots: sub-curve(s), rows as above
  std::vector<Node> nodes_;
  std::vector<int> free_slots_;
  std::vector<HeapEntry> heap_;  // min-heap on the lower bound
  double best_ = 0.0;            // best attained distance (upper bound)
  double best_s1_ = 0.0;
  double best_s2_ = 0.0;
  double dropped_lower_ = 0.0;   // smallest lower bound of a dropped node
};

/// MinDistanceSolver::ToPoint with a thread-local workspace (no allocation in steady state).
PointDistance MinDistanceToPoint(const Eigen::Ref<const Eigen::Matrix3Xd>& curve,
                                 const Eigen::Vector3d& point, double tolerance);

/// MinDistanceSolver::BetweenCurves with a thread-local workspace.
CurveDistance MinDistanceBetweenCurves(const Eigen::Ref<const Eigen::Matrix3Xd>& curve_1,
                                       const Eigen::Ref<const Eigen::Matrix3Xd>& curve_2,
                                       double tolerance);

}  // namespace fleet::planner
