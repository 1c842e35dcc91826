#pragma once
/// One vehicle's transition flight (TransitionProblem::Flight) written once for any scalar type,
/// so that the same code gives the values (Scalar = double) and exact first derivatives by
/// forward-mode automatic differentiation (Scalar = Dual, Eigen's AutoDiffScalar with one
/// derivative per local variable of the vehicle). The double path of the solver keeps its own
/// implementation (PhQuinticHermiteInFrame, PhQuinticHermite); this one mirrors it operation for
/// operation, which generic_flight_test checks to rounding.
///
/// Local variables of a vehicle, in this order (TransitionProblem's FlightSet uses the same):
/// |d_i|/L, |d_f|/L, φ_0, φ_2, then ψ_i and ψ_f where they are variables, then T_d / T_ref.
///
/// Construction (Eqs. 2, 3–5, 7): unit tangents t = (cos γ cos ψ, cos γ sin ψ, sin γ); the spatial
/// PH quintic Hermite interpolant in the frame R_WL (quaternion form: A_0, A_2 the preimages of
/// d_i, d_f with free angles φ_0, φ_2, A_1 from the preimage of
/// c = 120 (p_f − p_i) − 15 (d_i + d_f) + 5 (A_0 i A_2* + A_2 i A_0*)); θ_0 = v_i/|d_i|,
/// θ_2 = v_f/|d_f|, θ_1 = 3/T_d − θ_0 − θ_2.

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

