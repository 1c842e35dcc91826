#pragma once
/// Bernstein / Bézier algebra on Eigen.
///
/// A Bézier curve of degree n in R^d is stored as a d × (n+1) matrix whose columns are the
/// control points; a scalar Bernstein polynomial is a 1 × (n+1) row (BernsteinPolynomial).
/// The parameter is s ∈ [0, 1]; b^n_k(s) = C(n,k) s^k (1−s)^(n−k).
///
/// Everything here stays in the Bernstein basis (no conversion to the power basis): products
/// use C(m,i) C(n,j) / C(m+n,i+j), composition is de Casteljau's recursion with polynomial
/// arithmetic, subdivision is de Casteljau's triangle. These are convex combinations of the
/// input coefficients, hence numerically stable. A scalar polynomial is a 1-row curve, so every
/// curve operation also applies to scalars.
///
/// The algebra returns dynamically sized matrices (it allocates); the certified bounds in
/// bernstein_bounds.hpp and min_distance.hpp are the allocation-free inner loops.

#include <algorithm>
#include <array>
#include <cstddef>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace fleet::planner {

template <int Dim>
using ControlPoints = Eigen::Matrix<double, Dim, Eigen::Dynamic>;

/// A scalar Bernstein polynomial of degree n: its n+1 coefficients, as a row.
using BernsteinPolynomial = ControlPoints<1>;

namespace detail {

inline constexpr int kBinomialTableSize = 65;
using BinomialTable = std::array<std::array<double, kBinomialTableSize>, kBinomialTableSize>;

constexpr BinomialTable MakeBinomialTable() {
  BinomialTable table{};
  for (std::size_t n = 0; n < kBinomialTableSize; ++n) {
    table[n][0] = 1.0;
    for (std::size_t k = 1; k <= n; ++k) {
      table[n][k] = table[n - 1][k - 1] + (k < n ? table[n - 1][k] : 0.0);
    }
  }
  return table;
}

inline constexpr BinomialTable kBinomialTable = MakeBinomialTable();

/// The dynamic-width curve type with the row count of Derived.
template <typename Derived>
using CurveOf = ControlPoints<Derived::RowsAtCompileTime>;

/// f, f', f'' at s of the scalar Bernstein polynomial with `cols` ≥ 1 coefficients c, by de
/// Casteljau's algorithm stopped three points short. `scratch` holds `cols` doubles.
inline void EvaluateBernsteinDerivatives(const double* c, int cols, double s, double* scratch,
                                         double* f, double* f1, double* f2) {
  const int n = cols - 1;
  if (n <= 0) {
    *f = c[0];
    *f1 = 0.0;
    *f2 = 0.0;
    return;
  }
  const double r = 1.0 - s;
  std::copy(c, c + cols, scratch);
  for (int level = 1; level <= n - 2; ++level) {
    for (int k = 0; k + level <= n; ++k) scratch[k] = r * scratch[k] + s * scratch[k + 1];
  }
  if (n == 1) {
    *f = r * scratch[0] + s * scratch[1];
    *f1 = scratch[1] - scratch[0];
    *f2 = 0.0;
    return;
  }
  const double q0 = r * scratch[0] + s * scratch[1];
  const double q1 = r * scratch[1] + s * scratch[2];
  *f = r * q0 + s * q1;
  *f1 = n * (q1 - q0);
  *f2 = n * (n - 1) * (scratch[2] - 2.0 * scratch[1] + scratch[0]);
}

}  // namespace detail

/// Binomial coefficient C(n, k); 0 outside 0 ≤ k ≤ n. Exact in double for n ≤ 56.
inline double Binomial(int n, int k) {
  if (k < 0 || n < 0 || k > n) return 0.0;
  if (n < detail::kBinomialTableSize) {
    return detail::kBinomialTable[static_cast<std::size_t>(n)][static_cast<std::size_t>(k)];
  }
  k = std::min(k, n - k);
  double value = 1.0;
  for (int j = 1; j <= k; ++j) value = value * static_cast<double>(n - k + j) / j;
  return value;
}

/// Point of the curve at s by de Casteljau's algorithm (numerically stable for s ∈ [0, 1]).
/// Does not allocate for fixed-row curves of degree < 64. Precondition: at least one column.
template <typename Derived>
Eigen::Matrix<double, Derived::RowsAtCompileTime, 1> EvaluateBezier(
    const Eigen::MatrixBase<Derived>& control_points, double s) {
  const Eigen::Index rows = control_points.rows();
  const Eigen::Index cols = control_points.cols();
  Eigen::Matrix<double, Derived::RowsAtCompileTime, 1> result;
  result.resize(rows, 1);
  if (cols == 0) {
    result.setZero();
    return result;
  }
  constexpr Eigen::Index kStackColumns = 64;
  std::array<double, kStackColumns> stack_work{};
  std::vector<double> heap_work;
  double* work = stack_work.data();
  if (cols > kStackColumns) {
    heap_work.resize(static_cast<std::size_t>(cols));
    work = heap_work.data();
  }
  const double r = 1.0 - s;
  for (Eigen::Index row = 0; row < rows; ++row) {
    for (Eigen::Index k = 0; k < cols; ++k) work[k] = control_points(row, k);
    for (Eigen::Index level = 1; level < cols; ++level) {
      for (Eigen::Index k = 0; k < cols - level; ++k) work[k] = r * work[k] + s * work[k + 1];
    }
    result(row) = work[0];
  }
  return result;
}

