#include "vehicle/core/detour_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>

#include "avoidance_scenes.hpp"
#include "curved_trajectory.hpp"
#include "vehicle/core/leg_certificate.hpp"
#include "vehicle/core/motion_clearance.hpp"

namespace fleet::vehicle {
namespace {

using test::MovingObstacle;
using test::StaticObstacle;
using test::StraightTrajectory;

constexpr double kStep = 1e-3;            // [s] between dense samples
constexpr double kJoinStep = 1e-7;        // [s] either side of a join
constexpr double kRounding = 1e-9;
// Sampled maxima/minima lie inside the certified bounds; nothing to allow for but rounding.

CollisionParams Detection() {
  CollisionParams p;
  p.detection_range = 40.0;  // the scenes start some way off
  return p;
}

DetourParams Params() {
  DetourParams p;
  p.max_position = 3.0;
  p.max_velocity = 2.0;
  p.max_acceleration = 2.0;
  p.E_d = 4.5;  // ≥ E + Δp
  p.E = 1.0;
  return p;
}

// Independent checks of a returned plan by dense sampling of the new and the original trajectory.
void ExpectCertifiedDetour(const DetourPlan& plan, const planner::Trajectory& original, double gamma_start_min,
                           double gamma_now, double t_now, const ObstaclePrediction& o, const DetourParams& p) {
  ASSERT_TRUE(plan.trajectory.has_value()) << plan.why;
  const planner::Trajectory& fresh = *plan.trajectory;
  const planner::Detour& d = plan.detour;
  EXPECT_FALSE(fresh.Check(planner::Trajectory::Continuity::kC2).has_value()) << *fresh.Check(planner::Trajectory::Continuity::kC2);
  EXPECT_GE(d.start, gamma_start_min);
  EXPECT_LE(d.start + d.duration, original.duration() + kRounding);
  ASSERT_EQ(fresh.detours().size(), original.detours().size() + 1);

  const double end = std::max(d.start + d.duration, std::min(original.duration(), gamma_now + p.horizon));
  double min_clearance = std::numeric_limits<double>::infinity();
  double max_deviation = 0, max_velocity_deviation = 0, max_acceleration_deviation = 0;
  double max_speed_in_window = 0, max_acceleration_in_window = 0;
  for (double gamma = gamma_now; gamma <= end; gamma += kStep) {
    const planner::TrajectoryPoint a = fresh.Evaluate(gamma);
    const planner::TrajectoryPoint b = original.Evaluate(gamma);
    const double t = t_now + (gamma - gamma_now);  // γ̇ = 1
    const Eigen::Vector3d p_o = o.curve.col(0) + (t - o.t0) * (o.is_static ? Eigen::Vector3d::Zero() : o.v_W);
    min_clearance = std::min(min_clearance, (a.p_W - p_o).norm() - o.radius);  // Eq. (31) at γ̇ = 1
    max_deviation = std::max(max_deviation, (a.p_W - b.p_W).norm());
    max_velocity_deviation = std::max(max_velocity_deviation, (a.v_W - b.v_W).norm());
    max_acceleration_deviation = std::max(max_acceleration_deviation, (a.a_W - b.a_W).norm());
    if (gamma >= d.start && gamma <= d.start + d.duration) {
      max_speed_in_window = std::max(max_speed_in_window, a.v_W.norm());
      max_acceleration_in_window = std::max(max_acceleration_in_window, a.a_W.norm());
    }
  }
  EXPECT_GT(min_clearance, p.d_safe) << "sampled clearance to the surface";
  EXPECT_GE(min_clearance, plan.clearance_lower - kRounding) << "certified bound above a sampled value";
  EXPECT_GE(plan.clearance_lower, p.d_safe + p.margin);
  EXPECT_LE(max_deviation, plan.deviation_bound + kRounding);
  EXPECT_LE(plan.deviation_bound, p.max_position);
  EXPECT_LE(max_velocity_deviation, plan.velocity_deviation_bound + kRounding);
  EXPECT_LE(plan.velocity_deviation_bound, p.max_velocity);
  EXPECT_LE(max_acceleration_deviation, plan.acceleration_deviation_bound + kRounding);
  EXPECT_LE(plan.acceleration_deviation_bound, p.max_acceleration);
  EXPECT_LE(max_speed_in_window, plan.speed_bound + kRounding);
  EXPECT_LE(plan.speed_bound, p.v_limit);
  EXPECT_LE(max_acceleration_in_window, plan.acceleration_bound + kRounding);
  EXPECT_LE(plan.acceleration_bound, p.a_limit);
  EXPECT_GT(max_deviation, 0.1) << "the detour does deviate";

  // C² joins: position, velocity and acceleration just before and after each end of the detour.
  for (const double join : {d.start, d.start + d.duration}) {
    if (join >= original.duration()) continue;
    const planner::TrajectoryPoint before = fresh.Evaluate(join - kJoinStep);
    const planner::TrajectoryPoint after = fresh.Evaluate(join + kJoinStep);
    EXPECT_LT((after.p_W - before.p_W).norm(), 1e-5) << "position jump at " << join;
    EXPECT_LT((after.v_W - before.v_W).norm(), 1e-5) << "velocity jump at " << join;
    EXPECT_LT((after.a_W - before.a_W).norm(), 1e-4) << "acceleration jump at " << join;
  }
}

TEST(DetourPlannerTest, StaticObstacleNearThePathIsAvoided) {
  const planner::Trajectory original = StraightTrajectory();
  const double t_now = 8.0, gamma_now = 8.0, start_min = 8.5;
  const ObstaclePrediction o = StaticObstacle({60, 0.5, 2}, t_now, 20.0, 0.5);
  const CollisionPrediction c = DetectCollision(original, gamma_now, t_now, o, Detection());
  ASSERT_TRUE(c.must_avoid);
  const DetourParams p = Params();
  const DetourPlan plan = PlanDetour(original, start_min, gamma_now, t_now, o, c, p);
  ExpectCertifiedDetour(plan, original, start_min, gamma_now, t_now, o, p);
  // Away from the obstacle (it is at +y): the detour goes to −y.
  EXPECT_LT(plan.trajectory->Evaluate(12.0).p_W.y(), -0.5);
  // The planned trajectory no longer meets the obstacle.
  EXPECT_FALSE(DetectCollision(*plan.trajectory, gamma_now, t_now, o, Detection()).must_avoid);
}

TEST(DetourPlannerTest, CrossingObstacleIsAvoided) {
  const planner::Trajectory original = StraightTrajectory();
  const double t_now = 6.0, gamma_now = 6.0, start_min = 6.5;
  const ObstaclePrediction o = MovingObstacle({50, 0, 2}, 10.0, {0, 2, 0}, t_now, 20.0, 0.5);
  const CollisionPrediction c = DetectCollision(original, gamma_now, t_now, o, Detection());
  ASSERT_TRUE(c.must_avoid);
  const DetourParams p = Params();
  const DetourPlan plan = PlanDetour(original, start_min, gamma_now, t_now, o, c, p);
  ExpectCertifiedDetour(plan, original, start_min, gamma_now, t_now, o, p);
}

TEST(DetourPlannerTest, CrossingsFromManyDirectionsAreAvoided) {
  // Obstacles crossing x = 50 at t = 10 (with the vehicle) at various velocities; some need
  // more than the first candidate (a fast crossing leaves the disc late).
  const planner::Trajectory original = StraightTrajectory();
  const DetourParams p = Params();
  int needed_more = 0;
  for (const double vx : {-4.0, 0.0, 4.0}) {
    for (const double vy : {0.5, 4.0}) {
      SCOPED_TRACE(testing::Message() << "v = (" << vx << ", " << vy << ")");
      const ObstaclePrediction o = MovingObstacle({50, 0, 2}, 10.0, {vx, vy, 0}, 6.0, 20.0, 0.5);
      const CollisionPrediction c = DetectCollision(original, 6.0, 6.0, o, Detection());
      ASSERT_TRUE(c.must_avoid);
      const DetourPlan plan = PlanDetour(original, 6.5, 6.0, 6.0, o, c, p);
      ExpectCertifiedDetour(plan, original, 6.5, 6.0, 6.0, o, p);
      needed_more += plan.candidates_tried > 1 ? 1 : 0;
    }
  }
  EXPECT_GT(needed_more, 0) << "the search beyond the first candidate is exercised";
}

TEST(DetourPlannerTest, CurvedTrajectoryStaticObstacleIsAvoided) {
  const planner::Trajectory original = test::CurvedTrajectory();
  const double t_now = 0.5, gamma_now = 0.5, start_min = 1.0;
  const Eigen::Vector3d p_mid = original.Evaluate(3.5).p_W;
  const ObstaclePrediction o = StaticObstacle(p_mid + Eigen::Vector3d(0.2, -0.2, 0.0), t_now, 20.0, 0.3);
  const CollisionPrediction c = DetectCollision(original, gamma_now, t_now, o, Detection());
  ASSERT_TRUE(c.must_avoid);
  const DetourParams p = Params();
  const DetourPlan plan = PlanDetour(original, start_min, gamma_now, t_now, o, c, p);
  ExpectCertifiedDetour(plan, original, start_min, gamma_now, t_now, o, p);
}

TEST(DetourPlannerTest, TooSmallDeviationBoundFindsNoDetour) {
  const planner::Trajectory original = StraightTrajectory();
  const ObstaclePrediction o = StaticObstacle({60, 0.0, 2}, 8.0, 20.0, 0.5);  // on the path: needs 1.6 m
  const CollisionPrediction c = DetectCollision(original, 8.0, 8.0, o, Detection());
  DetourParams p = Params();
  p.max_position = 1.0;
  const DetourPlan plan = PlanDetour(original, 8.5, 8.0, 8.0, o, c, p);
  EXPECT_FALSE(plan.trajectory.has_value());
  EXPECT_NE(plan.why.find("no detour"), std::string::npos) << plan.why;
  EXPECT_NE(plan.why.find("clearance"), std::string::npos) << plan.why;
  EXPECT_GT(plan.candidates_tried, 0);
  // With Δp = 3 the same obstacle is avoided: it is the bound that refuses.
  EXPECT_TRUE(PlanDetour(original, 8.5, 8.0, 8.0, o, c, Params()).trajectory.has_value());
}

TEST(DetourPlannerTest, RefusesWhenInterVehicleMarginDoesNotCoverTheDeviation) {
  const planner::Trajectory original = StraightTrajectory();
  const ObstaclePrediction o = StaticObstacle({60, 0.5, 2}, 8.0, 20.0, 0.5);
  const CollisionPrediction c = DetectCollision(original, 8.0, 8.0, o, Detection());
  DetourParams p = Params();
  p.E_d = 3.0;  // < E + Δp = 4
  const DetourPlan plan = PlanDetour(original, 8.5, 8.0, 8.0, o, c, p);
  EXPECT_FALSE(plan.trajectory.has_value());
  EXPECT_NE(plan.why.find("E_d"), std::string::npos) << plan.why;
}

TEST(DetourPlannerTest, ConflictBeforeTheDetourCanStartIsRefused) {
  const planner::Trajectory original = StraightTrajectory();
  const ObstaclePrediction o = StaticObstacle({42, 0.0, 2}, 8.0, 20.0, 0.5);  // 2 m ahead
  const CollisionPrediction c = DetectCollision(original, 8.0, 8.0, o, Detection());
  const DetourPlan plan = PlanDetour(original, 9.0, 8.0, 8.0, o, c, Params());
  EXPECT_FALSE(plan.trajectory.has_value());
  EXPECT_NE(plan.why.find("before the detour"), std::string::npos) << plan.why;
}

TEST(DetourPlannerTest, SpeedAndAccelerationLimitsWidenTheWindowOrRefuse) {
  // The straight trajectory flies at 5 m/s with no acceleration: a detour's lateral velocity
  // and acceleration are all the headroom below v_d,max and a_d,max there is.
  const planner::Trajectory original = StraightTrajectory();
  const ObstaclePrediction o = StaticObstacle({60, 0.0, 2}, 8.0, 20.0, 0.5);
  const CollisionPrediction c = DetectCollision(original, 8.0, 8.0, o, Detection());
  const DetourPlan loose = PlanDetour(original, 8.5, 8.0, 8.0, o, c, Params());
  ASSERT_TRUE(loose.trajectory.has_value()) << loose.why;

  DetourParams slow = Params();
  slow.v_limit = 5.1;
  const DetourPlan wide_for_speed = PlanDetour(original, 8.5, 8.0, 8.0, o, c, slow);
  ExpectCertifiedDetour(wide_for_speed, original, 8.5, 8.0, 8.0, o, slow);
  EXPECT_GT(wide_for_speed.detour.duration, loose.detour.duration);
  EXPECT_GT(loose.speed_bound, slow.v_limit) << "the first choice would have been too fast";

  DetourParams gentle = Params();
  gentle.a_limit = 1.0;
  const DetourPlan wide_for_acceleration = PlanDetour(original, 8.5, 8.0, 8.0, o, c, gentle);
  ExpectCertifiedDetour(wide_for_acceleration, original, 8.5, 8.0, 8.0, o, gentle);
  EXPECT_GT(loose.acceleration_bound, gentle.a_limit) << "the first choice would have accelerated too hard";

  DetourParams too_slow = Params();
  too_slow.v_limit = 5.001;
  const DetourPlan none = PlanDetour(original, 8.5, 8.0, 8.0, o, c, too_slow);
  EXPECT_FALSE(none.trajectory.has_value());
  EXPECT_NE(none.why.find("speed"), std::string::npos) << none.why;
}

TEST(DetourPlannerTest, OriginalTrajectoryIsUntouched) {
  const planner::Trajectory original = StraightTrajectory();
  const ObstaclePrediction o = StaticObstacle({60, 0.5, 2}, 8.0, 20.0, 0.5);
  const DetourPlan plan =
      PlanDetour(original, 8.5, 8.0, 8.0, o, DetectCollision(original, 8.0, 8.0, o, Detection()), Params());
  ASSERT_TRUE(plan.trajectory.has_value());
  EXPECT_TRUE(original.detours().empty());
  ASSERT_EQ(plan.trajectory->segments().size(), original.segments().size());
  for (std::size_t i = 0; i < original.segments().size(); ++i) {
    for (std::size_t k = 0; k < 6; ++k) {
      EXPECT_EQ(plan.trajectory->segments()[i].spatial[k], original.segments()[i].spatial[k]);
    }
  }
  // Outside the detour window the new trajectory is the original.
  const double before = plan.detour.start - 0.5, after = plan.detour.start + plan.detour.duration + 0.5;
  EXPECT_EQ(plan.trajectory->Evaluate(before).p_W, original.Evaluate(before).p_W);
  EXPECT_EQ(plan.trajectory->Evaluate(after).p_W, original.Evaluate(after).p_W);
}

// A lane beside the straight trajectory (y = offset), the same γ: another vehicle's plan.
planner::Trajectory Lane(double offset) {
  return planner::Trajectory(std::vector<planner::Segment>{
      test::StraightSegment(Eigen::Vector3d(0, offset, 2), Eigen::Vector3d(50, offset, 2), 10.0),
      test::StraightSegment(Eigen::Vector3d(50, offset, 2), Eigen::Vector3d(100, offset, 2), 10.0)});
}

// How far q lies on `own`'s side of the surface midway between two plans' points (dense checks).
double MidwaySide(const Eigen::Vector3d& q, const Eigen::Vector3d& own, const Eigen::Vector3d& other) {
  return (q - 0.5 * (own + other)).dot((own - other).normalized());
}

TEST(DetourPlannerTest, TheOthersPlansSizeTheDetourByTheFreeSpace) {
  // 1 m obstacle dead on the lane: d_safe + r + margin = 2.3 m sideways; the blanket dp = 1.8 m
  // (E_d = E + dp) cannot, the free space beside the lane can.
  const planner::Trajectory original = StraightTrajectory();
  const double t_now = 6.0, gamma_now = 6.0, start_min = 6.5;
  const ObstaclePrediction o = StaticObstacle({60, 0.0, 2}, t_now, 20.0, 1.0);
  const CollisionPrediction c = DetectCollision(original, gamma_now, t_now, o, Detection());
  DetourParams p = Params();
  p.max_position = 1.8;
  p.E_d = 2.8;
  p.margin = 0.3;
  const DetourPlan blanket = PlanDetour(original, start_min, gamma_now, t_now, o, c, p);
  EXPECT_FALSE(blanket.trajectory) << "the control: dp alone is too small";
  // Neighbours 5 m to the left and 4 m to the right: half the gap either way keeps E + margin.
  const std::vector<planner::Trajectory> others = {Lane(5.0), Lane(-4.0)};
  const DetourPlan plan = PlanDetour(original, start_min, gamma_now, t_now, o, c, p, others);
  ASSERT_TRUE(plan.trajectory) << plan.why;
  EXPECT_GT(plan.deviation_bound, p.max_position);
  // Independently: at every γ the detour keeps to its side of the surface midway to each plan.
  double least_left = 1e9, least_right = 1e9, clearance = 1e9;
  for (double g = gamma_now; g <= 20.0; g += kStep) {
    const Eigen::Vector3d q = plan.trajectory->Evaluate(g).p_W;
    const Eigen::Vector3d own = original.Evaluate(g).p_W;
    least_left = std::min(least_left, MidwaySide(q, own, others[0].Evaluate(g).p_W));
    least_right = std::min(least_right, MidwaySide(q, own, others[1].Evaluate(g).p_W));
    clearance = std::min(clearance, (q - o.curve.col(0)).norm() - o.radius);
  }
  EXPECT_GE(least_left, 0.5 * (p.E + p.fleet_margin) - kRounding);
  EXPECT_GE(least_right, 0.5 * (p.E + p.fleet_margin) - kRounding);
  EXPECT_GE(clearance, p.d_safe + p.margin - p.tolerance);
  // Neighbours 3 m either side: their sides of the midway surfaces leave too little room for
  // 2.3 m sideways; what is found goes over (or under) the obstacle and keeps to its side.
  const std::vector<planner::Trajectory> close = {Lane(3.0), Lane(-3.0)};
  const DetourPlan narrow = PlanDetour(original, start_min, gamma_now, t_now, o, c, p, close);
  if (narrow.trajectory) {
    for (double g = gamma_now; g <= 20.0; g += kStep) {
      const Eigen::Vector3d q = narrow.trajectory->Evaluate(g).p_W;
      for (const planner::Trajectory& lane : close) {
        ASSERT_GE(MidwaySide(q, original.Evaluate(g).p_W, lane.Evaluate(g).p_W), 0.5 * (p.E + p.fleet_margin) - kRounding)
            << g;
      }
    }
  }
}

TEST(DetourPlannerTest, TwoVehiclesChangingTheirPathsAtOnceKeepTheirSeparation) {
  // Two plans 3 m apart at the same γ; each vehicle certifies a bump (its plateau offset from a
  // grid of directions and sizes) against the other's plan, the other the mirror image of it.
  // Whatever pair both certify keeps E + fleet_margin between the vehicles (dense check). The
  // rule FleetCheck replaced — |p_new − p_j| ≥ (E + fleet_margin + d)/2 from the other's plan —
  // passes pairs that meet on the midway surface (the control).
  const planner::Trajectory a = Lane(0.0), b = Lane(3.0);
  const double kept = 1.0 + 0.6;
  const planner::TrajectoryCurves a_curves(a), b_curves(b);
  const FleetCheck a_check(a_curves, {b}, kept, 0.01), b_check(b_curves, {a}, kept, 0.01);
  int certified = 0, old_rule_met = 0;
  for (double dy = -1.0; dy <= 3.01; dy += 0.25) {
    for (double dz = 0.0; dz <= 3.01; dz += 0.25) {
      planner::Detour da;
      da.start = 4.0;
      da.duration = 8.0;
      da.offset = Eigen::Matrix3Xd::Zero(3, 11);
      for (int k = 3; k <= 7; ++k) da.offset.col(k) = Eigen::Vector3d(0, dy, dz);
      planner::Detour db = da;  // the mirror image about y = 1.5
      for (int k = 3; k <= 7; ++k) db.offset.col(k) = Eigen::Vector3d(0, -dy, dz);
      const planner::Trajectory fa = a.WithDetour(da), fb = b.WithDetour(db);
      double least = 1e9, old_a = 1e9;
      for (double g = 4.0; g <= 12.0; g += 0.01) {
        least = std::min(least, (fa.Evaluate(g).p_W - fb.Evaluate(g).p_W).norm());
        old_a = std::min(old_a, (fa.Evaluate(g).p_W - b.Evaluate(g).p_W).norm());
      }
      if (old_a >= 0.5 * (kept + 3.0) && least < kept) ++old_rule_met;
      if (!a_check.Clear(4.0, 12.0, da) || !b_check.Clear(4.0, 12.0, db)) continue;
      ++certified;
      EXPECT_GE(least, kept - 1e-6) << dy << " " << dz;
    }
  }
  EXPECT_GT(certified, 50);
  EXPECT_GT(old_rule_met, 0) << "the control: the old rule let two vehicles meet";
  std::printf("pairs certified %d, pairs the old rule passed that came closer than E + margin %d\n", certified,
              old_rule_met);
}

TEST(DetourPlannerTest, AtAPaceOtherThanOneTheDetourIsCertifiedAgainstThatMotion) {
  // The fleet is stopped and resumes at a ramp: an obstacle crossing the path meets the vehicle
  // later than at gamma_dot = 1; the detour must clear it on the motion flown.
  const planner::Trajectory original = StraightTrajectory();
  const double t_now = 6.0, gamma_now = 6.0, start_min = 6.5;
  const PaceProfile release{5.0, -1.0, 1.0, 1.5};  // gamma_dot_d 0 until 7.5 s, then back to 1 by 8.5 s
  const ObstaclePrediction o = MovingObstacle({45, 0, 2}, 9.5, {0, -0.6, 0}, t_now, 20.0, 0.5);
  const CollisionPrediction c = DetectCollision(original, gamma_now, t_now, o, Detection());
  DetourParams p = Params();
  const DetourPlan plan = PlanDetour(original, start_min, gamma_now, t_now, o, c, p, {}, &release);
  ASSERT_TRUE(plan.trajectory) << plan.why;
  const PaceMotion motion(t_now, gamma_now, &release);
  double clearance = 1e9;
  for (double t = t_now; t <= t_now + 20.0; t += kStep) {
    const Eigen::Vector3d q = plan.trajectory->Evaluate(std::min(motion.GammaAt(t), 20.0)).p_W;
    clearance = std::min(clearance, (q - planner::LinearAt(o.curve, o.t0, o.t1, t)).norm() - o.radius);
  }
  EXPECT_GE(clearance, p.d_safe + p.margin - p.tolerance) << "sampled on the motion flown";
}

TEST(DetourPlannerTest, TheContinuousSearchFindsDetoursTheGridMisses) {
  // Static obstacles of 0.4-1.6 m on and beside the straight path, neighbours' lanes 4 m either
  // side (each vehicle keeps to its side of the midway surface by (E + margin)/2), deviations
  // within 1.6 m, 1 m/s, 1 m/s^2: the grid alone against the grid and the continuous search
  // (measured: 40 and 46 of 105).
  const planner::Trajectory original = StraightTrajectory();
  const double lane_gap = 4.0, dp = 1.6, dv = 1.0;
  const std::vector<planner::Trajectory> others = {Lane(lane_gap), Lane(-lane_gap)};
  int grid_found = 0, found = 0, scenes = 0;
  for (double radius = 0.4; radius <= 1.61; radius += 0.3) {
    for (double lateral = -0.9; lateral <= 0.91; lateral += 0.3) {
      for (double height = -0.6; height <= 0.61; height += 0.6) {
        ++scenes;
        const double t_now = 6.0, gamma_now = 6.0, start_min = 6.5;
        const ObstaclePrediction o = StaticObstacle({60, lateral, 2 + height}, t_now, 20.0, radius);
        const CollisionPrediction c = DetectCollision(original, gamma_now, t_now, o, Detection());
        DetourParams p = Params();
        p.max_position_with_plans = dp;
        p.max_velocity = dv;
        p.max_acceleration = dv;
        p.margin = 0.3;
        p.continuous_search = false;
        const DetourPlan grid = PlanDetour(original, start_min, gamma_now, t_now, o, c, p, others);
        p.continuous_search = true;
        const DetourPlan both = PlanDetour(original, start_min, gamma_now, t_now, o, c, p, others);
        grid_found += grid.trajectory.has_value();
        found += both.trajectory.has_value();
        if (grid.trajectory) {
          EXPECT_TRUE(both.trajectory) << "the grid comes first: what it finds is found";
        }
        if (!both.trajectory) continue;
        // Independently, by dense sampling: clearance, deviation, this vehicle's side of the
        // surface midway to each lane.
        double clearance = 1e9, deviation = 0.0, side = 1e9;
        for (double g = gamma_now; g <= 20.0; g += kStep) {
          const Eigen::Vector3d q = both.trajectory->Evaluate(g).p_W;
          const Eigen::Vector3d own = original.Evaluate(g).p_W;
          clearance = std::min(clearance, (q - o.curve.col(0)).norm() - radius);
          deviation = std::max(deviation, (q - own).norm());
          for (const planner::Trajectory& lane : others) {
            const Eigen::Vector3d other = lane.Evaluate(g).p_W;
            side = std::min(side, (q - 0.5 * (own + other)).dot((own - other).normalized()));
          }
        }
        EXPECT_GE(clearance, p.d_safe + p.margin - p.tolerance) << radius << " " << lateral << " " << height;
        EXPECT_LE(deviation, both.deviation_bound + kRounding);
        EXPECT_LE(both.deviation_bound, p.max_position_with_plans);
        EXPECT_GE(side, 0.5 * (p.E + p.fleet_margin) - kRounding);
      }
    }
  }
  std::printf("detours found: grid alone %d, with the continuous search %d, of %d scenes\n", grid_found, found,
              scenes);
  EXPECT_GT(found, grid_found) << "the continuous search reaches what the grid does not";
}

TEST(DetourPlannerTest, OneDetourClearsEveryTrackedObstacle) {
  // Obstacle A just left of the path pushes the detour right, where obstacle B stands: certified
  // against A alone the detour runs into B (the control); against both it goes round both.
  const planner::Trajectory original = StraightTrajectory();
  const double t_now = 6.0, gamma_now = 6.0, start_min = 6.5;
  const ObstaclePrediction a = StaticObstacle({60, 0.3, 2}, t_now, 20.0, 0.5);
  ObstaclePrediction b = StaticObstacle({60, -2.3, 2}, t_now, 20.0, 0.5);
  b.id = 2;
  const CollisionPrediction c = DetectCollision(original, gamma_now, t_now, a, Detection());
  const DetourParams p = Params();
  const auto least = [&](const planner::Trajectory& flown, const ObstaclePrediction& o) {
    double d = 1e9;
    for (double g = gamma_now; g <= 20.0; g += kStep) d = std::min(d, (flown.Evaluate(g).p_W - o.curve.col(0)).norm() - o.radius);
    return d;
  };
  const DetourPlan alone = PlanDetour(original, start_min, gamma_now, t_now, a, c, p);
  ASSERT_TRUE(alone.trajectory) << alone.why;
  EXPECT_LT(least(*alone.trajectory, b), p.d_safe) << "the control: certified against A alone, it meets B";
  const DetourPlan both = PlanDetour(original, start_min, gamma_now, t_now, a, c, p, {}, nullptr, {b});
  ASSERT_TRUE(both.trajectory) << both.why;
  EXPECT_GE(least(*both.trajectory, a), p.d_safe + p.margin - p.tolerance);
  EXPECT_GE(least(*both.trajectory, b), p.d_safe + p.margin - p.tolerance);
}

}  // namespace
}  // namespace fleet::vehicle
