#include "simulator/core/obstacle_field.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "simulator/core/sensor_model.hpp"
#include "tests/unit/simulator/allocation_counter.hpp"

namespace fleet::sim {
namespace {

// Positions are sums of a few products of exact decimals: equal to rounding.
constexpr double kPositionTolerance = 1e-12;

ObstacleSpec Obstacle(std::uint16_t id, double radius, Eigen::Vector3d position,
                      Eigen::Vector3d velocity = Eigen::Vector3d::Zero(), double appear_at = 0.0) {
  ObstacleSpec o;
  o.id = id;
  o.radius = radius;
  o.position = position;
  o.velocity = velocity;
  o.appear_at = appear_at;
  return o;
}

ObstacleSensingSpec Sensing(double range, double sigma_p = 0.0, double sigma_v = 0.0) {
  ObstacleSensingSpec s;
  s.detection_range = range;
  s.track_noise.position = sigma_p;
  s.track_noise.velocity = sigma_v;
  return s;
}

TEST(ObstacleField, ExistsOnlyFromAppearAt) {
  const ObstacleField field({Obstacle(1, 0.5, {30, 40, 6}, {0, -1.5, 0}, 8.0), Obstacle(2, 1.0, {100, 66, 10})});
  std::vector<ObstacleState> present;
  present.reserve(field.size());
  field.PresentAt(7.99, &present);
  ASSERT_EQ(present.size(), 1u);
  EXPECT_EQ(present[0].id, 2) << "the static one exists from t = 0";
  EXPECT_FALSE(field.StateAt(0, 7.99).present);
  EXPECT_EQ(field.StateAt(0, 7.99).v_W, Eigen::Vector3d::Zero()) << "an absent obstacle does not move";
  EXPECT_TRUE(field.StateAt(0, 8.0).present) << "present from appear_at on, inclusive";
  EXPECT_EQ(field.StateAt(0, 8.0).p_W, Eigen::Vector3d(30, 40, 6)) << "`position` is where it is at appear_at";
  field.PresentAt(8.0, &present);
  ASSERT_EQ(present.size(), 2u);
  EXPECT_EQ(present[0].id, 1) << "mission order";
  EXPECT_EQ(present[1].id, 2);
  EXPECT_TRUE(field.StateAt(1, 0.0).present);
}

TEST(ObstacleField, ConstantVelocityFromAppearAt) {
  const Eigen::Vector3d p0(30, 40, 6), v(0.5, -1.5, 0.25);
  const ObstacleField field({Obstacle(7, 0.5, p0, v, 8.0)});
  for (const double t : {8.0, 8.01, 9.5, 12.0, 40.0}) {
    const ObstacleState s = field.StateAt(0, t);
    EXPECT_TRUE(s.present);
    EXPECT_LT((s.p_W - (p0 + v * (t - 8.0))).norm(), kPositionTolerance) << "t = " << t;
    EXPECT_EQ(s.v_W, v);
    EXPECT_EQ(s.radius, 0.5);
    EXPECT_EQ(s.id, 7);
  }
  // The motion agrees with its velocity (a difference quotient, independent of the formula).
  const double h = 0.125;
  EXPECT_LT(((field.StateAt(0, 10.0 + h).p_W - field.StateAt(0, 10.0).p_W) / h - v).norm(), 1e-12);
}

TEST(ObstacleField, RefusesBadObstacles) {
  const auto message = [](std::vector<ObstacleSpec> obstacles) {
    try {
      ObstacleField field(std::move(obstacles));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message({Obstacle(0, 1.0, {0, 0, 0})}).find("obstacles[0].id = 0"), std::string::npos);
  EXPECT_NE(message({Obstacle(3, 1.0, {0, 0, 0}), Obstacle(3, 1.0, {1, 0, 0})}).find("obstacles[1].id = 3"),
            std::string::npos);
  EXPECT_NE(message({Obstacle(1, 0.0, {0, 0, 0})}).find("obstacles[0].radius"), std::string::npos);
  EXPECT_NE(message({Obstacle(1, nan, {0, 0, 0})}).find("obstacles[0].radius"), std::string::npos);
  EXPECT_NE(message({Obstacle(1, 1.0, {nan, 0, 0})}).find("obstacles[0].position"), std::string::npos);
  EXPECT_NE(message({Obstacle(1, 1.0, {0, 0, 0}, {0, nan, 0})}).find("obstacles[0].velocity"), std::string::npos);
  EXPECT_NE(message({Obstacle(1, 1.0, {0, 0, 0}, {0, 0, 0}, -1.0)}).find("obstacles[0].appear_at"),
            std::string::npos);
  EXPECT_EQ(message({}), "accepted");
}

TEST(ObstacleSensor, RefusesBadSpecs) {
  EXPECT_THROW(ObstacleSensor(Sensing(0.0), 1, 1, 1), std::invalid_argument);
  EXPECT_THROW(ObstacleSensor(Sensing(std::numeric_limits<double>::infinity()), 1, 1, 1), std::invalid_argument);
  EXPECT_THROW(ObstacleSensor(Sensing(10.0, -0.1), 1, 1, 1), std::invalid_argument);
  EXPECT_THROW(ObstacleSensor(Sensing(10.0, 0.0, -0.1), 1, 1, 1), std::invalid_argument);
  ObstacleSensingSpec none = Sensing(10.0);
  none.max_tracks = 0;
  EXPECT_THROW(ObstacleSensor(none, 1, 1, 1), std::invalid_argument);
}

TEST(ObstacleSensor, GatesOnCentreDistanceWithinDetectionRange) {
  constexpr double kRange = 15.0;
  // Along x from the vehicle at the origin: exactly at the range (in), just past it (out), a
  // big one whose surface is in range but whose centre is not (out: Eq. 27 is on the centre),
  // one in range that has not appeared yet (out).
  const ObstacleField field({Obstacle(1, 0.5, {kRange, 0, 0}), Obstacle(2, 0.5, {0, kRange + 1e-9, 0}),
                             Obstacle(3, 3.0, {0, 0, kRange + 1.0}), Obstacle(4, 0.5, {1, 1, 1}, {0, 0, 0}, 5.0),
                             Obstacle(5, 0.5, {-3, 4, 0}, {1, 0, 0})});
  ObstacleSensor sensor(Sensing(kRange), 1, 1, field.size());
  const auto& tracks = sensor.Sense(field, Eigen::Vector3d::Zero(), 2.0);
  ASSERT_EQ(tracks.size(), 2u);
  EXPECT_EQ(tracks[0].id, 1);
  EXPECT_EQ(tracks[1].id, 5);
  // No noise: the truth at the tick's time.
  EXPECT_EQ(tracks[0].p_W, Eigen::Vector3d(kRange, 0, 0));
  EXPECT_EQ(tracks[1].p_W, Eigen::Vector3d(-1, 4, 0));
  EXPECT_EQ(tracks[1].v_W, Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(tracks[1].radius, 0.5);
  EXPECT_EQ(tracks[1].t, 2.0);
  // Once obstacle 4 has appeared it is seen.
  const auto& later = sensor.Sense(field, Eigen::Vector3d::Zero(), 5.0);
  ASSERT_EQ(later.size(), 3u);
  EXPECT_EQ(later[1].id, 4);
}

TEST(ObstacleSensor, KeepsTheNearestWhenMoreThanMaxTracks) {
  // 20 obstacles on the x axis at 1, 2, ..., 20 m, listed far to near; range covers all.
  std::vector<ObstacleSpec> obstacles;
  for (int k = 20; k >= 1; --k) obstacles.push_back(Obstacle(static_cast<std::uint16_t>(k), 0.1, {double(k), 0, 0}));
  const ObstacleField field(obstacles);
  ObstacleSensingSpec spec = Sensing(50.0);
  spec.max_tracks = 16;
  ObstacleSensor sensor(spec, 1, 1, field.size());
  const auto& tracks = sensor.Sense(field, Eigen::Vector3d::Zero(), 0.0);
  ASSERT_EQ(tracks.size(), 16u);
  // The nearest 16 are ids 1..16, which the mission lists as 16, 15, ..., 1.
  for (std::size_t k = 0; k < tracks.size(); ++k) EXPECT_EQ(tracks[k].id, 16 - k) << "track " << k;
}

TEST(ObstacleSensor, SameSeedSameTracksAndTheStreamIgnoresTheGeometry) {
  const ObstacleField field({Obstacle(1, 0.5, {5, 0, 0}, {0, 1, 0}), Obstacle(2, 1.0, {0, 8, 2})});
  const ObstacleSensingSpec spec = Sensing(15.0, 0.2, 0.3);
  ObstacleSensor a(spec, 9, 4, field.size()), b(spec, 9, 4, field.size());
  ObstacleSensor other_vehicle(spec, 9, 5, field.size()), other_seed(spec, 10, 4, field.size());
  ObstacleSensor far_first(spec, 9, 4, field.size());
  int differs_vehicle = 0, differs_seed = 0;
  for (int n = 0; n < 100; ++n) {
    const double t = 0.01 * n;
    const Eigen::Vector3d p(0.1 * n, 0, 0);
    const auto ta = a.Sense(field, p, t);  // copies: the next call reuses the buffer
    const auto& tb = b.Sense(field, p, t);
    ASSERT_EQ(ta.size(), 2u);
    ASSERT_EQ(tb.size(), 2u);
    for (std::size_t k = 0; k < ta.size(); ++k) {
      EXPECT_EQ(ta[k].p_W, tb[k].p_W);
      EXPECT_EQ(ta[k].v_W, tb[k].v_W);
    }
    differs_vehicle += other_vehicle.Sense(field, p, t)[0].p_W != ta[0].p_W;
    differs_seed += other_seed.Sense(field, p, t)[0].p_W != ta[0].p_W;
    // A sensor that saw nothing for the first 50 ticks (far away) has the same noise afterwards.
    const auto& tf = far_first.Sense(field, n < 50 ? Eigen::Vector3d(1e4, 0, 0) : p, t);
    if (n < 50) {
      EXPECT_TRUE(tf.empty());
    } else {
      ASSERT_EQ(tf.size(), 2u);
      EXPECT_EQ(tf[0].p_W, ta[0].p_W) << "tick " << n;
      EXPECT_EQ(tf[1].v_W, ta[1].v_W) << "tick " << n;
    }
  }
  EXPECT_EQ(differs_vehicle, 100);
  EXPECT_EQ(differs_seed, 100);
  EXPECT_NE(ObstacleStreamSeed(9, 4), VehicleStreamSeed(9, 4)) << "not the state sensor's stream";
  EXPECT_NE(ObstacleStreamSeed(9, 4), ObstacleStreamSeed(9, 5));
}

// Sample standard deviations over 20000 draws: the relative standard error of a sample std is
// 1/√(2N) ≈ 0.5 %, so 10 % is a 20-sigma band (the seed is fixed anyway).
TEST(ObstacleSensor, NoiseStatistics) {
  constexpr int kSamples = 20000;
  constexpr double kStdTolerance = 0.10;
  constexpr double kSigmaP = 0.05, kSigmaV = 0.2;
  const Eigen::Vector3d p0(3, -2, 1), v(1, 0, -0.5);
  const ObstacleField field({Obstacle(1, 0.5, p0, v)});
  ObstacleSensor sensor(Sensing(1e5, kSigmaP, kSigmaV), 42, 3, field.size());
  Eigen::Matrix<double, 6, 1> sum = Eigen::Matrix<double, 6, 1>::Zero(), sum2 = sum;
  for (int n = 0; n < kSamples; ++n) {
    const double t = 0.01 * n;
    const auto& tracks = sensor.Sense(field, Eigen::Vector3d::Zero(), t);
    ASSERT_EQ(tracks.size(), 1u);
    Eigen::Matrix<double, 6, 1> e;
    e << tracks[0].p_W - (p0 + v * t), tracks[0].v_W - v;
    EXPECT_EQ(tracks[0].radius, 0.5) << "the radius is not noised";
    sum += e;
    sum2 += e.cwiseAbs2();
  }
  for (int k = 0; k < 6; ++k) {
    const double mean = sum[k] / kSamples;
    const double std = std::sqrt(sum2[k] / kSamples - mean * mean);
    const double expected = k < 3 ? kSigmaP : kSigmaV;
    EXPECT_NEAR(std, expected, kStdTolerance * expected) << "component " << k;
    EXPECT_NEAR(mean, 0.0, 5.0 * expected / std::sqrt(kSamples)) << "component " << k;  // 5 sigma
  }
}

TEST(ObstacleSensor, SenseDoesNotAllocate) {
  std::vector<ObstacleSpec> obstacles;
  for (int k = 1; k <= 24; ++k) {
    obstacles.push_back(Obstacle(static_cast<std::uint16_t>(k), 0.3, {double(k), 0, 0}, {0, 0.1, 0}, 0.05 * k));
  }
  const ObstacleField field(obstacles);
  ObstacleSensor sensor(Sensing(15.0, 0.05, 0.05), 3, 2, field.size());
  std::vector<ObstacleState> present;
  present.reserve(field.size());
  const std::size_t before = testing::allocation_count;
  std::size_t seen = 0;
  for (int n = 0; n < 300; ++n) {  // obstacles appear, the vehicle passes, more than 16 in range
    const double t = 0.01 * n;
    seen += sensor.Sense(field, Eigen::Vector3d(0.1 * n, 0, 0), t).size();
    field.PresentAt(t, &present);
  }
  EXPECT_EQ(testing::allocation_count - before, 0u);
  EXPECT_GT(seen, 0u);
}

}  // namespace
}  // namespace fleet::sim
