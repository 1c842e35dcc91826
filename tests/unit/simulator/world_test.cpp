#include "simulator/core/world.hpp"

#include <cstring>
#include <stdexcept>

#include <gtest/gtest.h>

#include "tests/unit/simulator/allocation_counter.hpp"

namespace fleet::sim {
namespace {

constexpr double kDt = 0.01;

WorldVehicleSpec Vehicle(std::uint16_t id, const Eigen::Vector3d& p) {
  return WorldVehicleSpec{id, AirframeSpec{}, p, CommandBoundsFor(AirframeSpec{}, 0.0, 6.0)};
}

WorldSpec TwoVehicles() {
  WorldSpec spec;
  spec.vehicles = {Vehicle(1, {0.0, 0.0, 2.0}), Vehicle(7, {5.0, 0.0, 2.0})};
  spec.noise.position = 0.02;
  spec.noise.velocity = 0.01;
  spec.delay = 0.02;  // two ticks
  spec.seed = 42;
  spec.overrun_budget = 0.03;
  return spec;
}

bool SameBits(const RigidBodyState& a, const RigidBodyState& b) {
  return std::memcmp(a.p_W.data(), b.p_W.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.v_W.data(), b.v_W.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.q_WB.coeffs().data(), b.q_WB.coeffs().data(), sizeof(double) * 4) == 0 &&
         std::memcmp(a.w_B.data(), b.w_B.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.rotor_speeds.data(), b.rotor_speeds.data(), sizeof(double) * 4) == 0;
}

// A command that moves: a little more thrust and a roll rate that changes with k.
ThrustRateCommand Wiggle(std::uint64_t k) {
  return ThrustRateCommand{15.0 + 0.01 * static_cast<double>(k % 7),
                           Eigen::Vector3d(0.1 * std::sin(0.05 * static_cast<double>(k)), 0.02, 0.0)};
}

TEST(World, StartsWithEveryVehicleLiveInHover) {
  World world(TwoVehicles());
  ASSERT_EQ(world.size(), 2u);
  EXPECT_EQ(world.live_count(), 2u);
  EXPECT_EQ(world.late_count(), 0u);
  EXPECT_EQ(world.IndexOf(7), std::optional<std::size_t>(1));
  EXPECT_FALSE(world.IndexOf(3));
  const VehicleTruth x = world.Truth(1);
  EXPECT_EQ(x.id, 7);
  EXPECT_TRUE(x.live);
  EXPECT_EQ(x.state.p_W, Eigen::Vector3d(5.0, 0.0, 2.0));
  EXPECT_EQ(world.flown(0).thrust, AirframeSpec{}.mass * kGravity);
  // No command yet: each hovers as spawned, and nothing is stale.
  for (std::uint64_t k = 0; k < 100; ++k) world.AdvancePeriod(k);
  EXPECT_LT((world.Truth(0).state.p_W - Eigen::Vector3d(0.0, 0.0, 2.0)).norm(), 1e-9);
  EXPECT_FALSE(world.command_age(0));
  EXPECT_EQ(world.overruns(), 0u);
  EXPECT_TRUE(world.events().empty());
}

TEST(World, MeasuresTheLiveVehiclesWithNoiseAndDelay) {
  World world(TwoVehicles());
  const auto& m0 = world.Measure(0);
  ASSERT_EQ(m0.size(), 2u);
  EXPECT_EQ(m0[0].id, 1);
  EXPECT_EQ(m0[1].id, 7);
  EXPECT_EQ(m0[1].index, 1u);
  EXPECT_TRUE(m0[0].tracks.empty());
  EXPECT_DOUBLE_EQ(m0[0].t_measured, 0.0);  // the delay buffer starts with tick 0's measurement
  EXPECT_NE(m0[0].state.p_W, Eigen::Vector3d(0.0, 0.0, 2.0));  // noise
  EXPECT_LT((m0[0].state.p_W - Eigen::Vector3d(0.0, 0.0, 2.0)).norm(), 0.2);
  world.AdvancePeriod(0);
  world.Measure(1);
  world.AdvancePeriod(1);
  const auto& m2 = world.Measure(2);
  EXPECT_EQ(m2[0].state.age_ticks, 2u);
  EXPECT_DOUBLE_EQ(m2[0].t_measured, 0.0);  // t_2 − 2 dt
}

// The world must give exactly what its parts give when called in the same order: this is what
// keeps a lockstep run byte-identical to the simulator before the World existed.
TEST(World, IsItsPartsInTheSameOrderBitForBit) {
  const WorldSpec spec = TwoVehicles();
  World world(spec);
  Quadrotor body(spec.vehicles[1].airframe, spec.autopilot, spec.vehicles[1].initial_position);
  SensorModel sensors(spec.noise, spec.delay, spec.dt_ctrl, spec.seed, spec.vehicles[1].id);
  for (std::uint64_t k = 0; k < 300; ++k) {
    const auto& measured = world.Measure(k);
    const MeasuredState m = sensors.Measure(body.state());
    ASSERT_EQ(std::memcmp(measured[1].state.p_W.data(), m.p_W.data(), sizeof(double) * 3), 0) << "tick " << k;
    world.Fly(0, k, Wiggle(k + 3));
    world.Fly(1, k, Wiggle(k));
    world.AdvancePeriod(k);
    body.Advance(Wiggle(k), spec.dt_ctrl, spec.dt_phys);
    ASSERT_TRUE(SameBits(world.Truth(1).state, body.state())) << "tick " << k;
  }
  EXPECT_EQ(world.overruns(), 0u);  // every command answered its own tick
}

TEST(World, TwoWorldsOfOneSpecAreIdentical) {
  World a(TwoVehicles()), b(TwoVehicles());
  for (std::uint64_t k = 0; k < 200; ++k) {
    const auto& ma = a.Measure(k);
    const auto& mb = b.Measure(k);
    ASSERT_EQ(std::memcmp(ma[0].state.v_W.data(), mb[0].state.v_W.data(), sizeof(double) * 3), 0);
    a.Fly(0, k, Wiggle(k));
    b.Fly(0, k, Wiggle(k));
    a.AdvancePeriod(k);
    b.AdvancePeriod(k);
  }
  EXPECT_TRUE(SameBits(a.Truth(0).state, b.Truth(0).state));
}

TEST(World, ALostVehicleHoversOnItsAutopilotAndLeavesTheTick) {
  World world(TwoVehicles());
  world.Fly(1, 0, Wiggle(0));
  EXPECT_TRUE(world.DeclareLost(1));
  EXPECT_FALSE(world.DeclareLost(1));  // once
  EXPECT_EQ(world.live_count(), 1u);
  EXPECT_EQ(world.status(1), VehicleStatus::kLost);
  world.AdvancePeriod(0);
  EXPECT_DOUBLE_EQ(world.flown(1).thrust, AirframeSpec{}.mass * kGravity);
  EXPECT_EQ(world.flown(1).w_B, Eigen::Vector3d::Zero());
  const auto& m = world.Measure(1);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].id, 1);
  EXPECT_FALSE(world.Truth(1).live);
  EXPECT_FALSE(world.command_age(1));
}

