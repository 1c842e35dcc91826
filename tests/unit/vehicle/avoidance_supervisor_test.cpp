// The avoidance supervisor's decisions (Eqs. 27–31 wired): nothing for obstacles that are no
// threat, a speed-adjustment request for a moving obstacle on a collision course, a detour job
// (applied at its stated tick) for a static one, replanning when another vehicle's request in
// force points the other way. Every decision is checked against what the flight would be: the
// request's profile is integrated, the detour's clearance sampled.

#include <algorithm>
#include <optional>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "avoidance_scenes.hpp"
#include "vehicle/core/avoidance_supervisor.hpp"
#include "planner/trajectory/trajectory_curves.hpp"

namespace fleet::vehicle {
namespace {

constexpr double kDt = 0.01;
constexpr std::uint16_t kOwnId = 2;

AvoidanceParams Params() {
  AvoidanceParams p;
  p.dt_ctrl = kDt;
  p.collision.detection_range = 30.0;
  p.collision.d_safe = 1.0;
  p.collision.t_sep = 2.0;
  p.speed.limits = VirtualTimeLimits::FromLimits(planner::Limits{});
  p.speed.t_sep = 2.0;
  p.speed.margin = 0.5;
  p.detour.max_position = 2.0;
  p.detour.max_velocity = 3.0;
  p.detour.max_acceleration = 3.0;
  p.detour.E_d = 3.0;
  p.detour.E = 1.0;
  p.detour.margin = 0.3;
  return p;
}

/// Flies the supervisor on the straight 5 m/s trajectory (γ = t: on schedule) with an obstacle
/// at `p0` at t = 0 moving at `v`, noise-free tracks every tick, from t_from to t_to.
struct Flight {
  AvoidanceSupervisor supervisor{kOwnId, Params()};
  SharedPace pace;
  std::vector<AvoidanceNotice> notices;
  std::vector<ReplanJob> jobs;
  std::vector<std::uint64_t> job_ticks;

  explicit Flight() { supervisor.SetTrajectory(test::StraightTrajectory()); }

