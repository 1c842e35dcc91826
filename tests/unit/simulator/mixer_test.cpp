#include "simulator/core/mixer.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "simulator/core/rigid_body.hpp"

namespace fleet::sim {
namespace {

// Allocation is a 4×4 product on values up to ~1e6 (ω²): 1e-9 relative is round-off.
constexpr double kRelativeTolerance = 1e-9;

void ExpectWithinLimits(const MixerOutput& out, const AirframeSpec& a) {
  for (int i = 0; i < 4; ++i) {
    EXPECT_GE(out.rotor_speeds[i], a.rotor_speed_min * (1.0 - kRelativeTolerance)) << "rotor " << i;
    EXPECT_LE(out.rotor_speeds[i], a.rotor_speed_max * (1.0 + kRelativeTolerance)) << "rotor " << i;
  }
}

TEST(Mixer, AllocationMatrixMatchesTheModel) {
  const AirframeSpec a;
  const Mixer mixer(a);
  const RigidBody body(a);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> speed(a.rotor_speed_min, a.rotor_speed_max);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector4d w(speed(rng), speed(rng), speed(rng), speed(rng));
    const Eigen::Vector4d wrench = mixer.allocation() * w.cwiseAbs2();
    const RotorWrench model = body.RotorWrenchAt(w);
    EXPECT_NEAR(wrench[0], model.thrust, kRelativeTolerance * model.thrust);
    EXPECT_NEAR((wrench.tail<3>() - model.tau_B).norm(), 0.0, kRelativeTolerance * model.thrust);
  }
}

TEST(Mixer, RoundTripInsideTheFeasibleSet) {
  const AirframeSpec a;
  const Mixer mixer(a);
  const RigidBody body(a);
  const double hover = a.mass * 9.81;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> thrust(0.5 * hover, 1.5 * hover);
  std::uniform_real_distribution<double> roll_pitch(-0.5, 0.5);  // [N m], well inside authority
  std::uniform_real_distribution<double> yaw(-0.05, 0.05);
  for (int trial = 0; trial < 200; ++trial) {
    const double T = thrust(rng);
    const Eigen::Vector3d tau(roll_pitch(rng), roll_pitch(rng), yaw(rng));
    const MixerOutput out = mixer.Mix(T, tau);
    ExpectWithinLimits(out, a);
    // Round trip through the model's own cross-product wrench, not the mixer's matrix.
    const RotorWrench back = body.RotorWrenchAt(out.rotor_speeds);
    EXPECT_NEAR(back.thrust, T, kRelativeTolerance * hover) << "trial " << trial;
    EXPECT_NEAR((back.tau_B - tau).norm(), 0.0, kRelativeTolerance * hover) << "trial " << trial;
    EXPECT_FALSE(out.thrust_saturated);
    EXPECT_FALSE(out.torque_saturated[0] || out.torque_saturated[1] || out.torque_saturated[2]);
    EXPECT_EQ(out.roll_pitch_scale, 1.0);
    EXPECT_EQ(out.yaw_scale, 1.0);
  }
}

TEST(Mixer, RollPitchSaturationKeepsTheTorqueDirection) {
  const AirframeSpec a;
  const Mixer mixer(a);
  const MixerOutput out = mixer.Mix(a.mass * 9.81, Eigen::Vector3d(20.0, -10.0, 0.0));
  ExpectWithinLimits(out, a);
  EXPECT_LT(out.roll_pitch_scale, 1.0);
  EXPECT_TRUE(out.torque_saturated[0]);
  EXPECT_TRUE(out.torque_saturated[1]);
  EXPECT_FALSE(out.torque_saturated[2]);
  EXPECT_NEAR(out.tau_B.x() / out.tau_B.y(), -2.0, 1e-9);
  EXPECT_NEAR(out.tau_B.x(), 20.0 * out.roll_pitch_scale, 1e-9);
  // The full rotor range is used: one rotor at each limit.
  EXPECT_NEAR(out.rotor_speeds.maxCoeff(), a.rotor_speed_max, 1e-6);
  EXPECT_NEAR(out.rotor_speeds.minCoeff(), a.rotor_speed_min, 1e-6);
}

TEST(Mixer, YawIsGivenUpBeforeRollPitch) {
  const AirframeSpec a;
  const Mixer mixer(a);
  const RigidBody body(a);
  const Eigen::Vector3d tau(1.5, 0.8, 1.0);  // roll/pitch feasible, yaw far beyond authority
  const MixerOutput out = mixer.Mix(a.mass * 9.81, tau);
  ExpectWithinLimits(out, a);
  const RotorWrench back = body.RotorWrenchAt(out.rotor_speeds);
  EXPECT_NEAR(back.tau_B.x(), tau.x(), 1e-9);
  EXPECT_NEAR(back.tau_B.y(), tau.y(), 1e-9);
  EXPECT_NEAR(back.thrust, a.mass * 9.81, 1e-9);
  EXPECT_GT(back.tau_B.z(), 0.0);
  EXPECT_LT(back.tau_B.z(), tau.z());
  EXPECT_NEAR(back.tau_B.z(), out.yaw_scale * tau.z(), 1e-9);
  EXPECT_FALSE(out.torque_saturated[0] || out.torque_saturated[1]);
  EXPECT_TRUE(out.torque_saturated[2]);
  // Yaw is used up to the limit: some rotor touches a bound.
  const bool at_bound = (out.rotor_speeds.array() >= a.rotor_speed_max - 1e-6).any() ||
                        (out.rotor_speeds.array() <= a.rotor_speed_min + 1e-6).any();
  EXPECT_TRUE(at_bound);
}

TEST(Mixer, ThrustBeyondRangeShiftsTheCollectiveAndKeepsRollPitch) {
  const AirframeSpec a;
  const Mixer mixer(a);
  const Eigen::Vector3d tau(0.3, -0.2, 0.0);
  const MixerOutput high = mixer.Mix(1000.0, tau);
  ExpectWithinLimits(high, a);
  EXPECT_TRUE(high.thrust_saturated);
  EXPECT_NEAR(high.rotor_speeds.maxCoeff(), a.rotor_speed_max, 1e-6);
  EXPECT_LT(high.thrust, 1000.0);
  EXPECT_NEAR((high.tau_B - tau).norm(), 0.0, 1e-9);

  const MixerOutput low = mixer.Mix(0.0, tau);
  ExpectWithinLimits(low, a);
  EXPECT_TRUE(low.thrust_saturated);
  EXPECT_NEAR(low.rotor_speeds.minCoeff(), a.rotor_speed_min, 1e-6);
  EXPECT_GT(low.thrust, 0.0);
  EXPECT_NEAR((low.tau_B - tau).norm(), 0.0, 1e-9);

  // Yaw ranks below thrust: with the collective pinned at a limit, a yaw request that needs
  // rotors beyond it is given up rather than the thrust.
  const MixerOutput pinned = mixer.Mix(1000.0, Eigen::Vector3d(0.0, 0.0, 0.02));
  EXPECT_NEAR(pinned.tau_B.z(), 0.0, 1e-9);
  EXPECT_TRUE(pinned.torque_saturated[2]);
  EXPECT_EQ(pinned.yaw_scale, 0.0);
}

TEST(Mixer, NonFiniteRequestGivesMinimumSpeeds) {
  const AirframeSpec a;
  const Mixer mixer(a);
  const MixerOutput out = mixer.Mix(std::nan(""), Eigen::Vector3d::Zero());
  EXPECT_EQ(out.rotor_speeds, Eigen::Vector4d::Constant(a.rotor_speed_min));
  EXPECT_TRUE(out.thrust_saturated);
  const MixerOutput out2 = mixer.Mix(10.0, Eigen::Vector3d(0.0, std::numeric_limits<double>::infinity(), 0.0));
  EXPECT_EQ(out2.rotor_speeds, Eigen::Vector4d::Constant(a.rotor_speed_min));
}

TEST(Mixer, NoYawAuthorityWithoutDragTorque) {
  AirframeSpec a;
  a.drag_torque_coefficient = 0.0;
  const Mixer mixer(a);
  const MixerOutput out = mixer.Mix(a.mass * 9.81, Eigen::Vector3d(0.1, 0.0, 0.05));
  EXPECT_TRUE(out.torque_saturated[2]);
  EXPECT_FALSE(out.torque_saturated[0]);
  EXPECT_NEAR(out.tau_B.x(), 0.1, 1e-9);
  EXPECT_TRUE(out.rotor_speeds.allFinite());
}

}  // namespace
}  // namespace fleet::sim
