// The last-resort layer: PaceMotion against an integration of γ̈, MotionClearance against an
// independent evaluation, and StopGuard's stop, its release and its refusal to stop where a stop
// is no safer.
#include "vehicle/core/stop_guard.hpp"

#include <cmath>
#include <functional>
#include <limits>

#include <gtest/gtest.h>

#include "tests/unit/vehicle/avoidance_scenes.hpp"

namespace fleet::vehicle {
namespace {

using test::MovingObstacle;
using test::StaticObstacle;
using test::StraightTrajectory;

// γ(τ) by small steps of γ̇ = γ̇_d(τ), then braking at −g from t_brake, γ̇ ≥ 0.
double Integrated(double t, double gamma, const PaceProfile* profile, double t_brake, double g, double tau) {
  const double dt = 1e-5;
  double rate = profile != nullptr ? profile->GammaDotD(t) : 1.0;
  for (double s = t; s < tau - 0.5 * dt; s += dt) {
    const double mid = s + 0.5 * dt;
    double accel = mid >= t_brake ? -g : (profile != nullptr ? profile->GammaDDotD(mid) : 0.0);
    const double next = std::max(0.0, rate + accel * dt);
    gamma += 0.5 * (rate + next) * dt;
    rate = next;
  }
  return gamma;
}

TEST(PaceMotionTest, MatchesAnIntegrationOfTheProfileAndTheBrake) {
  const PaceProfile slow{2.0, -0.3, 1.5, 2.0};
  for (const double t_brake : {std::numeric_limits<double>::infinity(), 1.0, 3.0, 5.2}) {
    const PaceMotion motion(0.5, 4.0, &slow, t_brake, 1.2);
    for (const double tau : {0.5, 1.7, 2.9, 4.4, 6.0, 9.0}) {
      EXPECT_NEAR(motion.GammaAt(tau), Integrated(0.5, 4.0, &slow, t_brake, 1.2, tau), 1e-4)
          << "brake at " << t_brake << ", tau " << tau;
    }
  }
  const PaceMotion plain(0.0, 1.0, nullptr);
  EXPECT_DOUBLE_EQ(plain.GammaAt(3.0), 4.0);
}

TEST(MotionClearanceTest, BracketsAnIndependentEvaluation) {
  const planner::Trajectory trajectory = StraightTrajectory();  // x = 5 γ, z = 2
  const planner::TrajectoryCurves curves(trajectory);
  const PaceProfile slow{1.0, -0.35, 2.0, 1.0};
  struct Case {
    ObstaclePrediction obstacle;
    double t_brake;
  };
  const std::vector<Case> cases = {
      {StaticObstacle(Eigen::Vector3d(30, 1.5, 2), 0.0, 20.0, 0.5), std::numeric_limits<double>::infinity()},
      {StaticObstacle(Eigen::Vector3d(30, 0.2, 2), 0.0, 20.0, 0.5), 2.0},
      {MovingObstacle(Eigen::Vector3d(30, 0, 2), 6.0, Eigen::Vector3d(0, -1, 0), 0.0, 20.0, 0.5), 8.0},
      {MovingObstacle(Eigen::Vector3d(40, 0.5, 2), 7.0, Eigen::Vector3d(-2, 0, 0), 0.0, 20.0, 0.5),
       std::numeric_limits<double>::infinity()},
  };
  for (const Case& c : cases) {
    const PaceMotion motion(0.0, 0.0, &slow, c.t_brake, 1.1);
    double sampled = std::numeric_limits<double>::infinity();
    for (double tau = 0.0; tau <= 12.0; tau += 1e-3) {
      const Eigen::Vector3d p = trajectory.Evaluate(std::clamp(motion.GammaAt(tau), 0.0, 20.0)).p_W;
      const Eigen::Vector3d o = c.obstacle.is_static ? Eigen::Vector3d(c.obstacle.curve.col(0))
                                                     : planner::LinearAt(c.obstacle.curve, c.obstacle.t0, c.obstacle.t1, tau);
      sampled = std::min(sampled, (p - o).norm());
    }
    const double tolerance = 0.01;
    const double bound = MotionClearance(curves, trajectory, motion, c.obstacle, 0.0, 12.0, 1e9, tolerance);
    EXPECT_LE(bound, sampled + 1e-9);
    EXPECT_GE(bound, sampled - tolerance - 0.01) << "within the tolerance (and the sampling's step)";
    // Against a threshold: either at least it, or the exact bound.
    const double with_threshold = MotionClearance(curves, trajectory, motion, c.obstacle, 0.0, 12.0, 2.0, tolerance);
    EXPECT_LE(with_threshold, sampled + 1e-9);
    if (sampled < 2.0) {
      EXPECT_GE(with_threshold, sampled - tolerance - 0.01);
    }
  }
}

// A vehicle flying the straight trajectory at the pace held, tick by tick, with its guard.
struct Flight {
  planner::Trajectory trajectory = StraightTrajectory();
  planner::TrajectoryCurves curves{trajectory};
  StopGuardParams params;
  std::uint32_t epoch = 0;
  SharedPace pace;
  StopGuard guard{1, params, epoch};
  double gamma = 0.0;
  double min_clearance = std::numeric_limits<double>::infinity();
  int stops = 0, releases = 0, not_safer = 0;

