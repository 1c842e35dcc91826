// The sample validators of the DDS edge (idl/transport/validate.hpp), on the checks the hostile-input
// audit added: a trajectory beyond the limits it states, ticks with repeated or absurd entries,
// fault commands the vehicles could not apply as meant.

#include <cmath>
#include <string>

#include <limits>

#include <gtest/gtest.h>

#include "idl/transport/conversions.hpp"
#include "idl/transport/validate.hpp"
#include "config/loader/plan_file.hpp"

namespace fleet::dds_edge {
namespace {

mission::VehiclePlan CurvedPlan() {
  planner::Segment s;
  s.duration = 6.0;
  s.spatial = {Eigen::Vector3d(0, 0, 2),   Eigen::Vector3d(4, 0, 2),  Eigen::Vector3d(8, 1, 2.5),
               Eigen::Vector3d(11, 4, 3), Eigen::Vector3d(12, 8, 3), Eigen::Vector3d(12, 12, 3)};
  s.timing = {0.0, 0.25, 0.25};  // peak speed about 5 m/s
  mission::VehiclePlan plan;
  plan.id = 1;
  plan.segments = {s};
  return plan;
}

bool Mentions(const std::optional<std::string>& why, const std::string& what) {
  return why && why->find(what) != std::string::npos;
}

TEST(ValidateTest, ATrajectoryMustKeepTheLimitsItStates) {
  mission::VehiclePlan plan = CurvedPlan();
  EXPECT_EQ(Validate(ToIdl(plan, 1)), std::nullopt);
  plan.limits.v_d_max = 2.0;  // the plan flies at about 5 m/s
  EXPECT_TRUE(Mentions(Validate(ToIdl(plan, 1)), "vehicle 1: speed")) << *Validate(ToIdl(plan, 1));
  plan = CurvedPlan();
  for (auto& p : plan.segments[0].spatial) p.x() += 1e8;
  EXPECT_TRUE(Mentions(Validate(ToIdl(plan, 1)), "farther than"));
}

fleet::SimTick TwoVehicleTick() {
  fleet::SimTick tick;
  tick.tick(5);
  tick.t(0.05);
  tick.live({1, 2});
  tick.states().resize(2);
  for (std::size_t i = 0; i < 2; ++i) {
    fleet::MeasuredState& s = tick.states()[i];
    s.vehicle_id(static_cast<std::uint16_t>(i + 1));
    s.q_WB(ToIdl(Eigen::Quaterniond::Identity()));
    s.t_measured(0.05);
  }
  return tick;
}

TEST(ValidateTest, ATickListsEachVehicleOnceWithAPlausibleState) {
  EXPECT_EQ(Validate(TwoVehicleTick()), std::nullopt);
  fleet::SimTick tick = TwoVehicleTick();
  tick.live({1, 1});
  EXPECT_EQ(Validate(tick), "live vehicle 1 appears twice");
  tick = TwoVehicleTick();
  tick.states()[1].vehicle_id(1);
  EXPECT_EQ(Validate(tick), "vehicle 1 appears twice");
  tick = TwoVehicleTick();
  tick.states()[0].p_W(ToIdl(Eigen::Vector3d(0.0, 1e300, 0.0)));  // finite, but no multirotor's
  EXPECT_EQ(Validate(tick), "states[0]: position, velocity or rate beyond any multirotor's");
  tick = TwoVehicleTick();
  tick.states()[1].w_B(ToIdl(Eigen::Vector3d(2e4, 0.0, 0.0)));
  EXPECT_EQ(Validate(tick), "states[1]: position, velocity or rate beyond any multirotor's");
}

TEST(ValidateTest, AnObstacleTrackIsOneOfAnObstacleTheLoaderAccepts) {
  fleet::ObstacleTrack o;
  o.obstacle_id(4);
  o.t(1.0);
  o.p_W(ToIdl(Eigen::Vector3d(15, 10, 4)));
  o.v_W(ToIdl(Eigen::Vector3d(0, -1, 0)));
  o.radius(0.5);
  EXPECT_EQ(Validate(o), std::nullopt);
  // Found by fuzz_sample_tick: finite, but the tracker's prediction of it was not.
  o.v_W(ToIdl(Eigen::Vector3d(0, 7.7e307, 0)));
  EXPECT_EQ(Validate(o), "position, velocity or radius beyond any obstacle's");
  o.v_W(ToIdl(Eigen::Vector3d(0, -1, 0)));
  o.radius(1e300);
  EXPECT_EQ(Validate(o), "position, velocity or radius beyond any obstacle's");
  fleet::SimTick tick = TwoVehicleTick();
  o.v_W(ToIdl(Eigen::Vector3d(0, 7.7e307, 0)));
  o.radius(0.5);
  tick.states()[0].obstacles().push_back(o);
  EXPECT_EQ(Validate(tick), "states[0].obstacles[0]: position, velocity or radius beyond any obstacle's");
}

fleet::FaultCommand Topology(const std::string& name) {
  fleet::FaultCommand c;
  c.kind(fleet::FAULT_TOPOLOGY);
  c.apply_at(-1.0);
  c.topology(name);
  return c;
}

TEST(ValidateTest, AFaultCommandIsOneTheVehiclesCanApply) {
  for (const char* name : {"all_to_all", "ring", "line", "edges"}) EXPECT_EQ(Validate(Topology(name)), std::nullopt);
  // An unknown name used to become all_to_all silently.
  EXPECT_EQ(Validate(Topology("star")), "topology = \"star\" (must be all_to_all, ring, line or edges)");
  fleet::FaultCommand c = Topology("ring");
  c.kind(static_cast<fleet::FaultKind>(7));
  EXPECT_EQ(Validate(c), "kind = 7 (not a fault kind)");
  c = Topology("ring");
  c.kind(fleet::FAULT_DELAY);
  c.delay_ticks(2147483647);  // + 1 overflowed where the vehicle checks it against its table
  EXPECT_TRUE(Mentions(Validate(c), "delay_ticks = 2147483647 (must be in [0, 100000])"));
  c.delay_ticks(3);
  EXPECT_EQ(Validate(c), std::nullopt);
  c.apply_at(1e300);
  EXPECT_TRUE(Mentions(Validate(c), "apply_at"));
}

fleet::TaskCommand Inspect() {
  fleet::TaskCommand c;
  c.task_id(7);
  c.vehicle_id(3);
  c.apply_at(30.0);
  c.kind(fleet::TASK_INSPECT);
  c.point_x(110);
  c.point_y(54);
  c.point_z(8);
  c.radius(0.5);
  return c;
}

fleet::TaskCommand Road(std::initializer_list<std::pair<double, double>> points) {
  fleet::TaskCommand c = Inspect();
  c.kind(fleet::TASK_ROAD);
  for (const auto& [x, y] : points) {
    fleet::GroundPoint q;
    q.x(x);
    q.y(y);
    c.polyline().push_back(q);
  }
  return c;
}

TEST(ValidateTest, ATaskIsOneAVehicleCanPlan) {
  EXPECT_EQ(Validate(Inspect()), std::nullopt);
  EXPECT_EQ(Validate(Road({{88, 68}, {106, 77}})), std::nullopt);
  fleet::TaskCommand c = Inspect();
  c.task_id(0);
  EXPECT_TRUE(Mentions(Validate(c), "task_id = 0"));
  c = Inspect();
  c.vehicle_id(0);
  EXPECT_TRUE(Mentions(Validate(c), "vehicle_id"));
  c = Inspect();
  c.point_y(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(Mentions(Validate(c), "point is not finite"));
  c = Inspect();
  c.radius(0.0);
  EXPECT_TRUE(Mentions(Validate(c), "radius"));
  c = Inspect();
  c.apply_at(std::numeric_limits<double>::infinity());
  EXPECT_TRUE(Mentions(Validate(c), "apply_at"));
  c = Inspect();
  c.kind(static_cast<fleet::TaskKind>(5));
  EXPECT_TRUE(Mentions(Validate(c), "not a task kind"));
  EXPECT_TRUE(Mentions(Validate(Road({{88, 68}})), "a road needs 2 or more"));
  EXPECT_TRUE(Mentions(Validate(Road({{88, 68}, {88.05, 68}})), "within 0.1 m"));
  EXPECT_TRUE(Mentions(Validate(Road({{88, 68}, {1e9, 68}})), "polyline point 1"));
}

}  // namespace
}  // namespace fleet::dds_edge
