#include "planner/trajectory/timing_law.hpp"

namespace fleet::planner {

BernsteinPolynomial ThetaPolynomial(const TimingCoefficients& theta) {
  BernsteinPolynomial p(1, 3);
  p << theta[0], theta[1], theta[2];
  return p;
}

BernsteinPolynomial ZetaPolynomial(const TimingCoefficients& theta, double duration) {
  return duration * IntegrateBezier(ThetaPolynomial(theta));  // Eq. (5)
}

BernsteinPolynomial SpeedPolynomial(const Eigen::Ref<const BernsteinPolynomial>& sigma,
                                    const TimingCoefficients& theta, double duration) {
  const BernsteinPolynomial sigma_of_tau = ComposeBezier(sigma, ZetaPolynomial(theta, duration));
  return MultiplyBezier(ThetaPolynomial(theta), sigma_of_tau);  // Eq. (9)
}

BernsteinPolynomial SpeedPolynomial(const PhQuintic& path, const TimingCoefficients& theta,
                                    double duration) {
  return SpeedPolynomial(path.sigma, theta, duration);
}

ControlPoints<3> VelocityCurve(const Eigen::Ref<const Eigen::Matrix3Xd>& spatial,
                               const TimingCoefficients& theta, double duration) {
  const ControlPoints<3> hodograph_of_tau =
      ComposeBezier(DerivativeBezier(spatial), ZetaPolynomial(theta, duration));
  return MultiplyBezier(ThetaPolynomial(theta), hodograph_of_tau);
}

ControlPoints<3> AccelerationCurve(const Eigen::Ref<const Eigen::Matrix3Xd>& spatial,
                                   const TimingCoefficients& theta, double duration) {
  const BernsteinPolynomial zeta = ZetaPolynomial(theta, duration);
  const BernsteinPolynomial th = ThetaPolynomial(theta);
  const ControlPoints<3> first = DerivativeBezier(spatial);
  const ControlPoints<3> second = DerivativeBezier(first);
  // dθ/dt_d = θ'(τ)/T (a line in τ)
  const BernsteinPolynomial theta_dot = DerivativeBezier(th) / duration;
  const ControlPoints<3> normal_part = MultiplyBezier(MultiplyBezier(th, th), ComposeBezier(second, zeta));
  const ControlPoints<3> tangential_part = MultiplyBezier(theta_dot, ComposeBezier(first, zeta));
  return AddBezier(normal_part, tangential_part);  // Eq. (10), vector form
}

BernsteinPolynomial AccelerationSquaredPolynomial(
    const Eigen::Ref<const Eigen::Matrix3Xd>& spatial, const TimingCoefficients& theta,
    double duration) {
  const ControlPoints<3> a = AccelerationCurve(spatial, theta, duration);
  return DotBezier(a, a);  // Eq. (11)
}

ControlPoints<3> TrajectoryCurve(const Eigen::Ref<const Eigen::Matrix3Xd>& spatial,
                                 const TimingCoefficients& theta, double duration) {
  return ComposeBezier(spatial, ZetaPolynomial(theta, duration));  // Eq. (12)
}

ControlPoints<3> TrajectoryCurve(const Segment& segment) {
  Eigen::Matrix<double, 3, 6> spatial;
  for (int k = 0; k < 6; ++k) spatial.col(k) = segment.spatial[static_cast<std::size_t>(k)];
  return TrajectoryCurve(spatial, segment.timing, segment.duration);
}

ControlPoints<3> RelativeTrajectory(const Eigen::Ref<const Eigen::Matrix3Xd>& a,
                                    const Eigen::Ref<const Eigen::Matrix3Xd>& b) {
  return SubtractBezier(a, b);
}

Segment MakeSegment(const PhQuintic& path, const TimingCoefficients& theta, double duration) {
  Segment segment;
  segment.duration = duration;
  segment.timing = theta;
  for (int k = 0; k < 6; ++k) segment.spatial[static_cast<std::size_t>(k)] = path.control_points.col(k);
  return segment;
}

}  // namespace fleet::planner
