// The guidance core: one vehicle's whole tick, driven as fleet_vehicle drives it.

#include "vehicle/core/guidance_core.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "coordination_fleet.hpp"
#include "curved_trajectory.hpp"

namespace fleet::vehicle {
namespace {

constexpr double kDt = 0.01;          // [s]
constexpr double kStart = 1.0;        // mission start [s]
constexpr double kExact = 1e-12;      // rounding of a few products
const Eigen::Vector3d kSpawn(-1.0, 2.0, 0.5);

GuidanceCore MakeCore(const planner::Trajectory& trajectory = test::CurvedTrajectory()) {
  GuidanceParams params;
  params.dt_ctrl = kDt;
  GuidanceCore core(params);
  EXPECT_TRUE(core.SetHoldPoint(kSpawn));
  EXPECT_FALSE(core.SetTrajectory(trajectory).has_value());
  return core;
}

GuidanceInput At(double t, const VehicleState* state) {
  GuidanceInput input;
  input.t = t;
  input.mission_start = kStart;
  input.state = state;
  return input;
}

// The measured state exactly on the desired trajectory at planning time t_d, pace 1.
VehicleState OnPath(const planner::Trajectory& trajectory, double t_d) {
  const planner::TrajectoryPoint d = trajectory.Evaluate(t_d);
  VehicleState s;
  s.p_W = d.p_W;
  s.v_W = d.v_W;
  return s;
}

TEST(GuidanceCoreTest, HoldsTheSpawnPointUntilTheStart) {
  GuidanceCore core = MakeCore();
  VehicleState s;
  s.p_W = kSpawn + Eigen::Vector3d(0.1, 0.0, 0.0);
  for (int k = 0; k < 100; ++k) {  // t = 0 .. 0.99 s
    const GuidanceOutput out = core.Step(At(k * kDt, &s));
    ASSERT_FALSE(out.started);
    ASSERT_EQ(out.mode, GuidanceMode::kWaiting);
    ASSERT_EQ(out.target.p_W, kSpawn);
    ASSERT_EQ(out.time.gamma, 0.0);
    ASSERT_EQ(out.time.gamma_dot, 1.0);
    ASSERT_NEAR(out.path_error, 0.1, kExact);
  }
  EXPECT_EQ(core.virtual_time().gamma, 0.0);  // Eq. (25) at the start
  const GuidanceOutput first = core.Step(At(kStart, &s));
  EXPECT_TRUE(first.started);
  EXPECT_EQ(first.mode, GuidanceMode::kFollowing);
  EXPECT_EQ(first.time.gamma, 0.0);
  EXPECT_GT(core.virtual_time().gamma, 0.0);
}

// On the path at every tick, perfect network, alone: γ runs at exactly the planned pace, the
// target goes through the end into braking and holding, and arrival is reported once.
TEST(GuidanceCoreTest, FollowsBrakesHoldsAndArrivesOnce) {
  const planner::Trajectory trajectory = test::CurvedTrajectory();
  GuidanceCore core = MakeCore(trajectory);
  const double T = trajectory.duration();
  int arrivals = 0;
  bool braked = false;
  GuidanceOutput out;
  for (int k = 100; k < 100 + static_cast<int>(std::lround((T + 6.0) / kDt)); ++k) {
    const double t = k * kDt;
    // On the path while following; past the end, where the target was at the last tick.
    VehicleState s = OnPath(trajectory, std::min(core.virtual_time().gamma, T));
    if (core.virtual_time().gamma >= T) {
      s.p_W = out.target.p_W;
      s.v_W = out.target.v_W;
    }
    out = core.Step(At(t, &s));
    arrivals += out.arrived_now ? 1 : 0;
    braked = braked || out.mode == GuidanceMode::kBraking;
    if (out.mode == GuidanceMode::kFollowing) {
      ASSERT_NEAR(out.time.gamma, t - kStart, 1e-9) << "t = " << t;  // alone, no lag: γ̇ = 1
      ASSERT_LT(out.path_error, 1e-9);
    }
  }
  EXPECT_EQ(arrivals, 1);
  EXPECT_TRUE(braked);
  EXPECT_EQ(out.mode, GuidanceMode::kHolding);
  EXPECT_TRUE(out.arrived);
  EXPECT_LT((out.target.p_W - core.target().stop_point_W()).norm(), kExact);
}

// The acceleration feed-forward uses the γ̈ the law found at this tick (Eq. 14), and the own
// coordination state of the tick carries that same γ̈.
TEST(GuidanceCoreTest, FeedForwardUsesThisTicksGammaDdot) {
  const planner::Trajectory trajectory = test::CurvedTrajectory();
  GuidanceCore core = MakeCore(trajectory);
  for (int k = 100; k < 300; ++k) {
    const double t = k * kDt;
    const VehicleState s = OnPath(trajectory, core.virtual_time().gamma);
    GuidanceInput input = At(t, &s);
    // A neighbour 0.05 s ahead, then behind: consensus accelerates, then decelerates γ.
    const std::vector<double> neighbour{core.virtual_time().gamma + (k < 200 ? 0.05 : -0.05)};
    input.neighbours = GammaSpan(neighbour);
    const VirtualTime before = core.virtual_time();
    const GuidanceOutput out = core.Step(input);
    ASSERT_NE(out.coordination.gamma_ddot, 0.0);
    ASSERT_EQ(out.time.gamma_ddot, out.coordination.gamma_ddot);
    const planner::TrajectoryPoint d = trajectory.Evaluate(before.gamma);
    const Eigen::Vector3d expected =
        d.a_W * before.gamma_dot * before.gamma_dot + d.v_W * out.coordination.gamma_ddot;  // Eq. (14)
    ASSERT_LT((out.target.a_W - expected).norm(), 1e-9) << "t = " << t;
  }
}

// A measurement `age` old is carried forward: with constant velocity the predicted position is
// exactly p + v age, so the error is measured against where the vehicle is now.
TEST(GuidanceCoreTest, PredictsADelayedMeasurementOverItsAge) {
  GuidanceCore core = MakeCore();
  VehicleState s;
  s.p_W = kSpawn;
  s.v_W = Eigen::Vector3d(2.0, -1.0, 0.5);
  GuidanceInput input = At(0.0, &s);  // hovering target at the spawn point, a_c = 0
  input.state_age = 0.03;
  const GuidanceOutput out = core.Step(input);
  EXPECT_LT((out.e_p_W - (-0.03 * s.v_W)).norm(), kExact);
  input.state_age = 0.0;
  EXPECT_LT(core.Step(input).e_p_W.norm(), kExact);
}

TEST(GuidanceCoreTest, WithoutAMeasurementHoversAndKeepsThePace) {
  GuidanceCore core = MakeCore();
  const double hover = core.controller().HoverCommand().thrust;
  for (int k = 100; k < 150; ++k) {
    const GuidanceOutput out = core.Step(At(k * kDt, nullptr));
    ASSERT_TRUE(out.missing_state);
    ASSERT_EQ(out.mode, GuidanceMode::kFailsafe);
    ASSERT_EQ(out.command.thrust, hover);
    ASSERT_EQ(out.command.w_B, Eigen::Vector3d::Zero());
    ASSERT_EQ(out.coordination.alpha_bar, 0.0);  // nobody is held back by a vehicle it cannot see
  }
  EXPECT_NEAR(core.virtual_time().gamma, 0.5, 1e-9);
}

// A vehicle with a start delay holds its spawn point with γ = 0 until mission start + delay.
TEST(GuidanceCoreTest, StartDelayHoldsUntilThisVehicleSetsOff) {
  GuidanceParams params;
  params.dt_ctrl = kDt;
  params.start_delay = 0.5;
  GuidanceCore core(params);
  ASSERT_TRUE(core.SetHoldPoint(kSpawn));
  ASSERT_FALSE(core.SetTrajectory(test::CurvedTrajectory()).has_value());
  VehicleState s;
  s.p_W = kSpawn;
  for (int k = 100; k < 150; ++k) {  // mission time 0 .. 0.49 s
    const GuidanceOutput out = core.Step(At(k * kDt, &s));
    ASSERT_FALSE(out.started) << "k = " << k;
    ASSERT_EQ(out.mode, GuidanceMode::kWaiting);
    ASSERT_EQ(out.time.gamma, 0.0);
  }
  EXPECT_FALSE(core.Started(kStart + 0.49, kStart));
  EXPECT_TRUE(core.Started(kStart + 0.5, kStart));
  const GuidanceOutput off = core.Step(At(150 * kDt, &s));
  EXPECT_TRUE(off.started);
  EXPECT_EQ(off.mode, GuidanceMode::kFollowing);
  GuidanceParams bad = params;
  bad.start_delay = -1.0;
  EXPECT_THROW(GuidanceCore{bad}, std::invalid_argument);
}

TEST(GuidanceCoreTest, StartedWithoutATrajectoryHoldsAndSaysSo) {
  GuidanceParams params;
  GuidanceCore core(params);
  ASSERT_TRUE(core.SetHoldPoint(kSpawn));
  VehicleState s;
  s.p_W = kSpawn;
  const GuidanceOutput before = core.Step(At(0.5, &s));
  EXPECT_FALSE(before.missing_trajectory);
  const GuidanceOutput after = core.Step(At(kStart, &s));
  EXPECT_TRUE(after.missing_trajectory);
  EXPECT_EQ(after.mode, GuidanceMode::kWaiting);
  EXPECT_EQ(after.target.p_W, kSpawn);
}

TEST(GuidanceCoreTest, RefusesANonFiniteVirtualTimeAndBadParameters) {
  GuidanceCore core = MakeCore();
  EXPECT_FALSE(core.SetVirtualTime(VirtualTime{std::nan(""), 1.0, 0.0}));
  EXPECT_TRUE(core.SetVirtualTime(VirtualTime{2.0, 1.0, 0.0}));
  EXPECT_EQ(core.virtual_time().gamma, 2.0);
  GuidanceParams bad;
  bad.dt_ctrl = 0.0;
  EXPECT_THROW(GuidanceCore{bad}, std::invalid_argument);
  bad = GuidanceParams{};
  bad.path_following.kp = -1.0;
  EXPECT_THROW(GuidanceCore{bad}, std::invalid_argument);
}

TEST(GuidanceCoreTest, StepDoesNotAllocate) {
  const planner::Trajectory trajectory = test::CurvedTrajectory();
  GuidanceCore core = MakeCore(trajectory);
  const std::vector<double> neighbours{0.01, -0.02};
  VehicleState s = OnPath(trajectory, 0.0);
  const std::size_t before = test::AllocationCount();
  for (int k = 0; k < 300; ++k) {
    GuidanceInput input = At(k * kDt, k % 7 == 0 ? nullptr : &s);
    input.state_age = 0.02;
    input.neighbours = GammaSpan(neighbours);
    core.Step(input);
  }
  EXPECT_EQ(test::AllocationCount(), before);
}

}  // namespace
}  // namespace fleet::vehicle
