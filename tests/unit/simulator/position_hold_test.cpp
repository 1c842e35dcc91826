#include "simulator/core/position_hold.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <gtest/gtest.h>

#include "simulator/core/quadrotor.hpp"

namespace fleet::sim {
namespace {

constexpr double kDtCtrl = 0.01;  // the default control period [s]
constexpr double kDtPhys = 0.001;
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;

double TiltDeg(const Eigen::Quaterniond& q_WB) {
  return std::acos(std::clamp(q_WB.normalized().toRotationMatrix()(2, 2), -1.0, 1.0)) * kRadToDeg;
}

double TiltDeg(const Eigen::Vector3d& F_W) {
  return std::atan2(F_W.head<2>().norm(), F_W.z()) * kRadToDeg;
}

double YawDeg(const Eigen::Quaterniond& q_WB) {
  const Eigen::Matrix3d R = q_WB.normalized().toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0)) * kRadToDeg;
}

/// A hold flown closed loop on the simulated quadrotor (rotors, mixer, rate autopilot, RK4).
struct HoldRun {
  double settle_time = -1.0;  ///< from then on within 0.1 m and 0.1 m/s of the hold point [s]; −1: never
  double max_tilt_deg = 0.0;  ///< of the body
  double max_command_tilt_deg = 0.0;  ///< of the desired thrust vector
  double max_thrust = 0.0;    ///< commanded [N]
  double min_thrust = 1e9;
  double max_rate = 0.0;      ///< |w_B| commanded [rad/s]
  double overshoot = 0.0;     ///< largest distance past the hold point along the initial offset [m]
  double max_distance = 0.0;  ///< largest distance from the hold point [m]
  double final_error = 0.0;   ///< |p − p_h| at the end [m]
  double final_speed = 0.0;   ///< [m/s]
  Eigen::Quaterniond final_q = Eigen::Quaterniond::Identity();
};

constexpr double kSettleDistance = 0.1;  // [m], the requirement
constexpr double kSettleSpeed = 0.1;     // [m/s], the requirement

HoldRun FlyHold(const AirframeSpec& airframe, const RigidBodyState& start, const Eigen::Vector3d& p_hold,
                double seconds, const PositionHoldGains& gains = {}) {
  Quadrotor quad(airframe, AutopilotSpec{}, start.p_W);
  quad.set_state(start);
  const PositionHold hold(airframe, gains);
  const double yaw_hold = PositionHold::Heading(start.q_WB);  // the World holds the heading it has
  HoldRun run;
  const Eigen::Vector3d offset_dir = (start.p_W - p_hold).normalized();
  const int ticks = static_cast<int>(std::lround(seconds / kDtCtrl));
  bool settled = false;
  for (int k = 0; k < ticks; ++k) {
    const PositionHoldOutput out = hold.Compute(quad.state(), p_hold, yaw_hold);
    run.max_command_tilt_deg = std::max(run.max_command_tilt_deg, TiltDeg(out.F_W));
    run.max_thrust = std::max(run.max_thrust, out.command.thrust);
    run.min_thrust = std::min(run.min_thrust, out.command.thrust);
    run.max_rate = std::max(run.max_rate, out.command.w_B.norm());
    quad.Advance(out.command, kDtCtrl, kDtPhys);
    const RigidBodyState& x = quad.state();
    run.max_tilt_deg = std::max(run.max_tilt_deg, TiltDeg(x.q_WB));
    run.overshoot = std::max(run.overshoot, -(x.p_W - p_hold).dot(offset_dir));
    run.max_distance = std::max(run.max_distance, (x.p_W - p_hold).norm());
    const bool inside = (x.p_W - p_hold).norm() < kSettleDistance && x.v_W.norm() < kSettleSpeed;
    if (inside && !settled) run.settle_time = (k + 1) * kDtCtrl;
    if (!inside) run.settle_time = -1.0;
    settled = inside;
  }
  run.final_error = (quad.state().p_W - p_hold).norm();
  run.final_speed = quad.state().v_W.norm();
  run.final_q = quad.state().q_WB;
  return run;
}

RigidBodyState StateAt(const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W, double hover_speed,
                       double yaw_rad = 0.0) {
  RigidBodyState x;
  x.p_W = p_W;
  x.v_W = v_W;
  x.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
  x.rotor_speeds.setConstant(hover_speed);
  return x;
}

