// The vehicle's tick path as fleet_vehicle runs it — the tick reader's validation
// (dds_edge::Validate), OnTick with its tick checks (TickGuard) → the guidance core → the
// coordination link (CoordinationGuard) and world radio → the command written to DDS — allocates
// nothing once flying (issue 8), answers a repeated tick with the same command, and refuses
// hostile ticks without changing the flight.

#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "idl/transport/conversions.hpp"
#include "idl/transport/validate.hpp"
#include "config/loader/mission.hpp"
#include "config/loader/plan_file.hpp"
#include "vehicle/dds/vehicle_node.hpp"

namespace fleet::vehicle {
namespace {

constexpr int kTestDomain = 137;  // unit tests' own id (multi-process tests: 100–140)

class VehicleTick : public ::testing::Test {
 protected:
  void SetUp() override {
    mission_ = mission::LoadMission(FLEET_SOURCE_DIR "/config/given_plan_three.yaml");
    plan_ = mission::ReadPlan(*mission_.plan);
    for (const mission::VehiclePlan& p : plan_.vehicles) trajectories_.push_back(dds_edge::ToCore(dds_edge::ToIdl(p, 1)));
    tick_.lockstep(true);
    tick_.mission_start(mission_.simulation.start_time);
    tick_.live().reserve(mission_.vehicles.size());
    tick_.states().resize(mission_.vehicles.size());
    for (const mission::VehicleSpec& v : mission_.vehicles) tick_.live().push_back(v.id);
  }

  // Tick k: every vehicle exactly on its plan at t − start (γ = t − start), with last tick's γ.
  const fleet::SimTick& Tick(std::uint64_t k) {
    const double t = static_cast<double>(k) * mission_.simulation.dt_ctrl;
    const double gamma = std::max(0.0, t - mission_.simulation.start_time);
    tick_.tick(k);
    tick_.t(t);
    for (std::size_t i = 0; i < mission_.vehicles.size(); ++i) {
      fleet::MeasuredState& s = tick_.states()[i];
      const planner::TrajectoryPoint desired = trajectories_[i].Evaluate(gamma);
      s.vehicle_id(mission_.vehicles[i].id);
      s.p_W(dds_edge::ToIdl(desired.p_W));
      s.v_W(dds_edge::ToIdl(t > mission_.simulation.start_time ? desired.v_W : Eigen::Vector3d::Zero()));
      s.q_WB(dds_edge::ToIdl(Eigen::Quaterniond::Identity()));
      s.w_B(dds_edge::ToIdl(Eigen::Vector3d::Zero()));
      s.t_measured(t);
      fleet::RadioState radio;
      radio.valid(k > 0);
      radio.tick(k > 0 ? k - 1 : 0);
      radio.gamma(std::max(0.0, gamma - mission_.simulation.dt_ctrl));
      radio.gamma_dot(1.0);
      s.radio(radio);
      if (i == 0 && sense_obstacle_) {
        // The obstacle vehicle 1 senses (the simulator's track), refilled in place.
        s.obstacles().resize(1);
        fleet::ObstacleTrack& o = s.obstacles()[0];
        o.obstacle_id(1);
        o.t(t);
        o.p_W(dds_edge::ToIdl(Eigen::Vector3d(15.0, -8.0, 4.0)));
        o.v_W(dds_edge::ToIdl(Eigen::Vector3d::Zero()));
        o.radius(0.5);
        o.present(true);
      }
    }
    return tick_;
  }
  bool sense_obstacle_ = false;

