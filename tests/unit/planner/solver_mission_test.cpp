// SolveMission end to end: the article's Table I transition for both costs, spatial
// deconfliction, an infeasible mission, a multi-segment (route) mission, goals reached with zero
// acceleration (as a road sweep begins) and bad input. Every
// returned plan is checked independently here by dense sampling (10^4+ samples per segment) of
// Trajectory::Evaluate, which shares no code with the certified bounds the solver uses.

#include "planner/solver/mission_solver.hpp"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "planner/trajectory/trajectory.hpp"
#include "config/loader/mission.hpp"
#include "config/loader/plan_file.hpp"
#include "planner/solver/ipopt_status.hpp"
#include "planner/solver/ipopt_transition_nlp.hpp"
#include "planner/solver/plan_check.hpp"
#include "planner/solver/transition_problem.hpp"

namespace fleet::planner {
namespace {

using mission::FleetPlan;
using mission::Mission;
using mission::PlanStatus;

constexpr double kDegree = 3.14159265358979323846 / 180.0;
constexpr int kSamplesPerSegment = 10000;
// Sampled values are attained values of a plan whose certified bounds hold, so they must not
// exceed the limits by more than rounding.
constexpr double kRounding = 1e-9;
constexpr double kBoundaryTolerance = 1e-6;  // [m], [m/s], [rad]: constructions are exact to ~1e-12

std::string Join(const std::vector<std::string>& problems) {
  std::string all;
  for (const auto& p : problems) all += "\n  " + p;
  return all;
}

bool Planned(const FleetPlan& plan) {
  return plan.status == PlanStatus::kOptimal || plan.status == PlanStatus::kFeasible;
}

// Every vehicle's segments equal, bit for bit (`what` names the comparison in a failure).
void ExpectSameSegments(const FleetPlan& a, const FleetPlan& b, const std::string& what) {
  ASSERT_EQ(b.vehicles.size(), a.vehicles.size()) << what;
  for (std::size_t i = 0; i < a.vehicles.size(); ++i) {
    ASSERT_EQ(b.vehicles[i].segments.size(), a.vehicles[i].segments.size()) << what << ", vehicle " << i;
    for (std::size_t k = 0; k < a.vehicles[i].segments.size(); ++k) {
      const Segment& sa = a.vehicles[i].segments[k];
      const Segment& sb = b.vehicles[i].segments[k];
      EXPECT_EQ(sa.duration, sb.duration) << what << ", vehicle " << i << " segment " << k;
      EXPECT_EQ(sa.timing, sb.timing) << what << ", vehicle " << i << " segment " << k;
      for (std::size_t c = 0; c < 6; ++c) EXPECT_EQ(sa.spatial[c], sb.spatial[c]) << what << ", vehicle " << i << " segment " << k;
    }
  }
}

// The independent check: limits, separation, boundary conditions, ζ(1) = 1, C¹ joins.
void DenseCheck(const FleetPlan& plan, const Mission& mission) {
  ASSERT_EQ(plan.vehicles.size(), mission.vehicles.size());
  std::vector<Trajectory> trajectories;
  for (const auto& v : plan.vehicles) trajectories.emplace_back(v.segments);
  const double total = trajectories.front().duration();
  for (std::size_t i = 0; i < plan.vehicles.size(); ++i) {
    const mission::VehicleSpec* spec = mission.FindVehicle(plan.vehicles[i].id);
    ASSERT_NE(spec, nullptr);
    const auto& segments = plan.vehicles[i].segments;
    EXPECT_NEAR(trajectories[i].duration(), total, 1e-9) << "vehicle " << spec->id << ": simultaneous arrival";
    EXPECT_EQ(plan.vehicles[i].limits.v_d_max, spec->limits.v_d_max);
    EXPECT_EQ(plan.vehicles[i].limits.a_d_max, spec->limits.a_d_max);
    for (std::size_t k = 0; k < segments.size(); ++k) {
      const Segment& s = segments[k];
      double v_max = 0.0;
      double a_max = 0.0;
      for (int j = 0; j <= kSamplesPerSegment; ++j) {
        const TrajectoryPoint p = EvaluateSegment(s, s.duration * j / kSamplesPerSegment);
        v_max = std::max(v_max, p.v_W.norm());
        a_max = std::max(a_max, p.a_W.norm());
      }
      EXPECT_LE(v_max, spec->limits.v_d_max + kRounding) << "vehicle " << spec->id << " segment " << k;
      EXPECT_LE(a_max, spec->limits.a_d_max + kRounding) << "vehicle " << spec->id << " segment " << k;
      EXPECT_NEAR(EvaluateSegment(s, s.duration).zeta, 1.0, kBoundaryTolerance);  // ζ(1) = 1
      for (double theta : s.timing) EXPECT_GE(theta, 0.0);
      if (k + 1 < segments.size()) {  // C¹ join: position and velocity continuous
        const TrajectoryPoint end = EvaluateSegment(s, s.duration);
        const TrajectoryPoint next = EvaluateSegment(segments[k + 1], 0.0);
        EXPECT_LT((end.p_W - next.p_W).norm(), kBoundaryTolerance) << "join " << k;
        EXPECT_LT((end.v_W - next.v_W).norm(), kBoundaryTolerance) << "join " << k;
        EXPECT_NEAR(end.v_W.norm(), spec->goal.speed, kBoundaryTolerance) << "join " << k;
      }
    }
    const TrajectoryPoint start = EvaluateSegment(segments.front(), 0.0);
    const TrajectoryPoint goal = EvaluateSegment(segments.front(), segments.front().duration);
    EXPECT_LT((start.p_W - spec->start.position).norm(), kBoundaryTolerance);
    EXPECT_LT((goal.p_W - spec->goal.position).norm(), kBoundaryTolerance);
    EXPECT_NEAR(start.v_W.norm(), spec->start.speed, kBoundaryTolerance);
    EXPECT_NEAR(goal.v_W.norm(), spec->goal.speed, kBoundaryTolerance);
    const auto direction = [](const mission::BoundaryState& b) {
      return Eigen::Vector3d(std::cos(b.flight_path_deg * kDegree) * std::cos(*b.course_deg * kDegree),
                             std::cos(b.flight_path_deg * kDegree) * std::sin(*b.course_deg * kDegree),
                             std::sin(b.flight_path_deg * kDegree));
    };
    // Tangent directions (the velocity's, or the path's where the speed is 0).
    const Segment& s0 = segments.front();
    if (spec->start.course_deg) {
      EXPECT_GT((s0.spatial[1] - s0.spatial[0]).normalized().dot(direction(spec->start)), 1.0 - kBoundaryTolerance);
    }
    if (spec->goal.course_deg) {
      EXPECT_GT((s0.spatial[5] - s0.spatial[4]).normalized().dot(direction(spec->goal)), 1.0 - kBoundaryTolerance);
      if (spec->goal.speed > 0.0) {
        EXPECT_GT(goal.v_W.normalized().dot(direction(spec->goal)), 1.0 - kBoundaryTolerance);
      }
    }
    if (!spec->route.empty()) {
      EXPECT_LT((trajectories[i].Evaluate(total).p_W - spec->route.back()).norm(), kBoundaryTolerance);
    }
  }
  // Separation, sampled at 10^4 instants per segment of the first vehicle (temporal) or between
  // 2·10³ points of each path (spatial).
  for (std::size_t i = 0; i < trajectories.size(); ++i) {
    for (std::size_t j = i + 1; j < trajectories.size(); ++j) {
      double d_min = 1e9;
      if (mission.deconfliction == mission::Deconfliction::kTemporal) {
        const int samples = kSamplesPerSegment * static_cast<int>(plan.vehicles[0].segments.size());
        for (int k = 0; k <= samples; ++k) {
          const double t = total * k / samples;
          d_min = std::min(d_min, (trajectories[i].Evaluate(t).p_W - trajectories[j].Evaluate(t).p_W).norm());
        }
      } else {
        constexpr int kPathSamples = 2000;
        std::vector<Eigen::Vector3d> a;
        std::vector<Eigen::Vector3d> b;
        for (int k = 0; k <= kPathSamples; ++k) {
          a.push_back(trajectories[i].Evaluate(total * k / kPathSamples).p_W);
          b.push_back(trajectories[j].Evaluate(total * k / kPathSamples).p_W);
        }
        for (const auto& p : a) {
          for (const auto& q : b) d_min = std::min(d_min, (p - q).norm());
        }
      }
      EXPECT_GE(d_min, mission.E_d - kRounding) << "vehicles " << plan.vehicles[i].id << "-" << plan.vehicles[j].id;
      EXPECT_GE(d_min, plan.min_separation - kRounding) << "min_separation is a lower bound";
    }
  }
  EXPECT_TRUE(mission::CheckPlanAgainstMission(plan, mission).empty()) << Join(mission::CheckPlanAgainstMission(plan, mission));
  EXPECT_TRUE(CheckPlanConstraints(plan, mission).empty()) << Join(CheckPlanConstraints(plan, mission));
}

Mission TableOneFromFile() { return mission::LoadMission(std::string(FLEET_CONFIG_DIR) + "/table1_transition.yaml"); }

TEST(SolverMissionTest, TableOneFileIsTheArticlesTransition) {
  const Mission m = TableOneFromFile();
  ASSERT_EQ(m.vehicles.size(), 3u);
  EXPECT_EQ(m.vehicles[1].start.position, Eigen::Vector3d(5, 5, 1));
  EXPECT_EQ(m.vehicles[2].goal.position, Eigen::Vector3d(45, 66, 10));
  EXPECT_FALSE(m.vehicles[0].start.course_deg.has_value());
  EXPECT_EQ(*m.vehicles[0].goal.course_deg, 0.0);
  EXPECT_EQ(m.vehicles[0].goal.speed, 4.0);
  EXPECT_EQ(m.vehicles[0].limits.a_d_max, 4.28);
  EXPECT_EQ(m.E_d, 2.0);
  EXPECT_EQ(m.E, 1.0);
  EXPECT_EQ(m.cost, mission::Cost::kLength);
  EXPECT_EQ(m.deconfliction, mission::Deconfliction::kTemporal);
  EXPECT_FALSE(m.plan.has_value());
}

TEST(SolverMissionTest, TableOneSolvesForBothCosts) {
  Mission m = TableOneFromFile();
  std::vector<std::string> lines;
  SolverOptions options;
  options.progress = [&](const std::string& line) { lines.push_back(line); };
  const FleetPlan by_length = SolveMission(m, options);
  ASSERT_TRUE(Planned(by_length)) << mission::ToString(by_length.status) << ": " << by_length.message;
  EXPECT_GT(by_length.solve_time_s, 0.0);
  EXPECT_GE(by_length.min_separation, m.E_d);
  EXPECT_EQ(by_length.deconfliction, mission::Deconfliction::kTemporal);
  ASSERT_FALSE(lines.empty());
  bool reported = false;
  for (const auto& line : lines) reported = reported || line.find("start 1/") != std::string::npos;
  EXPECT_TRUE(reported) << "no per-start progress line";
  DenseCheck(by_length, m);
  // The plan survives its file (fleet-plan/1) and still passes the re-check read back.
  const FleetPlan read_back = mission::ParsePlan(mission::PlanToJson(by_length), "table1 plan");
  EXPECT_EQ(read_back.status, by_length.status);
  EXPECT_TRUE(CheckPlanConstraints(read_back, m).empty()) << Join(CheckPlanConstraints(read_back, m));

  m.cost = mission::Cost::kTime;
  const FleetPlan by_time = SolveMission(m);
  ASSERT_TRUE(Planned(by_time)) << mission::ToString(by_time.status) << ": " << by_time.message;
  DenseCheck(by_time, m);
  // Each plan is (locally) best in its own cost: the time plan is not slower, the length plan
  // not longer, beyond the tie-breaking terms (≤ 1 % of the other cost).
  const auto arc = [](const FleetPlan& plan) {
    double total = 0.0;
    for (const auto& v : plan.vehicles) {
      const Segment& s = v.segments.front();
      for (int k = 0; k < 2000; ++k) {
        total += (EvaluateSegment(s, s.duration * (k + 1) / 2000.0).p_W - EvaluateSegment(s, s.duration * k / 2000.0).p_W).norm();
      }
    }
    return total;
  };
  const double t_length = by_length.vehicles[0].segments[0].duration;
  const double t_time = by_time.vehicles[0].segments[0].duration;
  EXPECT_LE(t_time, t_length * 1.001);
  EXPECT_LE(arc(by_length), arc(by_time) * 1.01);
}

TEST(SolverMissionTest, SpatialDeconflictionSeparatesCrossingPaths) {
  // Straight chords that cross at (20, 10, 5): the paths themselves must stay E_d apart.
  Mission m;
  m.deconfliction = mission::Deconfliction::kSpatial;
  m.E_d = 2.0;
  m.cost = mission::Cost::kLength;
  mission::VehicleSpec a;
  a.id = 1;
  a.start.position = {0, 0, 5};
  a.goal.position = {40, 20, 5};
  a.goal.speed = 3.0;
  a.goal.course_deg = 0.0;
  mission::VehicleSpec b = a;
  b.id = 2;
  b.start.position = {0, 20, 5};
  b.goal.position = {40, 0, 5};
  m.vehicles = {a, b};
  const FleetPlan plan = SolveMission(m);
  ASSERT_TRUE(Planned(plan)) << mission::ToString(plan.status) << ": " << plan.message;
  DenseCheck(plan, m);
  EXPECT_GE(CertifiedSeparation(plan.vehicles[0].segments, plan.vehicles[1].segments, mission::Deconfliction::kSpatial, 1e-9),
            m.E_d);
}

TEST(SolverMissionTest, GoalsCloserThanEdAreInfeasibleAndNameThePair) {
  Mission m = TableOneFromFile();
  m.vehicles[1].goal.position = m.vehicles[0].goal.position + Eigen::Vector3d(0, 1, 0);
  const FleetPlan plan = SolveMission(m);
  EXPECT_EQ(plan.status, PlanStatus::kInfeasible);
  EXPECT_NE(plan.message.find("vehicles 1-2"), std::string::npos) << plan.message;
  EXPECT_NE(plan.message.find("1 m apart < E_d 2 m"), std::string::npos) << plan.message;
  EXPECT_TRUE(plan.vehicles.empty());
}

TEST(SolverMissionTest, UnreachableLimitsEndInfeasibleWithTheNumbers) {
  // A goal speed of 6.7 m/s 3 m ahead of a start at rest needs 7.5 m/s² at least (v²/2s):
  // above a_d_max = 4.28 for every timing law. The optimiser cannot meet it; no plan is returned.
  Mission m;
  m.E_d = 2.0;
  mission::VehicleSpec v;
  v.id = 1;
  v.start.position = {0, 0, 5};
  v.start.course_deg = 0.0;
  v.goal.position = {3, 0, 5};
  v.goal.speed = 6.7;
  v.goal.course_deg = 0.0;
  m.vehicles = {v};
  SolverOptions options;
  options.max_starts = 2;
  options.max_iterations = 100;
  const FleetPlan plan = SolveMission(m, options);
  EXPECT_EQ(plan.status, PlanStatus::kInfeasible);
  EXPECT_NE(plan.message.find("vehicle 1"), std::string::npos) << plan.message;
  EXPECT_NE(plan.message.find("a_d_max 4.28"), std::string::npos) << plan.message;
  EXPECT_TRUE(plan.vehicles.empty());
}

Mission RouteMission() {
  Mission m = TableOneFromFile();
  for (auto& v : m.vehicles) {
    // The goal first (as the mission file reference shows it), then a road: 35 m east, a 45° turn north-east for 35 m,
    // then 30 m north (translated copies for the three vehicles, 3 m apart).
    v.route = {v.goal.position, v.goal.position + Eigen::Vector3d(35, 0, 0), v.goal.position + Eigen::Vector3d(60, 25, 0),
               v.goal.position + Eigen::Vector3d(60, 55, 0)};
  }
  return m;
}

TEST(SolverMissionTest, RoutesAreFlownAsC1SegmentsWithCommonDurations) {
  const Mission m = RouteMission();
  const FleetPlan plan = SolveMission(m);
  ASSERT_TRUE(Planned(plan)) << mission::ToString(plan.status) << ": " << plan.message;
  for (const auto& v : plan.vehicles) {
    ASSERT_EQ(v.segments.size(), 4u);
    for (std::size_t k = 1; k < 4; ++k) {
      EXPECT_NEAR(v.segments[k].duration, plan.vehicles[0].segments[k].duration, 1e-12) << "segment " << k;
    }
  }
  DenseCheck(plan, m);  // includes position/velocity continuity and the speed at each join
  // Continuity seen through the whole trajectory too: just before and after each join.
  for (const auto& v : plan.vehicles) {
    const Trajectory t(v.segments);
    double join = 0.0;
    for (std::size_t k = 0; k + 1 < v.segments.size(); ++k) {
      join += v.segments[k].duration;
      constexpr double kEps = 1e-7;  // [s]: position moves ≤ 7e-7 m, velocity ≤ 5e-7 m/s
      EXPECT_LT((t.Evaluate(join - kEps).p_W - t.Evaluate(join + kEps).p_W).norm(), 1e-5);
      EXPECT_LT((t.Evaluate(join - kEps).v_W - t.Evaluate(join + kEps).v_W).norm(), 1e-5);
    }
  }
}

TEST(SolverMissionTest, RouteFirstPointMayOmitTheGoal) {
  Mission m = RouteMission();
  for (auto& v : m.vehicles) v.route.erase(v.route.begin());
  const FleetPlan plan = SolveMission(m);
  ASSERT_TRUE(Planned(plan)) << plan.message;
  EXPECT_EQ(plan.vehicles[0].segments.size(), 4u);
}

TEST(SolverMissionTest, ConflictingRouteLegsEndInfeasible) {
  // Routes that cross 30 m after the goals (3 m apart there, ±6 m of lateral shift): the legs
  // are not optimised, so the re-check must catch them and name the pairs and the segment.
  Mission m = TableOneFromFile();
  for (std::size_t i = 0; i < 3; ++i) {
    auto& v = m.vehicles[i];
    v.route = {v.goal.position, v.goal.position + Eigen::Vector3d(30, 6.0 - 6.0 * static_cast<double>(i), 0)};
  }
  const FleetPlan plan = SolveMission(m);
  EXPECT_EQ(plan.status, PlanStatus::kInfeasible);
  EXPECT_NE(plan.message.find("the route legs conflict"), std::string::npos) << plan.message;
  EXPECT_NE(plan.message.find("vehicles 1-2: separation"), std::string::npos) << plan.message;
  EXPECT_NE(plan.message.find("segment 1)"), std::string::npos) << plan.message;
  EXPECT_TRUE(plan.vehicles.empty());
}

TEST(SolverMissionTest, InconsistentRoutesAreErrors) {
  Mission m = RouteMission();
  m.vehicles[1].route.clear();
  FleetPlan plan = SolveMission(m);
  EXPECT_EQ(plan.status, PlanStatus::kError);
  EXPECT_NE(plan.message.find("2 of 3 vehicles have a route; vehicles 2 have none"), std::string::npos) << plan.message;

  m = RouteMission();
  m.vehicles[2].route.push_back(m.vehicles[2].route.back() + Eigen::Vector3d(30, 0, 0));
  plan = SolveMission(m);
  EXPECT_EQ(plan.status, PlanStatus::kError);
  EXPECT_NE(plan.message.find("vehicle 3 has 4"), std::string::npos) << plan.message;
  EXPECT_TRUE(plan.vehicles.empty());
}

TEST(SolverMissionTest, BadInputIsAnError) {
  Mission m;
  EXPECT_EQ(SolveMission(m).status, PlanStatus::kError);
  m = TableOneFromFile();
  m.vehicles[0].goal.speed = 7.0;  // above v_d_max
  const FleetPlan plan = SolveMission(m);
  EXPECT_EQ(plan.status, PlanStatus::kError);
  EXPECT_NE(plan.message.find("vehicle 1: goal.speed = 7"), std::string::npos) << plan.message;
}

TEST(SolverMissionTest, SingleVehicleAndDeterminism) {
  Mission m = TableOneFromFile();
  m.vehicles.resize(1);
  const FleetPlan a = SolveMission(m);
  ASSERT_TRUE(Planned(a)) << a.message;
  DenseCheck(a, m);
  EXPECT_EQ(a.min_separation, 0.0);  // no pair
  const FleetPlan b = SolveMission(m);
  ASSERT_EQ(b.vehicles.size(), 1u);
  EXPECT_EQ(mission::PlanToJson(a).substr(0, 20), mission::PlanToJson(b).substr(0, 20));
  ExpectSameSegments(a, b, "second solve");
}

// The rows are evaluated on several threads (SolverOptions::threads), each into its own slots and
// summed in row order: the plan is the same, bit for bit, for any count.
TEST(SolverMissionTest, TheSamePlanForAnyNumberOfThreads) {
  for (const auto cost : {mission::Cost::kLength, mission::Cost::kTime}) {
    Mission m = TableOneFromFile();
    m.cost = cost;
    SolverOptions one;
    one.threads = 1;
    const FleetPlan a = SolveMission(m, one);
    ASSERT_TRUE(Planned(a)) << a.message;
    for (const int threads : {2, 3}) {
      SolverOptions several;
      several.threads = threads;
      ExpectSameSegments(a, SolveMission(m, several), std::to_string(threads) + " threads");
    }
  }
}

// A warm start from a converged solve and its multipliers is already at the solution: Ipopt
// confirms it in a few iterations and ends at the same cost.
TEST(SolverMissionTest, WarmStartFromASolutionConvergesAtOnce) {
  const Mission m = TableOneFromFile();
  const FleetPlan plan = SolveMission(m);
  ASSERT_TRUE(Planned(plan)) << plan.message;
  const TransitionProblem problem(m);
  // The planned flights back as variables: the solver's start and a cold solve from it.
  std::vector<double> x0(static_cast<std::size_t>(problem.num_variables()), 1.0);
  for (int i = 0; i < problem.num_vehicles(); ++i) {
    const VehicleVariables& v = problem.variables(i);
    if (v.course_start >= 0) x0[static_cast<std::size_t>(v.course_start)] = problem.ChordCourse(i);
    x0[static_cast<std::size_t>(v.phi_0)] = 0.3;
    x0[static_cast<std::size_t>(v.phi_2)] = -0.3;
  }
  x0[static_cast<std::size_t>(problem.duration_index())] = 1.2;
  IpoptSettings settings;
  settings.stall_iterations = 0;  // run to `tol`, so both solves end by the same criterion
  const IpoptRun cold = RunIpopt(problem, x0, settings);
  ASSERT_EQ(cold.status, IpoptStatus::kSolveSucceeded) << ToString(cold.status);
  ASSERT_EQ(cold.multipliers.lambda.size(), static_cast<std::size_t>(problem.num_constraints()));
  ASSERT_EQ(cold.multipliers.z_lower.size(), static_cast<std::size_t>(problem.num_variables()));
  IpoptWarmStart warm;
  warm.multipliers = cold.multipliers;
  const IpoptRun again = RunIpopt(problem, cold.x, settings, &warm);
  EXPECT_TRUE(IsConverged(again.status)) << ToString(again.status);
  constexpr int kWarmIterations = 10;  // a cold solve of this problem takes 30-60
  EXPECT_LE(again.iterations, kWarmIterations) << "cold: " << cold.iterations;
  EXPECT_NEAR(again.cost, cold.cost, 1e-6 * std::abs(cold.cost));
  // Wrong sizes are refused rather than read out of bounds.
  IpoptWarmStart bad = warm;
  bad.multipliers.lambda.pop_back();
  EXPECT_FALSE(IsConverged(RunIpopt(problem, cold.x, settings, &bad).status));
}

Mission WithZeroGoalAcceleration(Mission m) {
  for (auto& v : m.vehicles) v.goal.zero_acceleration = true;
  return m;
}

// a(T_d) = 0 at every goal with zero_acceleration, evaluated independently (EvaluateSegment), and
// the certified maxima of speed and acceleration within the limits.
void ExpectZeroGoalAcceleration(const FleetPlan& plan, const Mission& mission) {
  constexpr double kZeroAcceleration = 1e-6;  // [m/s²]
  const PlanMeasures measures = MeasurePlan(plan, mission.deconfliction);
  ASSERT_EQ(measures.max_speed.size(), plan.vehicles.size());
  for (std::size_t i = 0; i < plan.vehicles.size(); ++i) {
    const mission::VehicleSpec* spec = mission.FindVehicle(plan.vehicles[i].id);
    ASSERT_NE(spec, nullptr);
    const Segment& s = plan.vehicles[i].segments.front();
    if (spec->goal.zero_acceleration) {
      EXPECT_LT(EvaluateSegment(s, s.duration).a_W.norm(), kZeroAcceleration) << "vehicle " << spec->id;
    }
    EXPECT_LE(measures.max_speed[i], spec->limits.v_d_max) << "vehicle " << spec->id;
    EXPECT_LE(measures.max_acceleration[i], spec->limits.a_d_max) << "vehicle " << spec->id;
  }
}

TEST(SolverMissionTest, TableOneWithZeroGoalAccelerationSolvesForBothCosts) {
  const Mission plain = TableOneFromFile();
  Mission m = WithZeroGoalAcceleration(plain);
  const FleetPlan by_length = SolveMission(m);
  ASSERT_TRUE(Planned(by_length)) << mission::ToString(by_length.status) << ": " << by_length.message;
  RecordProperty("solve_time_s_length", std::to_string(by_length.solve_time_s));
  ExpectZeroGoalAcceleration(by_length, m);
  DenseCheck(by_length, m);
  m.cost = mission::Cost::kTime;
  const FleetPlan by_time = SolveMission(m);
  ASSERT_TRUE(Planned(by_time)) << mission::ToString(by_time.status) << ": " << by_time.message;
  RecordProperty("solve_time_s_time", std::to_string(by_time.solve_time_s));
  ExpectZeroGoalAcceleration(by_time, m);
  DenseCheck(by_time, m);
  EXPECT_LE(by_time.vehicles[0].segments[0].duration, by_length.vehicles[0].segments[0].duration * 1.001);

  // Without the flag the plan ends turning at the acceleration limit: the re-check against the
  // flagged mission names every vehicle.
  const FleetPlan free_end = SolveMission(plain);
  ASSERT_TRUE(Planned(free_end)) << free_end.message;
  RecordProperty("solve_time_s_without_flag", std::to_string(free_end.solve_time_s));
  const std::vector<std::string> problems = CheckPlanConstraints(free_end, WithZeroGoalAcceleration(plain));
  ASSERT_EQ(problems.size(), 3u) << Join(problems);
  for (const std::string& p : problems) EXPECT_NE(p.find("m/s^2 at the goal (must be 0"), std::string::npos) << p;
}

TEST(SolverMissionTest, FiveVehiclesInARowReachTheirGoalsWithZeroAcceleration) {
  // Five vehicles hovering 2.5 m apart in a row near the origin, to goals 3 m apart in y at
  // x = 45 m, z = 10 m, all heading +x at 4 m/s where the sweep begins.
  Mission m;
  m.E_d = 2.0;
  for (int k = 0; k < 5; ++k) {
    mission::VehicleSpec v;
    v.id = static_cast<std::uint16_t>(k + 1);
    v.start.position = {0.0, 2.5 * k, 1.0};
    v.goal.position = {45.0, 3.0 * k, 10.0};
    v.goal.speed = 4.0;
    v.goal.course_deg = 0.0;
    v.goal.zero_acceleration = true;
    m.vehicles.push_back(v);
  }
  const FleetPlan plan = SolveMission(m);
  ASSERT_TRUE(Planned(plan)) << mission::ToString(plan.status) << ": " << plan.message;
  RecordProperty("solve_time_s", std::to_string(plan.solve_time_s));
  ExpectZeroGoalAcceleration(plan, m);
  DenseCheck(plan, m);
}

TEST(SolverMissionTest, VehiclesWithAndWithoutZeroGoalAccelerationShareAPairRound) {
  // Five vehicles hovering in a row along x, to the same goals; every other one with
  // zero_acceleration, so the vehicles have different row counts. The far pairs get their rows
  // only when they come near in the solution: the second round is warm-started from the first
  // one's multipliers, whose vehicle rows must land on the same rows.
  Mission m;
  m.E_d = 2.0;
  for (int k = 0; k < 5; ++k) {
    mission::VehicleSpec v;
    v.id = static_cast<std::uint16_t>(k + 1);
    v.start.position = {2.5 * k, 0.0, 1.0};
    v.goal.position = {45.0, 3.0 * k, 10.0};
    v.goal.speed = 4.0;
    v.goal.course_deg = 0.0;
    v.goal.zero_acceleration = k % 2 == 0;
    m.vehicles.push_back(v);
  }
  std::vector<std::string> lines;
  SolverOptions options;
  options.progress = [&](const std::string& line) { lines.push_back(line); };
  const FleetPlan plan = SolveMission(m, options);
  ASSERT_TRUE(Planned(plan)) << mission::ToString(plan.status) << ": " << plan.message;
  bool second_round = false;
  for (const auto& line : lines) second_round = second_round || line.find("2 round(s)") != std::string::npos;
  EXPECT_TRUE(second_round) << "no pair round: the warm start with different row counts went untested";
  ExpectZeroGoalAcceleration(plan, m);
  DenseCheck(plan, m);
  for (const auto& v : plan.vehicles) {  // the vehicles without the flag end turning
    if (v.id % 2 == 0) {
      EXPECT_GT(EvaluateSegment(v.segments[0], v.segments[0].duration).a_W.norm(), 1e-3) << "vehicle " << v.id;
    }
  }
}

TEST(SolverMissionTest, ZeroGoalAccelerationNeedsAGoalSpeed) {
  Mission m = WithZeroGoalAcceleration(TableOneFromFile());
  m.vehicles[1].goal.speed = 0.0;
  const FleetPlan plan = SolveMission(m);
  EXPECT_EQ(plan.status, PlanStatus::kError);
  EXPECT_NE(plan.message.find("vehicle 2: goal.zero_acceleration needs goal.speed > 0"), std::string::npos)
      << plan.message;
}

TEST(SolverMissionTest, IpoptStatusesMapToNames) {
  EXPECT_EQ(ToString(IpoptStatusFromCode(0)), "Solve_Succeeded (converged)");
  EXPECT_EQ(IpoptStatusFromCode(1), IpoptStatus::kSolvedToAcceptableLevel);
  EXPECT_EQ(IpoptStatusFromCode(-1), IpoptStatus::kMaximumIterationsExceeded);
  EXPECT_EQ(IpoptStatusFromCode(-2), IpoptStatus::kRestorationFailed);
  EXPECT_EQ(IpoptStatusFromCode(12345), IpoptStatus::kInternalError);
  EXPECT_TRUE(IsConverged(IpoptStatus::kSolvedToAcceptableLevel));
  EXPECT_FALSE(IsConverged(IpoptStatus::kMaximumIterationsExceeded));
  EXPECT_TRUE(IsConverged(IpoptStatus::kStalledAtKink));
  EXPECT_EQ(ToString(IpoptStatus::kStalledAtKink).rfind("Stalled_At_Kink", 0), 0u);
}

}  // namespace
}  // namespace fleet::planner