// Realtime: the newest command is flown each period; once older than the budget the autopilot
// holds the vehicle where that happened, until a fresh command comes.
TEST(World, StaleCommandsAreHeldOnTheFailsafe) {
  World world(TwoVehicles());
  const ThrustRateCommand climb{16.0, Eigen::Vector3d::Zero()};
  std::uint64_t k = 0;
  for (; k < 50; ++k) {  // fresh every tick
    world.Fly(0, k, climb);
    world.AdvancePeriod(k);
    ASSERT_DOUBLE_EQ(*world.command_age(0), 0.0);
  }
  EXPECT_FALSE(world.held(0));
  // Vehicle 0 goes silent after tick 49: ages 1, 2, 3 ticks are within the 3-tick budget.
  for (; k < 53; ++k) {
    world.AdvancePeriod(k);
    EXPECT_FALSE(world.held(0)) << k;
    EXPECT_DOUBLE_EQ(world.flown(0).thrust, climb.thrust);
  }
  const Eigen::Vector3d stale_at = world.Truth(0).state.p_W;
  world.AdvancePeriod(k++);  // 4 ticks old
  ASSERT_TRUE(world.held(0));
  ASSERT_EQ(world.events().size(), 1u);
  EXPECT_EQ(world.events()[0].kind, WorldEventKind::kOverrun);
  EXPECT_EQ(world.events()[0].vehicle, 0u);
  EXPECT_NEAR(world.events()[0].command_age, 0.04, 1e-12);
  EXPECT_DOUBLE_EQ(world.events()[0].t, 0.53);
  EXPECT_NE(world.flown(0).thrust, climb.thrust);
  world.ClearEvents();
  for (; k < 400; ++k) world.AdvancePeriod(k);
  EXPECT_LT((world.Truth(0).state.p_W - stale_at).norm(), 0.2);  // came back and holds (it was climbing)
  EXPECT_LT(world.Truth(0).state.v_W.norm(), 0.01);
  EXPECT_EQ(world.overruns(0), 1u);
  EXPECT_EQ(world.held_ticks(), 400u - 53u);
  EXPECT_TRUE(world.events().empty());
  // Fresh again: it flies its commands, and says so.
  world.Fly(0, k, climb);
  world.AdvancePeriod(k);
  EXPECT_FALSE(world.held(0));
  ASSERT_EQ(world.events().size(), 1u);
  EXPECT_EQ(world.events()[0].kind, WorldEventKind::kOverrunEnded);
  EXPECT_DOUBLE_EQ(world.flown(0).thrust, climb.thrust);
  EXPECT_EQ(world.overruns(), 1u);
  // The other vehicle never had a command: it hovers, and is never held.
  EXPECT_EQ(world.overruns(1), 0u);
}

