// Time per call of the collision-avoidance core (issue 9): detection runs every control tick
// per obstacle in range; speed adjustment and detours only when a collision is predicted.
//
//   build/bench/collision_avoidance_bench [--benchmark_filter=...]

#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "planner/trajectory/trajectory.hpp"
#include "config/loader/mission.hpp"
#include "config/loader/plan_file.hpp"
#include "config/loader/vehicle_params.hpp"
#include "vehicle/core/collision_detector.hpp"
#include "vehicle/core/detour_planner.hpp"
#include "vehicle/core/speed_adjustment.hpp"
#include "vehicle/core/stop_guard.hpp"
#include "planner/trajectory/trajectory_curves.hpp"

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

// The Fig. 10 case as flown (scripts/bench.sh avoidance plans it first): UAV 3's planned
// trajectory, its avoidance parameters from config/fig10_static_obstacle.yaml, the static
// obstacle as its tracker predicts it. FLEET_FIG10_MISSION, FLEET_FIG10_PLAN name the files.
struct Fig10Case {
  planner::Trajectory trajectory;
  std::vector<planner::Trajectory> others;  // UAV 1's and UAV 2's plans
  AvoidanceParams params;
  ObstaclePrediction obstacle;
};

const Fig10Case* LoadFig10() {
  static const std::optional<Fig10Case> scene = []() -> std::optional<Fig10Case> {
    const char* mission_file = std::getenv("FLEET_FIG10_MISSION");
    const char* plan_file = std::getenv("FLEET_FIG10_PLAN");
    if (mission_file == nullptr || plan_file == nullptr) return std::nullopt;
    const mission::Mission m = mission::LoadMission(mission_file);
    const mission::FleetPlan plan = mission::ReadPlan(plan_file);
    const mission::VehiclePlan* uav3 = plan.Find(3);
    if (uav3 == nullptr || m.obstacles.empty()) return std::nullopt;
    Fig10Case c;
    c.trajectory = uav3->trajectory();
    for (const std::uint16_t id : {1, 2}) {
      if (const mission::VehiclePlan* other = plan.Find(id)) c.others.push_back(other->trajectory());
    }
    c.params = AvoidanceParamsFor(m, 3);
    c.obstacle = Moving(m.obstacles.front().position, Eigen::Vector3d::Zero(), 0.0);
    c.obstacle.id = m.obstacles.front().id;
    c.obstacle.radius = m.obstacles.front().radius;
    c.obstacle.is_static = true;
    return c;
  }();
  return scene ? &*scene : nullptr;
}

// Detection per obstacle per tick over the approach: the target at trajectory time γ = t.
void BM_Fig10Detect(benchmark::State& state) {
  const Fig10Case* c = LoadFig10();
  if (c == nullptr) return state.SkipWithError("set FLEET_FIG10_MISSION and FLEET_FIG10_PLAN (scripts/bench.sh avoidance)");
  const double gamma = 0.1 * static_cast<double>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(DetectCollision(c->trajectory, gamma, gamma, c->obstacle, c->params.collision));
  }
}
BENCHMARK(BM_Fig10Detect)->DenseRange(20, 120, 20);  // γ = 2 … 12 s

// The same as the control tick runs it: the trajectory's pieces composed once (the supervisor
// keeps them per trajectory), restricted in fixed buffers.
void BM_Fig10DetectOnTheTick(benchmark::State& state) {
  const Fig10Case* c = LoadFig10();
  if (c == nullptr) return state.SkipWithError("set FLEET_FIG10_MISSION and FLEET_FIG10_PLAN (scripts/bench.sh avoidance)");
  const TrajectoryCurves curves(c->trajectory);
  const double gamma = 0.1 * static_cast<double>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(DetectCollision(curves, c->trajectory, gamma, gamma, c->obstacle, c->params.collision));
  }
}
BENCHMARK(BM_Fig10DetectOnTheTick)->DenseRange(20, 120, 20);

// One detour, built and certified, asked at the detection moments of the flights (γ ≈ 6 … 9 s:
// where the obstacle comes into range, settles, and later); the worst of them must stay under
// one control period. Second argument 1: sized by the free space, certified against UAV 1's and
// UAV 2's plans; 0: the blanket Δp.
void BM_Fig10PlanDetour(benchmark::State& state) {
  const Fig10Case* c = LoadFig10();
  if (c == nullptr) return state.SkipWithError("set FLEET_FIG10_MISSION and FLEET_FIG10_PLAN (scripts/bench.sh avoidance)");
  const double gamma = 0.1 * static_cast<double>(state.range(0));
  const std::vector<planner::Trajectory> none;
  const std::vector<planner::Trajectory>& others = state.range(1) != 0 ? c->others : none;
  const CollisionPrediction collision = DetectCollision(c->trajectory, gamma, gamma, c->obstacle, c->params.collision);
  const double start_min = gamma + c->params.replan_lead * c->params.speed.limits.gamma_dot_max + 0.05;
  bool found = true;
  for (auto _ : state) {
    const DetourPlan plan =
        PlanDetour(c->trajectory, start_min, gamma, gamma, c->obstacle, collision, c->params.detour, others);
    found = plan.trajectory.has_value();
    benchmark::DoNotOptimize(plan);
  }
  state.counters["found"] = found ? 1.0 : 0.0;
}
BENCHMARK(BM_Fig10PlanDetour)
    ->ArgsProduct({{60, 65, 70, 75, 80, 85, 90}, {0, 1}})
    ->ArgNames({"gamma_ds", "plans"})
    ->Unit(benchmark::kMicrosecond);

// The last-resort layer's tick over the Fig. 10 approach without a detour (γ = 2 … 12 s: far off,
// then flying on comes within d_safe and the stop checks run too): one obstacle, no pace held.
void BM_Fig10StopGuardTick(benchmark::State& state) {
  const Fig10Case* c = LoadFig10();
  if (c == nullptr) return state.SkipWithError("set FLEET_FIG10_MISSION and FLEET_FIG10_PLAN (scripts/bench.sh avoidance)");
  const TrajectoryCurves curves(c->trajectory);
  const double gamma = 0.1 * static_cast<double>(state.range(0));
  const std::vector<ObstaclePrediction> obstacles = {c->obstacle};
  for (auto _ : state) {
    std::uint32_t epoch = 0;
    StopGuard guard(3, c->params.stop, epoch);
    SharedPace pace;
    guard.Step(gamma, gamma, curves, c->trajectory, obstacles, pace);
    benchmark::DoNotOptimize(pace);
  }
}
BENCHMARK(BM_Fig10StopGuardTick)->DenseRange(20, 120, 20)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace fleet::vehicle

BENCHMARK_MAIN();
