#include "simulator/core/rigid_body.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>


namespace fleet::sim {
namespace {

// Derivatives are a few dozen flops on O(1)–O(1e6) inputs: anything beyond 1e-9 relative is a bug.
constexpr double kDerivativeTolerance = 1e-9;

AirframeSpec DefaultAirframe() { return AirframeSpec{}; }

RigidBodyState Hover(const RigidBody& body) {
  RigidBodyState x;
  x.p_W = Eigen::Vector3d(1.0, 2.0, 3.0);
  x.rotor_speeds.setConstant(body.HoverRotorSpeed());
  return x;
}

// The rotor positions written out independently of rotor_layout.hpp's sign tables:
// 1 front-left, 2 rear-left, 3 rear-right, 4 front-right; 1 and 3 spin clockwise (seen from above).
Eigen::Vector3d ExpectedRotorTorque(const AirframeSpec& a, const Eigen::Vector4d& w) {
  const double d = a.arm_length * std::sqrt(0.5);
  const Eigen::Vector3d r[4] = {{d, d, 0.0}, {-d, d, 0.0}, {-d, -d, 0.0}, {d, -d, 0.0}};
  const double yaw_sign[4] = {1.0, -1.0, 1.0, -1.0};
  Eigen::Vector3d tau = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    const double f = a.thrust_coefficient * w[i] * w[i];
    tau += r[i].cross(Eigen::Vector3d(0.0, 0.0, f));
    tau.z() += yaw_sign[i] * a.drag_torque_coefficient * w[i] * w[i];
  }
  return tau;
}

TEST(RigidBody, HoverIsAnEquilibrium) {
  const RigidBody body(DefaultAirframe());
  const RigidBodyState x = Hover(body);
  const RigidBodyDerivative d = body.Derivative(x, x.rotor_speeds);
  EXPECT_NEAR(d.v_dot_W.norm(), 0.0, kDerivativeTolerance * kGravity);
  EXPECT_NEAR(d.w_dot_B.norm(), 0.0, kDerivativeTolerance);
  EXPECT_NEAR(d.rotor_speeds_dot.norm(), 0.0, kDerivativeTolerance);
  EXPECT_EQ(d.p_dot_W, Eigen::Vector3d::Zero());
  const double k_f = DefaultAirframe().thrust_coefficient;
  EXPECT_NEAR(4.0 * k_f * std::pow(body.HoverRotorSpeed(), 2), 1.5 * 9.81, 1e-12);
}

TEST(RigidBody, TorqueStepGivesInverseInertiaTimesTorque) {
  const AirframeSpec a = DefaultAirframe();
  const RigidBody body(a);
  RigidBodyState x = Hover(body);
  const double h = body.HoverRotorSpeed();
  x.rotor_speeds = Eigen::Vector4d(h + 40.0, h + 10.0, h - 25.0, h - 5.0);
  const Eigen::Vector3d tau = ExpectedRotorTorque(a, x.rotor_speeds);
  const Eigen::Vector3d expected = tau.cwiseQuotient(a.inertia);  // w_B = 0: no gyroscopic term
  const RigidBodyDerivative d = body.Derivative(x, x.rotor_speeds);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(d.w_dot_B[k], expected[k], kDerivativeTolerance * expected.norm()) << "axis " << k;
  }
  EXPECT_GT(std::abs(expected.x()), 1.0);  // the step is not trivially small
}

TEST(RigidBody, TorqueSignsMatchTheLayout) {
  const RigidBody body(DefaultAirframe());
  const double h = body.HoverRotorSpeed();
  RigidBodyState x = Hover(body);
  const auto w_dot = [&](const Eigen::Vector4d& w) {
    x.rotor_speeds = w;
    return body.Derivative(x, w).w_dot_B;
  };
  // Left rotors (1, 2; +y) faster lift the left side: positive rotation about +x.
  EXPECT_GT(w_dot(Eigen::Vector4d(h + 10, h + 10, h, h)).x(), 0.0);
  // Front rotors (1, 4; +x) faster raise the nose: a positive rotation about +y pitches the
  // nose down, so this is negative.
  EXPECT_LT(w_dot(Eigen::Vector4d(h + 10, h, h, h + 10)).y(), 0.0);
  // Clockwise rotors (1, 3) faster push the body counter-clockwise: positive yaw.
  EXPECT_GT(w_dot(Eigen::Vector4d(h + 10, h, h + 10, h)).z(), 0.0);
}

TEST(RigidBody, GyroscopicTermOfEulersEquation) {
  const AirframeSpec a = DefaultAirframe();
  const RigidBody body(a);
  RigidBodyState x = Hover(body);
  x.w_B = Eigen::Vector3d(1.0, -2.0, 3.0);
  const RigidBodyDerivative d = body.Derivative(x, x.rotor_speeds);
  const Eigen::Vector3d& J = a.inertia;
  const Eigen::Vector3d& w = x.w_B;
  // Torque-free Euler equations, written per component.
  const Eigen::Vector3d expected((J.y() - J.z()) * w.y() * w.z() / J.x(),
                                 (J.z() - J.x()) * w.z() * w.x() / J.y(),
                                 (J.x() - J.y()) * w.x() * w.y() / J.z());
  EXPECT_NEAR((d.w_dot_B - expected).norm(), 0.0, kDerivativeTolerance * expected.norm());
}

