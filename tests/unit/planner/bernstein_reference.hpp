#pragma once
// Independent reference computations for the planner maths tests: the explicit Bernstein sum
// Σ C(n,k) s^k (1−s)^(n−k) P_k (not de Casteljau), random fixed-seed curves, and dense-sampling
// minimisers with local refinement. Nothing here uses planner/core.

#include <algorithm>
#include <array>
#include <tuple>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Core>

namespace fleet::planner::testing {

inline double ReferenceBinomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  long double value = 1.0L;
  for (int j = 1; j <= k; ++j) value = value * (n - k + j) / j;
  return static_cast<double>(value);
}

/// Σ_k C(n,k) s^k (1−s)^(n−k) P_k: the textbook definition (powers by repeated
/// multiplication, degree ≤ 63).
template <typename Derived>
Eigen::VectorXd ExplicitBernstein(const Eigen::MatrixBase<Derived>& points, double s) {
  const int n = static_cast<int>(points.cols()) - 1;
  std::array<double, 64> s_power{};
  std::array<double, 64> r_power{};
  s_power[0] = r_power[0] = 1.0;
  for (int k = 1; k <= n; ++k) {
    s_power[static_cast<std::size_t>(k)] = s_power[static_cast<std::size_t>(k - 1)] * s;
    r_power[static_cast<std::size_t>(k)] = r_power[static_cast<std::size_t>(k - 1)] * (1.0 - s);
  }
  Eigen::VectorXd value = Eigen::VectorXd::Zero(points.rows());
  for (int k = 0; k <= n; ++k) {
    value += ReferenceBinomial(n, k) * s_power[static_cast<std::size_t>(k)] *
             r_power[static_cast<std::size_t>(n - k)] * points.col(k).template cast<double>();
  }
  return value;
}

template <typename Derived>
double ExplicitScalar(const Eigen::MatrixBase<Derived>& coefficients, double s) {
  return ExplicitBernstein(coefficients, s)(0);
}

/// A scalar polynomial evaluated by the explicit sum without allocation (for dense sampling).
class ExplicitPolynomial {
 public:
  explicit ExplicitPolynomial(const Eigen::MatrixXd& coefficients) : c_(coefficients.row(0)) {
    for (int k = 0; k < c_.size(); ++k) {
      binomials_[static_cast<std::size_t>(k)] = ReferenceBinomial(static_cast<int>(c_.size()) - 1, k);
    }
  }
  double operator()(double s) const {
    const int n = static_cast<int>(c_.size()) - 1;
    std::array<double, 64> r_power{};
    r_power[0] = 1.0;
    for (int k = 1; k <= n; ++k) r_power[static_cast<std::size_t>(k)] = r_power[static_cast<std::size_t>(k - 1)] * (1.0 - s);
    double value = 0.0;
    double s_power = 1.0;
    for (int k = 0; k <= n; ++k) {
      value += binomials_[static_cast<std::size_t>(k)] * s_power * r_power[static_cast<std::size_t>(n - k)] * c_(k);
      s_power *= s;
    }
    return value;
  }

 private:
  Eigen::RowVectorXd c_;
  std::array<double, 64> binomials_{};
};

/// A 3-D curve evaluated by the explicit sum without allocation (for dense sampling).
class ExplicitCurve {
 public:
  explicit ExplicitCurve(const Eigen::MatrixXd& points) : points_(points) {
    for (int k = 0; k < points.cols(); ++k) {
      binomials_[static_cast<std::size_t>(k)] = ReferenceBinomial(static_cast<int>(points.cols()) - 1, k);
    }
  }
  Eigen::Vector3d operator()(double s) const {
    const int n = static_cast<int>(points_.cols()) - 1;
    std::array<double, 64> r_power{};
    r_power[0] = 1.0;
    for (int k = 1; k <= n; ++k) r_power[static_cast<std::size_t>(k)] = r_power[static_cast<std::size_t>(k - 1)] * (1.0 - s);
    Eigen::Vector3d value = Eigen::Vector3d::Zero();
    double s_power = 1.0;
    for (int k = 0; k <= n; ++k) {
      value += binomials_[static_cast<std::size_t>(k)] * s_power * r_power[static_cast<std::size_t>(n - k)] *
               points_.col(k).head<3>();
      s_power *= s;
    }
    return value;
  }

 private:
  Eigen::MatrixXd points_;
  std::array<double, 64> binomials_{};
};

inline Eigen::MatrixXd RandomCurve(std::mt19937& rng, int rows, int degree, double half_width) {
  std::uniform_real_distribution<double> u(-half_width, half_width);
  Eigen::MatrixXd m(rows, degree + 1);
  for (int k = 0; k <= degree; ++k) {
    for (int r = 0; r < rows; ++r) m(r, k) = u(rng);
  }
  return m;
}

