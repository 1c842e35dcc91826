#include "simulator/core/sim_clock.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace fleet::sim {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr double kDt = 0.01;
const WallClock::time_point kT0 = WallClock::time_point() + seconds(1000);  // a made-up wall time

LockstepClock::Timing Timing(double max_real_time_factor = 0.0) {
  return LockstepClock::Timing{2.0, max_real_time_factor, milliseconds(50), milliseconds(20)};
}

TEST(LockstepClock, ATickEndsWithTheLastLiveVehiclesAnswer) {
  LockstepClock clock(3, kDt, 1.0, Timing());
  clock.Start(100, kT0);
  const bool live[] = {true, false, true};
  clock.Await(kT0, [&](std::size_t i) { return live[i]; });
  clock.Sent(kT0);
  EXPECT_EQ(clock.awaited(), 2u);
  EXPECT_FALSE(clock.awaiting(1));
  EXPECT_FALSE(clock.Answer(1));  // not awaited (lost)
  EXPECT_FALSE(clock.Answer(0));
  EXPECT_FALSE(clock.Answer(0));  // a repeat counts once
  EXPECT_EQ(clock.awaited(), 1u);
  EXPECT_TRUE(clock.Answer(2));   // the last one: the tick is complete
  EXPECT_EQ(clock.awaited(), 0u);
  EXPECT_FALSE(clock.Answer(7));  // no such vehicle
  EXPECT_EQ(clock.End(), LockstepClock::Then::kBegin);
  EXPECT_EQ(clock.k(), 1u);
  EXPECT_DOUBLE_EQ(clock.t(), 0.01);
  EXPECT_FALSE(clock.finished());
}

TEST(LockstepClock, FinishesAfterItsTicks) {
  LockstepClock clock(1, kDt, 1.0, Timing());
  clock.Start(3, kT0);
  for (int k = 0; k < 2; ++k) {
    clock.Await(kT0, [](std::size_t) { return true; });
    ASSERT_TRUE(clock.Answer(0));
    EXPECT_EQ(clock.End(), LockstepClock::Then::kBegin);
  }
  clock.Await(kT0, [](std::size_t) { return true; });
  ASSERT_TRUE(clock.Answer(0));
  EXPECT_EQ(clock.End(), LockstepClock::Then::kFinished);
  EXPECT_TRUE(clock.finished());
  EXPECT_EQ(clock.k(), 3u);
  EXPECT_DOUBLE_EQ(clock.duration(), 0.03);
}

TEST(LockstepClock, SilentVehiclesTimeOutAndUnansweredTicksAreResent) {
  LockstepClock clock(2, kDt, 1.0, Timing());
  clock.Start(100, kT0);
  clock.Await(kT0, [](std::size_t) { return true; });
  clock.Sent(kT0);
  clock.Answer(0);
  EXPECT_FALSE(clock.ResendDue(kT0 + milliseconds(49)));
  EXPECT_TRUE(clock.ResendDue(kT0 + milliseconds(50)));
  EXPECT_EQ(clock.WakeAt(kT0 + milliseconds(40)), kT0 + milliseconds(50));  // the resend comes first
  EXPECT_EQ(clock.WakeAt(kT0), kT0 + milliseconds(20));                     // else the poll
  clock.Sent(kT0 + milliseconds(50));  // written again
  EXPECT_FALSE(clock.ResendDue(kT0 + milliseconds(60)));
  EXPECT_FALSE(clock.TimedOut(kT0 + milliseconds(1999)));
  EXPECT_TRUE(clock.TimedOut(kT0 + seconds(2)));
  EXPECT_TRUE(clock.awaiting(1));  // the silent one, to be declared lost
  EXPECT_FALSE(clock.awaiting(0));
  EXPECT_EQ(clock.End(), LockstepClock::Then::kBegin);
  EXPECT_FALSE(clock.awaiting(1));
  EXPECT_FALSE(clock.TimedOut(kT0 + seconds(10)));  // nothing awaited
  EXPECT_FALSE(clock.ResendDue(kT0 + seconds(10)));
}