TEST(World, ALateVehicleIsHeldAtItsSpawnPointUntilItJoins) {
  WorldSpec spec = TwoVehicles();
  spec.disturbances = {DisturbanceSpec{7, 0.0, 100.0, Eigen::Vector3d(0.5, 0.0, 0.0)}};  // it is pushed
  World world(spec);
  world.StartLate(1);
  EXPECT_EQ(world.status(1), VehicleStatus::kLate);
  EXPECT_EQ(world.live_count(), 1u);
  EXPECT_EQ(world.late_count(), 1u);
  EXPECT_FALSE(world.DeclareLost(1));  // not live: stays late
  for (std::uint64_t k = 0; k < 500; ++k) {
    ASSERT_EQ(world.Measure(k).size(), 1u);
    world.AdvancePeriod(k);
  }
  EXPECT_TRUE(world.held(1));
  // The push leaves its steady offset f / (m kp) = 0.5 / (1.5 · 4) m, no more.
  EXPECT_NEAR((world.Truth(1).state.p_W - Eigen::Vector3d(5.0, 0.0, 2.0)).norm(), 0.5 / 6.0, 0.01);
  EXPECT_EQ(world.held_ticks(), 0u);  // only stale commands count
  world.Join(1);
  EXPECT_EQ(world.live_count(), 2u);
  EXPECT_EQ(world.late_count(), 0u);
  EXPECT_FALSE(world.held(1));
  EXPECT_EQ(world.Measure(500).size(), 2u);
}

TEST(World, DisturbancesAreAppliedAndEndedWithEvents) {
  WorldSpec spec = TwoVehicles();
  spec.disturbances = {DisturbanceSpec{1, 0.1, 0.2, Eigen::Vector3d(0.0, 3.0, 0.0)}};
  World world(spec);
  std::vector<WorldEvent> seen;
  for (std::uint64_t k = 0; k < 50; ++k) {
    world.AdvancePeriod(k);
    seen.insert(seen.end(), world.events().begin(), world.events().end());
    world.ClearEvents();
  }
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].kind, WorldEventKind::kDisturbanceApplied);
  EXPECT_DOUBLE_EQ(seen[0].t, 0.1);
  EXPECT_EQ(seen[0].force_W, Eigen::Vector3d(0.0, 3.0, 0.0));
  EXPECT_EQ(seen[1].kind, WorldEventKind::kDisturbanceEnded);
  EXPECT_NEAR(seen[1].t, 0.3, 0.011);  // the first tick at or after 0.1 + 0.2 (round-off)
  EXPECT_GT(world.Truth(0).state.v_W.y(), 0.1);  // pushed: 3 N for 0.2 s on 1.5 kg
  EXPECT_NEAR(world.Truth(1).state.v_W.y(), 0.0, 1e-12);
}

