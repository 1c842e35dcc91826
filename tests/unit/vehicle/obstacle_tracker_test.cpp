#include "vehicle/core/obstacle_tracker.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"

namespace fleet::vehicle {
namespace {

// The mission file's track noise (avoidance.track_noise_*) at the 100 Hz control tick.
constexpr double kDt = 0.01;             // [s] between tracks
constexpr double kPositionNoise = 0.05;  // [m], 1 σ per axis
constexpr double kVelocityNoise = 0.05;  // [m/s], 1 σ per axis

struct Noise {
  double dt = kDt;
  double position = kPositionNoise;
  double velocity = kVelocityNoise;
};

// Feeds `count` noisy tracks of an obstacle at p0 + v t and returns the last time.
double FeedNoisy(ObstacleTracker& tracker, std::uint16_t id, const Eigen::Vector3d& p0, const Eigen::Vector3d& v,
                 int count, std::mt19937& rng, const Noise& noise = Noise{}) {
  std::normal_distribution<double> position_noise(0.0, noise.position);
  std::normal_distribution<double> velocity_noise(0.0, noise.velocity);
  double t = 0.0;
  for (int k = 0; k < count; ++k) {
    t = k * noise.dt;
    ObstacleTrack track;
    track.id = id;
    track.t = t;
    track.p_W = p0 + v * t + Eigen::Vector3d(position_noise(rng), position_noise(rng), position_noise(rng));
    track.v_W = v + Eigen::Vector3d(velocity_noise(rng), velocity_noise(rng), velocity_noise(rng));
    track.radius = 0.5;
    EXPECT_TRUE(tracker.Update(track));
  }
  return t;
}

TEST(ObstacleTrackerTest, ExactTracksPredictTheLineExactly) {
  ObstacleTracker tracker;
  const Eigen::Vector3d p0(10, -5, 3), v(1.0, 2.0, 0.0);
  for (int k = 0; k < 5; ++k) {
    ObstacleTrack track{7, k * kDt, p0 + v * (k * kDt), v, 0.4};
    ASSERT_TRUE(tracker.Update(track));
  }
  const double t_last = 4 * kDt;
  const auto prediction = tracker.Predict(7, t_last + 1.0, 10.0);
  ASSERT_TRUE(prediction.has_value());
  EXPECT_FALSE(prediction->is_static);
  EXPECT_DOUBLE_EQ(prediction->t0, t_last + 1.0);
  EXPECT_DOUBLE_EQ(prediction->t1, t_last + 11.0);
  EXPECT_NEAR((prediction->curve.col(0) - (p0 + v * (t_last + 1.0))).norm(), 0.0, 1e-9);
  EXPECT_NEAR((prediction->curve.col(1) - (p0 + v * (t_last + 11.0))).norm(), 0.0, 1e-9);
  EXPECT_NEAR((prediction->v_W - v).norm(), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(prediction->radius, 0.4);
}

// Over many seeds the filtered position and velocity errors must be well below the raw
// noise (passing tracks through would give RMS errors of σ √3).
void ExpectSmoothed(const Noise& noise, int count, double window) {
  const Eigen::Vector3d p0(0, 0, 5), v(3.0, -1.0, 0.0);
  double squared_error = 0.0, squared_velocity_error = 0.0;
  constexpr int kSeeds = 100;
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(static_cast<unsigned>(seed));
    ObstacleTracker tracker(0.1, 1.0, window);
    const double t = FeedNoisy(tracker, 3, p0, v, count, rng, noise);
    const auto prediction = tracker.Predict(3, t, 5.0);
    ASSERT_TRUE(prediction.has_value());
    squared_error += (prediction->p_W - (p0 + v * t)).squaredNorm();
    squared_velocity_error += (prediction->v_W - v).squaredNorm();
  }
  const double rms = std::sqrt(squared_error / kSeeds);
  const double rms_velocity = std::sqrt(squared_velocity_error / kSeeds);
  const double raw = noise.position * std::sqrt(3.0);
  const double raw_velocity = noise.velocity * std::sqrt(3.0);
  EXPECT_LT(rms, 0.5 * raw) << "rms position error " << rms << " m, raw " << raw << " m";
  EXPECT_LT(rms_velocity, 0.5 * raw_velocity) << "rms velocity error " << rms_velocity << " m/s, raw " << raw_velocity;
}

TEST(ObstacleTrackerTest, FilterSmoothsTickRateNoise) { ExpectSmoothed(Noise{}, 300, 1.0); }

TEST(ObstacleTrackerTest, FilterSmoothsSparseCoarseTracks) {
  ExpectSmoothed(Noise{0.1, 0.3, 0.3}, 50, 3.0);  // 10 Hz, σ 0.3: a longer window
}

TEST(ObstacleTrackerTest, SlowObstacleIsStaticWithAConstantPrediction) {
  ObstacleTracker tracker(/*static_speed=*/0.1);
  std::mt19937 rng(11);
  const Eigen::Vector3d p0(20, 1, 2);
  const double t = FeedNoisy(tracker, 4, p0, Eigen::Vector3d(0.01, 0, 0), 300, rng);
  const auto prediction = tracker.Predict(4, t + 2.0, 10.0);
  ASSERT_TRUE(prediction.has_value());
  EXPECT_TRUE(prediction->is_static);
  EXPECT_EQ(prediction->v_W, Eigen::Vector3d::Zero());
  EXPECT_EQ(prediction->curve.col(0), prediction->curve.col(1));
  EXPECT_LT((prediction->p_W - p0).norm(), 0.1);

  ObstacleTracker moving(/*static_speed=*/0.1);
  FeedNoisy(moving, 5, p0, Eigen::Vector3d(0.5, 0, 0), 300, rng);
  EXPECT_FALSE(moving.Predict(5, t, 10.0)->is_static);
}

TEST(ObstacleTrackerTest, BadAndStaleTracksAreIgnored) {
  ObstacleTracker tracker;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(tracker.Update({1, 0.0, Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d::Zero(), 1.0}));
  EXPECT_FALSE(tracker.Update({1, nan, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1.0}));
  EXPECT_FALSE(tracker.Update({1, 0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), -1.0}));
  EXPECT_EQ(tracker.size(), 0u);
  EXPECT_FALSE(tracker.Predict(1, 0.0, 1.0).has_value());
  EXPECT_TRUE(tracker.Update({1, 1.0, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Zero(), 1.0}));
  EXPECT_FALSE(tracker.Update({1, 0.5, Eigen::Vector3d(50, 0, 0), Eigen::Vector3d::Zero(), 1.0}));  // older
  EXPECT_NEAR(tracker.Predict(1, 1.0, 1.0)->p_W.x(), 1.0, 1e-12);
}

TEST(ObstacleTrackerTest, ForgetDropsObstaclesNotSeenRecently) {
  ObstacleTracker tracker(0.1, /*forget_after=*/1.0);
  tracker.Update({1, 0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1.0});
  tracker.Update({2, 0.8, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1.0});
  tracker.Update({3, 1.5, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1.0});
  tracker.Forget(1.6);
  ASSERT_EQ(tracker.size(), 2u);
  EXPECT_FALSE(tracker.Predict(1, 1.6, 1.0).has_value());
  EXPECT_TRUE(tracker.Predict(2, 1.6, 1.0).has_value());
  EXPECT_TRUE(tracker.Predict(3, 1.6, 1.0).has_value());
  for (const std::uint16_t id : tracker.ids()) EXPECT_NE(id, 1);
}

TEST(ObstacleTrackerTest, SteadyStateDoesNotAllocate) {
  ObstacleTracker tracker;
  for (std::uint16_t id = 0; id < 8; ++id) tracker.Update({id, 0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1.0});
  const std::size_t before = test::AllocationCount();
  for (int k = 1; k <= 100; ++k) {
    for (std::uint16_t id = 0; id < 8; ++id) {
      tracker.Update({id, k * kDt, Eigen::Vector3d(k, id, 0), Eigen::Vector3d(1, 0, 0), 1.0});
      const auto prediction = tracker.Predict(id, k * kDt, 20.0);
      EXPECT_TRUE(prediction.has_value());
    }
    tracker.Forget(k * kDt);
  }
  EXPECT_EQ(test::AllocationCount() - before, 0u);
}

}  // namespace
}  // namespace fleet::vehicle