  mission::Mission mission_;
  mission::FleetPlan plan_;
  std::vector<planner::Trajectory> trajectories_;
  fleet::SimTick tick_;
};

// Counted on this thread (the tick handler's, as on the DDS delivery thread): Fast DDS's own
// threads allocate on their own schedule (discovery, heartbeats), and a loaded CI machine once
// caught 8 of theirs in the window.
TEST_F(VehicleTick, FlyingTicksAllocateNothing) {
  VehicleNode node(mission_, mission_.vehicles[0].id, kTestDomain, RadioKind::kWorld);
  node.OnTrajectory(dds_edge::ToIdl(plan_.vehicles[0], 1));
  for (std::uint64_t k = 0; k < 300; ++k) node.OnTick(Tick(k));  // hover, set off, first coordination
  const std::size_t before = test::ThreadAllocationCount();
  for (std::uint64_t k = 300; k < 800; ++k) {  // 5 s of coordinated flight, as the reader delivers it
    const fleet::SimTick& tick = Tick(k);
    ASSERT_EQ(dds_edge::Validate(tick), std::nullopt);
    node.OnTick(tick);
  }
  EXPECT_EQ(test::ThreadAllocationCount(), before);
  EXPECT_EQ(node.rejected_ticks(), 0u);
}

TEST_F(VehicleTick, HostileTicksAreRefusedAndChangeNothing) {
  VehicleNode node(mission_, mission_.vehicles[0].id, kTestDomain, RadioKind::kWorld);
  node.OnTrajectory(dds_edge::ToIdl(plan_.vehicles[0], 1));
  for (std::uint64_t k = 0; k < 400; ++k) node.OnTick(Tick(k));
  std::uint64_t refused = 0;
  const auto expect_refused = [&](const fleet::SimTick& tick, const char* what) {
    node.OnTick(tick);
    EXPECT_EQ(node.rejected_ticks(), ++refused) << what;
  };
  fleet::SimTick hostile = Tick(350);
  expect_refused(hostile, "a stale tick");
  hostile = Tick(1000000);  // had it been taken, every true tick after it would look stale
  expect_refused(hostile, "a tick from the future");
  hostile = Tick(400);
  hostile.t(hostile.t() + 1.0);
  expect_refused(hostile, "a tick whose time is not its number's");
  hostile = Tick(400);
  hostile.live()[1] = 77;
  hostile.states()[1].vehicle_id(77);
  expect_refused(hostile, "an unknown vehicle");
  hostile = Tick(400);
  std::swap(hostile.live()[0], hostile.live()[1]);
  std::swap(hostile.states()[0], hostile.states()[1]);
  expect_refused(hostile, "the vehicles out of mission order");
  hostile = Tick(400);
  hostile.mission_start(hostile.mission_start() + 2.0);
  expect_refused(hostile, "another mission's start");
  hostile = Tick(400);
  hostile.lockstep(false);
  expect_refused(hostile, "another clock mode");
  // The true ticks go on as before: none of those was taken for the newest tick.
  const std::size_t before = test::ThreadAllocationCount();
  for (std::uint64_t k = 400; k < 500; ++k) node.OnTick(Tick(k));
  EXPECT_EQ(test::ThreadAllocationCount(), before);
  EXPECT_EQ(node.rejected_ticks(), refused);
  node.OnTick(Tick(499));  // a repeat is answered again, not refused
  EXPECT_EQ(node.rejected_ticks(), refused);
}

TEST_F(VehicleTick, FlyingTicksWithAnObstacleInRangeAllocateNothing) {
  // Collision avoidance on the tick: the track filed, the obstacle predicted, the certified
  // detection against the remaining trajectory, every tick (beside the path: no manoeuvre).
  mission_.obstacles.push_back(mission::ObstacleSpec{1, 0.5, Eigen::Vector3d(15.0, -8.0, 4.0)});
  mission_.obstacle_sensing.detection_range = 40.0;
  sense_obstacle_ = true;
  VehicleNode node(mission_, mission_.vehicles[0].id, kTestDomain, RadioKind::kWorld);
  node.OnTrajectory(dds_edge::ToIdl(plan_.vehicles[0], 1));
  for (std::uint64_t k = 0; k < 300; ++k) node.OnTick(Tick(k));
  const std::size_t before = test::ThreadAllocationCount();
  for (std::uint64_t k = 300; k < 800; ++k) node.OnTick(Tick(k));
  EXPECT_EQ(test::ThreadAllocationCount(), before);
}

TEST_F(VehicleTick, ObstacleTracksFromTheFutureAreRefused) {
  mission_.obstacles.push_back(mission::ObstacleSpec{1, 0.5, Eigen::Vector3d(15.0, -8.0, 4.0)});
  mission_.obstacle_sensing.detection_range = 40.0;
  sense_obstacle_ = true;
  VehicleNode node(mission_, mission_.vehicles[0].id, kTestDomain, RadioKind::kWorld);
  node.OnTrajectory(dds_edge::ToIdl(plan_.vehicles[0], 1));
  for (std::uint64_t k = 0; k < 300; ++k) node.OnTick(Tick(k));
  fleet::SimTick tick = Tick(300);
  tick.states()[0].obstacles()[0].t(tick.t() + 5.0);
  node.OnTick(tick);
  EXPECT_EQ(node.rejected_tracks(), 1u);
  EXPECT_EQ(node.rejected_ticks(), 0u);  // the tick itself is good
  for (std::uint64_t k = 301; k < 310; ++k) node.OnTick(Tick(k));
  EXPECT_EQ(node.rejected_tracks(), 1u);
}

}  // namespace
}  // namespace fleet::vehicle
