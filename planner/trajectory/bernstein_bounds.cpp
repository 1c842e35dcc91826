#include "planner/trajectory/bernstein_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fleet::planner {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kEpsilon = std::numeric_limits<double>::epsilon();
// Halving de Casteljau steps round each coefficient by ≤ 1 ulp per level; 1024 ulps of the
// largest coefficient covers ~60 levels with margin, so bounds stay valid in floating point.
constexpr double kRoundingSlackUlps = 1024.0;
constexpr int kPolishIterations = 40;

double MaxCoefficient(const double* c, int cols) { return *std::max_element(c, c + cols); }

}  // namespace

BernsteinBounder::BernsteinBounder(int max_expansions) : max_expansions_(max_expansions) {}

int BernsteinBounder::AllocateSlot() {
  if (!free_slots_.empty()) {
    const int slot = free_slots_.back();
    free_slots_.pop_back();
    return slot;
  }
  const int slot = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  pool_.resize(nodes_.size() * stride_);
  return slot;
}

BernsteinExtremum BernsteinBounder::Max(const Eigen::Ref<const BernsteinPolynomial>& coefficients,
                                        double tolerance) {
  return Maximise(coefficients, 1.0, tolerance);
}

BernsteinExtremum BernsteinBounder::Min(const Eigen::Ref<const BernsteinPolynomial>& coefficients,
                                        double tolerance) {
  return Maximise(coefficients, -1.0, tolerance);
}

BernsteinExtremum BernsteinBounder::Maximise(
    const Eigen::Ref<const BernsteinPolynomial>& coefficients, double sign, double tolerance) {
  BernsteinExtremum result;
  const int cols = static_cast<int>(coefficients.cols());
  if (cols == 0) {
    result.upper = kInfinity;
    result.lower = -kInfinity;
    return result;
  }
  const int n = cols - 1;
  stride_ = static_cast<std::size_t>(cols);
  nodes_.clear();
  free_slots_.clear();
  heap_.clear();
  pool_.clear();

  // Work on g = sign · f and maximise g.
  function_.resize(stride_);
  scratch_.resize(stride_);
  double scale = 0.0;
  for (int k = 0; k < cols; ++k) {
    function_[static_cast<std::size_t>(k)] = sign * coefficients(0, k);
    scale = std::max(scale, std::abs(coefficients(0, k)));
  }
  const double slack = kRoundingSlackUlps * kEpsilon * scale;
  double* scratch = scratch_.data();

  double best = function_[0];
  double best_s = 0.0;
  if (function_[static_cast<std::size_t>(n)] > best) {
    best = function_[static_cast<std::size_t>(n)];
    best_s = 1.0;
  }

  // Newton on g' = 0 from s, keeping only improvements of g (a lower bound is any value attained).
  auto polish = [&](double s) {
    double g = 0.0, g1 = 0.0, g2 = 0.0;
    detail::EvaluateBernsteinDerivatives(function_.data(), cols, s, scratch, &g, &g1, &g2);
    for (int iteration = 0; iteration < kPolishIterations; ++iteration) {
      if (!(g2 < 0.0)) break;  // not locally concave: leave it to the subdivision
      const double s_new = std::clamp(s - g1 / g2, 0.0, 1.0);
      if (s_new == s) break;
      double h = 0.0, h1 = 0.0, h2 = 0.0;
      detail::EvaluateBernsteinDerivatives(function_.data(), cols, s_new, scratch, &h, &h1, &h2);
      if (!(h > g)) break;
      s = s_new;
      g = h;
      g1 = h1;
      g2 = h2;
    }
    if (g > best) {
      best = g;
      best_s = s;
    }
  };
  if (n >= 2) {
    const double* g = function_.data();
    const int k_max = static_cast<int>(std::max_element(g, g + cols) - g);
    polish(static_cast<double>(k_max) / n);
  }
  double best_at_last_polish = best;

  const int root = AllocateSlot();
  std::copy(function_.begin(), function_.end(), Slot(root));
  nodes_[static_cast<std::size_t>(root)] = Node{0.0, 1.0};
  const double root_upper = MaxCoefficient(Slot(root), cols) + slack;
  double discarded_upper = -kInfinity;
  double upper = root_upper;
  bool converged = false;
  if (root_upper <= best + tolerance) {
    converged = true;
  } else {
    heap_.emplace_back(root_upper, root);
    for (;;) {
      if (heap_.empty()) {
        upper = -kInfinity;
        converged = true;
        break;
      }
      const double top_upper = heap_.front().first;
      if (top_upper <= best + tolerance) {
        upper = top_upper;
        converged = true;
        break;
      }
      if (result.expansions >= max_expansions_) {
        upper = top_upper;
        break;
      }
      std::pop_heap(heap_.begin(), heap_.end());
      const int slot = heap_.back().second;
      heap_.pop_back();
      ++result.expansions;

      const int left = AllocateSlot();  // may move pool_: take pointers afterwards
      double* right_c = Slot(slot);
      double* left_c = Slot(left);
      // In-place de Casteljau at 1/2: slot becomes the right half, the left half is collected.
      left_c[0] = right_c[0];
      for (int level = 1; level <= n; ++level) {
        for (int k = 0; k + level <= n; ++k) right_c[k] = 0.5 * (right_c[k] + right_c[k + 1]);
        left_c[level] = right_c[0];
      }
      const Node parent = nodes_[static_cast<std::size_t>(slot)];
      const double mid = 0.5 * (parent.a + parent.b);
      const double mid_value = right_c[0];
      if (mid_value > best) {
        best = mid_value;
        best_s = mid;
      }
      nodes_[static_cast<std::size_t>(left)] = Node{parent.a, mid};
      nodes_[static_cast<std::size_t>(slot)] = Node{mid, parent.b};
      for (const int child : {left, slot}) {
        const double child_upper = MaxCoefficient(Slot(child), cols) + slack;
        if (child_upper <= best + tolerance) {
          discarded_upper = std::max(discarded_upper, child_upper);
          free_slots_.push_back(child);
        } else {
          heap_.emplace_back(child_upper, child);
          std::push_heap(heap_.begin(), heap_.end());
        }
      }
      if (best > best_at_last_polish + tolerance) {
        polish(best_s);
        best_at_last_polish = best;
      }
    }
  }
  upper = std::max({upper, discarded_upper, best});
  converged = converged || upper - best <= tolerance;

  result.converged = converged;
  result.s = best_s;
  if (sign > 0.0) {
    result.upper = upper;
    result.lower = best;
  } else {
    result.upper = -best;
    result.lower = -upper;
  }
  return result;
}

BernsteinExtremum MaxBernstein(const Eigen::Ref<const BernsteinPolynomial>& coefficients,
                               double tolerance) {
  thread_local BernsteinBounder bounder;
  return bounder.Max(coefficients, tolerance);
}

BernsteinExtremum MinBernstein(const Eigen::Ref<const BernsteinPolynomial>& coefficients,
                               double tolerance) {
  thread_local BernsteinBounder bounder;
  return bounder.Min(coefficients, tolerance);
}

BernsteinRangeResult BernsteinRange(const Eigen::Ref<const BernsteinPolynomial>& coefficients,
                                    double tolerance) {
  return {MinBernstein(coefficients, tolerance), MaxBernstein(coefficients, tolerance)};
}

}  // namespace fleet::planner
