// Points of interest (inspection_planner.hpp): the detour passes through the point, re-converges
// C² in time, and its certified figures bound what dense sampling of the trajectory finds here.
#include "planner/solver/inspection_planner.hpp"

#include <gtest/gtest.h>

#include "planner/solver/mission_solver.hpp"
#include "planner/solver/plan_check.hpp"
#include "planner/solver/road_planner.hpp"

namespace fleet::planner {
namespace {

struct Fleet {
  mission::RoadSpec road;
  std::vector<Trajectory> lanes;
  mission::Limits limits;
};

Fleet StraightRoad() {
  Fleet f;
  f.road.centreline = {{0, 0}, {120, 0}};
  f.limits.v_d_max = 6.76;
  f.limits.a_d_max = 4.28;
  f.limits.v_max = 10;
  f.limits.a_max = 12;
  std::vector<RoadLane> lanes;
  for (std::size_t k = 0; k < 3; ++k) lanes.push_back({static_cast<std::uint16_t>(k + 1), mission::LaneOffset(f.road, k, 3), f.limits});
  const RoadSweep sweep = PlanRoadSweep(f.road, lanes, 2.0);
  EXPECT_FALSE(sweep.error);
  for (const auto& s : sweep.segments) f.lanes.emplace_back(s);
  return f;
}

TEST(Inspection, PassesThroughThePointAndRejoinsTheLaneInTime) {
  const Fleet f = StraightRoad();
  const Eigen::Vector3d point(60, -9, 8);  // 6 m right of the rightmost lane (y = −3), 2 m lower
  const InspectionPlan plan = PlanInspection(f.lanes[0], 0.0, {f.lanes[1], f.lanes[2]}, point, 0.5, f.limits, 2.0);
  ASSERT_TRUE(plan.detour) << plan.why;
  EXPECT_NEAR(plan.closest_time, 15.0, 1e-3);         // x = 4 t reaches 60 at 15 s
  EXPECT_NEAR(plan.lane_distance, std::sqrt(40.0), 1e-3);
  const Trajectory flown = f.lanes[0].WithDetour(*plan.detour);
  EXPECT_FALSE(flown.Check(Trajectory::Continuity::kC2));
  EXPECT_NEAR((flown.Evaluate(plan.closest_time).p_W - point).norm(), 0.0, 1e-9);
  // Outside the window the vehicle is exactly on its lane, abreast of the others.
  const double end = plan.detour->start + plan.detour->duration;
  for (double t : {plan.detour->start - 1.0, plan.detour->start, end, end + 2.0}) {
    EXPECT_NEAR((flown.Evaluate(t).p_W - f.lanes[0].Evaluate(t).p_W).norm(), 0.0, 1e-9) << t;
    EXPECT_NEAR((flown.Evaluate(t).v_W - f.lanes[0].Evaluate(t).v_W).norm(), 0.0, 1e-9) << t;
    EXPECT_NEAR((flown.Evaluate(t).a_W - f.lanes[0].Evaluate(t).a_W).norm(), 0.0, 1e-9) << t;
  }
  // The certified figures bound the sampled ones, and meet the limits.
  double speed = 0.0, acceleration = 0.0, separation = 1e9;
  for (double t = plan.detour->start; t <= end; t += 0.002) {
    const TrajectoryPoint q = flown.Evaluate(t);
    speed = std::max(speed, q.v_W.norm());
    acceleration = std::max(acceleration, q.a_W.norm());
    for (std::size_t k = 1; k < 3; ++k) separation = std::min(separation, (q.p_W - f.lanes[k].Evaluate(t).p_W).norm());
  }
  EXPECT_LE(speed, plan.peak_speed + 1e-9);
  EXPECT_LE(acceleration, plan.peak_acceleration + 1e-9);
  EXPECT_GE(separation, plan.min_separation - 1e-3);
  EXPECT_GT(plan.peak_speed, 4.1);  // it did leave the lane
  EXPECT_LE(plan.peak_speed, 6.76);
  EXPECT_LE(plan.peak_acceleration, 4.28);
  EXPECT_GE(plan.min_separation, 2.0);
}

TEST(Inspection, APointAcrossTheOtherLanesIsRefusedWithTheReason) {
  const Fleet f = StraightRoad();
  // Left of the leftmost lane, inspected by the rightmost vehicle: its detour would cross the
  // others' lanes while they fly abreast.
  const InspectionPlan plan =
      PlanInspection(f.lanes[0], 0.0, {f.lanes[1], f.lanes[2]}, Eigen::Vector3d(60, 9, 10), 0.5, f.limits, 2.0);
  ASSERT_FALSE(plan.detour);
  EXPECT_NE(plan.why.find("separation"), std::string::npos) << plan.why;
}

TEST(Inspection, APointTooFarForTheLimitsIsRefused) {
  const Fleet f = StraightRoad();
  const InspectionPlan plan =
      PlanInspection(f.lanes[0], 0.0, {f.lanes[1], f.lanes[2]}, Eigen::Vector3d(60, -80, 10), 0.5, f.limits, 2.0);
  ASSERT_FALSE(plan.detour);
  EXPECT_NE(plan.why.find("no detour"), std::string::npos) << plan.why;
}

// The whole mission: the planner adds the inspection to the plan, and the exact re-check covers
// the detour's window (a detour pushed into the neighbour's lane is caught, with its numbers).
TEST(Inspection, TheSolverPlansItAndTheReCheckCoversTheDetour) {
  const mission::Mission m = mission::ParseMission(
      "mission: {separation: {planning: 2.0, required: 1.0}}\n"
      "vehicles:\n"
      "  - {id: 1, start: {position: [0, 0, 1]}}\n"
      "  - {id: 2, start: {position: [4, 0, 1]}}\n"
      "road: {centreline: [[30, 10], [110, 10]], altitude: 10, speed: 4, lateral_spacing: 3}\n"
      "points_of_interest: [{id: 1, vehicle: 1, position: [70, 2, 9], radius: 0.5}]\n",
      "poi.yaml");
  mission::FleetPlan plan = SolveMission(m);
  ASSERT_EQ(plan.status, mission::PlanStatus::kOptimal) << plan.message;
  ASSERT_EQ(plan.vehicles[0].detours.size(), 1u);
  EXPECT_TRUE(plan.vehicles[1].detours.empty());
  EXPECT_TRUE(CheckPlanConstraints(plan, m).empty());
  // Point the same bump at the neighbour's lane instead (3 m to the left): the check says so.
  plan.vehicles[0].detours[0].offset *= -1.0;
  const std::vector<std::string> problems = CheckPlanConstraints(plan, m);
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems.front().find("vehicle 1 detour at t_d = "), std::string::npos) << problems.front();
  EXPECT_NE(problems.front().find("separation from the others"), std::string::npos) << problems.front();
}

}  // namespace
}  // namespace fleet::planner