namespace fleet::planner::generic {

inline constexpr int kMaxLocal = 7;  ///< 4 shape variables, 2 free courses, T_d
using Gradient = Eigen::Matrix<double, kMaxLocal, 1>;
using Dual = Eigen::AutoDiffScalar<Gradient>;

inline double Value(double v) { return v; }
inline double Value(const Dual& v) { return v.value(); }

/// A variable with derivative e_k (k < kMaxLocal), or a constant for k < 0.
inline Dual Seed(double value, int k) {
  Dual d(value);
  d.derivatives().setZero();
  if (k >= 0) d.derivatives()(k) = 1.0;
  return d;
}

/// What the flight depends on besides its variables.
struct FlightConstants {
  Eigen::Matrix3d R_WL = Eigen::Matrix3d::Identity();  ///< the construction frame (x along the chord)
  Eigen::Vector3d p_start = Eigen::Vector3d::Zero();   ///< [m]
  Eigen::Vector3d p_goal = Eigen::Vector3d::Zero();    ///< [m]
  double v_start = 0.0;          ///< [m/s]
  double v_goal = 0.0;           ///< [m/s]
  double flight_path_start = 0.0;  ///< γ [rad]
  double flight_path_goal = 0.0;
  double length = 1.0;           ///< L_i [m]
  double reference_duration = 1.0;  ///< T_ref [s]
};

template <typename S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Quat = Eigen::Matrix<S, 4, 1>;  // (w, x, y, z)

template <typename S>
struct Flight {
  Eigen::Matrix<S, 3, 6> control_points;  ///< world frame [m]
  Eigen::Matrix<S, 3, 5> hodograph;       ///< world frame [m]
  Eigen::Matrix<S, 1, 5> sigma;           ///< parametric speed, Bernstein coefficients [m]
  std::array<S, 3> theta;                 ///< [1/s]
  S duration;                             ///< T_d [s]
  S arc_length;                           ///< [m]
};

template <typename S>
Quat<S> Multiply(const Quat<S>& a, const Quat<S>& b) {
  Quat<S> q;
  q(0) = a(0) * b(0) - a(1) * b(1) - a(2) * b(2) - a(3) * b(3);
  q(1) = a(0) * b(1) + a(1) * b(0) + a(2) * b(3) - a(3) * b(2);
  q(2) = a(0) * b(2) - a(1) * b(3) + a(2) * b(0) + a(3) * b(1);
  q(3) = a(0) * b(3) + a(1) * b(2) - a(2) * b(1) + a(3) * b(0);
  return q;
}

// Vector part of a i b* (i the unit quaternion (0, 1, 0, 0)).
template <typename S>
Vec3<S> ImageHalf(const Quat<S>& a, const Quat<S>& b) {
  Quat<S> ai;  // a i = (−a_x, a_w, a_z, −a_y)
  ai << -a(1), a(0), a(3), -a(2);
  Quat<S> b_conjugate;
  b_conjugate << b(0), -b(1), -b(2), -b(3);
  return Multiply(ai, b_conjugate).template tail<3>();
}

template <typename S>
Vec3<S> Image(const Quat<S>& a) {
  return ImageHalf(a, a);
}

template <typename S>
Vec3<S> Image(const Quat<S>& a, const Quat<S>& b) {
  return ImageHalf(a, b) + ImageHalf(b, a);
}

/// QuaternionPreimage (ph_quintic.hpp) for any scalar: A with A i A* = d, free angle φ.
template <typename S>
Quat<S> Preimage(const Vec3<S>& d, const S& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const double scale = std::max({std::abs(Value(d(0))), std::abs(Value(d(1))), std::abs(Value(d(2)))});
  Quat<S> q;
  if (!(scale > 0.0)) {
    for (int k = 0; k < 4; ++k) q(k) = S(0.0);
    return q;
  }
  const Vec3<S> u = d / S(scale);
  const S u_norm = sqrt(u.squaredNorm());
  const S length = S(scale) * u_norm;
  const S lambda = u(0) / u_norm;
  const S mu = u(1) / u_norm;
  const S nu = u(2) / u_norm;
  const S one_plus_lambda = Value(lambda) >= 0.0 ? S(1.0 + lambda) : S((mu * mu + nu * nu) / (1.0 - lambda));
  const S c = cos(phi);
  const S s = sin(phi);
  const S root_length = sqrt(length);
  if (!(Value(one_plus_lambda) > 0.0)) {
    q << S(0.0), S(0.0), root_length * c, -root_length * s;
    return q;
  }
  const S root_one_plus_lambda = sqrt(one_plus_lambda);
  const S front = root_length * root_one_plus_lambda / std::sqrt(2.0);
  const S side = root_length / (std::sqrt(2.0) * root_one_plus_lambda);
  q << -front * s, front * c, side * (mu * c + nu * s), side * (nu * c - mu * s);
  return q;
}

template <typename S>
Vec3<S> Rotate(const Eigen::Matrix3d& R, const Vec3<S>& v) {
  Vec3<S> out;
  for (int r = 0; r < 3; ++r) out(r) = R(r, 0) * v(0) + R(r, 1) * v(1) + R(r, 2) * v(2);
  return out;
}

/// The flight of one vehicle (TransitionProblem::Flight) from its variables.
template <typename S>
Flight<S> BuildFlight(const FlightConstants& k, const S& d_i_scaled, const S& d_f_scaled, const S& phi_0,
                      const S& phi_2, const S& course_start, const S& course_goal, const S& duration_scale) {
  using std::cos;
  using std::sin;
  const auto tangent = [](const S& course, double flight_path) {
    Vec3<S> t;
    t << std::cos(flight_path) * cos(course), std::cos(flight_path) * sin(course), S(std::sin(flight_path));
    return t;
  };
  const S magnitude_i = d_i_scaled * k.length;
  const S magnitude_f = d_f_scaled * k.length;
  const Eigen::Matrix3d R_LW = k.R_WL.transpose();
  const Vec3<S> d_i = Rotate<S>(R_LW, Vec3<S>(tangent(course_start, k.flight_path_start) * magnitude_i));
  const Vec3<S> d_f = Rotate<S>(R_LW, Vec3<S>(tangent(course_goal, k.flight_path_goal) * magnitude_f));
  const Eigen::Vector3d chord = R_LW * (k.p_goal - k.p_start);

  // PhQuinticHermite in the local frame (p_i = 0).
  const Quat<S> a0 = Preimage(d_i, phi_0);
  const Quat<S> a2 = Preimage(d_f, phi_2);
  Vec3<S> c = Vec3<S>(Image(a0, a2) * S(5.0)) - Vec3<S>((d_i + d_f) * S(15.0));
  for (int r = 0; r < 3; ++r) c(r) += 120.0 * chord(r);
  const Quat<S> root = Preimage(c, S(0.0));
  const Quat<S> a1 = root * S(0.25) - (a0 + a2) * S(0.75);

  Eigen::Matrix<S, 3, 5> w;
  w.col(0) = Image(a0);
  w.col(1) = Image(a0, a1) * S(0.5);
  w.col(2) = (Image(a0, a2) + Image(a1) * S(4.0)) / S(6.0);
  w.col(3) = Image(a1, a2) * S(0.5);
  w.col(4) = Image(a2);
  Flight<S> f;
  for (int col = 0; col < 5; ++col) f.hodograph.col(col) = Rotate<S>(k.R_WL, Vec3<S>(w.col(col)));
  // P_{k+1} = P_k + w_k/5 from both ends, rotated back and moved to p_i; exact end points.
  Eigen::Matrix<S, 3, 6> local;
  for (int r = 0; r < 3; ++r) {
    local(r, 0) = S(0.0);
    local(r, 5) = S(chord(r));
  }
  local.col(1) = local.col(0) + w.col(0) / S(5.0);
  local.col(4) = local.col(5) - w.col(4) / S(5.0);
  local.col(2) = local.col(1) + w.col(1) / S(5.0);
  local.col(3) = local.col(4) - w.col(3) / S(5.0);
  for (int col = 0; col < 6; ++col) {
    f.control_points.col(col) = Rotate<S>(k.R_WL, Vec3<S>(local.col(col)));
    for (int r = 0; r < 3; ++r) f.control_points(r, col) += k.p_start(r);
  }
  for (int r = 0; r < 3; ++r) {
    f.control_points(r, 0) = S(k.p_start(r));
    f.control_points(r, 5) = S(k.p_goal(r));
  }
  f.sigma(0) = a0.squaredNorm();
  f.sigma(1) = a0.dot(a1);
  f.sigma(2) = (S(2.0) * a1.squaredNorm() + a0.dot(a2)) / S(3.0);
  f.sigma(3) = a1.dot(a2);
  f.sigma(4) = a2.squaredNorm();
  f.arc_length = f.sigma.sum() / S(5.0);

  f.duration = duration_scale * k.reference_duration;
  f.theta[0] = k.v_start / magnitude_i;
  f.theta[2] = k.v_goal / magnitude_f;
  f.theta[1] = S(3.0) / f.duration - f.theta[0] - f.theta[2];  // ζ(1) = 1 (Eq. 5)
  return f;
}

/// ζ(τ), θ(τ) and dθ/dt_d of a timing law (Eqs. 4–5).
template <typename S>
struct TimingAt {
  S zeta;
  S theta;
  S theta_dot;
};

template <typename S>
TimingAt<S> EvaluateTiming(const std::array<S, 3>& th, const S& duration, double tau) {
  const double r = 1.0 - tau;
  const S c1 = th[0];
  const S c2 = th[0] + th[1];
  const S c3 = th[0] + th[1] + th[2];
  TimingAt<S> out;
  out.zeta = duration / S(3.0) * (c1 * (3.0 * r * r * tau) + c2 * (3.0 * r * tau * tau) + c3 * (tau * tau * tau));
  out.theta = th[0] * (r * r) + th[1] * (2.0 * r * tau) + th[2] * (tau * tau);
  out.theta_dot = ((th[1] - th[0]) * (2.0 * r) + (th[2] - th[1]) * (2.0 * tau)) / duration;
  return out;
}

/// de Casteljau evaluation of Bézier control points (columns) at s.
template <typename S, int Rows, int Cols>
Eigen::Matrix<S, Rows, 1> Casteljau(const Eigen::Matrix<S, Rows, Cols>& points, const S& s) {
  Eigen::Matrix<S, Rows, Cols> work = points;
  const S r = 1.0 - s;
  for (int level = 1; level < Cols; ++level) {
    for (int k = 0; k < Cols - level; ++k) {
      for (int row = 0; row < Rows; ++row) work(row, k) = r * work(row, k) + s * work(row, k + 1);
    }
  }
  return work.col(0);
}

/// Speed v(τ) = σ(ζ(τ)) θ(τ) [m/s] (Eq. 9).
template <typename S>
S SpeedAt(const Flight<S>& f, double tau) {
  const TimingAt<S> t = EvaluateTiming(f.theta, f.duration, tau);
  return Casteljau(f.sigma, t.zeta)(0) * t.theta;
}

/// Acceleration a(τ) = p''(ζ) θ² + p'(ζ) dθ/dt_d [m/s²], world frame (Eq. 10).
template <typename S>
Vec3<S> AccelerationAt(const Flight<S>& f, double tau) {
  const TimingAt<S> t = EvaluateTiming(f.theta, f.duration, tau);
  Eigen::Matrix<S, 3, 4> second;
  for (int k = 0; k < 4; ++k) second.col(k) = (f.hodograph.col(k + 1) - f.hodograph.col(k)) * S(4.0);
  const Vec3<S> p1 = Casteljau(f.hodograph, t.zeta);
  const Vec3<S> p2 = Casteljau(second, t.zeta);
  const S theta_squared = t.theta * t.theta;
  Vec3<S> a;
  for (int r = 0; r < 3; ++r) a(r) = p2(r) * theta_squared + p1(r) * t.theta_dot;
  return a;
}

/// |a(τ)|² [m²/s⁴] (Eq. 10).
template <typename S>
S AccelerationSquaredAt(const Flight<S>& f, double tau) {
  const Vec3<S> a = AccelerationAt(f, tau);
  S sum = S(0.0);
  for (int r = 0; r < 3; ++r) sum += a(r) * a(r);
  return sum;
}

/// p(ζ(τ)) [m] (the trajectory of Eq. 12 at τ).
template <typename S>
Vec3<S> PositionAtTime(const Flight<S>& f, double tau) {
  return Casteljau(f.control_points, EvaluateTiming(f.theta, f.duration, tau).zeta);
}

/// p(s) [m] (the path, spatial deconfliction).
template <typename S>
Vec3<S> PositionOnPath(const Flight<S>& f, double s) {
  return Casteljau(f.control_points, S(s));
}

}  // namespace fleet::planner::generic