TEST(PositionHold, AtTheHoldPointInHoverItCommandsHover) {
  const AirframeSpec a;
  const PositionHold hold(a);
  const Eigen::Vector3d p(1.0, -2.0, 5.0);
  const PositionHoldOutput out = hold.Compute(StateAt(p, Eigen::Vector3d::Zero(), 0.0), p, 0.0);
  EXPECT_DOUBLE_EQ(out.command.thrust, a.mass * kGravity);
  EXPECT_EQ(out.command.w_B, Eigen::Vector3d::Zero());
  EXPECT_FALSE(out.tilt_limited || out.thrust_limited || out.rate_limited || out.speed_limited || out.not_finite);
  // Flown for 10 s from hover equilibrium it does not move (a late vehicle waits like this).
  Quadrotor quad(a, AutopilotSpec{}, p);
  const HoldRun run = FlyHold(a, quad.state(), p, 10.0);
  EXPECT_LT(run.final_error, 1e-9);
  EXPECT_LT(run.max_tilt_deg, 1e-6);
}

struct Case {
  const char* name;
  Eigen::Vector3d offset;    ///< start − hold point [m], |offset| = 1
  Eigen::Vector3d velocity;  ///< [m/s], |velocity| = 1
};

// From 1 m off and at 1 m/s, in the directions that matter: moving away (the worst), towards,
// across, vertically (up and down: the thrust margin differs) and obliquely.
TEST(PositionHold, FromOneMetreAndOneMetrePerSecondItSettlesWithinTheLimits) {
  const AirframeSpec a;
  const Quadrotor reference(a, AutopilotSpec{}, Eigen::Vector3d::Zero());
  const PositionHoldGains gains;
  const Eigen::Vector3d p_hold(0.0, 0.0, 10.0);
  const double s = 1.0 / std::sqrt(3.0);
  const Case cases[] = {
      {"away along x", {1, 0, 0}, {1, 0, 0}},
      {"towards along x", {1, 0, 0}, {-1, 0, 0}},
      {"across (offset x, moving y)", {1, 0, 0}, {0, 1, 0}},
      {"below, sinking", {0, 0, -1}, {0, 0, -1}},
      {"above, climbing", {0, 0, 1}, {0, 0, 1}},
      {"oblique", {s, -s, s}, {-s, -s, -s}},
  };
  constexpr double kSettleWithin = 3.0;  // [s]: "within a few seconds"
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const HoldRun run = FlyHold(a, StateAt(p_hold + c.offset, c.velocity, reference.HoverRotorSpeed()), p_hold, 8.0);
    std::printf("  %-28s settles in %.2f s; tilt max %.1f deg (command %.1f, limit %.0f); thrust %.1f..%.1f N "
                "(max %.1f); |w| max %.2f rad/s; overshoot %.3f m; final %.1e m, %.1e m/s\n",
                c.name, run.settle_time, run.max_tilt_deg, run.max_command_tilt_deg, gains.max_tilt_deg,
                run.min_thrust, run.max_thrust, a.MaxThrust(), run.max_rate, run.overshoot, run.final_error,
                run.final_speed);
    EXPECT_GT(run.settle_time, 0.0) << "never settled";
    EXPECT_LE(run.settle_time, kSettleWithin);
    EXPECT_LE(run.max_command_tilt_deg, gains.max_tilt_deg + 1e-9);
    EXPECT_LE(run.max_tilt_deg, gains.max_tilt_deg + 3.0);  // the body lags the command a little
    EXPECT_GE(run.min_thrust, 0.0);
    EXPECT_LE(run.max_thrust, a.MaxThrust());
    EXPECT_LE(run.max_rate, gains.max_rate + 1e-9);
    EXPECT_LT(run.overshoot, 0.15);
    EXPECT_LT(run.final_error, 1e-3);
    EXPECT_LT(run.final_speed, 1e-3);
  }
}

// The realtime overrun case (tests/multiprocess, mp_realtime_overrun): a vehicle cruising at
// 1.2 m/s is held where its commands went stale; within the ~0.47 s of a 0.5 s stall it must be
// below 0.5 m/s, and never more than 1 m from the hold point.
TEST(PositionHold, BrakesFromCruiseWithinAnOverrun) {
  const AirframeSpec a;
  const Quadrotor reference(a, AutopilotSpec{}, Eigen::Vector3d::Zero());
  const Eigen::Vector3d p_hold(3.0, 4.0, 2.0);
  const HoldRun stall = FlyHold(a, StateAt(p_hold, {1.2, 0.0, 0.0}, reference.HoverRotorSpeed()), p_hold, 0.47);
  const HoldRun after = FlyHold(a, StateAt(p_hold, {1.2, 0.0, 0.0}, reference.HoverRotorSpeed()), p_hold, 5.0);
  std::printf("  from 1.2 m/s: %.2f m/s and %.3f m off after 0.47 s; largest excursion %.3f m; settles in %.2f s\n",
              stall.final_speed, stall.final_error, after.max_distance, after.settle_time);
  EXPECT_LT(stall.final_speed, 0.5);
  EXPECT_LT(after.max_distance, 1.0);
  EXPECT_GT(after.settle_time, 0.0);
  EXPECT_LT(after.settle_time, 3.0);
}