/// Minimises f on [0, 1]: `samples` uniform samples, then golden-section refinement in the
/// bracket around each of the best few samples that are local minima. Returns {f_min, s}.
inline std::pair<double, double> DenseMinimum1d(const std::function<double(double)>& f,
                                                int samples = 100000) {
  std::vector<double> values(static_cast<std::size_t>(samples) + 1);
  for (int i = 0; i <= samples; ++i) values[static_cast<std::size_t>(i)] = f(static_cast<double>(i) / samples);
  double best = std::numeric_limits<double>::infinity();
  double best_s = 0.0;
  for (int i = 0; i <= samples; ++i) {
    const double v = values[static_cast<std::size_t>(i)];
    const bool local_min = (i == 0 || v <= values[static_cast<std::size_t>(i - 1)]) &&
                           (i == samples || v <= values[static_cast<std::size_t>(i + 1)]);
    if (!local_min) continue;
    double lo = std::max(0.0, static_cast<double>(i - 1) / samples);
    double hi = std::min(1.0, static_cast<double>(i + 1) / samples);
    const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = hi - ratio * (hi - lo);
    double x2 = lo + ratio * (hi - lo);
    double f1 = f(x1);
    double f2 = f(x2);
    for (int it = 0; it < 80 && hi - lo > 1e-15; ++it) {
      if (f1 < f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - ratio * (hi - lo);
        f1 = f(x1);
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + ratio * (hi - lo);
        f2 = f(x2);
      }
    }
    for (const double x : {lo, hi, x1, x2, static_cast<double>(i) / samples}) {
      const double v2 = f(x);
      if (v2 < best) {
        best = v2;
        best_s = x;
      }
    }
  }
  return {best, best_s};
}

/// min_{s,t} |c1(s) − c2(t)|: both curves sampled at `samples`+1 points, all pairs compared,
/// the best few local minima of the grid refined by compass search down to 1e-13 in (s, t).
/// Returns {distance, s, t}.
inline std::tuple<double, double, double> DenseCurveDistance(const Eigen::MatrixXd& c1,
                                                             const Eigen::MatrixXd& c2,
                                                             int samples = 1000, int refine = 8) {
  const ExplicitCurve e1(c1);
  const ExplicitCurve e2(c2);
  const int g1 = c1.cols() > 1 ? samples : 0;  // a degree-0 curve needs one sample
  const int g2 = c2.cols() > 1 ? samples : 0;
  std::vector<Eigen::Vector3d> p1, p2;
  for (int i = 0; i <= g1; ++i) p1.push_back(e1(g1 ? static_cast<double>(i) / g1 : 0.0));
  for (int j = 0; j <= g2; ++j) p2.push_back(e2(g2 ? static_cast<double>(j) / g2 : 0.0));
  std::vector<double> values(p1.size() * p2.size());
  auto at = [&](int i, int j) -> double& { return values[static_cast<std::size_t>(i) * p2.size() + static_cast<std::size_t>(j)]; };
  for (int i = 0; i <= g1; ++i) {
    for (int j = 0; j <= g2; ++j) at(i, j) = (p1[static_cast<std::size_t>(i)] - p2[static_cast<std::size_t>(j)]).squaredNorm();
  }
  struct Candidate {
    double value;
    double s;
    double t;
  };
  std::vector<Candidate> candidates;
  for (int i = 0; i <= g1; ++i) {
    for (int j = 0; j <= g2; ++j) {
      const double v = at(i, j);
      bool local_min = true;
      for (int di = -1; di <= 1 && local_min; ++di) {
        for (int dj = -1; dj <= 1; ++dj) {
          const int a = i + di;
          const int b = j + dj;
          if (a < 0 || b < 0 || a > g1 || b > g2 || (di == 0 && dj == 0)) continue;
          if (at(a, b) < v) {
            local_min = false;
            break;
          }
        }
      }
      if (local_min) {
        candidates.push_back({std::sqrt(v), g1 ? static_cast<double>(i) / g1 : 0.0,
                              g2 ? static_cast<double>(j) / g2 : 0.0});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.value < b.value; });
  if (static_cast<int>(candidates.size()) > refine) candidates.resize(static_cast<std::size_t>(refine));
  auto f = [&](double s, double t) { return (e1(s) - e2(t)).norm(); };
  Candidate best{std::numeric_limits<double>::infinity(), 0.0, 0.0};
  for (Candidate c : candidates) {
    double step = 1.0 / samples;
    while (step > 1e-13) {
      bool improved = false;
      for (const auto& [ds, dt] : {std::pair{1.0, 0.0}, std::pair{-1.0, 0.0}, std::pair{0.0, 1.0},
                                   std::pair{0.0, -1.0}, std::pair{1.0, 1.0}, std::pair{-1.0, -1.0},
                                   std::pair{1.0, -1.0}, std::pair{-1.0, 1.0}}) {
        const double s = std::clamp(c.s + ds * step, 0.0, 1.0);
        const double t = std::clamp(c.t + dt * step, 0.0, 1.0);
        const double v = f(s, t);
        if (v < c.value) {
          c = {v, s, t};
          improved = true;
        }
      }
      if (!improved) step *= 0.5;
    }
    if (c.value < best.value) best = c;
  }
  return {best.value, best.s, best.t};
}

}  // namespace fleet::planner::testing