namespace detail {
/// The hodograph's type: one column fewer, fixed-size when the curve's is (so that evaluating
/// a fixed-degree curve's derivatives never touches the heap), at least one column.
template <typename Derived>
using HodographOf =
    Eigen::Matrix<double, Derived::RowsAtCompileTime,
                  Derived::ColsAtCompileTime == Eigen::Dynamic
                      ? Eigen::Dynamic
                      : (Derived::ColsAtCompileTime > 1 ? Derived::ColsAtCompileTime - 1 : 1)>;
}  // namespace detail

/// Control points of the hodograph d/ds: n (P_{k+1} − P_k), degree n−1.
/// A degree-0 curve has the zero polynomial (one zero control point) as derivative.
template <typename Derived>
detail::HodographOf<Derived> DerivativeBezier(const Eigen::MatrixBase<Derived>& control_points) {
  const Eigen::Index n = control_points.cols() - 1;
  if (n <= 0) return detail::HodographOf<Derived>::Zero(control_points.rows(), 1);
  return static_cast<double>(n) *
         (control_points.rightCols(n) - control_points.leftCols(n));
}

/// The same curve written with degree n + r (r ≥ 0):
/// Q_k = Σ_j C(n,j) C(r,k−j) / C(n+r,k) P_j.
template <typename Derived>
detail::CurveOf<Derived> ElevateBezier(const Eigen::MatrixBase<Derived>& control_points, int r) {
  const int n = static_cast<int>(control_points.cols()) - 1;
  r = std::max(r, 0);
  detail::CurveOf<Derived> out = detail::CurveOf<Derived>::Zero(control_points.rows(), n + r + 1);
  for (int k = 0; k <= n + r; ++k) {
    const double denominator = Binomial(n + r, k);
    for (int j = std::max(0, k - r); j <= std::min(n, k); ++j) {
      out.col(k) += (Binomial(n, j) * Binomial(r, k - j) / denominator) * control_points.col(j);
    }
  }
  return out;
}

/// Product f(s) c(s) of a scalar Bernstein polynomial f (1 × (m+1)) and a curve c (degree n):
/// a curve of degree m + n with H_k = Σ_{i+j=k} C(m,i) C(n,j) / C(m+n,k) f_i C_j.
/// With a 1-row c this is the product of two scalar polynomials.
template <typename DerivedF, typename DerivedC>
detail::CurveOf<DerivedC> MultiplyBezier(const Eigen::MatrixBase<DerivedF>& scalar,
                                         const Eigen::MatrixBase<DerivedC>& curve) {
  eigen_assert(scalar.rows() == 1);
  const int m = static_cast<int>(scalar.cols()) - 1;
  const int n = static_cast<int>(curve.cols()) - 1;
  detail::CurveOf<DerivedC> out = detail::CurveOf<DerivedC>::Zero(curve.rows(), m + n + 1);
  for (int i = 0; i <= m; ++i) {
    const double weight_i = Binomial(m, i) * scalar(0, i);
    for (int j = 0; j <= n; ++j) {
      out.col(i + j) += (weight_i * Binomial(n, j) / Binomial(m + n, i + j)) * curve.col(j);
    }
  }
  return out;
}

/// Dot product a(s) · b(s) of two curves of the same dimension (degrees m, n): a scalar
/// polynomial of degree m + n, e.g. |p'(s)|² = DotBezier(p', p').
template <typename DerivedA, typename DerivedB>
BernsteinPolynomial DotBezier(const Eigen::MatrixBase<DerivedA>& a,
                              const Eigen::MatrixBase<DerivedB>& b) {
  eigen_assert(a.rows() == b.rows());
  const int m = static_cast<int>(a.cols()) - 1;
  const int n = static_cast<int>(b.cols()) - 1;
  BernsteinPolynomial out = BernsteinPolynomial::Zero(1, m + n + 1);
  for (int i = 0; i <= m; ++i) {
    const double binomial_i = Binomial(m, i);
    for (int j = 0; j <= n; ++j) {
      out(0, i + j) +=
          binomial_i * Binomial(n, j) / Binomial(m + n, i + j) * a.col(i).dot(b.col(j));
    }
  }
  return out;
}