TEST(PositionHold, AFarHoldPointIsApproachedAtMaxSpeed) {
  const AirframeSpec a;
  const Quadrotor reference(a, AutopilotSpec{}, Eigen::Vector3d::Zero());
  const PositionHoldGains gains;
  Quadrotor quad(a, AutopilotSpec{}, Eigen::Vector3d::Zero());
  quad.set_state(StateAt({0.0, 0.0, 5.0}, Eigen::Vector3d::Zero(), reference.HoverRotorSpeed()));
  const PositionHold hold(a, gains);
  const Eigen::Vector3d p_hold(30.0, 0.0, 5.0);
  double top_speed = 0.0, max_tilt = 0.0, min_z = 5.0;
  for (int k = 0; k < 2000; ++k) {
    const PositionHoldOutput out = hold.Compute(quad.state(), p_hold, 0.0);
    quad.Advance(out.command, kDtCtrl, kDtPhys);
    top_speed = std::max(top_speed, quad.state().v_W.norm());
    max_tilt = std::max(max_tilt, TiltDeg(quad.state().q_WB));
    min_z = std::min(min_z, quad.state().p_W.z());
  }
  EXPECT_LT(top_speed, gains.max_speed * 1.05);
  EXPECT_GT(top_speed, gains.max_speed * 0.9);
  EXPECT_LE(max_tilt, gains.max_tilt_deg + 3.0);
  EXPECT_GT(min_z, 5.0 - 0.2);  // altitude kept while it saturates
  EXPECT_LT((quad.state().p_W - p_hold).norm(), 0.01);
}

TEST(PositionHold, KeepsTheHeadingItHas) {
  const AirframeSpec a;
  const Quadrotor reference(a, AutopilotSpec{}, Eigen::Vector3d::Zero());
  const Eigen::Vector3d p_hold(0.0, 0.0, 10.0);
  constexpr double kYaw = 2.0;  // [rad]
  const HoldRun run = FlyHold(a, StateAt(p_hold + Eigen::Vector3d(0.6, 0.8, 0.0), {0.0, 1.0, 0.0},
                                         reference.HoverRotorSpeed(), kYaw),
                              p_hold, 6.0);
  EXPECT_NEAR(YawDeg(run.final_q), kYaw * kRadToDeg, 1.0);
  EXPECT_LT(run.final_error, 1e-3);
  EXPECT_NEAR(PositionHold::Heading(run.final_q), YawDeg(run.final_q) / kRadToDeg, 1e-12);
}

TEST(PositionHold, TurnsToTheHoldHeading) {
  const AirframeSpec a;
  Quadrotor quad(a, AutopilotSpec{}, Eigen::Vector3d(0.0, 0.0, 10.0));
  const PositionHold hold(a);
  for (int k = 0; k < 500; ++k) {
    quad.Advance(hold.Compute(quad.state(), {0.0, 0.0, 10.0}, -0.5).command, kDtCtrl, kDtPhys);
  }
  EXPECT_NEAR(YawDeg(quad.state().q_WB), -0.5 * kRadToDeg, 0.1);
  EXPECT_LT((quad.state().p_W - Eigen::Vector3d(0.0, 0.0, 10.0)).norm(), 1e-3);
}

// On the airframe it is given: a heavier vehicle with other drag holds as well.
TEST(PositionHold, UsesTheAirframesOwnParameters) {
  AirframeSpec heavy;
  heavy.mass = 2.6;
  heavy.inertia = {0.05, 0.05, 0.09};
  heavy.rotor_speed_max = 1400.0;
  heavy.linear_drag = {0.3, 0.3, 0.4};
  const Quadrotor reference(heavy, AutopilotSpec{}, Eigen::Vector3d::Zero());
  const Eigen::Vector3d p_hold(0.0, 0.0, 10.0);
  const HoldRun run = FlyHold(heavy, StateAt(p_hold + Eigen::Vector3d(1, 0, 0), {1, 0, 0}, reference.HoverRotorSpeed()),
                              p_hold, 6.0);
  EXPECT_GT(run.settle_time, 0.0);
  EXPECT_LE(run.settle_time, 3.0);
  EXPECT_LT(run.final_error, 1e-3);
  // At rest at the hold point its hover thrust is its own weight.
  const PositionHold hold(heavy);
  EXPECT_DOUBLE_EQ(hold.Compute(StateAt(p_hold, Eigen::Vector3d::Zero(), 0.0), p_hold, 0.0).command.thrust,
                   heavy.mass * kGravity);
}

