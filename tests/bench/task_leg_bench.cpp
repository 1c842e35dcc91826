// The onboard planning of a task's leg (vehicle/core/task_leg.hpp), as a tasked vehicle of the
// road search does it at the tick the ground station named: three lanes 3 m apart at 4 m/s,
// the leg certified against the other two vehicles' plans. Issue 24's target: median <= 5 ms.
#include <benchmark/benchmark.h>

#include "vehicle/core/task_leg.hpp"

namespace {

using fleet::planner::Trajectory;
using fleet::vehicle::PlanTaskLeg;
using fleet::vehicle::Task;
using fleet::vehicle::TaskKind;
using fleet::vehicle::TaskLegParams;

Trajectory Lane(double y) {
  fleet::planner::Segment s;
  s.duration = 35.0;
  const Eigen::Vector3d a(45, y, 10), b(185, y, 10);
  for (int k = 0; k <= 5; ++k) s.spatial[static_cast<std::size_t>(k)] = a + (b - a) * k / 5.0;
  s.timing = {1.0 / 35.0, 1.0 / 35.0, 1.0 / 35.0};
  return Trajectory({s});
}

void Run(benchmark::State& state, const Task& task, double own_lane, std::vector<double> other_lanes) {
  const Trajectory own = Lane(own_lane);
  std::vector<Trajectory> others;
  for (const double y : other_lanes) others.push_back(Lane(y));
  TaskLegParams params;
  params.footprint_width = 6.0;
  int candidates = 0;
  for (auto _ : state) {
    const fleet::vehicle::TaskLeg leg = PlanTaskLeg(own, 5.0, 5.0, 5.0, task, params, others);
    if (!leg.trajectory) state.SkipWithError(leg.why.c_str());
    candidates = leg.candidates;
    benchmark::DoNotOptimize(leg);
  }
  state.counters["candidates"] = candidates;
}

void BM_InspectLeg(benchmark::State& state) {
  Task task;
  task.kind = TaskKind::kInspect;
  task.point = Eigen::Vector3d(110, 54, 8);
  task.radius = 0.5;
  Run(state, task, 60.0, {63.0, 66.0});
}

void BM_SecondaryRoadLeg(benchmark::State& state) {
  Task task;
  task.kind = TaskKind::kRoad;
  task.road = {{88, 68}, {106, 77}};
  Run(state, task, 66.0, {60.0, 63.0});
}

}  // namespace

BENCHMARK(BM_InspectLeg)->Unit(benchmark::kMillisecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(BM_SecondaryRoadLeg)->Unit(benchmark::kMillisecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK_MAIN();
