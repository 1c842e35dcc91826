#include "planner/trajectory/ph_quintic.hpp"

#include <cmath>

namespace fleet::planner {

namespace {

const Eigen::Quaterniond kI(0.0, 1.0, 0.0, 0.0);

double RealPartOfProductWithConjugate(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.coeffs().dot(b.coeffs());  // Re(a b*) = the 4-vector dot product
}

}  // namespace

Eigen::Vector3d QuaternionImage(const Eigen::Quaterniond& a) {
  return (a * kI * a.conjugate()).vec();
}

Eigen::Vector3d QuaternionImage(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return (a * kI * b.conjugate()).vec() + (b * kI * a.conjugate()).vec();
}

Eigen::Quaterniond QuaternionPreimage(const Eigen::Vector3d& d, double phi) {
  // Normalise by the largest component first so that tiny or huge |d| neither under- nor
  // overflows.
  const double scale = d.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return Eigen::Quaterniond(0.0, 0.0, 0.0, 0.0);
  const Eigen::Vector3d u = d / scale;
  const double u_norm = u.norm();
  const double length = scale * u_norm;  // |d|
  const double lambda = u.x() / u_norm;
  const double mu = u.y() / u_norm;
  const double nu = u.z() / u_norm;
  const double one_plus_lambda = lambda >= 0.0 ? 1.0 + lambda : (mu * mu + nu * nu) / (1.0 - lambda);
  const double c = std::cos(phi);
  const double s = std::sin(phi);
  const double root_length = std::sqrt(length);
  if (!(one_plus_lambda > 0.0)) {
    return Eigen::Quaterniond(0.0, 0.0, root_length * c, -root_length * s);
  }
  // √(|d|(1+λ)/2) · (…)/(1+λ) written as √(|d|/2) (…)/√(1+λ) to keep it well conditioned.
  const double root_one_plus_lambda = std::sqrt(one_plus_lambda);
  const double front = root_length * root_one_plus_lambda / std::sqrt(2.0);
  const double side = root_length / (std::sqrt(2.0) * root_one_plus_lambda);
  return Eigen::Quaterniond(-front * s, front * c, side * (mu * c + nu * s), side * (nu * c - mu * s));
}

PhQuintic PhQuinticHermite(const Eigen::Vector3d& p_i, const Eigen::Vector3d& p_f,
                           const Eigen::Vector3d& d_i, const Eigen::Vector3d& d_f, double phi_0,
                           double phi_2) {
  PhQuintic ph;
  const Eigen::Quaterniond a0 = QuaternionPreimage(d_i, phi_0);
  const Eigen::Quaterniond a2 = QuaternionPreimage(d_f, phi_2);
  const Eigen::Vector3d c = 120.0 * (p_f - p_i) - 15.0 * (d_i + d_f) + 5.0 * QuaternionImage(a0, a2);
  const Eigen::Quaterniond root = QuaternionPreimage(c, 0.0);
  Eigen::Quaterniond a1;
  a1.coeffs() = 0.25 * root.coeffs() - 0.75 * (a0.coeffs() + a2.coeffs());
  ph.quaternion_coefficients = {a0, a1, a2};

  ph.hodograph.col(0) = QuaternionImage(a0);
  ph.hodograph.col(1) = 0.5 * QuaternionImage(a0, a1);
  ph.hodograph.col(2) = (QuaternionImage(a0, a2) + 4.0 * QuaternionImage(a1)) / 6.0;
  ph.hodograph.col(3) = 0.5 * QuaternionImage(a1, a2);
  ph.hodograph.col(4) = QuaternionImage(a2);

  // P_{k+1} = P_k + w_k/5, built inwards from both ends so that the four Hermite conditions are
  // met to one rounding; the middle difference P_3 − P_2 = w_2/5 then holds to rounding.
  ph.control_points.col(0) = p_i;
  ph.control_points.col(5) = p_f;
  ph.control_points.col(1) = p_i + ph.hodograph.col(0) / 5.0;
  ph.control_points.col(4) = p_f - ph.hodograph.col(4) / 5.0;
  ph.control_points.col(2) = ph.control_points.col(1) + ph.hodograph.col(1) / 5.0;
  ph.control_points.col(3) = ph.control_points.col(4) - ph.hodograph.col(3) / 5.0;

  ph.sigma(0) = a0.squaredNorm();
  ph.sigma(1) = RealPartOfProductWithConjugate(a0, a1);
  ph.sigma(2) = (2.0 * a1.squaredNorm() + RealPartOfProductWithConjugate(a0, a2)) / 3.0;
  ph.sigma(3) = RealPartOfProductWithConjugate(a1, a2);
  ph.sigma(4) = a2.squaredNorm();
  ph.arc_length = ph.sigma.sum() / 5.0;
  return ph;
}

PhQuintic PlanarPhQuintic(const Eigen::Vector3d& origin, const Eigen::Vector3d& x_axis,
                          const Eigen::Vector3d& y_axis, std::complex<double> w0, std::complex<double> w1,
                          std::complex<double> w2) {
  using Complex = std::complex<double>;
  const auto world = [&](Complex z) { return Eigen::Vector3d(z.real() * x_axis + z.imag() * y_axis); };
  PhQuintic ph;
  const std::array<Complex, 5> h = {w0 * w0, w0 * w1, (2.0 * w1 * w1 + w0 * w2) / 3.0, w1 * w2, w2 * w2};
  for (int k = 0; k < 5; ++k) ph.hodograph.col(k) = world(h[static_cast<std::size_t>(k)]);
  ph.control_points.col(0) = origin;
  for (int k = 0; k < 5; ++k) ph.control_points.col(k + 1) = ph.control_points.col(k) + ph.hodograph.col(k) / 5.0;
  const auto dot = [](Complex a, Complex b) { return (a * std::conj(b)).real(); };
  ph.sigma << std::norm(w0), dot(w0, w1), (2.0 * std::norm(w1) + dot(w0, w2)) / 3.0, dot(w1, w2), std::norm(w2);
  ph.arc_length = ph.sigma.sum() / 5.0;
  // u + v k in the plane's frame (i = x_axis, j = y_axis, k = their cross product) gives
  // (u + v k) i (u + v k)* = (u² − v²) i + 2uv j = w²; rotated, the same in the world frame.
  Eigen::Matrix3d R;
  R << x_axis, y_axis, x_axis.cross(y_axis);
  const Eigen::Quaterniond q(R);
  const auto lift = [&](Complex w) { return q * Eigen::Quaterniond(w.real(), 0.0, 0.0, w.imag()); };
  ph.quaternion_coefficients = {lift(w0), lift(w1), lift(w2)};
  return ph;
}

}  // namespace fleet::planner
