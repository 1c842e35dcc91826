#pragma once
/// Spatial Pythagorean-hodograph (PH) quintic Hermite interpolation in quaternion form
/// (Farouki, "Pythagorean-Hodograph Curves", 2008; Farouki, Giannelli, Manni, Sestini 2008).
///
/// The hodograph is p'(ζ) = A(ζ) i A*(ζ) with the quadratic quaternion polynomial
/// A(ζ) = A_0 b²_0(ζ) + A_1 b²_1(ζ) + A_2 b²_2(ζ); hence |p'(ζ)| = σ(ζ) = |A(ζ)|², a quartic
/// polynomial, and the arc length has a closed form (Eq. 2; docs/equations.md).
///
/// Hermite data: p(0) = p_i, p(1) = p_f, p'(0) = d_i, p'(1) = d_f (d in metres per unit ζ).
///   A_0 = Q(d_i, φ_0),  A_2 = Q(d_f, φ_2),  A_1 = −¾ (A_0 + A_2) + ¼ Q(c, 0),
///   c = 120 (p_f − p_i) − 15 (d_i + d_f) + 5 (A_0 i A_2* + A_2 i A_0*),
/// where Q(d, φ) is the one-parameter family of quaternions with Q i Q* = d (QuaternionPreimage).
/// Multiplying all three A_k on the right by exp(iψ) leaves the curve unchanged, so the angle
/// of the middle solution is fixed to 0 without loss of generality and φ_0, φ_2 are the two
/// free angles (the optimiser's shape variables).
///
/// With collinear data d_i = λ_i Δp, d_f = λ_f Δp (λ > 0, Δp = p_f − p_i) and
/// 120 − 15 (λ_i + λ_f) + 10 √(λ_i λ_f) > 0, φ_0 = φ_2 = 0 gives the straight segment (A(ζ) is a
/// real multiple of one quaternion); with d_i = d_f = Δp it is p(ζ) = p_i + ζ Δp. (When that
/// number is negative the end speeds are too large for a monotone straight path and every
/// member of the family leaves the line.)

#include <array>
#include <complex>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fleet::planner {

struct PhQuintic {
  /// P_0..P_5 (Eq. 2), world frame [m]. P_0 = p_i and P_5 = p_f exactly; P_1 = p_i + d_i/5 and
  /// P_4 = p_f − d_f/5 to one rounding; P_2, P_3 are built from both ends, so the hodograph of the
  /// control points, 5 (P_{k+1} − P_k), equals `hodograph` to rounding.
  Eigen::Matrix<double, 3, 6> control_points = Eigen::Matrix<double, 3, 6>::Zero();
  /// p'(ζ) = Σ w_k b⁴_k(ζ): w_0 = A_0iA_0*, w_1 = (A_0iA_1* + A_1iA_0*)/2,
  /// w_2 = (A_0iA_2* + 4A_1iA_1* + A_2iA_0*)/6, w_3 = (A_1iA_2* + A_2iA_1*)/2, w_4 = A_2iA_2* [m].
  Eigen::Matrix<double, 3, 5> hodograph = Eigen::Matrix<double, 3, 5>::Zero();
  /// σ(ζ) = |p'(ζ)| = Σ σ_k b⁴_k(ζ): σ_0 = |A_0|², σ_1 = Re(A_0 A_1*),
  /// σ_2 = (2|A_1|² + Re(A_0 A_2*))/3, σ_3 = Re(A_1 A_2*), σ_4 = |A_2|² [m].
  Eigen::Matrix<double, 1, 5> sigma = Eigen::Matrix<double, 1, 5>::Zero();
  /// A_0, A_1, A_2 [√m].
  std::array<Eigen::Quaterniond, 3> quaternion_coefficients{
      Eigen::Quaterniond(0, 0, 0, 0), Eigen::Quaterniond(0, 0, 0, 0),
      Eigen::Quaterniond(0, 0, 0, 0)};
  /// ∫₀¹ σ(ζ) dζ = (σ_0 + … + σ_4)/5 [m].
  double arc_length = 0.0;
};

/// A i A* for a quaternion A: the vector |A|² R(A/|A|) e_x.
Eigen::Vector3d QuaternionImage(const Eigen::Quaterniond& a);

/// The symmetrised product (A i B* + B i A*) — a pure vector.
Eigen::Vector3d QuaternionImage(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

/// Q(d, φ) with Q i Q* = d (Farouki's form, d/|d| = (λ, μ, ν)):
///   Q = √(|d|(1+λ)/2) (−sin φ + cos φ i + (μ cos φ + ν sin φ)/(1+λ) j
///                          + (ν cos φ − μ sin φ)/(1+λ) k)  =  Q(d, 0) exp(iφ).
/// 1 + λ is computed without cancellation ((μ² + ν²)/(1 − λ) for λ < 0). For d exactly along
/// −x (λ = −1, no unique limit) it returns the limit from the +y side, √|d| (cos φ j − sin φ k).
/// For d = 0 it returns the zero quaternion (no NaN).
Eigen::Quaterniond QuaternionPreimage(const Eigen::Vector3d& d, double phi);

/// The PH quintic Hermite interpolant of p(0) = p_i, p(1) = p_f, p'(0) = d_i, p'(1) = d_f
/// [m, m per unit ζ], with free angles φ_0, φ_2 [rad]. Never NaN for finite input:
/// a zero end derivative gives A_0 = 0 (resp. A_2 = 0), i.e. the curve starts (ends) with zero
/// parametric speed and the direction there is not prescribed; p_i = p_f with zero derivatives
/// gives the constant curve.
PhQuintic PhQuinticHermite(const Eigen::Vector3d& p_i, const Eigen::Vector3d& p_f,
                           const Eigen::Vector3d& d_i, const Eigen::Vector3d& d_f, double phi_0,
                           double phi_2);

/// The planar PH quintic (Farouki's complex form) in the plane through `origin` spanned by the
/// orthonormal `x_axis`, `y_axis`: p'(ζ) = w(ζ)², w(ζ) = w_0 b²_0 + w_1 b²_1 + w_2 b²_2 (complex,
/// [√m]), p(0) = origin. P_1 = P_0 + w_0²/5, P_2 = P_1 + w_0w_1/5, P_3 = P_2 + (2w_1² + w_0w_2)/15,
/// P_4 = P_3 + w_1w_2/5, P_5 = P_4 + w_2²/5; σ = |w|². Its quaternion coefficients are the
/// complex ones (u + v k) rotated into the world frame, so every field means what it does for
/// PhQuinticHermite. Zero curvature at ζ = 0 iff w_1/w_0 is real; σ'(0) = 0 iff w_1 = w_0.
PhQuintic PlanarPhQuintic(const Eigen::Vector3d& origin, const Eigen::Vector3d& x_axis,
                          const Eigen::Vector3d& y_axis, std::complex<double> w0, std::complex<double> w1,
                          std::complex<double> w2);

}  // namespace fleet::planner