  void Run(const Eigen::Vector3d& p0, const Eigen::Vector3d& v, double radius, double t_from, double t_to) {
    for (auto k = static_cast<std::uint64_t>(t_from / kDt + 0.5); k * kDt < t_to; ++k) {
      const double t = static_cast<double>(k) * kDt;
      supervisor.Track(ObstacleTrack{1, t, p0 + t * v, v, radius});
      if (auto job = supervisor.Step(k, t, t, pace)) {
        job_ticks.push_back(k);
        jobs.push_back(std::move(*job));
      }
      for (auto& n : supervisor.TakeNotices()) notices.push_back(std::move(n));
    }
  }
  bool Noticed(const std::string& event) const {
    return std::any_of(notices.begin(), notices.end(), [&](const AvoidanceNotice& n) { return n.event == event; });
  }
};

TEST(AvoidanceSupervisorTest, ObstaclesThatAreNoThreatTriggerNothing) {
  {
    Flight f;  // crosses the path at x = 50 (t = 10) 5 s after the vehicle: Δt_v = 5 s ≥ t_sep
    f.Run(Eigen::Vector3d(50, -15, 2), Eigen::Vector3d(0, 1, 0), 0.5, 0.0, 12.0);
    EXPECT_TRUE(f.notices.empty()) << f.notices.front().event << ": " << f.notices.front().detail;
    EXPECT_TRUE(f.jobs.empty());
    EXPECT_FALSE(f.pace.held().valid());
  }
  {
    Flight f;  // static, on the path, but 60 m beyond the detection range until t = 3
    f.Run(Eigen::Vector3d(95, 0, 2), Eigen::Vector3d::Zero(), 0.5, 0.0, 3.0);
    EXPECT_TRUE(f.notices.empty());
    EXPECT_TRUE(f.jobs.empty());
  }
}

TEST(AvoidanceSupervisorTest, MovingObstacleOnCourseGetsASpeedAdjustmentThatSeparatesIt) {
  Flight f;  // crosses x = 50 at t = 9.2 s: 0.8 s before the vehicle (Δt_v < t_sep)
  const Eigen::Vector3d p0(50, -9.2, 2), v(0, 1, 0);
  f.Run(p0, v, 0.5, 0.0, 6.0);  // in range (30 m) from t ≈ 4.3 s
  ASSERT_TRUE(f.pace.held().valid());
  EXPECT_EQ(f.pace.held().origin, kOwnId);
  EXPECT_LT(f.pace.held().profile.accel, 0.0) << "the obstacle gets there first: slow down (Eq. 30)";
  EXPECT_TRUE(f.jobs.empty());
  ASSERT_TRUE(f.Noticed("avoidance_started"));
  EXPECT_NE(f.notices.front().detail.find("speed_adjustment asked by vehicle 2"), std::string::npos);
  // Flying γ̇ = γ̇_d from the request's start (integrated here), the vehicle reaches x = 50 at
  // least t_sep after the obstacle did.
  const PaceProfile& profile = f.pace.held().profile;
  double gamma = profile.t0, t = profile.t0;
  while (gamma < 10.0) {
    gamma += profile.GammaDotD(t + 0.5e-3) * 1e-3;
    t += 1e-3;
  }
  EXPECT_GE(t - 9.2, 2.0) << "arrives at " << t << " s, the obstacle at 9.2 s";
}

TEST(AvoidanceSupervisorTest, StaticObstacleGetsADetourJobAtItsStatedTick) {
  Flight f;
  const Eigen::Vector3d obstacle(50, 0.2, 2);
  // Sensed from t = 4 s (in range at x = 20), as the simulator sends tracks only within range.
  f.Run(obstacle, Eigen::Vector3d::Zero(), 0.5, 4.0, 6.0);
  ASSERT_EQ(f.jobs.size(), 1u) << "one job, however many ticks see the obstacle";
  const ReplanJob& job = f.jobs.front();
  EXPECT_EQ(job.apply_tick, f.job_ticks.front() + 50) << "replan_lead 0.5 s at dt 0.01 s";
  EXPECT_GE(f.job_ticks.front(), 425u) << "acted on only after settle_time (0.25 s) of tracking";
  EXPECT_FALSE(f.pace.held().valid()) << "no speed adjustment for a static obstacle";
  const DetourPlan plan = job.Run();
  ASSERT_TRUE(plan.trajectory) << plan.why;
  EXPECT_GE(plan.detour.start, job.gamma_start_min);
  double closest = 1e9;
  for (double g = 0.0; g <= 20.0; g += 1e-3) {
    closest = std::min(closest, (plan.trajectory->Evaluate(g).p_W - obstacle).norm() - 0.5);
  }
  EXPECT_GT(closest, 1.0) << "sampled clearance of the detour";
  f.supervisor.ReplanDone(1, 6.0, true, "applied");
  f.supervisor.SetTrajectory(*plan.trajectory);
  f.Run(obstacle, Eigen::Vector3d::Zero(), 0.5, 6.0, 6.5);
  EXPECT_EQ(f.jobs.size(), 1u) << "no second job once the detour clears it";
  EXPECT_TRUE(f.Noticed("avoidance_ended"));
}

TEST(AvoidanceSupervisorTest, NoDetourMakesTheFleetStopBeforeTheObstacleUntilItIsGone) {
  AvoidanceParams params = Params();
  params.detour.max_position = 0.3;  // no detour can clear d_safe + r = 1.5 m
  params.detour.E_d = 1.3;
  AvoidanceSupervisor supervisor(kOwnId, params);
  const planner::Trajectory trajectory = test::StraightTrajectory();
  supervisor.SetTrajectory(trajectory);
  SharedPace pace;
  const Eigen::Vector3d obstacle(50, 0.2, 2);
  std::vector<AvoidanceNotice> notices;
  double gamma = 4.0;
  double closest = 1e9;
  const auto tick = [&](std::uint64_t k, bool sensed) {
    const double t = static_cast<double>(k) * kDt;
    if (sensed) supervisor.Track(ObstacleTrack{1, t, obstacle, Eigen::Vector3d::Zero(), 0.5});
    std::optional<ReplanJob> job = supervisor.Step(k, t, gamma, pace);
    if (job) {
      const DetourPlan plan = job->Run();
      EXPECT_FALSE(plan.trajectory) << "the case needs a refused detour";
      supervisor.ReplanDone(job->obstacle, t, false, plan.why);
    }
    for (auto& n : supervisor.TakeNotices()) notices.push_back(std::move(n));
    pace.Expire(t);
    // The target flies the pace held (the coordination law's job), exactly.
    gamma = PaceMotion(t, gamma, pace.Holds(t) ? &pace.held().profile : nullptr).GammaAt(t + kDt);
    closest = std::min(closest, (trajectory.Evaluate(gamma).p_W - obstacle).norm() - 0.5);
  };
  for (std::uint64_t k = 400; k < 1400; ++k) tick(k, true);
  const auto noticed = [&](const char* event) {
    return std::any_of(notices.begin(), notices.end(), [&](const AvoidanceNotice& n) { return n.event == event; });
  };
  ASSERT_TRUE(noticed("replan_failed"));
  ASSERT_TRUE(noticed("avoidance_stop"));
  ASSERT_TRUE(pace.held().valid());
  EXPECT_EQ(pace.held().origin, kOwnId);
  EXPECT_TRUE(pace.held().profile.IsStop()) << "the fleet stops on its paths";
  EXPECT_NEAR(pace.GammaDotD(14.0), 0.0, 1e-12);
  EXPECT_GE(closest, params.collision.d_safe) << "stopped outside d_safe";
  EXPECT_LT(gamma, 10.0) << "before the obstacle (x = 50 at gamma 10)";
  // The obstacle goes (no more tracks): once forgotten, the stop is released and the fleet flies on.
  for (std::uint64_t k = 1400; k < 1800; ++k) tick(k, false);
  ASSERT_TRUE(noticed("avoidance_stop_released"));
  EXPECT_NEAR(pace.GammaDotD(18.0), 1.0, 1e-12);
  EXPECT_GT(gamma, 10.0) << "flew on past where the obstacle was";
}

TEST(AvoidanceSupervisorTest, ConflictingRequestInForceMakesItReplan) {
  Flight f;
  // Vehicle 1 asked the fleet to slow down; this vehicle's obstacle needs a speed-up.
  f.pace.Offer(PaceRequest{1, 1, PaceProfile{0.0, -0.05, 1.0, 20.0}}, 0.0);
  f.Run(Eigen::Vector3d(50, -10.8, 2), Eigen::Vector3d(0, 1, 0), 0.5, 0.0, 6.0);
  EXPECT_TRUE(f.Noticed("avoidance_conflict"));
  ASSERT_EQ(f.jobs.size(), 1u);
  EXPECT_EQ(f.pace.held().origin, 1) << "the request in force stays the fleet's";
}

TEST(AvoidanceSupervisorTest, TickWithAnObstacleInRangeDoesNotAllocate) {
  // Tracking, prediction and the certified detection of an obstacle in range, every tick: the
  // pieces are restricted in fixed buffers, the segment curves composed once per trajectory.
  Flight f;
  f.Run(Eigen::Vector3d(50, -15, 2), Eigen::Vector3d(0, 1, 0), 0.5, 0.0, 5.0);  // warm up, in range
  const std::size_t before = test::AllocationCount();
  f.Run(Eigen::Vector3d(50, -15, 2), Eigen::Vector3d(0, 1, 0), 0.5, 5.0, 6.0);
  const double per_tick = static_cast<double>(test::AllocationCount() - before) / 100.0;
  std::printf("allocations per tick, one obstacle in range: %.1f\n", per_tick);
  EXPECT_EQ(per_tick, 0.0);
}

TEST(TrajectoryCurvesTest, FixedBufferPiecesEqualTheAllocatingOnes) {
  // The in-place de Casteljau restriction and elevation against the library's, a detour included.
  planner::Detour detour;
  detour.start = 6.0;
  detour.duration = 8.0;
  detour.offset = Eigen::Matrix3Xd::Zero(3, 10);
  for (int k = 3; k < 7; ++k) detour.offset.col(k) = Eigen::Vector3d(0.0, 1.5, 0.3);
  const planner::Trajectory trajectory = test::StraightTrajectory().WithDetour(detour);
  const TrajectoryCurves curves(trajectory);
  std::vector<double> cuts;
  curves.Breakpoints(1.3, 19.1, nullptr, cuts);
  ASSERT_EQ(cuts.size(), 5u) << "1.3, 6 (detour), 10 (segment), 14 (detour end), 19.1";
  PieceCurve piece;
  for (int order = 0; order < 3; ++order) {
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      ASSERT_TRUE(curves.CurveInto(order, cuts[i], cuts[i + 1], piece));
      const Eigen::Matrix3Xd reference = curves.Curve(order, cuts[i], cuts[i + 1]);
      // Equal as polynomials: compare values (the degrees may differ after elevation).
      for (double u = 0.0; u <= 1.0; u += 0.05) {
        EXPECT_LT((planner::EvaluateBezier(Eigen::Matrix3Xd(piece), u) - planner::EvaluateBezier(reference, u)).norm(),
                  1e-9) << "order " << order << ", piece " << i << ", u " << u;
      }
    }
  }
}

}  // namespace
}  // namespace fleet::vehicle