  // Flies from t_from to t_to; the obstacle's prediction is its truth.
  void Fly(double t_from, double t_to, const std::function<ObstaclePrediction(double)>& obstacle_at) {
    for (double t = t_from; t < t_to; t += params.dt_ctrl) {
      const ObstaclePrediction o = obstacle_at(t);
      guard.Step(t, gamma, curves, trajectory, {o}, pace);
      for (const GuardNotice& n : guard.notices()) {
        stops += n.event == "avoidance_stop";
        releases += n.event == "avoidance_stop_released";
        not_safer += n.event == "avoidance_stop_not_safer";
      }
      guard.notices().clear();
      pace.Expire(t);
      // The target flies γ̇ = γ̇_d exactly (the coordination law's job); the exact step of the profile.
      const PaceMotion step(t, gamma, pace.Holds(t) ? &pace.held().profile : nullptr);
      gamma = step.GammaAt(t + params.dt_ctrl);
      const Eigen::Vector3d p = trajectory.Evaluate(std::min(gamma, 20.0)).p_W;
      min_clearance = std::min(min_clearance, (p - o.curve.col(0)).norm() - o.radius);
    }
  }
};

TEST(StopGuardTest, StopsAtTheLastMomentBeforeAStaticObstacleAndKeepsDSafe) {
  Flight flight;
  // 1 m obstacle dead on the path at x = 40 (γ = 8 s): at 5 m/s and γ̈ 1.14 a stop takes 2.2 m.
  const auto obstacle = [](double t) { return StaticObstacle(Eigen::Vector3d(40, 0, 2), t, 20.0, 1.0); };
  flight.Fly(0.0, 12.0, obstacle);
  EXPECT_EQ(flight.stops, 1);
  EXPECT_EQ(flight.releases, 0) << "the obstacle stays on the path";
  EXPECT_TRUE(flight.guard.Stopping(flight.pace));
  EXPECT_GE(flight.min_clearance, flight.params.d_safe) << "stopped outside d_safe";
  // The stop acts at once; the guard allows for `reaction` of lag (5 m/s here) and a tick.
  EXPECT_LE(flight.min_clearance, flight.params.d_safe + flight.params.margin + 5.0 * flight.params.reaction + 0.1)
      << "at the last moment, not before";
}

TEST(StopGuardTest, WithoutTheGuardTheSameFlightHitsTheObstacle) {
  // The control: the same flight, no guard step.
  const planner::Trajectory trajectory = StraightTrajectory();
  double least = std::numeric_limits<double>::infinity();
  for (double gamma = 0.0; gamma <= 12.0; gamma += 0.01) {
    least = std::min(least, (trajectory.Evaluate(gamma).p_W - Eigen::Vector3d(40, 0, 2)).norm() - 1.0);
  }
  EXPECT_LT(least, 0.0);
}

TEST(StopGuardTest, ReleasesOnceTheObstacleHasGone) {
  Flight flight;
  // It stands on the path until t = 9 s, then moves off sideways at 2 m/s.
  const auto obstacle = [](double t) {
    if (t < 9.0) return StaticObstacle(Eigen::Vector3d(40, 0, 2), t, 20.0, 1.0);
    return MovingObstacle(Eigen::Vector3d(40, 0, 2), 9.0, Eigen::Vector3d(0, 2, 0), t, 20.0, 1.0);
  };
  flight.Fly(0.0, 16.0, obstacle);
  EXPECT_EQ(flight.stops, 1);
  EXPECT_EQ(flight.releases, 1);
  EXPECT_FALSE(flight.guard.Stopping(flight.pace));
  EXPECT_GT(flight.gamma, 9.0) << "flew on past the obstacle's place";
  EXPECT_GE(flight.min_clearance, flight.params.d_safe);
}

TEST(StopGuardTest, DoesNotStopWhereAStopIsNoSafer) {
  Flight flight;
  // Head-on along the path at 3 m/s: stopped, the vehicle would be hit as surely.
  const auto obstacle = [](double t) {
    return MovingObstacle(Eigen::Vector3d(40, 0, 2), 8.0, Eigen::Vector3d(-3, 0, 0), t, 20.0, 0.5);
  };
  flight.Fly(0.0, 6.0, obstacle);
  EXPECT_EQ(flight.stops, 0);
  EXPECT_EQ(flight.not_safer, 1) << "said once";
}

TEST(StopGuardTest, AStopWinsOverASpeedAdjustmentAndALaterStopOverAnEarlierOne) {
  const PaceRequest adjust{2, 1, PaceProfile{1.0, 0.3, 1.0, 2.0}};
  const PaceRequest stop_a{3, 1, PaceProfile{2.0, -1.1, 1.0 / 1.1, 3600.0}};
  const PaceRequest stop_b{1, 4, PaceProfile{2.5, -1.1, 1.0 / 1.1, 3600.0}};
  ASSERT_TRUE(stop_a.profile.IsStop());
  ASSERT_FALSE(adjust.profile.IsStop());
  for (int order = 0; order < 2; ++order) {
    SharedPace pace;
    if (order == 0) {
      ASSERT_TRUE(pace.Offer(adjust, 2.0));
      EXPECT_TRUE(pace.Offer(stop_a, 2.0)) << "a stop is never refused for an adjustment";
    } else {
      ASSERT_TRUE(pace.Offer(stop_a, 2.0));
      EXPECT_FALSE(pace.Offer(adjust, 2.0));
    }
    EXPECT_TRUE(pace.Offer(stop_b, 2.6)) << "the later stop holds the fleet longer";
    EXPECT_FALSE(pace.Offer(stop_a, 2.7));
    EXPECT_EQ(pace.held().origin, 1);
  }
  // A released stop gives way to a stop still needed, and its older epoch never comes back.
  SharedPace pace;
  ASSERT_TRUE(pace.Offer(stop_a, 3.0));
  PaceRequest release = stop_a;
  release.epoch = 2;
  release.profile.hold = 4.0;
  ASSERT_TRUE(pace.Offer(release, 7.0));
  EXPECT_FALSE(pace.Offer(stop_a, 7.1)) << "stale: its origin has said more since";
  const PaceRequest still_needed{1, 1, PaceProfile{7.2, -1.1, 1.0 / 1.1, 3600.0}};
  EXPECT_TRUE(pace.Offer(still_needed, 7.2));
}

}  // namespace
}  // namespace fleet::vehicle