TEST(World, SensesObstaclesInRangeAndReportsChanges) {
  WorldSpec spec = TwoVehicles();
  spec.obstacles = {ObstacleSpec{3, 0.5, {0.0, 10.0, 2.0}, {0.0, -1.0, 0.0}, 0.0}};
  spec.obstacle_sensing.detection_range = 5.0;
  spec.obstacle_sensing.track_noise = {0.0, 0.0};
  World world(spec);
  const auto& m0 = world.Measure(0);  // 8 m from vehicle 1: out of range
  EXPECT_TRUE(m0[0].tracks.empty());
  EXPECT_TRUE(world.events().empty());
  std::uint64_t k = 1;
  for (; k < 600 && world.events().empty(); ++k) {
    world.AdvancePeriod(k - 1);
    world.Measure(k);
  }
  ASSERT_EQ(world.events().size(), 1u);  // vehicle 1 first (vehicle 7 is 5 m further off)
  const WorldEvent e = world.events()[0];
  EXPECT_EQ(e.kind, WorldEventKind::kObstaclesSensed);
  EXPECT_EQ(e.vehicle, 0u);
  ASSERT_EQ(e.obstacle_ids.size(), 1u);
  EXPECT_EQ(e.obstacle_ids[0], 3);
  EXPECT_NEAR(e.t, 5.0, 0.02);  // the obstacle at y = 10 − t comes within 5 m of y = 0
  const auto& m = world.Measure(k);
  ASSERT_EQ(m[0].tracks.size(), 1u);
  EXPECT_EQ(m[0].tracks[0].id, 3);
  EXPECT_DOUBLE_EQ(m[0].tracks[0].radius, 0.5);
  EXPECT_EQ(world.obstacles().size(), 1u);
  EXPECT_EQ(world.ObstaclesAt(k).size(), 1u);
}

TEST(World, AdvancesWithoutAllocating) {
  WorldSpec spec = TwoVehicles();
  spec.obstacles = {ObstacleSpec{3, 0.5, {0.0, 3.0, 2.0}, {0.0, 0.0, 0.0}, 0.0}};
  World world(spec);
  for (std::uint64_t k = 0; k < 5; ++k) {  // the first change of the sensed set is an event
    world.Measure(k);
    world.AdvancePeriod(k);
  }
  world.ClearEvents();
  const std::size_t before = testing::allocation_count;
  for (std::uint64_t k = 5; k < 105; ++k) {
    world.Measure(k);
    world.Fly(0, k, Wiggle(k));
    world.AdvancePeriod(k);
    world.ObstaclesAt(k);
  }
  EXPECT_EQ(testing::allocation_count, before);
}

TEST(World, RefusesABadSpec) {
  WorldSpec spec = TwoVehicles();
  spec.vehicles[1].id = 1;
  EXPECT_THROW(World{spec}, std::invalid_argument);
  spec = TwoVehicles();
  spec.dt_ctrl = 0.0;
  EXPECT_THROW(World{spec}, std::invalid_argument);
  spec = TwoVehicles();
  spec.vehicles[0].airframe.mass = -1.0;
  EXPECT_THROW(World{spec}, std::invalid_argument);
  spec = TwoVehicles();
  spec.obstacles = {ObstacleSpec{0, 1.0, {}, {}, 0.0}};
  EXPECT_THROW(World{spec}, std::invalid_argument);
}

}  // namespace
}  // namespace fleet::sim
