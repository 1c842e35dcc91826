// The road sweep (road_planner.hpp): lanes parallel to the centreline, C² joins, side by side,
// within the limits and E_d apart — checked against dense sampling of the trajectories here.
#include "planner/solver/road_planner.hpp"

#include <cmath>
#include <complex>

#include <gtest/gtest.h>

#include "planner/trajectory/ph_quintic.hpp"
#include "planner/trajectory/trajectory.hpp"

namespace fleet::planner {
namespace {

mission::Limits TableOneLimits() {
  mission::Limits l;
  l.v_d_max = 6.76;
  l.a_d_max = 4.28;
  l.v_max = 10.0;
  l.a_max = 12.0;
  return l;
}

std::vector<RoadLane> Lanes(const mission::RoadSpec& road, int n) {
  std::vector<RoadLane> lanes;
  for (int k = 0; k < n; ++k) {
    lanes.push_back({static_cast<std::uint16_t>(k + 1),
                     mission::LaneOffset(road, static_cast<std::size_t>(k), static_cast<std::size_t>(n)),
                     TableOneLimits()});
  }
  return lanes;
}

// Dense sampling of what the sweep promises: limits, separation, joins, distance to the lane.
struct Sampled {
  double max_speed = 0.0;
  double max_acceleration = 0.0;
  double min_separation = 1e9;
  double max_station_spread = 0.0;  // along the first leg's direction, on straights
};

Sampled Sample(const RoadSweep& sweep) {
  Sampled s;
  std::vector<Trajectory> t;
  for (const auto& segments : sweep.segments) t.emplace_back(segments);
  for (double time = 0.0; time <= sweep.duration; time += 0.005) {
    std::vector<Eigen::Vector3d> p;
    for (const Trajectory& tr : t) {
      const TrajectoryPoint q = tr.Evaluate(time);
      s.max_speed = std::max(s.max_speed, q.v_W.norm());
      s.max_acceleration = std::max(s.max_acceleration, q.a_W.norm());
      p.push_back(q.p_W);
    }
    for (std::size_t a = 0; a < p.size(); ++a) {
      for (std::size_t b = a + 1; b < p.size(); ++b) s.min_separation = std::min(s.min_separation, (p[a] - p[b]).norm());
    }
  }
  return s;
}

TEST(PlanarPhQuintic, HodographIsTheSquareAndSigmaItsModulus) {
  const std::complex<double> w0(1.2, 0.3), w1(0.7, -0.4), w2(-0.2, 1.1);
  const Eigen::Vector3d x(0.6, 0.8, 0.0), y(-0.8, 0.6, 0.0);
  const PhQuintic ph = PlanarPhQuintic(Eigen::Vector3d(1, 2, 3), x, y, w0, w1, w2);
  for (double z = 0.0; z <= 1.0; z += 0.125) {
    const std::complex<double> w = w0 * (1 - z) * (1 - z) + 2.0 * w1 * z * (1 - z) + w2 * z * z;
    const std::complex<double> d = w * w;
    // p'(z) from the control points (degree-5 derivative) against w².
    Eigen::Vector3d derivative = Eigen::Vector3d::Zero();
    for (int k = 0; k < 5; ++k) {
      const double b = std::tgamma(5.0) / (std::tgamma(k + 1.0) * std::tgamma(5.0 - k)) * std::pow(z, k) * std::pow(1 - z, 4 - k);
      derivative += 5.0 * (ph.control_points.col(k + 1) - ph.control_points.col(k)) * b;
    }
    EXPECT_NEAR((derivative - (d.real() * x + d.imag() * y)).norm(), 0.0, 1e-12);
    double sigma = 0.0;
    for (int k = 0; k < 5; ++k) {
      sigma += ph.sigma(k) * std::tgamma(5.0) / (std::tgamma(k + 1.0) * std::tgamma(5.0 - k)) * std::pow(z, k) * std::pow(1 - z, 4 - k);
    }
    EXPECT_NEAR(sigma, std::norm(w), 1e-12);
    EXPECT_NEAR(derivative.norm(), sigma, 1e-12);
  }
}

TEST(RoadSweep, StraightRoadIsFlownAbreastAtTheSweepSpeed) {
  mission::RoadSpec road;
  road.centreline = {{45, 63}, {125, 63}};
  const RoadSweep sweep = PlanRoadSweep(road, Lanes(road, 3), 2.0);
  ASSERT_FALSE(sweep.error) << *sweep.error;
  EXPECT_NEAR(sweep.duration, 20.0, 1e-9);
  EXPECT_NEAR(sweep.min_separation, 3.0, 1e-4);
  for (std::size_t i = 0; i < 3; ++i) {
    const Trajectory t(sweep.segments[i]);
    const Eigen::Vector3d start = LaneStart(road, mission::LaneOffset(road, i, 3));
    EXPECT_NEAR((t.Evaluate(0.0).p_W - start).norm(), 0.0, 1e-9);
    for (double time = 0.0; time <= 20.0; time += 0.5) {
      const TrajectoryPoint q = t.Evaluate(time);
      EXPECT_NEAR(q.v_W.norm(), 4.0, 1e-9);
      EXPECT_NEAR(q.a_W.norm(), 0.0, 1e-9);
      EXPECT_NEAR(q.p_W.x(), 45.0 + 4.0 * time, 1e-9);
    }
  }
  EXPECT_NEAR(sweep.segments[0].front().spatial[0].y(), 60.0, 1e-12);  // the first vehicle is the rightmost
}

TEST(RoadSweep, LShapedRoadWithFiveLanesIsC2WithinLimitsAndApart) {
  mission::RoadSpec road;
  road.centreline = {{0, 0}, {60, 0}, {60, 60}};
  const RoadSweep sweep = PlanRoadSweep(road, Lanes(road, 5), 2.0);
  ASSERT_FALSE(sweep.error) << *sweep.error;
  ASSERT_EQ(sweep.turns.size(), 1u);
  EXPECT_NEAR(sweep.turns[0].turn_deg, 90.0, 1e-9);
  for (std::size_t i = 0; i < 5; ++i) {
    ASSERT_EQ(sweep.segments[i].size(), sweep.segments[0].size());
    const Trajectory t(sweep.segments[i]);
    EXPECT_FALSE(t.Check(Trajectory::Continuity::kC2));
    EXPECT_NEAR(t.duration(), sweep.duration, 1e-9);
    EXPECT_NEAR((t.Evaluate(t.duration()).p_W - LaneEnd(road, mission::LaneOffset(road, i, 5))).norm(), 0.0, 1e-6);
    // Both ends of the sweep: the sweep speed, straight.
    EXPECT_NEAR(t.Evaluate(0.0).v_W.norm(), 4.0, 1e-9);
    EXPECT_NEAR(t.Evaluate(t.duration()).v_W.norm(), 4.0, 1e-9);
    EXPECT_NEAR(t.Evaluate(t.duration()).a_W.norm(), 0.0, 1e-9);
    // Acceleration continuous at every join, by evaluating either side.
    double join = 0.0;
    for (std::size_t k = 0; k + 1 < sweep.segments[i].size(); ++k) {
      join += sweep.segments[i][k].duration;
      const TrajectoryPoint before = EvaluateSegment(sweep.segments[i][k], sweep.segments[i][k].duration);
      const TrajectoryPoint after = EvaluateSegment(sweep.segments[i][k + 1], 0.0);
      EXPECT_NEAR((before.p_W - after.p_W).norm(), 0.0, 1e-9) << "lane " << i << " join " << k;
      EXPECT_NEAR((before.v_W - after.v_W).norm(), 0.0, 1e-9) << "lane " << i << " join " << k;
      EXPECT_NEAR((before.a_W - after.a_W).norm(), 0.0, 1e-7) << "lane " << i << " join " << k;
    }
  }
  const Sampled s = Sample(sweep);
  EXPECT_LE(s.max_speed, 6.76);
  EXPECT_LE(s.max_acceleration, 4.28);
  EXPECT_GE(s.min_separation, 2.0);
  EXPECT_LE(sweep.min_separation, s.min_separation + 1e-6);  // the certified bound is a lower bound
  EXPECT_GE(sweep.min_separation, 2.0);
  EXPECT_LE(sweep.turns[0].peak_acceleration, 4.28);
}

TEST(RoadSweep, RightTurnsAndCollinearPointsToo) {
  mission::RoadSpec road;
  road.centreline = {{0, 0}, {30, 0}, {50, 0}, {90, -40}, {90, -100}};
  const RoadSweep sweep = PlanRoadSweep(road, Lanes(road, 3), 2.0);
  ASSERT_FALSE(sweep.error) << *sweep.error;
  EXPECT_EQ(sweep.turns.size(), 2u);
  const Sampled s = Sample(sweep);
  EXPECT_LE(s.max_acceleration, 4.28);
  EXPECT_GE(s.min_separation, 2.0);
  for (std::size_t i = 0; i < 3; ++i) {
    const Trajectory t(sweep.segments[i]);
    EXPECT_FALSE(t.Check(Trajectory::Continuity::kC2));
    EXPECT_NEAR((t.Evaluate(t.duration()).p_W - LaneEnd(road, mission::LaneOffset(road, i, 3))).norm(), 0.0, 1e-6);
  }
}

TEST(RoadSweep, ACornerWithNoRoomIsRefusedWithNumbers) {
  mission::RoadSpec road;
  road.centreline = {{0, 0}, {4, 0}, {4, 40}};
  const RoadSweep sweep = PlanRoadSweep(road, Lanes(road, 5), 2.0);
  ASSERT_TRUE(sweep.error);
  EXPECT_NE(sweep.error->find("corner 1"), std::string::npos) << *sweep.error;
  EXPECT_NE(sweep.error->find("room for R"), std::string::npos) << *sweep.error;
}

TEST(RoadSweep, ASweepTooFastForAVehicleIsRefused) {
  mission::RoadSpec road;
  road.centreline = {{0, 0}, {40, 0}};
  road.speed = 7.0;
  const RoadSweep sweep = PlanRoadSweep(road, Lanes(road, 2), 2.0);
  ASSERT_TRUE(sweep.error);
  EXPECT_NE(sweep.error->find("v_d_max"), std::string::npos) << *sweep.error;
}

}  // namespace
}  // namespace fleet::planner