TEST(LockstepClock, PacedTicksWaitForTheirDueTime) {
  LockstepClock clock(1, kDt, 1.0, Timing(2.0));  // at most twice real time
  clock.Start(100, kT0);
  clock.Await(kT0, [](std::size_t) { return true; });
  clock.Sent(kT0);
  ASSERT_TRUE(clock.Answer(0));
  EXPECT_EQ(clock.End(), LockstepClock::Then::kPause);
  EXPECT_TRUE(clock.paused());
  EXPECT_EQ(clock.due(), kT0 + milliseconds(5));  // t_1 / 2
  EXPECT_EQ(clock.WakeAt(kT0 + milliseconds(1)), kT0 + milliseconds(5));
  clock.Resume();
  EXPECT_FALSE(clock.paused());
}

TEST(TickClock, MeasuresTheSteadyRealTimeFactorAfterStartUp) {
  RealtimeClock clock(kDt, 1.0, milliseconds(50));  // steady from t = 1 s
  clock.Start(300, kT0);
  for (int k = 0; k < 300; ++k) {
    // 1 s of wall time for the first simulated second, then twice real time.
    const auto now = k < 100 ? kT0 + milliseconds(10 * k) : kT0 + seconds(1) + milliseconds(5 * (k - 100));
    clock.BeginTick(now);
    clock.Next();
  }
  EXPECT_TRUE(clock.finished());
  const RealTimeFactor r = clock.Rate(kT0 + seconds(2));
  EXPECT_DOUBLE_EQ(r.sim_seconds, 2.0);  // ticks 100 to 300
  EXPECT_DOUBLE_EQ(r.wall_seconds, 1.0);
  EXPECT_DOUBLE_EQ(r.factor, 2.0);
  EXPECT_DOUBLE_EQ(r.run_wall_seconds, 2.0);
}

TEST(TickClock, WithoutASteadyPartTheWholeRunCounts) {
  RealtimeClock clock(kDt, 5.0, milliseconds(50));
  clock.Start(100, kT0);
  for (int k = 0; k < 100; ++k) {
    clock.BeginTick(kT0 + milliseconds(10 * k));
    clock.Next();
  }
  const RealTimeFactor r = clock.Rate(kT0 + milliseconds(500));
  EXPECT_DOUBLE_EQ(r.sim_seconds, 1.0);
  EXPECT_DOUBLE_EQ(r.wall_seconds, 0.5);
  EXPECT_DOUBLE_EQ(r.factor, 2.0);
}

TEST(TickClock, ReportsProgressOnceASecond) {
  RealtimeClock clock(kDt, 1.0, milliseconds(50));
  clock.Start(100, kT0);
  EXPECT_FALSE(clock.ProgressDue(kT0 + milliseconds(999)));
  EXPECT_TRUE(clock.ProgressDue(kT0 + seconds(1)));
  EXPECT_FALSE(clock.ProgressDue(kT0 + milliseconds(1500)));
  EXPECT_TRUE(clock.ProgressDue(kT0 + seconds(2)));
  EXPECT_DOUBLE_EQ(clock.WallSecondsSince(kT0 + milliseconds(2500)), 2.5);
}

TEST(TickClock, RefusesABadPeriod) {
  EXPECT_THROW(RealtimeClock(0.0, 1.0, milliseconds(50)), std::invalid_argument);
  EXPECT_THROW(LockstepClock(1, -1.0, 1.0, Timing()), std::invalid_argument);
}

TEST(RealtimeClock, PacesPeriodsOnTheWallClockAndCountsTheLateOnes) {
  RealtimeClock clock(kDt, 1.0, milliseconds(50));
  clock.Start(100, kT0);
  EXPECT_EQ(clock.PeriodEnd(), kT0 + milliseconds(10));
  EXPECT_FALSE(clock.EndPeriod(kT0 + milliseconds(12)));  // a little late is not late
  clock.Next();
  EXPECT_EQ(clock.PeriodEnd(), kT0 + milliseconds(20));
  EXPECT_FALSE(clock.EndPeriod(kT0 + milliseconds(30)));  // one period after: still not
  clock.Next();
  EXPECT_TRUE(clock.EndPeriod(kT0 + milliseconds(41)));   // more than one period after its end
  EXPECT_EQ(clock.late_ticks(), 1u);
  clock.Next();
  EXPECT_EQ(clock.PeriodEnd(), kT0 + milliseconds(40));  // the schedule does not slip
}

}  // namespace
}  // namespace fleet::sim