TEST(RigidBody, QuaternionDerivativeIsHalfQTimesRate) {
  const RigidBody body(DefaultAirframe());
  RigidBodyState x = Hover(body);
  x.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  x.w_B = Eigen::Vector3d(0.3, -0.4, 1.1);
  const RigidBodyDerivative d = body.Derivative(x, x.rotor_speeds);
  // Finite difference of q(t) = q0 ⊗ Exp(w t) at t = 0 (central, step 1e-6 s).
  constexpr double kStep = 1e-6;
  const auto q_at = [&](double t) {
    return x.q_WB * Eigen::Quaterniond(Eigen::AngleAxisd(x.w_B.norm() * t, x.w_B.normalized()));
  };
  const Eigen::Vector4d fd = (q_at(kStep).coeffs() - q_at(-kStep).coeffs()) / (2.0 * kStep);
  EXPECT_NEAR((d.q_dot_WB.coeffs() - fd).norm(), 0.0, 1e-8);  // central difference error ~ kStep²
}

TEST(RigidBody, LinearDragActsInTheBodyFrame) {
  const AirframeSpec a = DefaultAirframe();
  const RigidBody body(a);
  RigidBodyState x;
  x.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.2, -1.0, 0.4).normalized()));
  x.v_W = Eigen::Vector3d(3.0, -2.0, 1.5);
  x.rotor_speeds.setZero();  // no thrust: only drag and gravity
  const RigidBodyDerivative d = body.Derivative(x, x.rotor_speeds);
  const Eigen::Matrix3d R_WB = Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.2, -1.0, 0.4).normalized()).toRotationMatrix();
  Eigen::Vector3d v_B = R_WB.transpose() * x.v_W;
  const Eigen::Vector3d drag_B(-a.linear_drag.x() * v_B.x(), -a.linear_drag.y() * v_B.y(),
                               -a.linear_drag.z() * v_B.z());
  const Eigen::Vector3d expected = R_WB * drag_B / a.mass - Eigen::Vector3d(0, 0, 9.81);
  EXPECT_NEAR((d.v_dot_W - expected).norm(), 0.0, kDerivativeTolerance * 10.0);
  // Drag opposes the motion.
  EXPECT_LT((d.v_dot_W + Eigen::Vector3d(0, 0, 9.81)).dot(x.v_W), 0.0);
}

TEST(RigidBody, ThrustActsAlongBodyZ) {
  const AirframeSpec a = DefaultAirframe();
  const RigidBody body(a);
  RigidBodyState x = Hover(body);
  x.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()));
  const RigidBodyDerivative d = body.Derivative(x, x.rotor_speeds);
  // Rolled by +0.5 rad about x: body z points to (0, −sin, cos) in W; thrust = m g.
  const Eigen::Vector3d expected = 9.81 * Eigen::Vector3d(0.0, -std::sin(0.5), std::cos(0.5) - 1.0);
  EXPECT_NEAR((d.v_dot_W - expected).norm(), 0.0, kDerivativeTolerance * 10.0);
}

TEST(RigidBody, MotorLagAndCommandSaturation) {
  const AirframeSpec a = DefaultAirframe();
  const RigidBody body(a);
  RigidBodyState x = Hover(body);
  x.rotor_speeds = Eigen::Vector4d(500.0, 500.0, 500.0, 500.0);
  const Eigen::Vector4d commands(600.0, 5000.0, -10.0, std::nan(""));
  const RigidBodyDerivative d = body.Derivative(x, commands);
  const double tau_m = a.motor_time_constant;
  EXPECT_DOUBLE_EQ(d.rotor_speeds_dot[0], (600.0 - 500.0) / tau_m);
  EXPECT_DOUBLE_EQ(d.rotor_speeds_dot[1], (a.rotor_speed_max - 500.0) / tau_m);
  EXPECT_DOUBLE_EQ(d.rotor_speeds_dot[2], (a.rotor_speed_min - 500.0) / tau_m);
  EXPECT_DOUBLE_EQ(d.rotor_speeds_dot[3], (a.rotor_speed_min - 500.0) / tau_m);  // NaN: spin down
}

TEST(RigidBody, ExternalWrench) {
  const AirframeSpec a = DefaultAirframe();
  RigidBody body(a);
  const RigidBodyState x = Hover(body);
  body.set_external_wrench(Eigen::Vector3d(3.0, 0.0, 0.0), Eigen::Vector3d(0.0, 0.0, 0.11));
  const RigidBodyDerivative d = body.Derivative(x, x.rotor_speeds);
  EXPECT_NEAR(d.v_dot_W.x(), 3.0 / a.mass, kDerivativeTolerance);
  EXPECT_NEAR(d.w_dot_B.z(), 0.11 / a.inertia.z(), kDerivativeTolerance);
}

TEST(RigidBody, RejectsUnphysicalAirframes) {
  AirframeSpec a;
  a.mass = 0.0;
  EXPECT_THROW(RigidBody{a}, std::invalid_argument);
  a = {};
  a.inertia.y() = -1.0;
  EXPECT_THROW(RigidBody{a}, std::invalid_argument);
  a = {};
  a.rotor_speed_max = a.rotor_speed_min;
  EXPECT_THROW(RigidBody{a}, std::invalid_argument);
  a = {};
  a.motor_time_constant = std::nan("");
  EXPECT_THROW(RigidBody{a}, std::invalid_argument);
  try {
    a = {};
    a.arm_length = -0.1;
    RigidBody body(a);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("arm_length"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fleet::sim
