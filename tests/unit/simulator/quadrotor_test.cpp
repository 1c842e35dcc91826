#include "simulator/core/quadrotor.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "tests/unit/simulator/allocation_counter.hpp"

namespace fleet::sim {
namespace {

constexpr double kDtCtrl = 0.01;
constexpr double kDtPhys = 0.001;
constexpr double kG = 9.81;

double TiltAngle(const Eigen::Quaterniond& q_WB) {
  return std::acos(std::clamp(q_WB.toRotationMatrix()(2, 2), -1.0, 1.0));
}

TEST(Quadrotor, StartsInHoverEquilibrium) {
  const AirframeSpec a;
  const Quadrotor quad(a, AutopilotSpec{}, Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_DOUBLE_EQ(quad.HoverThrust(), a.mass * kG);
  EXPECT_EQ(quad.state().p_W, Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(quad.state().v_W, Eigen::Vector3d::Zero());
  EXPECT_EQ(quad.state().w_B, Eigen::Vector3d::Zero());
  EXPECT_NEAR(quad.state().q_WB.angularDistance(Eigen::Quaterniond::Identity()), 0.0, 1e-15);
  const double w_h = quad.HoverRotorSpeed();
  EXPECT_NEAR(4.0 * a.thrust_coefficient * w_h * w_h, a.mass * kG, 1e-12);
  EXPECT_EQ(quad.state().rotor_speeds, Eigen::Vector4d::Constant(w_h));
}

TEST(Quadrotor, HoverHoldsForTenSeconds) {
  Quadrotor quad(AirframeSpec{}, AutopilotSpec{}, Eigen::Vector3d(0.0, 0.0, 5.0));
  const ThrustRateCommand hover{quad.HoverThrust(), Eigen::Vector3d::Zero()};
  for (int k = 0; k < 1000; ++k) quad.Advance(hover, kDtCtrl, kDtPhys);
  constexpr double kMaxDrift = 0.01;    // [m], the requirement
  constexpr double kMaxTilt = 1e-6;     // [rad]; nothing excites attitude, so only round-off
  EXPECT_LT((quad.state().p_W - Eigen::Vector3d(0.0, 0.0, 5.0)).norm(), kMaxDrift);
  EXPECT_LT(TiltAngle(quad.state().q_WB), kMaxTilt);
  EXPECT_LT(quad.state().w_B.norm(), 1e-9);
}

// Zero thrust with ω_min = 0: the rotors spin down as ω_h e^{−t/τ}, so the thrust is
// m g e^{−2t/τ} and, without drag, exactly
//   v_z(t) = −g t + (g τ/2)(1 − e^{−2t/τ}),  z(t) = z0 − ½ g t² + (g τ/2)(t − (τ/2)(1 − e^{−2t/τ})).
TEST(Quadrotor, FreeFallMatchesGravity) {
  AirframeSpec a;
  a.rotor_speed_min = 0.0;
  a.linear_drag.setZero();
  constexpr double kZ0 = 100.0;
  Quadrotor quad(a, AutopilotSpec{}, Eigen::Vector3d(0.0, 0.0, kZ0));
  const ThrustRateCommand off{0.0, Eigen::Vector3d::Zero()};
  const double tau = a.motor_time_constant;
  for (int k = 1; k <= 200; ++k) {
    quad.Advance(off, kDtCtrl, kDtPhys);
    const double t = k * kDtCtrl;
    const double decay = 1.0 - std::exp(-2.0 * t / tau);
    const double z = kZ0 - 0.5 * kG * t * t + 0.5 * kG * tau * (t - 0.5 * tau * decay);
    const double v_z = -kG * t + 0.5 * kG * tau * decay;
    // RK4 at h/τ = 0.05 integrates the exponential to ~1e-9 relative per step.
    ASSERT_NEAR(quad.state().p_W.z(), z, 1e-6) << "t = " << t;
    ASSERT_NEAR(quad.state().v_W.z(), v_z, 1e-6) << "t = " << t;
  }
  // After 2 s the rotors are stopped: pure −g, no horizontal motion, no rotation.
  const RigidBodyDerivative d = quad.model().Derivative(quad.state(), Eigen::Vector4d::Zero());
  EXPECT_NEAR(d.v_dot_W.z(), -kG, 1e-9);
  EXPECT_NEAR(quad.state().p_W.head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(quad.state().w_B.norm(), 0.0, 1e-12);
  // Against ½ g t² directly: the spin-down only costs g τ/2 · (t − τ/2) of fall.
  EXPECT_NEAR(kZ0 - quad.state().p_W.z(), 0.5 * kG * 4.0 - 0.5 * kG * tau * (2.0 - 0.5 * tau), 1e-6);
}

TEST(Quadrotor, AdvanceRunsRoundedNumberOfPhysicsSteps) {
  AirframeSpec a;
  a.linear_drag.setZero();
  Quadrotor quad(a, AutopilotSpec{}, Eigen::Vector3d::Zero());
  RigidBodyState x = quad.state();
  x.v_W = Eigen::Vector3d(1.0, 0.0, 0.0);
  quad.set_state(x);
  const ThrustRateCommand hover{quad.HoverThrust(), Eigen::Vector3d::Zero()};
  quad.Advance(hover, 0.01, 0.003);  // round(3.33) = 3 steps: 9 ms of flight
  EXPECT_NEAR(quad.state().p_W.x(), 0.009, 1e-12);
  quad.Advance(hover, 0.01, 0.0045);  // round(2.22) = 2 steps: 9 ms more
  EXPECT_NEAR(quad.state().p_W.x(), 0.018, 1e-12);
}

TEST(Quadrotor, InvalidInputsAreContained) {
  Quadrotor quad(AirframeSpec{}, AutopilotSpec{}, Eigen::Vector3d::Zero());
  const ThrustRateCommand hover{quad.HoverThrust(), Eigen::Vector3d::Zero()};
  quad.Advance(hover, kDtCtrl, kDtPhys);
  const ThrustRateCommand bad{std::nan(""), Eigen::Vector3d::Zero()};
  quad.Advance(bad, kDtCtrl, kDtPhys);
  EXPECT_EQ(quad.rejected_commands(), 1u);
  EXPECT_EQ(quad.last_command().thrust, quad.HoverThrust());  // the last valid command is held
  EXPECT_TRUE(quad.state().p_W.allFinite());
  EXPECT_LT(quad.state().p_W.norm(), 1e-9);
  const RigidBodyState before = quad.state();
  quad.Advance(hover, 0.0, kDtPhys);
  quad.Advance(hover, kDtCtrl, -1.0);
  quad.Advance(hover, kDtCtrl, std::nan(""));
  EXPECT_EQ(quad.state().p_W, before.p_W);
}

TEST(Quadrotor, AdvanceDoesNotAllocate) {
  Quadrotor quad(AirframeSpec{}, AutopilotSpec{}, Eigen::Vector3d::Zero());
  const ThrustRateCommand cmd{quad.HoverThrust() * 1.1, Eigen::Vector3d(0.3, -0.2, 0.5)};
  const std::size_t before = testing::allocation_count;
  for (int k = 0; k < 10; ++k) quad.Advance(cmd, kDtCtrl, kDtPhys);
  EXPECT_EQ(testing::allocation_count, before);
  EXPECT_GT(quad.state().p_W.z(), 0.0);  // it did fly
  // The counter itself works (a direct call: new-expressions may be elided).
  void* probe = ::operator new(sizeof(double));
  EXPECT_EQ(testing::allocation_count, before + 1);
  ::operator delete(probe);
}

TEST(Quadrotor, SetStateNormalisesAttitude) {
  Quadrotor quad(AirframeSpec{}, AutopilotSpec{}, Eigen::Vector3d::Zero());
  RigidBodyState x = quad.state();
  x.q_WB.coeffs() *= 2.0;
  quad.set_state(x);
  EXPECT_NEAR(quad.state().q_WB.norm(), 1.0, 1e-15);
}

}  // namespace
}  // namespace fleet::sim
