// The vehicle's input guards (vehicle/core/input_guard.hpp): ticks and neighbour messages checked
// against the mission before they reach a control law — and a sample that passes costs no
// allocation.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "vehicle/core/input_guard.hpp"

namespace fleet::vehicle {
namespace {

// Three vehicles 1, 2, 5 in mission order; this is vehicle 2. Vehicle 5 is slower (γ̇_max 1.2).
InputGuardParams Params() {
  InputGuardParams p;
  p.own_id = 2;
  p.vehicle_ids = {1, 2, 5};
  VirtualTimeLimits fast;
  fast.gamma_dot_max = 1.5;
  fast.gamma_ddot_max = 0.4;
  VirtualTimeLimits slow;
  slow.gamma_dot_max = 1.2;
  slow.gamma_ddot_max = 0.3;
  p.vehicle_limits = {fast, fast, slow};
  p.fleet_limits = slow;
  p.dt_ctrl = 0.01;
  p.start_time = 1.0;
  p.max_hold = 3600.0;
  return p;
}

TickHeader Tick(std::uint64_t k, bool lockstep = true) {
  return TickHeader{k, static_cast<double>(k) * 0.01, 1.0, lockstep, false};
}

const std::vector<std::uint16_t> kAll = {1, 2, 5};

std::optional<std::string> Check(const TickGuard& guard, const TickHeader& tick, const std::vector<std::uint16_t>& live,
                                 const std::vector<std::uint16_t>& states, double now_s = 0.0) {
  TickKind kind = TickKind::kNew;
  return guard.Check(tick, live, states, now_s, kind);
}

TEST(TickGuardTest, AcceptsTheSimulatorsTicks) {
  TickGuard guard(Params());
  for (std::uint64_t k = 0; k < 5; ++k) {
    TickKind kind = TickKind::kRepeat;
    ASSERT_EQ(guard.Check(Tick(k), kAll, kAll, 0.0, kind), std::nullopt);
    EXPECT_EQ(kind, TickKind::kNew);
    guard.Accept(Tick(k), 0.0);
  }
  // A vehicle lost: the others go on, in mission order.
  EXPECT_EQ(Check(guard, Tick(5), {1, 2}, {1, 2}), std::nullopt);
  EXPECT_EQ(guard.newest(), 4u);
}

TEST(TickGuardTest, RefusesATickThatIsNotTheMissions) {
  TickGuard guard(Params());
  TickHeader wrong_time = Tick(10);
  wrong_time.t = 0.2;  // tick 10 is at 0.1 s
  EXPECT_EQ(Check(guard, wrong_time, kAll, kAll), "tick 10 at t = 0.2 s (tick x dt_ctrl = 0.1 s)");
  TickHeader wrong_start = Tick(10);
  wrong_start.mission_start = 3.0;
  EXPECT_EQ(Check(guard, wrong_start, kAll, kAll), "mission_start = 3 s (the mission's start_time is 1 s)");
  TickHeader late = Tick(2000000000);
  EXPECT_EQ(Check(guard, late, kAll, kAll), "t = 2e+07 s (at most 1e+07 s)");
  EXPECT_EQ(Check(guard, Tick(1), {1, 2, 9}, {1, 2, 9}), "live vehicle 9 is not in the mission");
  EXPECT_EQ(Check(guard, Tick(1), {2, 1, 5}, {2, 1, 5}), "live vehicle 1 out of mission order, or listed twice");
  EXPECT_EQ(Check(guard, Tick(1), {1, 2, 2}, {1, 2, 2}), "live vehicle 2 out of mission order, or listed twice");
  EXPECT_EQ(Check(guard, Tick(1), kAll, {1, 2}), "2 states for 3 live vehicles");
  EXPECT_EQ(Check(guard, Tick(1), kAll, {1, 5, 2}), "states[1] is vehicle 5's, live[1] is 2");
}

TEST(TickGuardTest, LockstepTicksComeInOrder) {
  TickGuard guard(Params());
  guard.Accept(Tick(7), 0.0);
  TickKind kind = TickKind::kNew;
  EXPECT_EQ(guard.Check(Tick(7), kAll, kAll, 0.0, kind), std::nullopt);
  EXPECT_EQ(kind, TickKind::kRepeat);  // written again: answered again
  EXPECT_EQ(Check(guard, Tick(6), kAll, kAll), "stale: tick 6 is older than tick 7, acted on already");
  EXPECT_EQ(Check(guard, Tick(8), kAll, kAll), std::nullopt);
  // The clock waits for this vehicle: a later tick with it still live is from the future...
  const auto future = Check(guard, Tick(1000000), kAll, kAll);
  ASSERT_TRUE(future);
  EXPECT_EQ(future->rfind("from the future: tick 1000000 after tick 7", 0), 0u) << *future;
  // ...unless the run ended, or went on without it (declared lost: the vehicle stops).
  TickHeader final_tick = Tick(1000);
  final_tick.final_tick = true;
  EXPECT_EQ(Check(guard, final_tick, kAll, kAll), std::nullopt);
  EXPECT_EQ(Check(guard, Tick(1000), {1, 5}, {1, 5}), std::nullopt);
  // Nor may the clock change its mode.
  EXPECT_EQ(Check(guard, Tick(8, false), kAll, kAll), "the clock mode changed (lockstep so far)");
}

TEST(TickGuardTest, RealtimeTicksMayNotOutrunTheWallClock) {
  TickGuard guard(Params());
  guard.Accept(Tick(100, false), 50.0);
  // 0.5 s of wall time (a stalled vehicle): 1.5 x 50 periods and the slack of 10.
  EXPECT_EQ(Check(guard, Tick(100 + 80, false), kAll, kAll, 50.5), std::nullopt);
  EXPECT_TRUE(Check(guard, Tick(100 + 90, false), kAll, kAll, 50.5));
  EXPECT_TRUE(Check(guard, Tick(100 + 1000000, false), kAll, kAll, 50.5));
  EXPECT_TRUE(Check(guard, Tick(99, false), kAll, kAll, 50.5));  // stale
}

TEST(TickGuardTest, TracksAreOfTheTicksTime) {
  EXPECT_EQ(TickGuard::CheckTrack(5.0, 5.0), std::nullopt);
  EXPECT_EQ(TickGuard::CheckTrack(4.5, 5.0), std::nullopt);
  EXPECT_TRUE(TickGuard::CheckTrack(5.01, 5.0));
  EXPECT_TRUE(TickGuard::CheckTrack(3.9, 5.0));
  EXPECT_TRUE(TickGuard::CheckTrack(std::numeric_limits<double>::quiet_NaN(), 5.0));
}

RadioMessage Message(std::uint16_t sender, std::uint64_t tick, double gamma, double gamma_dot = 1.0) {
  RadioMessage m;
  m.sender = sender;
  m.tick = tick;
  m.gamma = gamma;
  m.gamma_dot = gamma_dot;
  return m;
}

TEST(CoordinationGuardTest, AcceptsWhatANeighbourCanSend) {
  const CoordinationGuard guard(Params());
  EXPECT_EQ(guard.Check(Message(1, 299, 1.98), 300), std::nullopt);  // 1.99 s after the start
  EXPECT_EQ(guard.Check(Message(5, 299, 0.0, 0.0), 300), std::nullopt);  // held back, stopped
  EXPECT_EQ(guard.Check(Message(5, 50, 0.0), 300), std::nullopt);  // before the start: γ = 0
}

TEST(CoordinationGuardTest, RefusesSpoofedFutureOrImpossibleMessages) {
  const CoordinationGuard guard(Params());
  EXPECT_EQ(guard.Check(Message(9, 299, 1.0), 300), "sender 9 is not in the mission");
  EXPECT_EQ(guard.Check(Message(2, 299, 1.0), 300), "sender is this vehicle");
  EXPECT_EQ(guard.Check(Message(1, 300, 1.0), 300), "from the future: of tick 300, at tick 300");
  // Vehicle 5 reaches at most γ̇_max 1.2 × (2.99 − 1 + one period) = 2.4 s by tick 299.
  EXPECT_EQ(guard.Check(Message(5, 299, 2.39), 300), std::nullopt);
  EXPECT_TRUE(guard.Check(Message(5, 299, 2.41), 300));
  EXPECT_TRUE(guard.Check(Message(1, 299, -0.5), 300));
  EXPECT_TRUE(guard.Check(Message(1, 299, 1e12), 300));
  EXPECT_TRUE(guard.Check(Message(5, 299, 1.0, 1.25), 300));  // above its γ̇_max
  EXPECT_TRUE(guard.Check(Message(1, 299, 1.0, -0.1), 300));
  EXPECT_TRUE(guard.Check(Message(1, 299, std::numeric_limits<double>::quiet_NaN()), 300));
}

TEST(CoordinationGuardTest, APaceRequestMustBeOneTheFleetCanHaveMade) {
  const CoordinationGuard guard(Params());
  // The fleet's limits are vehicle 5's: γ̈_max 0.3, γ̇ in [0, 1.2].
  const PaceRequest speed_up{5, 1, PaceProfile{2.5, 0.21, 0.5, 1.0}};      // γ̇_d to 1.105
  const PaceRequest hold{1, 3, PaceProfile{2.5, -0.21, 1.0 / 0.21, 3600.0}};  // γ̇_d to 0, an hour
  EXPECT_EQ(guard.CheckPace(speed_up, 299), std::nullopt);
  EXPECT_EQ(guard.CheckPace(hold, 299), std::nullopt);
  RadioMessage relayed = Message(1, 299, 1.9);
  relayed.pace = speed_up;
  EXPECT_EQ(guard.Check(relayed, 300), std::nullopt);

  PaceRequest bad = speed_up;
  bad.origin = 7;
  EXPECT_EQ(guard.CheckPace(bad, 299), "origin 7 is not in the mission");
  bad = speed_up;
  bad.profile.accel = 0.5;
  EXPECT_EQ(guard.CheckPace(bad, 299), "gamma_ddot_d = 0.5 1/s (the fleet's limit is 0.3 1/s)");
  bad = speed_up;
  bad.profile.ramp = 1.5;  // γ̇_d to 1.315 > 1.2
  EXPECT_EQ(guard.CheckPace(bad, 299), "gamma_dot_d to 1.315 (the fleet's limits: [0, 1.2])");
  bad = hold;
  bad.profile.hold = 1e9;
  EXPECT_EQ(guard.CheckPace(bad, 299), "ramp 4.7619 s, hold 1e+09 s (at most 3600 s)");
  bad = speed_up;
  bad.profile.t0 = 10.0;  // after it was sent
  EXPECT_EQ(guard.CheckPace(bad, 299), "starts at t0 = 10 s (sent at 2.99 s, the mission starts at 1 s)");
  bad = speed_up;
  bad.profile.ramp = -1.0;
  EXPECT_EQ(guard.CheckPace(bad, 299), "not finite, or a negative ramp or hold");
  relayed.pace = bad;
  EXPECT_EQ(guard.Check(relayed, 300), "pace request: not finite, or a negative ramp or hold");
}

TEST(CoordinationGuardTest, ArrivalWindowKeepsTheInboxBounded) {
  EXPECT_EQ(CheckArrivalTick(101, 100, true), std::nullopt);
  EXPECT_EQ(CheckArrivalTick(102, 100, true), std::nullopt);
  EXPECT_TRUE(CheckArrivalTick(103, 100, true));
  EXPECT_EQ(CheckArrivalTick(200, 100, false), std::nullopt);
  EXPECT_TRUE(CheckArrivalTick(201, 100, false));
  EXPECT_TRUE(CheckArrivalTick(std::numeric_limits<std::uint64_t>::max(), 100, false));
  EXPECT_EQ(CheckArrivalTick(3, 100, true), std::nullopt);  // old: the receiver drops it as stale
}

TEST(InputGuardTest, AcceptingASampleAllocatesNothing) {
  TickGuard ticks(Params());
  const CoordinationGuard messages(Params());
  RadioMessage relayed = Message(1, 299, 1.9);
  relayed.pace = PaceRequest{5, 1, PaceProfile{2.5, 0.21, 0.5, 1.0}};
  ticks.Accept(Tick(299), 0.0);
  const std::size_t before = test::ThreadAllocationCount();
  TickKind kind = TickKind::kNew;
  for (std::uint64_t k = 300; k < 400; ++k) {
    ASSERT_EQ(ticks.Check(Tick(k), kAll, kAll, 0.0, kind), std::nullopt);
    ticks.Accept(Tick(k), 0.0);
    ASSERT_EQ(messages.Check(relayed, k), std::nullopt);
    ASSERT_EQ(TickGuard::CheckTrack(Tick(k).t, Tick(k).t), std::nullopt);
  }
  EXPECT_EQ(test::ThreadAllocationCount(), before);
}

}  // namespace
}  // namespace fleet::vehicle
