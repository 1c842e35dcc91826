#include "simulator/core/integrator.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "simulator/core/rigid_body.hpp"

namespace fleet::sim {
namespace {

Eigen::Matrix<double, 17, 1> Flatten(const RigidBodyState& x) {
  Eigen::Matrix<double, 17, 1> v;
  v << x.p_W, x.v_W, x.q_WB.coeffs(), x.w_B, x.rotor_speeds;
  return v;
}

RigidBodyState Integrate(const RigidBody& body, RigidBodyState x, const Eigen::Vector4d& u,
                         double duration, int steps) {
  const double h = duration / steps;
  for (int k = 0; k < steps; ++k) x = Rk4Step(body, x, u, h);
  return x;
}

// A state that exercises every term: tilted, moving, tumbling, rotors off their commands.
RigidBodyState Busy() {
  RigidBodyState x;
  x.p_W = Eigen::Vector3d(1.0, -2.0, 5.0);
  x.v_W = Eigen::Vector3d(2.0, 1.0, -0.5);
  x.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1.0, 1.0, 0.3).normalized()));
  x.w_B = Eigen::Vector3d(0.8, -0.6, 1.5);
  x.rotor_speeds = Eigen::Vector4d(600.0, 700.0, 650.0, 720.0);
  return x;
}

const Eigen::Vector4d kCommands(680.0, 640.0, 700.0, 660.0);

TEST(Rk4, FourthOrderConvergence) {
  AirframeSpec a;
  a.inertia = Eigen::Vector3d(0.02, 0.03, 0.05);  // asymmetric: Euler's coupling is active
  const RigidBody body(a);
  constexpr double kDuration = 0.5;
  // h = 5, 2.5, 1.25 ms: h/τ_m ≤ 0.25 keeps RK4 in its asymptotic regime for the 20 ms motor
  // lag (at h = 10 ms the ratio is still ~19), and the finest difference (~3e-8) stays far
  // above round-off (~1e-11 on rotor speeds of ~700 rad/s).
  const Eigen::VectorXd x1 = Flatten(Integrate(body, Busy(), kCommands, kDuration, 100));
  const Eigen::VectorXd x2 = Flatten(Integrate(body, Busy(), kCommands, kDuration, 200));
  const Eigen::VectorXd x4 = Flatten(Integrate(body, Busy(), kCommands, kDuration, 400));
  const double e_coarse = (x1 - x2).norm();
  const double e_fine = (x2 - x4).norm();
  const double ratio = e_coarse / e_fine;
  // Halving h divides a p-th order error by 2^p = 16; the band allows higher-order terms.
  EXPECT_GT(ratio, 14.0) << "e_coarse " << e_coarse << " e_fine " << e_fine;
  EXPECT_LT(ratio, 18.5) << "e_coarse " << e_coarse << " e_fine " << e_fine;
  EXPECT_GT(e_fine, 1e-9);  // the test measured truncation, not round-off
}

TEST(Rk4, MatchesFineReferenceAtTheDefaultStep) {
  const RigidBody body(AirframeSpec{});
  const Eigen::VectorXd reference = Flatten(Integrate(body, Busy(), kCommands, 1.0, 16000));
  const Eigen::VectorXd at_1ms = Flatten(Integrate(body, Busy(), kCommands, 1.0, 1000));
  // 1 ms RK4 on dynamics with a 20 ms time constant: relative error ~ (h/τ)^4 ≈ 6e-6 at most.
  EXPECT_LT((at_1ms - reference).norm() / reference.norm(), 1e-6);
}

TEST(Rk4, ConstantSpinMatchesClosedFormAndStaysUnit) {
  const RigidBody body(AirframeSpec{});
  RigidBodyState x;
  x.rotor_speeds.setConstant(body.HoverRotorSpeed());  // no rotor torque
  x.w_B = Eigen::Vector3d(2.0, 0.0, 0.0);              // principal axis: no gyroscopic torque
  const RigidBodyState end = Integrate(body, x, x.rotor_speeds, 1.0, 1000);
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitX()));
  EXPECT_LT(end.q_WB.angularDistance(expected), 1e-10);
  EXPECT_NEAR(end.q_WB.norm(), 1.0, 1e-15);
  EXPECT_NEAR((end.w_B - x.w_B).norm(), 0.0, 1e-12);
}

// On the linear motor lag ω̇ = (c − ω)/τ, one RK4 step multiplies ω − c by exactly the
// degree-4 Taylor polynomial of e^z, z = −h/τ: a closed form for the integrator itself.
TEST(Rk4, MotorLagMatchesTheRk4AmplificationFactorAndTheExponential) {
  const AirframeSpec a;
  const RigidBody body(a);
  RigidBodyState x;
  x.rotor_speeds.setConstant(300.0);
  const Eigen::Vector4d u(900.0, 300.0, 2000.0, 150.0);
  constexpr int kSteps = 50;
  constexpr double kH = 0.001;
  const RigidBodyState end = Integrate(body, x, u, kSteps * kH, kSteps);
  const double z = -kH / a.motor_time_constant;
  const double factor = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
  for (int i = 0; i < 4; ++i) {
    const double target = std::clamp(u[i], a.rotor_speed_min, a.rotor_speed_max);
    const double rk4 = target + (300.0 - target) * std::pow(factor, kSteps);
    const double exact = target + (300.0 - target) * std::exp(kSteps * z);
    EXPECT_NEAR(end.rotor_speeds[i], rk4, 1e-9 * 1000.0) << "rotor " << i;  // round-off only
    // Global error ≤ n |z|⁵/120 |ω0 − c| = 50 · 2.6e-9 · |ω0 − c|.
    EXPECT_NEAR(end.rotor_speeds[i], exact, kSteps * std::pow(-z, 5) / 120.0 * std::abs(300.0 - target))
        << "rotor " << i;
  }
}

}  // namespace
}  // namespace fleet::sim
