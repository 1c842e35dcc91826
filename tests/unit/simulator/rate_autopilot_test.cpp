#include "simulator/core/rate_autopilot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "simulator/core/quadrotor.hpp"

// Closed-loop tests use the defaults of AutopilotSpec on purpose: they show whether
// the shipped gains meet the requirements.

namespace fleet::sim {
namespace {

constexpr double kDt = 0.001;  // physics (and autopilot) step [s]

// One closed-loop run sampled every physics step.
class Flight {
 public:
  explicit Flight(const AutopilotSpec& gains = {})
      : quad_(AirframeSpec{}, gains, Eigen::Vector3d(0.0, 0.0, 50.0)) {}
  Quadrotor& quad() { return quad_; }
  const Eigen::Vector3d& w_B() const { return quad_.state().w_B; }
  void Step(const Eigen::Vector3d& w_B_cmd) {
    quad_.Advance(ThrustRateCommand{quad_.HoverThrust(), w_B_cmd}, kDt, kDt);
  }

 private:
  Quadrotor quad_;
};

TEST(RateAutopilot, CommandStepCausesNoDerivativeKick) {
  const AutopilotSpec gains;
  RateAutopilot autopilot(AirframeSpec{}, gains);
  const ThrustRateCommand zero{14.7, Eigen::Vector3d::Zero()};
  for (int k = 0; k < 5; ++k) autopilot.Update(zero, Eigen::Vector3d::Zero(), kDt);
  const ThrustRateCommand step{14.7, Eigen::Vector3d(1.0, 0.0, 0.0)};
  const RateAutopilotOutput& out = autopilot.Update(step, Eigen::Vector3d::Zero(), kDt);
  // Derivative on the error would add kd · 1 / dt = 200 rad/s² here.
  EXPECT_DOUBLE_EQ(out.alpha_B.x(), gains.rate_kp.x() * 1.0);
}

TEST(RateAutopilot, DerivativeActsOnTheMeasurement) {
  const AutopilotSpec gains;
  const AirframeSpec airframe;
  RateAutopilot autopilot(airframe, gains);
  const ThrustRateCommand hold{14.7, Eigen::Vector3d(0.2, 0.2, 0.0)};
  autopilot.Update(hold, Eigen::Vector3d(0.2, 0.2, 0.0), kDt);  // e = 0: integral stays 0
  const Eigen::Vector3d w_B(0.21, 0.19, 0.0);
  const RateAutopilotOutput& out = autopilot.Update(hold, w_B, kDt);
  const Eigen::Vector3d e = hold.w_B - w_B;
  const Eigen::Vector3d w_dot = (w_B - Eigen::Vector3d(0.2, 0.2, 0.0)) / kDt;
  const Eigen::Vector3d alpha = gains.rate_kp.cwiseProduct(e) - gains.rate_kd.cwiseProduct(w_dot);
  EXPECT_NEAR((out.alpha_B - alpha).norm(), 0.0, 1e-9);
  // τ = J α + w × J w, written out.
  const Eigen::Vector3d J = airframe.inertia;
  const Eigen::Vector3d tau = J.cwiseProduct(alpha) + w_B.cross(J.cwiseProduct(w_B));
  EXPECT_NEAR((out.tau_B - tau).norm(), 0.0, 1e-12);
}

TEST(RateAutopilot, RollRateStepSettlesWithoutSteadyStateError) {
  constexpr double kStep = 1.0;           // [rad/s]
  constexpr double kBand = 0.05;          // ±5 % settling band
  constexpr double kMaxSettle = 0.3;      // [s]
  constexpr double kMaxOvershoot = 0.05;  // fraction of the step
  Flight flight;
  double settled_at = 0.0;
  double peak = 0.0;
  double max_cross = 0.0;
  for (int k = 1; k <= 3000; ++k) {
    flight.Step(Eigen::Vector3d(kStep, 0.0, 0.0));
    const double w = flight.w_B().x();
    peak = std::max(peak, w);
    max_cross = std::max(max_cross, flight.w_B().tail<2>().cwiseAbs().maxCoeff());
    if (std::abs(w - kStep) > kBand * kStep) settled_at = k * kDt;  // last time outside the band
  }
  EXPECT_LT(settled_at, kMaxSettle);
  EXPECT_LT(peak, (1.0 + kMaxOvershoot) * kStep);
  EXPECT_LT(max_cross, 1e-6);  // pitch and yaw are decoupled (x–y symmetric frame)
  // The small remaining offset decays through the integrator; bounded well inside the band.
  EXPECT_LT(std::abs(flight.w_B().x() - kStep), 0.01 * kStep);
}

// A constant disturbance torque with a zero rate command: P alone would leave e = α_d / kp.
TEST(RateAutopilot, IntegratorRemovesTheDisturbanceOffset) {
  const AirframeSpec airframe;
  const AutopilotSpec gains;
  const Eigen::Vector3d tau_d(0.05, 0.0, 0.0);  // [N m], ~1.7 rad/s² on roll
  const double p_only_error = tau_d.x() / airframe.inertia.x() / gains.rate_kp.x();

  AutopilotSpec p_only = gains;
  p_only.rate_ki.setZero();
  Flight without(p_only);
  Flight with(gains);
  without.quad().set_external_wrench(Eigen::Vector3d::Zero(), tau_d);
  with.quad().set_external_wrench(Eigen::Vector3d::Zero(), tau_d);
  constexpr double kDuration = 15.0;  // [s] ≈ 3.5 integrator time constants kp / ki at the defaults
  for (int k = 0; k < kDuration / kDt; ++k) {
    without.Step(Eigen::Vector3d::Zero());
    with.Step(Eigen::Vector3d::Zero());
  }
  // Without the integrator the offset persists (the check that the scenario is meaningful) ...
  EXPECT_NEAR(without.w_B().x(), p_only_error, 0.02 * p_only_error);
  // ... with it, it is gone to 10 %, and the integral holds the disturbance: ki I = −α_d.
  EXPECT_LT(std::abs(with.w_B().x()), 0.1 * p_only_error);
  EXPECT_NEAR(gains.rate_ki.x() * with.quad().autopilot().integral().x(),
              -tau_d.x() / airframe.inertia.x(), 0.1 * tau_d.x() / airframe.inertia.x());
}

TEST(RateAutopilot, IntegralIsClampedToItsLimit) {
  const AirframeSpec airframe;
  const AutopilotSpec gains;
  Flight flight(gains);
  // A disturbance the clamped integral cannot hold: a residual rate error of kResidual remains.
  constexpr double kResidual = 0.1;  // [rad/s]
  const double alpha_d = gains.rate_ki.x() * gains.integral_limit.x() + gains.rate_kp.x() * kResidual;
  const double tau_d = alpha_d * airframe.inertia.x();
  const double roll_authority =
      flight.quad().autopilot().mixer().Mix(flight.quad().HoverThrust(), Eigen::Vector3d(100.0, 0.0, 0.0)).tau_B.x();
  ASSERT_LT(tau_d, 0.8 * roll_authority) << "the scenario must not saturate the mixer";
  flight.quad().set_external_wrench(Eigen::Vector3d::Zero(), Eigen::Vector3d(tau_d, 0.0, 0.0));
  for (int k = 0; k < 10000; ++k) flight.Step(Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(flight.quad().autopilot().integral().x(), -gains.integral_limit.x());
  EXPECT_NEAR(flight.w_B().x(), kResidual, 0.01 * kResidual);
}

// Yaw authority (k_m ω² differences) is small: a 5 rad/s yaw-rate step saturates the mixer for
// about a second. Conditional integration must keep the integral from winding up meanwhile.
TEST(RateAutopilot, NoWindupWhileSaturated) {
  constexpr double kStep = 5.0;  // [rad/s]
  Flight flight;
  double max_integral_saturated = 0.0;
  int saturated_steps = 0;
  double peak = 0.0;
  for (int k = 0; k < 3000; ++k) {
    flight.Step(Eigen::Vector3d(0.0, 0.0, kStep));
    const RateAutopilot& ap = flight.quad().autopilot();
    if (ap.output().mix.torque_saturated[2]) {
      ++saturated_steps;
      max_integral_saturated = std::max(max_integral_saturated, std::abs(ap.integral().z()));
    }
    peak = std::max(peak, flight.w_B().z());
  }
  EXPECT_GT(saturated_steps, 500);  // the scenario really saturates (> 0.5 s)
  // Integrating e ≈ 5 rad/s would hit the 1 rad clamp in 0.2 s.
  EXPECT_LT(max_integral_saturated, 0.01);
  EXPECT_LT(peak, 1.02 * kStep);
  EXPECT_NEAR(flight.w_B().z(), kStep, 0.01 * kStep);
}

// A disturbance beyond the yaw authority holds the mixer saturated for 2 s while the yaw rate
// runs away; after it is removed the rate must come back to zero without a windup overshoot.
TEST(RateAutopilot, LongSaturationThenReleaseDoesNotOvershoot) {
  const AirframeSpec airframe;
  Flight flight;
  flight.quad().set_external_wrench(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, -0.4));
  for (int k = 0; k < 2000; ++k) flight.Step(Eigen::Vector3d::Zero());
  const double runaway = flight.w_B().z();
  ASSERT_LT(runaway, -2.0);  // the disturbance won: long, one-sided saturation
  // What little there is was integrated in the first milliseconds, before the mixer saturated;
  // without conditional integration it would sit at the 1 rad clamp.
  EXPECT_LT(std::abs(flight.quad().autopilot().integral().z()), 0.05);

  flight.quad().set_external_wrench(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  double overshoot = 0.0;
  for (int k = 0; k < 5000; ++k) {
    flight.Step(Eigen::Vector3d::Zero());
    overshoot = std::max(overshoot, flight.w_B().z());
  }
  // A wound-up integral would push ~ki · limit / kp past zero (0.2 rad/s at the defaults).
  EXPECT_LT(overshoot, 0.02 * std::abs(runaway)) << "runaway " << runaway;
  EXPECT_LT(std::abs(flight.w_B().z()), 0.01);
}

TEST(RateAutopilot, InvalidInputsGiveMinimumSpeedsAndKeepState) {
  const AirframeSpec airframe;
  RateAutopilot autopilot(airframe, AutopilotSpec{});
  const ThrustRateCommand cmd{14.7, Eigen::Vector3d(1.0, 0.0, 0.0)};
  autopilot.Update(cmd, Eigen::Vector3d::Zero(), kDt);
  const Eigen::Vector3d integral = autopilot.integral();
  const RateAutopilotOutput& out = autopilot.Update(cmd, Eigen::Vector3d(std::nan(""), 0.0, 0.0), kDt);
  EXPECT_EQ(out.mix.rotor_speeds, Eigen::Vector4d::Constant(airframe.rotor_speed_min));
  EXPECT_EQ(autopilot.integral(), integral);
  autopilot.Update(cmd, Eigen::Vector3d::Zero(), 0.0);
  EXPECT_EQ(autopilot.integral(), integral);
}

TEST(RateAutopilot, RejectsNegativeGains) {
  AutopilotSpec gains;
  gains.rate_kd.z() = -1.0;
  EXPECT_THROW(RateAutopilot(AirframeSpec{}, gains), std::invalid_argument);
}

}  // namespace
}  // namespace fleet::sim
