// Time per call of the collision-avoidance core (issue 9): detection runs every control tick
// per obstacle in range; speed adjustment and detours only when a collision is predicted.
//
//   build/bench/collision_avoidance_bench [--benchmark_filter=...]

#include <vector>

#include <benchmark/benchmark.h>

#include "planner/core/trajectory.hpp"
#include "vehicle/core/collision_detector.hpp"
#include "vehicle/core/detour_planner.hpp"
#include "vehicle/core/speed_adjustment.hpp"

namespace fleet::vehicle {
namespace {

planner::Segment Straight(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double T) {
  planner::Segment s;
  s.duration = T;
  for (int k = 0; k < 6; ++k) s.spatial[static_cast<std::size_t>(k)] = from + (to - from) * (k / 5.0);
  s.timing = {1.0 / T, 1.0 / T, 1.0 / T};
  return s;
}

// Along x at 5 m/s, 100 m as four 5 s segments (the 20 s horizon spans them all).
planner::Trajectory Path() {
  std::vector<planner::Segment> segments;
  for (int i = 0; i < 4; ++i) segments.push_back(Straight({25.0 * i, 0, 2}, {25.0 * (i + 1), 0, 2}, 5.0));
  return planner::Trajectory(segments);
}

// The curved test segment (tests/unit/vehicle/curved_trajectory.hpp): a genuine degree-15 curve.
planner::Trajectory Curved() {
  planner::Segment s;
  s.duration = 6.0;
  s.spatial = {Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(4, 0, 2), Eigen::Vector3d(8, 1, 2.5),
               Eigen::Vector3d(11, 4, 3), Eigen::Vector3d(12, 8, 3), Eigen::Vector3d(12, 12, 3)};
  s.timing = {0.0, 1.5 / 6.0, 1.5 / 6.0};
  return planner::Trajectory({s});
}

ObstaclePrediction Moving(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double t0) {
  ObstaclePrediction o;
  o.t0 = t0;
  o.t1 = t0 + 20.0;
  o.p_W = p;
  o.v_W = v;
  o.curve.col(0) = p;
  o.curve.col(1) = p + 20.0 * v;
  o.radius = 0.5;
  return o;
}

void BM_DetectCrossingStraight(benchmark::State& state) {
  const planner::Trajectory path = Path();
  const ObstaclePrediction o = Moving({50, -4, 2}, {0, 2, 0}, 8.0);
  for (auto _ : state) benchmark::DoNotOptimize(DetectCollision(path, 8.0, 8.0, o, CollisionParams{}));
}
BENCHMARK(BM_DetectCrossingStraight);

void BM_DetectMissStraight(benchmark::State& state) {
  const planner::Trajectory path = Path();
  const ObstaclePrediction o = Moving({50, -4, 7}, {0, 2, 0}, 8.0);
  for (auto _ : state) benchmark::DoNotOptimize(DetectCollision(path, 8.0, 8.0, o, CollisionParams{}));
}
BENCHMARK(BM_DetectMissStraight);

void BM_DetectCurved(benchmark::State& state) {
  const planner::Trajectory path = Curved();
  const ObstaclePrediction o = Moving({8, 4, 2.5}, {1, -1, 0}, 1.0);
  for (auto _ : state) benchmark::DoNotOptimize(DetectCollision(path, 1.0, 1.0, o, CollisionParams{}));
}
BENCHMARK(BM_DetectCurved);

void BM_PlanSpeedAdjustment(benchmark::State& state) {
  const planner::Trajectory path = Path();
  const CollisionPrediction c = DetectCollision(path, 7.0, 7.0, Moving({50, -5, 2}, {0, 2, 0}, 7.0), CollisionParams{});
  for (auto _ : state) benchmark::DoNotOptimize(PlanSpeedAdjustment(c, 7.0, 7.0, SpeedAdjustmentParams{}));
}
BENCHMARK(BM_PlanSpeedAdjustment);

void BM_PlanDetourStatic(benchmark::State& state) {
  const planner::Trajectory path = Path();
  ObstaclePrediction o = Moving({60, 0.5, 2}, Eigen::Vector3d::Zero(), 8.0);
  o.is_static = true;
  const CollisionPrediction c = DetectCollision(path, 8.0, 8.0, o, CollisionParams{});
  DetourParams p;
  p.max_position = 3.0;
  p.E_d = 4.5;
  for (auto _ : state) benchmark::DoNotOptimize(PlanDetour(path, 8.5, 8.0, 8.0, o, c, p));
}
BENCHMARK(BM_PlanDetourStatic)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace fleet::vehicle

BENCHMARK_MAIN();