// Drag is fed forward: at the vehicle's velocity, level, the thrust vector gives the air's drag
// back on top of the PD's acceleration.
TEST(PositionHold, FeedsDragAndGravityForward) {
  AirframeSpec a;
  a.linear_drag = {0.5, 0.5, 0.5};
  const PositionHoldGains gains;
  const PositionHold hold(a, gains);
  const Eigen::Vector3d v(0.4, 0.0, 0.0);
  const PositionHoldOutput out =
      hold.Compute(StateAt(Eigen::Vector3d::Zero(), v, 0.0), Eigen::Vector3d::Zero(), 0.0);
  const Eigen::Vector3d expected = a.mass * (-gains.kv * v + kGravity * Eigen::Vector3d::UnitZ()) + 0.5 * v;
  EXPECT_NEAR((out.F_W - expected).norm(), 0.0, 1e-12);
}

// No integral: a steady push f leaves the offset f / (m kp).
TEST(PositionHold, ASteadyPushLeavesTheProportionalOffset) {
  const AirframeSpec a;
  const PositionHoldGains gains;
  Quadrotor quad(a, AutopilotSpec{}, Eigen::Vector3d(0.0, 0.0, 10.0));
  const Eigen::Vector3d push(1.0, 0.0, 0.0);  // [N]
  quad.set_external_wrench(push, Eigen::Vector3d::Zero());
  const PositionHold hold(a, gains);
  for (int k = 0; k < 1500; ++k) {
    quad.Advance(hold.Compute(quad.state(), {0.0, 0.0, 10.0}, 0.0).command, kDtCtrl, kDtPhys);
  }
  EXPECT_NEAR(quad.state().p_W.x(), push.x() / (a.mass * gains.kp), 0.01);
}

TEST(PositionHold, NonFiniteInputGivesHover) {
  const AirframeSpec a;
  const PositionHold hold(a);
  RigidBodyState x;
  x.p_W.x() = std::nan("");
  PositionHoldOutput out = hold.Compute(x, Eigen::Vector3d::Zero(), 0.0);
  EXPECT_TRUE(out.not_finite);
  EXPECT_DOUBLE_EQ(out.command.thrust, a.mass * kGravity);
  EXPECT_EQ(out.command.w_B, Eigen::Vector3d::Zero());
  out = hold.Compute(RigidBodyState{}, Eigen::Vector3d(INFINITY, 0.0, 0.0), 0.0);
  EXPECT_TRUE(out.not_finite);
  EXPECT_TRUE(hold.Compute(RigidBodyState{}, Eigen::Vector3d::Zero(), NAN).not_finite);
  x = RigidBodyState{};
  x.q_WB = Eigen::Quaterniond(0.0, 0.0, 0.0, 0.0);
  EXPECT_TRUE(hold.Compute(x, Eigen::Vector3d::Zero(), 0.0).not_finite);
}

TEST(PositionHold, RefusesBadGains) {
  const AirframeSpec a;
  const auto with = [](auto change) {
    PositionHoldGains g;
    change(g);
    return g;
  };
  EXPECT_THROW(PositionHold(a, with([](PositionHoldGains& g) { g.kp = 0.0; })), std::invalid_argument);
  EXPECT_THROW(PositionHold(a, with([](PositionHoldGains& g) { g.kv = -1.0; })), std::invalid_argument);
  EXPECT_THROW(PositionHold(a, with([](PositionHoldGains& g) { g.k_R = NAN; })), std::invalid_argument);
  EXPECT_THROW(PositionHold(a, with([](PositionHoldGains& g) { g.max_tilt_deg = 90.0; })), std::invalid_argument);
  EXPECT_THROW(PositionHold(a, with([](PositionHoldGains& g) { g.max_speed = 0.0; })), std::invalid_argument);
  EXPECT_THROW(PositionHold(a, with([](PositionHoldGains& g) { g.min_vertical_fraction = 1.5; })),
               std::invalid_argument);
  AirframeSpec weak;
  weak.rotor_speed_max = 300.0;  // 4 k_f ω² ≈ 3 N < m g
  EXPECT_THROW(PositionHold{weak}, std::invalid_argument);
}

}  // namespace
}  // namespace fleet::sim