/// a(s) + b(s), the lower-degree operand elevated to the common degree.
template <typename DerivedA, typename DerivedB>
detail::CurveOf<DerivedA> AddBezier(const Eigen::MatrixBase<DerivedA>& a,
                                    const Eigen::MatrixBase<DerivedB>& b) {
  eigen_assert(a.rows() == b.rows());
  const int degree = static_cast<int>(std::max(a.cols(), b.cols())) - 1;
  detail::CurveOf<DerivedA> out = ElevateBezier(a, degree - static_cast<int>(a.cols()) + 1);
  out += ElevateBezier(b, degree - static_cast<int>(b.cols()) + 1);
  return out;
}

/// a(s) − b(s), the lower-degree operand elevated to the common degree.
template <typename DerivedA, typename DerivedB>
detail::CurveOf<DerivedA> SubtractBezier(const Eigen::MatrixBase<DerivedA>& a,
                                         const Eigen::MatrixBase<DerivedB>& b) {
  eigen_assert(a.rows() == b.rows());
  const int degree = static_cast<int>(std::max(a.cols(), b.cols())) - 1;
  detail::CurveOf<DerivedA> out = ElevateBezier(a, degree - static_cast<int>(a.cols()) + 1);
  out -= ElevateBezier(b, degree - static_cast<int>(b.cols()) + 1);
  return out;
}

/// Composition c(ζ(τ)) of a curve c of degree n with a scalar Bernstein polynomial ζ of degree
/// m: a curve of degree n·m in τ (Eq. 12: a quintic path and the cubic ζ give degree 15).
/// Computed by de Casteljau's recursion with polynomial arithmetic,
/// Q^r_k(τ) = (1 − ζ(τ)) Q^{r−1}_k(τ) + ζ(τ) Q^{r−1}_{k+1}(τ), entirely in Bernstein form.
/// The identity holds for any ζ; it is a convex-combination scheme (best conditioned) when
/// ζ maps [0, 1] into [0, 1].
template <typename DerivedC, typename DerivedZ>
detail::CurveOf<DerivedC> ComposeBezier(const Eigen::MatrixBase<DerivedC>& curve,
                                        const Eigen::MatrixBase<DerivedZ>& zeta) {
  eigen_assert(zeta.rows() == 1);
  using Curve = detail::CurveOf<DerivedC>;
  const Eigen::Index n = curve.cols() - 1;
  const BernsteinPolynomial z = zeta;
  const BernsteinPolynomial one_minus_z = BernsteinPolynomial::Ones(1, z.cols()) - z;
  std::vector<Curve> level(static_cast<std::size_t>(n + 1));
  for (Eigen::Index k = 0; k <= n; ++k) level[static_cast<std::size_t>(k)] = curve.col(k);
  for (Eigen::Index r = 1; r <= n; ++r) {
    for (Eigen::Index k = 0; k + r <= n; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      level[uk] = MultiplyBezier(one_minus_z, level[uk]) + MultiplyBezier(z, level[uk + 1]);
    }
  }
  return level[0];
}

/// The two halves of the curve split at s ∈ [0, 1]: first on [0, s], second on [s, 1], each
/// reparameterised to [0, 1] (de Casteljau's triangle).
template <typename Derived>
std::pair<detail::CurveOf<Derived>, detail::CurveOf<Derived>> SubdivideBezier(
    const Eigen::MatrixBase<Derived>& control_points, double s) {
  using Curve = detail::CurveOf<Derived>;
  const Eigen::Index n = control_points.cols() - 1;
  Curve work = control_points;
  Curve left(control_points.rows(), n + 1);
  Curve right(control_points.rows(), n + 1);
  left.col(0) = work.col(0);
  right.col(n) = work.col(n);
  for (Eigen::Index level = 1; level <= n; ++level) {
    for (Eigen::Index k = 0; k + level <= n; ++k) {
      work.col(k) = (1.0 - s) * work.col(k) + s * work.col(k + 1);
    }
    left.col(level) = work.col(0);
    right.col(n - level) = work.col(n - level);
  }
  return {left, right};
}

/// Antiderivative F with F(0) = 0 and F' = c, degree n+1:
/// F_0 = 0, F_k = (1/(n+1)) Σ_{j<k} C_j. In particular F(1) = mean of the coefficients.
template <typename Derived>
detail::CurveOf<Derived> IntegrateBezier(const Eigen::MatrixBase<Derived>& control_points) {
  const Eigen::Index n = control_points.cols() - 1;
  detail::CurveOf<Derived> out =
      detail::CurveOf<Derived>::Zero(control_points.rows(), n + 2);
  const double scale = 1.0 / static_cast<double>(n + 1);
  for (Eigen::Index k = 1; k <= n + 1; ++k) {
    out.col(k) = out.col(k - 1) + scale * control_points.col(k - 1);
  }
  return out;
}

}  // namespace fleet::planner
