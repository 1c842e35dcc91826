// The exact re-check of a plan (CheckPlanConstraints, CertifiedSeparation) against hand-built
// plans whose figures are known in closed form: straight constant-speed segments (speed |Δp|/T,
// acceleration 0, parallel vehicles a fixed distance apart), then each constraint broken in turn.

#include "planner/solver/plan_check.hpp"

#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "planner/trajectory/ph_quintic.hpp"
#include "planner/trajectory/timing_law.hpp"
#include "planner/trajectory/trajectory.hpp"

namespace fleet::planner {
namespace {

using mission::FleetPlan;
using mission::Mission;
using mission::PlanStatus;
using mission::VehiclePlan;
using mission::VehicleSpec;

// A straight segment from a to b flown at constant speed |b − a| / T: d_i = d_f = b − a and
// φ_0 = φ_2 = 0 make the PH quintic p(ζ) = a + ζ (b − a) (ph_quintic.hpp), θ ≡ 1/T.
Segment Straight(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double duration) {
  const PhQuintic path = PhQuinticHermite(a, b, b - a, b - a, 0.0, 0.0);
  return MakeSegment(path, {1.0 / duration, 1.0 / duration, 1.0 / duration}, duration);
}

constexpr double kDuration = 10.0;   // [s]
constexpr double kLength = 40.0;     // [m] along +x: speed 4 m/s
constexpr double kSpacing = 3.0;     // [m] between the two parallel vehicles
constexpr double kSpeed = kLength / kDuration;

VehicleSpec Spec(std::uint16_t id, double y) {
  VehicleSpec v;
  v.id = id;
  v.start.position = {0.0, y, 5.0};
  v.start.speed = kSpeed;
  v.start.course_deg = 0.0;
  v.goal.position = {kLength, y, 5.0};
  v.goal.speed = kSpeed;
  v.goal.course_deg = 0.0;
  v.limits = {6.76, 4.28, 10.0, 12.0};
  v.initial_position = v.start.position;
  return v;
}

struct Fixture {
  Mission mission;
  FleetPlan plan;
};

Fixture Parallel() {
  Fixture f;
  f.mission.E_d = 2.0;
  f.mission.vehicles = {Spec(1, 0.0), Spec(2, kSpacing)};
  f.plan.status = PlanStatus::kOptimal;
  for (const VehicleSpec& v : f.mission.vehicles) {
    VehiclePlan p;
    p.id = v.id;
    p.limits = v.limits;
    p.segments = {Straight(v.start.position, v.goal.position, kDuration)};
    f.plan.vehicles.push_back(p);
  }
  return f;
}

bool Mentions(const std::vector<std::string>& problems, const std::string& text) {
  for (const auto& p : problems) {
    if (p.find(text) != std::string::npos) return true;
  }
  return false;
}

std::string Join(const std::vector<std::string>& problems) {
  std::string all;
  for (const auto& p : problems) all += "\n  " + p;
  return all;
}

TEST(SolverPlanCheckTest, ExactPlanPasses) {
  const Fixture f = Parallel();
  const auto problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(problems.empty()) << Join(problems);
  const PlanMeasures m = MeasurePlan(f.plan, f.mission.deconfliction);
  // Parallel vehicles at constant speed: every figure is exact up to the bounders' tolerances.
  constexpr double kFigureTolerance = 1e-6;
  EXPECT_NEAR(m.min_separation, kSpacing, kFigureTolerance);
  ASSERT_EQ(m.max_speed.size(), 2u);
  EXPECT_NEAR(m.max_speed[0], kSpeed, kFigureTolerance);
  EXPECT_NEAR(m.max_acceleration[0], 0.0, 1e-3);  // sqrt of a certified bound on a² = 0
}

TEST(SolverPlanCheckTest, SpeedAboveTheLimitIsNamedWithItsNumbers) {
  Fixture f = Parallel();
  f.mission.vehicles[0].limits.v_d_max = 3.5;  // the plan flies at 4 m/s
  f.mission.vehicles[0].limits.v_max = 9.0;
  const auto problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(Mentions(problems, "vehicle 1 segment 0: max speed 4 m/s > v_d_max 3.5 m/s")) << Join(problems);
  EXPECT_FALSE(Mentions(problems, "vehicle 2 segment 0: max speed")) << Join(problems);
}

TEST(SolverPlanCheckTest, AccelerationAboveTheLimitIsNamed) {
  Fixture f = Parallel();
  // Same straight path, θ = (0.05, 0.1, 0.15) / s: ζ(1) = T (θ0 + θ1 + θ2)/3 = 1, speed 40 θ(τ)
  // from 2 to 6 m/s, constant acceleration |Δp| θ'(τ)/T = 40 · 0.1 / 10 = 0.4 m/s².
  f.plan.vehicles[1].segments[0].timing = {0.05, 0.1, 0.15};
  f.mission.vehicles[1].start.speed = 2.0;
  f.mission.vehicles[1].goal.speed = 6.0;
  f.mission.vehicles[1].limits.a_d_max = 0.3;
  f.mission.vehicles[1].limits.a_max = 1.0;
  auto problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(Mentions(problems, "vehicle 2 segment 0: max acceleration 0.4 m/s^2 > a_d_max 0.3 m/s^2"))
      << Join(problems);
  EXPECT_EQ(problems.size(), 1u) << Join(problems);
  f.mission.vehicles[1].limits.a_d_max = 0.41;
  problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(problems.empty()) << Join(problems);
}

TEST(SolverPlanCheckTest, GoalAccelerationIsCheckedAtTheEndOfTheTransition) {
  Fixture f = Parallel();
  for (VehicleSpec& v : f.mission.vehicles) v.goal.zero_acceleration = true;
  auto problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(problems.empty()) << Join(problems);  // straight at constant speed: a ≡ 0

  // The accelerating timing law of AccelerationAboveTheLimitIsNamed: 0.4 m/s² up to the goal.
  f.plan.vehicles[1].segments[0].timing = {0.05, 0.1, 0.15};
  f.mission.vehicles[1].start.speed = 2.0;
  f.mission.vehicles[1].goal.speed = 6.0;
  problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(Mentions(problems, "vehicle 2: acceleration 0.4 m/s^2 at the goal (must be 0: the sweep begins "
                                 "straight at constant speed)"))
      << Join(problems);
  EXPECT_EQ(problems.size(), 1u) << Join(problems);
  f.mission.vehicles[1].goal.zero_acceleration = false;  // the same plan, a goal without the flag
  problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(problems.empty()) << Join(problems);

  // The goal is the end of the first segment: a route leg after it may accelerate (from 4 to
  // 6 m/s over 20 m: θ = (0.2, 0.25, 0.3) / s, T = 4 s, a = 20 m · 0.05 / s · 2 / 4 s = 0.5 m/s²).
  f = Parallel();
  for (VehiclePlan& v : f.plan.vehicles) {
    const Eigen::Vector3d a = v.segments[0].spatial[0];
    const Eigen::Vector3d b = v.segments[0].spatial[5];
    const Eigen::Vector3d mid = 0.5 * (a + b);
    Segment leg = Straight(mid, b, 4.0);
    leg.timing = {0.2, 0.25, 0.3};
    v.segments = {Straight(a, mid, 5.0), leg};
  }
  for (VehicleSpec& s : f.mission.vehicles) {
    s.route = {s.goal.position};
    s.goal.position = 0.5 * (s.start.position + s.goal.position);
    s.goal.zero_acceleration = true;
  }
  problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(problems.empty()) << Join(problems);
  // ... but a transition that ends accelerating is caught, whatever follows it.
  // θ = (0.12, 0.18, 0.3) / s over 20 m in 5 s: ζ(1) = 1, 2.4 → 6 m/s, a(1) = 20 · 0.24 / 5 m/s²;
  // the leg flies on from 6 m/s (θ_0 = 0.3 / s), decelerating to a constant speed 4 m/s.
  f.plan.vehicles[0].segments[0].timing = {0.12, 0.18, 0.3};
  f.plan.vehicles[0].segments[1].timing = {0.3, 0.25, 0.2};
  f.mission.vehicles[0].start.speed = 2.4;
  f.mission.vehicles[0].goal.speed = 6.0;
  problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(Mentions(problems, "vehicle 1: acceleration 0.96 m/s^2 at the goal")) << Join(problems);
  EXPECT_EQ(problems.size(), 1u) << Join(problems);
}

TEST(SolverPlanCheckTest, TemporalSeparationBelowEdIsNamedWithThePair) {
  Fixture f = Parallel();
  f.mission.E_d = 3.5;  // the vehicles fly 3 m apart throughout
  const auto problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(Mentions(problems, "vehicles 1-2: separation 3 m < E_d 3.5 m")) << Join(problems);
}

TEST(SolverPlanCheckTest, CrossingPathsAreSpatialButNotTemporalConflicts) {
  // Vehicle 1 flies (0,0,5) → (40,0,5) at 4 m/s, vehicle 2 (20,−20,5) → (20,40,5) at 6 m/s: their
  // paths cross at (20,0,5), but at time t they are (4t − 20, 20 − 6t) apart, at least
  // 40/√52 ≈ 5.547 m (at t = 200/52 s).
  Fixture f;
  f.mission.E_d = 2.0;
  VehicleSpec b = Spec(2, 0.0);
  b.start.position = {20.0, -20.0, 5.0};
  b.goal.position = {20.0, 40.0, 5.0};
  b.start.speed = b.goal.speed = 6.0;
  b.start.course_deg = b.goal.course_deg = 90.0;
  f.mission.vehicles = {Spec(1, 0.0), b};
  for (const VehicleSpec& v : f.mission.vehicles) {
    VehiclePlan p;
    p.id = v.id;
    p.limits = v.limits;
    p.segments = {Straight(v.start.position, v.goal.position, kDuration)};
    f.plan.vehicles.push_back(p);
  }
  double at = 0.0;
  const double d = CertifiedSeparation(f.plan.vehicles[0].segments, f.plan.vehicles[1].segments,
                                       mission::Deconfliction::kTemporal, 1e-9, &at);
  constexpr double kBound = 1e-8;  // tolerance 1e-9 plus the bounder's rounding allowance
  EXPECT_LE(d, 40.0 / std::sqrt(52.0) + 1e-12);
  EXPECT_NEAR(d, 40.0 / std::sqrt(52.0), kBound);
  EXPECT_NEAR(at, 200.0 / 52.0, 1e-4);
  auto problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(problems.empty()) << Join(problems);

  f.mission.deconfliction = mission::Deconfliction::kSpatial;
  problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(Mentions(problems, "vehicles 1-2: path separation")) << Join(problems);
  EXPECT_NEAR(CertifiedSeparation(f.plan.vehicles[0].segments, f.plan.vehicles[1].segments,
                                  mission::Deconfliction::kSpatial, 1e-9),
              0.0, kBound);
}

TEST(SolverPlanCheckTest, BoundarySpeedAndDirectionAreChecked) {
  Fixture f = Parallel();
  f.mission.vehicles[0].start.speed = 3.0;
  f.mission.vehicles[1].goal.course_deg = 10.0;
  const auto problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(Mentions(problems, "vehicle 1: start speed 4 m/s (mission: 3 m/s)")) << Join(problems);
  EXPECT_TRUE(Mentions(problems, "vehicle 2: goal direction is 10 deg off course 10 deg")) << Join(problems);
  // A free course is not checked.
  f.mission.vehicles[1].goal.course_deg.reset();
  EXPECT_FALSE(Mentions(CheckPlanConstraints(f.plan, f.mission), "vehicle 2: goal direction"));
}

TEST(SolverPlanCheckTest, NegativeTimingAndVelocityJumpsAreCaught) {
  Fixture f = Parallel();
  // θ_1 < 0 with ζ(1) = 1 still: (0.15, −0.05, 0.2) / s · 10 s / 3 = 1.
  f.plan.vehicles[0].segments[0].timing = {0.15, -0.05, 0.2};
  auto problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(Mentions(problems, "vehicle 1: segment 0: timing[1] = -0.05")) << Join(problems);

  // Two segments joined in position but not in velocity: 4 m/s then 2 m/s.
  f = Parallel();
  for (VehiclePlan& v : f.plan.vehicles) {
    const Eigen::Vector3d a = v.segments[0].spatial[0];
    const Eigen::Vector3d b = v.segments[0].spatial[5];
    const Eigen::Vector3d mid = 0.5 * (a + b);
    v.segments = {Straight(a, mid, 5.0), Straight(mid, b, 10.0)};
  }
  for (VehicleSpec& s : f.mission.vehicles) s.goal.position = 0.5 * (s.start.position + s.goal.position);
  for (VehicleSpec& s : f.mission.vehicles) s.route = {s.goal.position, s.goal.position + Eigen::Vector3d(20, 0, 0)};
  problems = CheckPlanConstraints(f.plan, f.mission);
  EXPECT_TRUE(Mentions(problems, "vehicle 1: velocity jumps by 2 m/s at the join of segments 0 and 1")) << Join(problems);
}

TEST(SolverPlanCheckTest, CertifiedTemporalSeparationBoundsDenseSamplingOfCurvedFlights) {
  // Curved PH flights with non-uniform timing laws, merged over different segment boundaries:
  // the certified lower bound must lie below every sampled distance and within the tolerance
  // plus the sampling resolution of the sampled minimum.
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto flight = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double T) {
    const Eigen::Vector3d d_i = 30.0 * Eigen::Vector3d(1.0, 0.5 * u(rng), 0.2 * u(rng)).normalized();
    const Eigen::Vector3d d_f = 30.0 * Eigen::Vector3d(1.0, 0.5 * u(rng), 0.2 * u(rng)).normalized();
    const PhQuintic p = PhQuinticHermite(a, b, d_i, d_f, 0.3 * u(rng), 0.3 * u(rng));
    const double w0 = 1.0 + 0.5 * u(rng), w1 = 1.0 + 0.5 * u(rng), w2 = 1.0 + 0.5 * u(rng);
    const double scale = 3.0 / (T * (w0 + w1 + w2));
    return MakeSegment(p, {w0 * scale, w1 * scale, w2 * scale}, T);
  };
  for (int trial = 0; trial < 5; ++trial) {
    const std::vector<Segment> a = {flight({0, 0, 5}, {30, 5, 5}, 7.0), flight({30, 5, 5}, {60, 0, 5}, 5.0)};
    const std::vector<Segment> b = {flight({0, 6, 5}, {25, 0, 6}, 4.0), flight({25, 0, 6}, {60, 4, 5}, 8.0)};
    const double bound = CertifiedSeparation(a, b, mission::Deconfliction::kTemporal, 1e-9);
    const Trajectory ta(a);
    const Trajectory tb(b);
    constexpr int kSamples = 20000;
    double sampled = 1e9;
    for (int k = 0; k <= kSamples; ++k) {
      const double t = 12.0 * k / kSamples;
      sampled = std::min(sampled, (ta.Evaluate(t).p_W - tb.Evaluate(t).p_W).norm());
    }
    // Relative speeds ≲ 20 m/s, samples 0.6 ms apart: the sampled minimum is within ~1e-4 m of
    // the true one (quadratic near the minimum), and never below the certified bound.
    EXPECT_LE(bound, sampled + 1e-12) << "trial " << trial;
    EXPECT_NEAR(bound, sampled, 1e-3) << "trial " << trial;
  }
}

}  // namespace
}  // namespace fleet::planner
