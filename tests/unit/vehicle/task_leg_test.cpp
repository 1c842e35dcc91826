// The onboard planning of a task's leg (vehicle/core/task_leg.hpp) on three straight sweep lanes
// at 4 m/s, checked against an independent dense evaluation of the trajectory it returns.
#include "vehicle/core/task_leg.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/unit/vehicle/avoidance_scenes.hpp"

namespace fleet::vehicle {
namespace {

constexpr double kSweep = 35.0;  // [s]: x from 45 to 185 at 4 m/s

// A straight lane at 4 m/s (the road search's sweep): x from 45 to 185 at height 10.
planner::Trajectory Lane(double y) {
  return planner::Trajectory({test::StraightSegment(Eigen::Vector3d(45, y, 10), Eigen::Vector3d(185, y, 10), kSweep)});
}

TaskLegParams Params() {
  TaskLegParams p;
  p.E = 1.0;
  p.footprint_width = 6.0;
  return p;
}

// Dense figures of a trajectory over [a, b] (the test's own evaluation, not the planner's bounds).
struct Dense {
  double max_speed = 0.0, max_acceleration = 0.0, min_separation = 1e9;
};
Dense Evaluate(const planner::Trajectory& t, double a, double b, const std::vector<planner::Trajectory>& others) {
  Dense d;
  for (double x = a; x <= b; x += 0.005) {
    const planner::TrajectoryPoint p = t.Evaluate(x);
    d.max_speed = std::max(d.max_speed, p.v_W.norm());
    d.max_acceleration = std::max(d.max_acceleration, p.a_W.norm());
    for (const auto& o : others) d.min_separation = std::min(d.min_separation, (p.p_W - o.Evaluate(x).p_W).norm());
  }
  return d;
}

// The fraction of the polyline within `within` of the trajectory's ground track (dense both ways).
double Coverage(const planner::Trajectory& t, const std::vector<Eigen::Vector2d>& road, double within) {
  std::vector<Eigen::Vector2d> track;
  for (double x = 0.0; x <= t.duration(); x += 0.02) track.push_back(t.Evaluate(x).p_W.head<2>());
  double total = 0.0, covered = 0.0;
  for (std::size_t i = 1; i < road.size(); ++i) {
    const double length = (road[i] - road[i - 1]).norm();
    const int n = static_cast<int>(length / 0.05);
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d q = road[i - 1] + (road[i] - road[i - 1]) * (k + 0.5) / n;
      double best = 1e9;
      for (const auto& p : track) best = std::min(best, (p - q).norm());
      total += length / n;
      if (best <= within) covered += length / n;
    }
  }
  return covered / total;
}

TEST(TaskLeg, InspectsAPointOffTheLaneAndRejoinsIt) {
  const planner::Trajectory lane = Lane(60.0);
  const std::vector<planner::Trajectory> others = {Lane(63.0), Lane(66.0)};
  Task task;
  task.kind = TaskKind::kInspect;
  task.point = Eigen::Vector3d(110, 54, 8);
  task.radius = 0.5;
  const TaskLeg leg = PlanTaskLeg(lane, 5.0, 5.0, 5.0, task, Params(), others, {}, nullptr, {2, 3});
  ASSERT_TRUE(leg.trajectory) << leg.why;
  EXPECT_LE(leg.pass_distance, task.radius);
  double closest = 1e9;
  for (double x = 0.0; x <= kSweep; x += 0.005) closest = std::min(closest, (leg.trajectory->Evaluate(x).p_W - task.point).norm());
  EXPECT_LE(closest, task.radius);
  const double a = leg.detour.start, b = a + leg.detour.duration;
  EXPECT_GE(a, 5.0);
  const Dense d = Evaluate(*leg.trajectory, a, b, others);
  EXPECT_LE(d.max_speed, leg.speed_bound + 1e-6);
  EXPECT_LE(d.max_speed, 0.9 * 6.76);
  EXPECT_LE(d.max_acceleration, leg.acceleration_bound + 1e-6);
  EXPECT_GE(d.min_separation, 1.0 + 0.6);
  // Outside its window the lane is untouched; at both ends C².
  for (const double x : {a - 1.0, b + 1.0, a, b}) {
    EXPECT_NEAR((leg.trajectory->Evaluate(x).p_W - lane.Evaluate(x).p_W).norm(), 0.0, 1e-9);
    EXPECT_NEAR((leg.trajectory->Evaluate(x).v_W - lane.Evaluate(x).v_W).norm(), 0.0, 1e-9);
    EXPECT_NEAR((leg.trajectory->Evaluate(x).a_W - lane.Evaluate(x).a_W).norm(), 0.0, 1e-9);
  }
}

TEST(TaskLeg, SweepsASecondaryRoadAndRejoinsTheLane) {
  const planner::Trajectory lane = Lane(66.0);
  const std::vector<planner::Trajectory> others = {Lane(60.0), Lane(63.0)};
  Task task;
  task.kind = TaskKind::kRoad;
  task.road = {{97, 68}, {117, 78}};
  const TaskLeg leg = PlanTaskLeg(lane, 5.0, 5.0, 5.0, task, Params(), others, {}, nullptr, {1, 2});
  ASSERT_TRUE(leg.trajectory) << leg.why;
  EXPECT_GE(leg.coverage, 0.95);
  EXPECT_GE(Coverage(*leg.trajectory, task.road, 3.0 - 0.5), 0.95);
  const double a = leg.detour.start, b = a + leg.detour.duration;
  const Dense d = Evaluate(*leg.trajectory, a, b, others);
  EXPECT_LE(d.max_speed, leg.speed_bound + 1e-6);
  EXPECT_LE(d.max_speed, 0.9 * 6.76);
  EXPECT_LE(d.max_acceleration, leg.acceleration_bound + 1e-6);
  EXPECT_LE(d.max_acceleration, 0.9 * 4.28);
  EXPECT_GE(d.min_separation, 1.0 + 0.6);
  std::printf("road leg [%.2f, %.2f] s, coverage %.3f, speed %.2f, accel %.2f, candidates %d\n", a, b, leg.coverage,
              leg.speed_bound, leg.acceleration_bound, leg.candidates);
}

// Each refusal names its reason, and nothing is returned to fly.
TEST(TaskLeg, RefusesWhatItCannotCertify) {
  const planner::Trajectory lane = Lane(60.0);
  const std::vector<planner::Trajectory> others = {Lane(63.0), Lane(66.0)};
  Task far;
  far.kind = TaskKind::kInspect;
  far.point = Eigen::Vector3d(110, 10, 8);  // 50 m off the lane
  far.radius = 0.5;
  TaskLeg leg = PlanTaskLeg(lane, 5.0, 5.0, 5.0, far, Params(), others, {}, nullptr, {2, 3});
  EXPECT_FALSE(leg.trajectory);
  EXPECT_NE(leg.why.find("out of reach"), std::string::npos) << leg.why;
  Task onto_neighbour = far;
  onto_neighbour.point = Eigen::Vector3d(110, 62.8, 10);  // on vehicle 2's lane, where vehicle 2 is then
  leg = PlanTaskLeg(lane, 5.0, 5.0, 5.0, onto_neighbour, Params(), others, {}, nullptr, {2, 3});
  EXPECT_FALSE(leg.trajectory);
  EXPECT_NE(leg.why.find("break separation"), std::string::npos) << leg.why;
  EXPECT_NE(leg.why.find("vehicle 2"), std::string::npos) << leg.why;
  // Without those plans the same leg is certified: the check is what refused it.
  EXPECT_TRUE(PlanTaskLeg(lane, 5.0, 5.0, 5.0, onto_neighbour, Params(), {}, {}, nullptr, {}).trajectory);
  Task behind = far;
  behind.point = Eigen::Vector3d(50, 57, 10);  // the lane passed it before the leg can begin
  leg = PlanTaskLeg(lane, 10.0, 10.0, 10.0, behind, Params(), others, {}, nullptr, {2, 3});
  EXPECT_FALSE(leg.trajectory);
  Task road;
  road.kind = TaskKind::kRoad;
  road.road = {{97, 58}, {117, 48}};
  TaskLegParams no_road = Params();
  no_road.footprint_width = 0.0;
  leg = PlanTaskLeg(lane, 5.0, 5.0, 5.0, road, no_road, others, {}, nullptr, {2, 3});
  EXPECT_FALSE(leg.trajectory);
  EXPECT_NE(leg.why.find("no road"), std::string::npos) << leg.why;
  // An obstacle standing on the road's far end: the leg keeps d_safe from it, or is refused.
  ObstaclePrediction o;
  o.id = 9;
  o.t0 = 0.0;
  o.t1 = 1.0;
  o.is_static = true;
  o.radius = 0.5;
  o.curve.col(0) = o.curve.col(1) = Eigen::Vector3d(117, 48, 10);
  leg = PlanTaskLeg(lane, 5.0, 5.0, 5.0, road, Params(), others, {o}, nullptr, {2, 3});
  if (leg.trajectory) {
    double closest = 1e9;
    for (double x = 0.0; x <= kSweep; x += 0.005) closest = std::min(closest, (leg.trajectory->Evaluate(x).p_W - o.curve.col(0)).norm());
    EXPECT_GE(closest - o.radius, 1.0);
  } else {
    EXPECT_NE(leg.why.find("obstacle 9"), std::string::npos) << leg.why;
  }
}

// A seeded family, not the demo's two tasks: points and roads drawn around the outer lane of
// three (most on its free side, some beyond its neighbours, which it may not reach), each leg planned and, when certified, checked by dense evaluation against what its
// certificate claims (limits, the midway rule to both neighbours, the pass distance, the
// coverage). Refusals must say why.
TEST(TaskLeg, SeededTasksKeepTheirCertificates) {
  const planner::Trajectory lane = Lane(66.0);
  const std::vector<planner::Trajectory> others = {Lane(60.0), Lane(63.0)};
  const TaskLegParams params = Params();
  const double kept = params.E + params.fleet_margin;
  std::mt19937 random(24);
  std::uniform_real_distribution<double> x(70.0, 150.0), side(-8.0, 20.0), z(6.0, 14.0), length(5.0, 30.0),
      heading(-1.6, 1.6);
  int accepted[2] = {0, 0}, refused[2] = {0, 0};
  for (int n = 0; n < 120; ++n) {
    Task task;
    task.kind = n % 2 == 0 ? TaskKind::kInspect : TaskKind::kRoad;
    const double x0 = x(random), y0 = 66.0 + side(random);
    if (task.kind == TaskKind::kInspect) {
      task.point = Eigen::Vector3d(x0, y0, z(random));
      task.radius = 0.5;
    } else {
      const double h = heading(random), l = length(random);
      task.road = {{x0, y0}, {x0 + l * std::cos(h), y0 + l * std::sin(h)}};
    }
    const TaskLeg leg = PlanTaskLeg(lane, 5.0, 5.0, 5.0, task, params, others, {}, nullptr, {1, 2});
    const int k = task.kind == TaskKind::kInspect ? 0 : 1;
    if (!leg.trajectory) {
      ++refused[k];
      EXPECT_FALSE(leg.why.empty());
      continue;
    }
    ++accepted[k];
    const double a = leg.detour.start, b = a + leg.detour.duration;
    EXPECT_GE(a, 5.0);
    const Dense d = Evaluate(*leg.trajectory, a, b, others);
    EXPECT_LE(d.max_speed, 0.9 * params.v_limit + 1e-6) << n;
    EXPECT_LE(d.max_acceleration, 0.9 * params.a_limit + 1e-6) << n;
    EXPECT_GE(d.min_separation, kept) << n;
    for (double g = a; g <= b; g += 0.01) {
      const Eigen::Vector3d q = leg.trajectory->Evaluate(g).p_W, own = lane.Evaluate(g).p_W;
      for (const auto& o : others) {
        const Eigen::Vector3d p = o.Evaluate(g).p_W;
        ASSERT_GE((q - 0.5 * (own + p)).dot((own - p).normalized()), 0.5 * kept - 1e-6) << n << " at " << g;
      }
    }
    if (task.kind == TaskKind::kInspect) {
      double closest = 1e9;
      for (double g = a; g <= b; g += 0.005) closest = std::min(closest, (leg.trajectory->Evaluate(g).p_W - task.point).norm());
      EXPECT_LE(closest, task.radius) << n;
    } else {
      EXPECT_GE(Coverage(*leg.trajectory, task.road, 0.5 * params.footprint_width - params.settings.track_margin),
                params.settings.coverage)
          << n;
    }
  }
  std::printf("inspect: %d certified, %d refused; road: %d certified, %d refused\n", accepted[0], refused[0],
              accepted[1], refused[1]);
  EXPECT_GT(accepted[0], 5);
  EXPECT_GT(accepted[1], 5);
  EXPECT_GT(refused[0] + refused[1], 5);  // the family reaches past what the limits allow
}

}  // namespace
}  // namespace fleet::vehicle
