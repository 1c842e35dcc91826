#include "simulator/core/sensor_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "tests/unit/simulator/allocation_counter.hpp"

namespace fleet::sim {
namespace {

constexpr double kDtCtrl = 0.01;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

RigidBodyState TruthAtTick(int n) {
  RigidBodyState x;
  x.p_W = Eigen::Vector3d(n, 2.0 * n, -n);
  x.v_W = Eigen::Vector3d(0.5 * n, 1.0, 2.0);
  x.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * n, Eigen::Vector3d(0.0, 0.6, 0.8)));
  x.w_B = Eigen::Vector3d(0.1 * n, 0.0, -0.2);
  x.rotor_speeds.setConstant(600.0);
  return x;
}

NoiseSpec SomeNoise() {
  NoiseSpec noise;
  noise.position = 0.1;
  noise.velocity = 0.2;
  noise.attitude_deg = 2.0;
  noise.rate = 0.05;
  return noise;
}

TEST(SensorModel, NoNoiseNoDelayIsIdentity) {
  SensorModel sensor(NoiseSpec{}, 0.0, kDtCtrl, 1, 1);
  EXPECT_EQ(sensor.delay_ticks(), 0u);
  for (int n = 0; n < 10; ++n) {
    const RigidBodyState truth = TruthAtTick(n);
    const MeasuredState m = sensor.Measure(truth);
    EXPECT_EQ(m.p_W, truth.p_W);
    EXPECT_EQ(m.v_W, truth.v_W);
    EXPECT_EQ(m.w_B, truth.w_B);
    EXPECT_LT(m.q_WB.angularDistance(truth.q_WB), 1e-15);
  }
}

TEST(SensorModel, DelayReturnsTheStateKTicksOld) {
  SensorModel sensor(NoiseSpec{}, 0.034, kDtCtrl, 1, 1);  // round(3.4) = 3 ticks
  constexpr int kDelay = 3;
  ASSERT_EQ(sensor.delay_ticks(), static_cast<std::size_t>(kDelay));
  for (int n = 0; n < 20; ++n) {
    const MeasuredState m = sensor.Measure(TruthAtTick(n));
    const int expected_tick = std::max(0, n - kDelay);  // before the buffer fills: the oldest
    const RigidBodyState expected = TruthAtTick(expected_tick);
    EXPECT_EQ(m.p_W, expected.p_W) << "tick " << n;
    EXPECT_EQ(m.v_W, expected.v_W) << "tick " << n;
    EXPECT_EQ(m.w_B, expected.w_B) << "tick " << n;
    EXPECT_LT(m.q_WB.angularDistance(expected.q_WB), 1e-15) << "tick " << n;
    EXPECT_EQ(m.age_ticks, static_cast<std::size_t>(n - expected_tick)) << "tick " << n;  // what it says of itself
  }
}

// Sample standard deviations over 20000 draws: the relative standard error of a sample std is
// 1/√(2N) ≈ 0.5 %, so 10 % is a 20-sigma band (the seed is fixed anyway).
TEST(SensorModel, NoiseStatistics) {
  constexpr int kSamples = 20000;
  constexpr double kStdTolerance = 0.10;
  const NoiseSpec noise = SomeNoise();
  SensorModel sensor(noise, 0.0, kDtCtrl, 42, 3);
  const RigidBodyState truth = TruthAtTick(5);
  Eigen::Matrix<double, 12, 1> sum = Eigen::Matrix<double, 12, 1>::Zero();
  Eigen::Matrix<double, 12, 1> sum2 = Eigen::Matrix<double, 12, 1>::Zero();
  for (int n = 0; n < kSamples; ++n) {
    const MeasuredState m = sensor.Measure(truth);
    const Eigen::AngleAxisd error(truth.q_WB.inverse() * m.q_WB);  // body-frame rotation
    Eigen::Matrix<double, 12, 1> e;
    e << m.p_W - truth.p_W, m.v_W - truth.v_W, error.angle() * error.axis(), m.w_B - truth.w_B;
    sum += e;
    sum2 += e.cwiseAbs2();
  }
  const double sigma[4] = {noise.position, noise.velocity, noise.attitude_deg * kDegToRad, noise.rate};
  for (int k = 0; k < 12; ++k) {
    const double mean = sum[k] / kSamples;
    const double std = std::sqrt(sum2[k] / kSamples - mean * mean);
    const double expected = sigma[k / 3];
    EXPECT_NEAR(std, expected, kStdTolerance * expected) << "component " << k;
    EXPECT_NEAR(mean, 0.0, 5.0 * expected / std::sqrt(kSamples)) << "component " << k;  // 5 sigma
  }
}

TEST(SensorModel, SameSeedSameSequence) {
  SensorModel a(SomeNoise(), 0.02, kDtCtrl, 9, 4);
  SensorModel b(SomeNoise(), 0.02, kDtCtrl, 9, 4);
  SensorModel other_vehicle(SomeNoise(), 0.02, kDtCtrl, 9, 5);
  SensorModel other_seed(SomeNoise(), 0.02, kDtCtrl, 10, 4);
  int differs_vehicle = 0;
  int differs_seed = 0;
  for (int n = 0; n < 100; ++n) {
    const RigidBodyState truth = TruthAtTick(n);
    const MeasuredState ma = a.Measure(truth);
    const MeasuredState mb = b.Measure(truth);
    EXPECT_EQ(ma.p_W, mb.p_W);
    EXPECT_EQ(ma.v_W, mb.v_W);
    EXPECT_EQ(ma.q_WB.coeffs(), mb.q_WB.coeffs());
    EXPECT_EQ(ma.w_B, mb.w_B);
    differs_vehicle += other_vehicle.Measure(truth).p_W != ma.p_W;
    differs_seed += other_seed.Measure(truth).p_W != ma.p_W;
  }
  EXPECT_EQ(differs_vehicle, 100);
  EXPECT_EQ(differs_seed, 100);
  EXPECT_NE(VehicleStreamSeed(9, 4), VehicleStreamSeed(9, 5));
}

TEST(SensorModel, MeasureDoesNotAllocate) {
  SensorModel sensor(SomeNoise(), 0.05, kDtCtrl, 3, 2);
  const RigidBodyState truth = TruthAtTick(1);
  const std::size_t before = testing::allocation_count;
  double sum = 0.0;
  for (int n = 0; n < 20; ++n) sum += sensor.Measure(truth).p_W.x();
  EXPECT_EQ(testing::allocation_count, before);
  EXPECT_NE(sum, 20.0);  // noise was applied
}

TEST(SensorModel, RejectsBadParameters) {
  NoiseSpec noise;
  noise.velocity = -1.0;
  EXPECT_THROW(SensorModel(noise, 0.0, kDtCtrl, 1, 1), std::invalid_argument);
  EXPECT_THROW(SensorModel(NoiseSpec{}, -0.1, kDtCtrl, 1, 1), std::invalid_argument);
  EXPECT_THROW(SensorModel(NoiseSpec{}, 0.0, 0.0, 1, 1), std::invalid_argument);
}

}  // namespace
}  // namespace fleet::sim
