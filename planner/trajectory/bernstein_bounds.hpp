#pragma once
/// Certified extrema of scalar Bernstein polynomials on [0, 1] by best-first subdivision.
///
/// On every sub-interval the Bernstein coefficients bound the polynomial (convex-hull property):
/// min_k b_k ≤ f(s) ≤ max_k b_k, and the end coefficients are the values at the interval's
/// ends. For the maximum, the lower bound is the best value actually evaluated (interval ends,
/// subdivision points, a Newton polish of the best one), the upper bound the largest coefficient
/// of any interval not yet excluded; the interval with the largest upper bound is split at its
/// middle until upper − lower ≤ tolerance. This is how the speed (Eq. 9) and squared
/// acceleration (Eq. 11) limits are checked exactly rather than by sampling. Upper bounds are
/// raised by 1024 ulps of the largest coefficient to cover subdivision rounding, so the
/// tolerance must exceed ~2e-13 × max |b_k|.

#include <cstddef>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/bezier.hpp"

namespace fleet::planner {

/// A certified bracket of an extremum over s ∈ [0, 1].
/// For a maximum: `lower` is a value attained, at `s`; the true maximum is in [lower, upper].
/// For a minimum: `upper` is a value attained, at `s`; the true minimum is in [lower, upper].
/// `converged`: upper − lower ≤ tolerance (false only when the expansion budget ran out or the
/// input was empty; the bracket is still valid then).
struct BernsteinExtremum {
  double upper = 0.0;
  double lower = 0.0;
  double s = 0.0;
  bool converged = false;
  int expansions = 0;  ///< sub-intervals split
};

struct BernsteinRangeResult {
  BernsteinExtremum minimum;
  BernsteinExtremum maximum;
};

/// Reusable workspace: after the first calls have grown its buffers, Max/Min do not allocate.
/// Not thread-safe (one instance per thread).
class BernsteinBounder {
 public:
  static constexpr int kDefaultMaxExpansions = 100000;

  explicit BernsteinBounder(int max_expansions = kDefaultMaxExpansions);

  /// Maximum of Σ b_k B^n_k(s) over [0, 1] to the absolute `tolerance` (> 0).
  BernsteinExtremum Max(const Eigen::Ref<const BernsteinPolynomial>& coefficients,
                        double tolerance);
  /// Minimum of Σ b_k B^n_k(s) over [0, 1] to the absolute `tolerance` (> 0).
  BernsteinExtremum Min(const Eigen::Ref<const BernsteinPolynomial>& coefficients,
                        double tolerance);

 private:
  BernsteinExtremum Maximise(const Eigen::Ref<const BernsteinPolynomial>& coefficients,
                             double sign, double tolerance);
  int AllocateSlot();
  double* Slot(int slot) { return pool_.data() + static_cast<std::size_t>(slot) * stride_; }

  struct Node {  // the sub-interval [a, b] whose coefficients a slot holds
    double a = 0.0;
    double b = 0.0;
  };

  int max_expansions_;
  std::size_t stride_ = 0;
  std::vector<double> pool_;                    // coefficient slots, stride_ doubles each
  std::vector<Node> nodes_;                     // one per slot
  std::vector<int> free_slots_;
  std::vector<std::pair<double, int>> heap_;    // (upper bound, slot), max-heap
  std::vector<double> function_;                // sign · coefficients
  std::vector<double> scratch_;                 // evaluation workspace
};

/// Maximum of a scalar Bernstein polynomial on [0, 1] (thread-local workspace, no allocation
/// in steady state).
BernsteinExtremum MaxBernstein(const Eigen::Ref<const BernsteinPolynomial>& coefficients,
                               double tolerance);
/// Minimum of a scalar Bernstein polynomial on [0, 1].
BernsteinExtremum MinBernstein(const Eigen::Ref<const BernsteinPolynomial>& coefficients,
                               double tolerance);
/// Both.
BernsteinRangeResult BernsteinRange(const Eigen::Ref<const BernsteinPolynomial>& coefficients,
                                    double tolerance);

}  // namespace fleet::planner
