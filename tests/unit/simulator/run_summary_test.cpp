// RunSummary (summary.json) on small hand-made runs whose figures are known by hand: vehicle
// arrival against γ arrival, separation with a lost vehicle, the coordination (Eq. 26) and
// progress errors, the figures' window, the measured PE-like connectivity (Eq. 23), the
// clearance to the obstacles and the road search's footprint overlap.
#include "simulator/analysis/run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace fleet::sim {
namespace {

constexpr double kStart = 1.0;  // mission start [s] (simulation time)
constexpr double kDt = 0.01;    // control period [s]
// Sums, interpolations and square roots of a few exact terms: rounding only.
constexpr double kExact = 1e-9;
// The nearest point comes from a certified distance to 1e-6 m (kProgressDistanceTolerance) and
// the timing law is inverted to 1e-9 s; on the curves below (speed ≥ 2 m/s where tested) the
// planning time is then good to well below this.
constexpr double kProgressAccuracy = 1e-6;

mission::Mission MakeMission(const std::vector<std::uint16_t>& ids) {
  mission::Mission m;
  m.name = "run_summary_test";
  for (const std::uint16_t id : ids) {
    mission::VehicleSpec v;
    v.id = id;
    m.vehicles.push_back(v);
  }
  m.simulation.start_time = kStart;
  m.simulation.dt_ctrl = kDt;
  m.simulation.record_period = 0.0;
  m.network.topology.kind = mission::Topology::Kind::kAllToAll;
  m.network.loss = 0.0;
  return m;
}

/// The straight segment from p0 to p1: P_k = p0 + (k/5)(p1 − p0) gives exactly
/// p(ζ) = p0 + ζ (p1 − p0) (Σ k b⁵_k(ζ) = 5ζ).
planner::Segment StraightSegment(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double T,
                                 std::array<double, 3> timing) {
  planner::Segment s;
  s.duration = T;
  for (int k = 0; k < 6; ++k) s.spatial[static_cast<std::size_t>(k)] = p0 + (k / 5.0) * (p1 - p0);
  s.timing = timing;
  return s;
}

/// θ ≡ 1/T: ζ = t/T, constant speed |p1 − p0| / T.
std::array<double, 3> Uniform(double T) { return {1.0 / T, 1.0 / T, 1.0 / T}; }
/// θ = (1.5/T, 1.5/T, 0): θ(τ) = 1.5 (1 − τ²)/T, ζ(1) = 1, ends at rest.
std::array<double, 3> EndingAtRest(double T) { return {1.5 / T, 1.5 / T, 0.0}; }
/// θ = (0, 3/T, 0): ζ(τ) = 3τ² − 2τ³ (smoothstep), at rest at both ends.
std::array<double, 3> Smoothstep(double T) { return {0.0, 3.0 / T, 0.0}; }

planner::Trajectory Straight(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double T,
                             std::array<double, 3> timing) {
  return planner::Trajectory({StraightSegment(p0, p1, T, timing)});
}

// The line of most tests: 20 m along x at 2 m/s in T = 10 s.
const Eigen::Vector3d kFrom(0, 0, 2), kTo(20, 0, 2);
constexpr double kT = 10.0;

std::uint64_t TickAt(double mission_time) { return static_cast<std::uint64_t>(std::llround((kStart + mission_time) / kDt)); }

TruthRow Truth(std::uint16_t id, double mission_time, const Eigen::Vector3d& p, bool alive = true) {
  TruthRow r;
  r.tick = TickAt(mission_time);
  r.t = kStart + mission_time;
  r.id = id;
  r.p_W = p;
  r.alive = alive;
  return r;
}

GuidanceRow Guidance(std::uint16_t id, double mission_time, double gamma, std::vector<std::uint16_t> used = {}) {
  GuidanceRow g;
  g.tick = TickAt(mission_time);
  g.t = kStart + mission_time;
  g.id = id;
  g.gamma = gamma;
  g.following = true;
  g.neighbours_used = std::move(used);
  return g;
}

const nlohmann::json& Vehicle(const nlohmann::json& summary, int id) {
  for (const auto& v : summary["vehicles"]) {
    if (v["id"] == id) return v;
  }
  ADD_FAILURE() << "no vehicle " << id << " in " << summary.dump();
  static const nlohmann::json none;
  return none;
}

TEST(RunSummaryTest, ArrivalIsThePlaneCrossingInterpolatedBetweenRows) {
  const mission::Mission mission = MakeMission({1});
  RunSummary summary(mission);
  summary.SetTrajectory(1, Straight(kFrom, kTo, kT, Uniform(kT)));
  // 0.8 m before p_f (outside the radius), 0.4 m before (inside it, plane not yet crossed),
  // 0.2 m past: the plane is crossed 0.4 / 0.6 = 2/3 of the way from 9.9 s to 10.0 s.
  summary.AddTruth(Truth(1, 9.8, {19.2, 0, 2}));
  summary.AddTruth(Truth(1, 9.9, {19.6, 0, 2}));
  summary.AddTruth(Truth(1, 10.0, {20.2, 0, 2}));
  summary.AddTruth(Truth(1, 10.1, {20.4, 0, 2}));
  // γ reaches the plan's end (10 s) at 10.1 s: reported apart.
  summary.AddGuidance(Guidance(1, 10.0, 9.95));
  summary.AddGuidance(Guidance(1, 10.1, 10.05));
  const nlohmann::json s = summary.ToJson();
  const nlohmann::json& v = Vehicle(s, 1);
  const double arrival = 9.9 + 0.1 * (2.0 / 3.0);
  ASSERT_TRUE(v["arrival_time"].is_number()) << v.dump(2);
  EXPECT_NEAR(v["arrival_time"].get<double>(), arrival, kExact);
  EXPECT_NEAR(v["arrival_delay"].get<double>(), arrival - kT, kExact);
  EXPECT_NEAR(v["gamma_arrival_time"].get<double>(), 10.1, kExact);
  EXPECT_NEAR(v["gamma_arrival_delay"].get<double>(), 0.1, kExact);
  EXPECT_NEAR(v["planned_duration"].get<double>(), kT, kExact);
  EXPECT_NEAR(v["closest_to_final_point"].get<double>(), 0.2, kExact);
  EXPECT_EQ(s["arrival_radius"].get<double>(), RunSummary::kArrivalRadius);
  EXPECT_TRUE(s["verdicts"]["all_arrived"].get<bool>());
}

TEST(RunSummaryTest, ArrivalNeedsTheRadiusAsWellAsThePlane) {
  const mission::Mission mission = MakeMission({1});
  RunSummary summary(mission);
  summary.SetTrajectory(1, Straight(kFrom, kTo, kT, Uniform(kT)));
  // Crosses the plane x = 20 two metres to the side at 9.95 s, then closes in along y:
  // on the chord y = 2 − 2λ (x = 20.2) the ball |p − p_f| ≤ 0.5 starts at y = √(0.25 − 0.04).
  summary.AddTruth(Truth(1, 9.9, {19.8, 2, 2}));
  summary.AddTruth(Truth(1, 10.0, {20.2, 2, 2}));
  summary.AddTruth(Truth(1, 10.5, {20.2, 0, 2}));
  const nlohmann::json s = summary.ToJson();
  const double lambda = (2.0 - std::sqrt(0.25 - 0.04)) / 2.0;
  EXPECT_NEAR(Vehicle(s, 1)["arrival_time"].get<double>(), 10.0 + 0.5 * lambda, kExact) << s.dump(2);
}

TEST(RunSummaryTest, ArrivalAtRestIsTheFirstTimeWithinTheRadius) {
  const mission::Mission mission = MakeMission({1});
  RunSummary summary(mission);
  const planner::Trajectory trajectory = Straight(kFrom, kTo, kT, EndingAtRest(kT));
  ASSERT_LT(trajectory.Evaluate(kT).v_W.norm(), RunSummary::kRestSpeed);
  summary.SetTrajectory(1, trajectory);
  // Stops 0.2 m short of p_f, never crossing x = 20: within 0.5 m from x = 19.5, i.e.
  // 0.5 / 0.8 of the way from 10.0 s to 10.4 s.
  summary.AddTruth(Truth(1, 10.0, {19.0, 0, 2}));
  summary.AddTruth(Truth(1, 10.4, {19.8, 0, 2}));
  summary.AddTruth(Truth(1, 11.0, {19.8, 0, 2}));
  const nlohmann::json s = summary.ToJson();
  EXPECT_NEAR(Vehicle(s, 1)["arrival_time"].get<double>(), 10.0 + 0.4 * 0.625, kExact) << s.dump(2);
}

TEST(RunSummaryTest, VehicleAndGammaArrivalSpreadsAreSeparate) {
  const mission::Mission mission = MakeMission({1, 2});
  RunSummary summary(mission);
  const Eigen::Vector3d side(0, 5, 0);
  summary.SetTrajectory(1, Straight(kFrom, kTo, kT, Uniform(kT)));
  summary.SetTrajectory(2, Straight(kFrom + side, kTo + side, kT, Uniform(kT)));
  // Vehicle 1 crosses x = 20 at 10.0 s, vehicle 2 at 10.5 s (midway between its rows).
  summary.AddTruth(Truth(1, 9.9, {19.8, 0, 2}));
  summary.AddTruth(Truth(1, 10.1, {20.2, 0, 2}));
  summary.AddTruth(Truth(2, 10.4, Eigen::Vector3d(19.8, 0, 2) + side));
  summary.AddTruth(Truth(2, 10.6, Eigen::Vector3d(20.2, 0, 2) + side));
  // γ reaches 10 s at 10.2 s and 10.3 s.
  summary.AddGuidance(Guidance(1, 10.2, 10.0));
  summary.AddGuidance(Guidance(2, 10.2, 9.9));
  summary.AddGuidance(Guidance(2, 10.3, 10.0));
  const nlohmann::json s = summary.ToJson();
  EXPECT_NEAR(Vehicle(s, 1)["arrival_time"].get<double>(), 10.0, kExact);
  EXPECT_NEAR(Vehicle(s, 2)["arrival_time"].get<double>(), 10.5, kExact);
  EXPECT_NEAR(Vehicle(s, 2)["arrival_delay"].get<double>(), 0.5, kExact);
  EXPECT_NEAR(Vehicle(s, 2)["gamma_arrival_delay"].get<double>(), 0.3, kExact);
  EXPECT_NEAR(s["arrival_spread"].get<double>(), 0.5, kExact) << s.dump(2);
  EXPECT_NEAR(s["gamma_arrival_spread"].get<double>(), 0.1, kExact);
}

TEST(RunSummaryTest, VehicleThatNeverReachesItsFinalPointHasNoArrival) {
  const mission::Mission mission = MakeMission({1, 2});
  RunSummary summary(mission);
  const Eigen::Vector3d side(0, 5, 0);
  summary.SetTrajectory(1, Straight(kFrom, kTo, kT, Uniform(kT)));
  summary.SetTrajectory(2, Straight(kFrom + side, kTo + side, kT, Uniform(kT)));
  summary.AddTruth(Truth(1, 9.9, {19.8, 0, 2}));
  summary.AddTruth(Truth(1, 10.1, {20.2, 0, 2}));
  // Vehicle 2 stops 1 m short, although its γ ran to the end.
  summary.AddTruth(Truth(2, 9.9, Eigen::Vector3d(18.8, 0, 2) + side));
  summary.AddTruth(Truth(2, 10.1, Eigen::Vector3d(19.0, 0, 2) + side));
  summary.AddGuidance(Guidance(2, 10.1, 10.0));
  summary.SetRunEnd(kStart + 10.1, true);
  const nlohmann::json s = summary.ToJson();
  const nlohmann::json& v = Vehicle(s, 2);
  EXPECT_TRUE(v["arrival_time"].is_null()) << v.dump(2);
  EXPECT_TRUE(v["arrival_delay"].is_null());
  EXPECT_NEAR(v["gamma_arrival_time"].get<double>(), 10.1, kExact);
  EXPECT_NEAR(v["closest_to_final_point"].get<double>(), 1.0, kExact);
  EXPECT_FALSE(s["verdicts"]["all_arrived"].get<bool>());
  EXPECT_FALSE(s["verdicts"]["mission_ok"].get<bool>());
  EXPECT_NEAR(s["arrival_spread"].get<double>(), 0.0, kExact);  // one vehicle arrived
}

TEST(RunSummaryTest, LostVehicleStaysInTheMinimumDistanceAfterItsLoss) {
  mission::Mission mission = MakeMission({1, 2});
  mission.E = 2.0;
  RunSummary summary(mission);
  summary.AddLost(2, kStart + 2.0);
  summary.AddTruth(Truth(1, 1.0, {0, 0, 2}));
  summary.AddTruth(Truth(2, 1.0, {5, 0, 2}));
  // After its loss vehicle 2 hovers (alive = false); vehicle 1 passes 1.5 m from it.
  summary.AddTruth(Truth(1, 3.0, {10, 1.5, 2}));
  summary.AddTruth(Truth(2, 3.0, {10, 0, 2}, false));
  summary.AddTruth(Truth(1, 4.0, {14, 0, 2}));
  summary.AddTruth(Truth(2, 4.0, {10, 0, 2}, false));
  const nlohmann::json s = summary.ToJson();
  EXPECT_NEAR(s["min_inter_vehicle_distance"].get<double>(), 1.5, kExact) << s.dump(2);
  EXPECT_NEAR(s["min_inter_vehicle_distance_at"]["t"].get<double>(), kStart + 3.0, kExact);
  EXPECT_EQ(s["min_inter_vehicle_distance_at"]["pair"], nlohmann::json({1, 2}));
  EXPECT_FALSE(s["verdicts"]["separation_ok"].get<bool>());
  EXPECT_TRUE(Vehicle(s, 2)["lost"].get<bool>());
}

// A lost vehicle that the simulator carries onto its final point after the loss has not arrived,
// and it is out of the arrival spread of the fleet that still flies its mission.
TEST(RunSummaryTest, ALostVehicleArrivesOnlyBeforeItsLoss) {
  const mission::Mission mission = MakeMission({1, 2, 3});
  RunSummary summary(mission);
  for (std::uint16_t id : {1, 2, 3}) summary.SetTrajectory(id, Straight(kFrom, kTo, kT, Uniform(kT)));
  summary.AddLost(3, kStart + 5.0);
  for (std::uint16_t id : {1, 2, 3}) {
    const double late = id == 3 ? 1.0 : 0.0;  // vehicle 3 would cross 1 s late, after its loss
    summary.AddTruth(Truth(id, kT - 0.5 + late, {19, 0, 2}, id != 3));
    summary.AddTruth(Truth(id, kT + 0.5 + late, {21, 0, 2}, id != 3));
  }
  const nlohmann::json s = summary.ToJson();
  EXPECT_TRUE(Vehicle(s, 3)["arrival_time"].is_null()) << s.dump(2);
  EXPECT_NEAR(Vehicle(s, 1)["arrival_time"].get<double>(), kT, kExact);
  EXPECT_NEAR(s["arrival_spread"].get<double>(), 0.0, kExact);  // vehicles 1 and 2 only
  EXPECT_TRUE(s["verdicts"]["all_arrived"].get<bool>());
}

TEST(RunSummaryTest, CoordinationErrorUsesTicksWithTwoReportersAndALostVehicleUntilItsLoss) {
  const mission::Mission mission = MakeMission({1, 2, 3});
  RunSummary summary(mission);
  summary.AddLost(3, kStart + 0.25);
  // Before mission start: not counted.
  summary.AddGuidance(Guidance(1, -0.5, 0.0));
  summary.AddGuidance(Guidance(2, -0.5, 7.0));
  // 0.0 s: all three; vehicle 3 (lost later) 0.9 s ahead: sqrt(0 + 0.81 + 0.81).
  summary.AddGuidance(Guidance(1, 0.0, 0.0));
  summary.AddGuidance(Guidance(2, 0.0, 0.0));
  summary.AddGuidance(Guidance(3, 0.0, 0.9));
  // 0.1 s: two of three report: |0.1 − 0.6|.
  summary.AddGuidance(Guidance(1, 0.1, 0.1));
  summary.AddGuidance(Guidance(2, 0.1, 0.6));
  // 0.2 s: all three agree.
  for (std::uint16_t id : {1, 2, 3}) summary.AddGuidance(Guidance(id, 0.2, 0.2));
  // 0.3 s: after vehicle 3's loss its row does not count: |0.3 − 0.4|.
  summary.AddGuidance(Guidance(1, 0.3, 0.3));
  summary.AddGuidance(Guidance(2, 0.3, 0.4));
  summary.AddGuidance(Guidance(3, 0.3, 5.0));
  // 0.4 s: one reporter: no figure.
  summary.AddGuidance(Guidance(1, 0.4, 0.4));
  const nlohmann::json s = summary.ToJson();
  EXPECT_EQ(s["coordination_ticks_used"].get<int>(), 4) << s.dump(2);
  EXPECT_NEAR(s["max_coordination_error"].get<double>(), std::sqrt(2 * 0.81), kExact);
  EXPECT_NEAR(s["final_coordination_error"].get<double>(), 0.1, kExact);
}

TEST(RunSummaryTest, ProgressErrorIsTheOffsetOverTheSpeed) {
  const mission::Mission mission = MakeMission({1, 2});
  RunSummary summary(mission);
  summary.SetTrajectory(1, Straight(kFrom, kTo, kT, Uniform(kT)));
  summary.SetTrajectory(2, Straight(kFrom, kTo, kT, Uniform(kT)));
  // Before mission start (hovering apart): not counted.
  summary.AddTruth(Truth(1, -0.5, {20, 0, 2}));
  summary.AddTruth(Truth(2, -0.5, {0, 0, 2}));
  // Vehicle 2 flies 1 m behind vehicle 1 at 2 m/s; vehicle 1 is also off the line sideways
  // (which moves its nearest point not at all): τ_1 − τ_2 = 1 m / 2 m/s = 0.5 s throughout.
  // Both γ equal t (as with coordination off): the γ-based error is 0.
  int ticks = 0;
  for (double m = 0.0; m <= 4.0 + 1e-9; m += 0.5, ++ticks) {
    summary.AddTruth(Truth(1, m, Eigen::Vector3d(2.0 + 2.0 * m, 0.3, 1.8)));
    summary.AddTruth(Truth(2, m, Eigen::Vector3d(1.0 + 2.0 * m, 0, 2)));
    summary.AddGuidance(Guidance(1, m, m));
    summary.AddGuidance(Guidance(2, m, m));
  }
  const nlohmann::json s = summary.ToJson();
  EXPECT_EQ(s["progress_ticks_used"].get<int>(), ticks) << s.dump(2);
  EXPECT_NEAR(s["max_progress_error"].get<double>(), 0.5, kProgressAccuracy);
  EXPECT_NEAR(s["final_progress_error"].get<double>(), 0.5, kProgressAccuracy);
  EXPECT_NEAR(s["max_coordination_error"].get<double>(), 0.0, kExact);
}

// Near rest a position says little about time (a smoothstep start: 1 cm is ~0.1 s at t_d = 0.5):
// such ticks do not count; ticks where every plan is under way (≥ 1 m/s) do.
TEST(RunSummaryTest, ProgressErrorSkipsTicksWhereAPlanIsNearlyAtRest) {
  const mission::Mission mission = MakeMission({1, 2});
  RunSummary summary(mission);
  const planner::Trajectory slow_start = Straight(kFrom, kTo, kT, Smoothstep(kT));
  summary.SetTrajectory(1, slow_start);
  summary.SetTrajectory(2, slow_start);
  ASSERT_LT(slow_start.Evaluate(0.5).v_W.norm(), RunSummary::kProgressMinPlannedSpeed);
  ASSERT_GT(slow_start.Evaluate(5.0).v_W.norm(), RunSummary::kProgressMinPlannedSpeed);
  // At t_d = 0.5 vehicle 1 is 3 cm ahead (a large τ difference); at t_d = 5 both are on time.
  summary.AddTruth(Truth(1, 0.5, slow_start.Evaluate(0.5).p_W + Eigen::Vector3d(0.03, 0, 0)));
  summary.AddTruth(Truth(2, 0.5, slow_start.Evaluate(0.5).p_W));
  summary.AddTruth(Truth(1, 5.0, slow_start.Evaluate(5.0).p_W));
  summary.AddTruth(Truth(2, 5.0, slow_start.Evaluate(5.0).p_W));
  const nlohmann::json s = summary.ToJson();
  EXPECT_EQ(s["progress_ticks_used"].get<int>(), 1) << s.dump(2);
  EXPECT_LT(s["max_progress_error"].get<double>(), kProgressAccuracy);
}

TEST(RunSummaryTest, ProgressInvertsEachSegmentsTimingLaw) {
  const mission::Mission mission = MakeMission({1, 2});
  RunSummary summary(mission);
  // Two segments: 20 m along x uniformly in 10 s, then 10 m along y with the smoothstep
  // timing law in 5 s. On the second, ζ = 0.15625 = 3/16 − 2/64 is τ = 1/4 (t_d = 10 + 1.25),
  // ζ = 1/2 is τ = 1/2 (t_d = 12.5).
  const double T2 = 5.0;
  const planner::Trajectory two({StraightSegment(kFrom, kTo, kT, Uniform(kT)),
                                 StraightSegment(kTo, kTo + Eigen::Vector3d(0, 10, 0), T2, Smoothstep(T2))});
  ASSERT_FALSE(two.Check().has_value());
  summary.SetTrajectory(1, two);
  summary.SetTrajectory(2, two);
  summary.AddTruth(Truth(1, 1.0, {20, 1.5625, 2}));
  summary.AddTruth(Truth(2, 1.0, {15, 0, 2}));   // t_d = 7.5
  summary.AddTruth(Truth(1, 2.0, {20.4, 5, 2}));  // beside ζ = 1/2
  summary.AddTruth(Truth(2, 2.0, {19, 0.5, 2}));  // beside x = 19: t_d = 9.5
  const nlohmann::json s = summary.ToJson();
  EXPECT_EQ(s["progress_ticks_used"].get<int>(), 2) << s.dump(2);
  EXPECT_NEAR(s["max_progress_error"].get<double>(), 11.25 - 7.5, kProgressAccuracy);
  EXPECT_NEAR(s["final_progress_error"].get<double>(), 12.5 - 9.5, kProgressAccuracy);
}

TEST(RunSummaryTest, SpeedAndAccelerationCountOnlyInsideTheFiguresWindow) {
  const mission::Mission mission = MakeMission({1});
  const auto row = [](double mission_time, double speed, double acceleration) {
    TruthRow r = Truth(1, mission_time, {0, 0, 2});
    r.v_W = Eigen::Vector3d(speed, 0, 0);
    r.a_W = Eigen::Vector3d(0, 0, acceleration);
    return r;
  };
  RunSummary summary(mission);
  summary.AddTruth(row(-0.5, 9.0, 20.0));  // before mission start (a take-off transient)
  summary.AddTruth(row(1.0, 3.0, 1.0));
  summary.AddTruth(row(2.0, 2.0, 2.0));
  summary.AddTruth(row(5.5, 8.0, 15.0));   // after run end
  summary.SetRunEnd(kStart + 5.0, true);
  const nlohmann::json s = summary.ToJson();
  EXPECT_NEAR(s["max_speed"].get<double>(), 3.0, kExact) << s.dump(2);
  EXPECT_NEAR(s["max_acceleration"].get<double>(), 2.0, kExact);
  EXPECT_NEAR(s["figures_window"]["from"].get<double>(), kStart, kExact);
  EXPECT_NEAR(s["figures_window"]["to"].get<double>(), kStart + 5.0, kExact);

  // Without a run end the window closes at the last row.
  RunSummary open(mission);
  open.AddTruth(row(-0.5, 9.0, 20.0));
  open.AddTruth(row(1.0, 3.0, 1.0));
  open.AddTruth(row(5.5, 4.0, 0.5));
  const nlohmann::json o = open.ToJson();
  EXPECT_NEAR(o["max_speed"].get<double>(), 4.0, kExact);
  EXPECT_NEAR(o["max_acceleration"].get<double>(), 1.0, kExact);
  EXPECT_NEAR(o["figures_window"]["to"].get<double>(), kStart + 5.5, kExact);
}

// The limits and bounds verdicts are informative: reported, never in mission_ok.
TEST(RunSummaryTest, LimitVerdictsAreInformative) {
  mission::Mission mission = MakeMission({1, 2});
  mission.vehicles[1].limits.v_max = 2.5;  // vehicle 2 flies at 3 m/s: over its own v_max
  mission.vehicles[0].limits.a_max = 0.5;  // vehicle 1 accelerates at 1 m/s²: over its a_max
  const auto row = [](std::uint16_t id, double mission_time, double speed, double acceleration) {
    TruthRow r = Truth(id, mission_time, {0, id * 5.0, 2});
    r.v_W = Eigen::Vector3d(speed, 0, 0);
    r.a_W = Eigen::Vector3d(0, 0, acceleration);
    return r;
  };
  RunSummary summary(mission);
  summary.AddTruth(row(1, 1.0, 3.0, 1.0));
  summary.AddTruth(row(2, 1.0, 3.0, 0.2));
  summary.SetRunEnd(kStart + 5.0, true);
  const nlohmann::json s = summary.ToJson();
  EXPECT_TRUE(Vehicle(s, 1)["speed_within_v_max"].get<bool>()) << s.dump(2);
  EXPECT_FALSE(Vehicle(s, 1)["acceleration_within_a_max"].get<bool>());
  EXPECT_FALSE(Vehicle(s, 2)["speed_within_v_max"].get<bool>());
  EXPECT_TRUE(Vehicle(s, 2)["acceleration_within_a_max"].get<bool>());
  EXPECT_EQ(Vehicle(s, 2)["limits"]["v_max"].get<double>(), 2.5);
  EXPECT_FALSE(s["verdicts"]["speed_within_v_max"].get<bool>());
  EXPECT_FALSE(s["verdicts"]["acceleration_within_a_max"].get<bool>());
  EXPECT_TRUE(s["verdicts"]["path_following_ok"].get<bool>());
  EXPECT_TRUE(s["verdicts"]["coordination_ok"].get<bool>());
  EXPECT_TRUE(s["verdicts"]["arrival_spread_ok"].is_null()) << "nobody arrived";
  EXPECT_EQ(s["bounds"]["arrival_spread"].get<double>(), RunSummary::kArrivalSpreadBound);
  EXPECT_EQ(s["mission_ok_counts"], nlohmann::json({"separation_ok", "all_arrived", "no_vehicle_lost", "completed"}));
}

// The path 1 – 2 – 3 with weights w1 on (1,2), w2 on (2,3): λ_2 = (w1 + w2) − √((w1+w2)² − 3 w1 w2)
// (the non-zero Laplacian eigenvalues have sum 2(w1 + w2) and product 3 w1 w2).
double PathLambda2(double w1, double w2) { return (w1 + w2) - std::sqrt((w1 + w2) * (w1 + w2) - 3.0 * w1 * w2); }

TEST(RunSummaryTest, MeasuredMuOfAlternatingDisconnectedGraphs) {
  const mission::Mission mission = MakeMission({1, 2, 3});
  RunSummary summary(mission);
  // The configured network (all-to-all, no loss) is connected at all times: μ = 1 and the
  // window is ChooseWindow's grid floor, T = 0.1 s (the bound only grows as T shrinks).
  const nlohmann::json configured = summary.NetworkReport();
  ASSERT_NEAR(configured["pe_window_T"].get<double>(), 0.1, kExact) << configured.dump(2);
  ASSERT_NEAR(configured["pe_mu"].get<double>(), 1.0, kExact);
  // What the vehicles used instead, over 1 s of 100 ticks, switching every 0.05 s between
  // A: 1 and 2 use each other (weight (1 + 1)/2 = 1 on 1–2), and
  // B: 2 uses 3 but 3 not 2 (weight (1 + 0)/2 = 0.5 on 2–3).
  // Each graph is disconnected. Every 0.1 s window holds 0.05 s of each, so
  // μ = (1/(N T)) λ_min(0.05 Q (L_A + L_B) Qᵀ) = (0.05 / 0.3) λ_2(path with weights 1, 0.5).
  for (int k = 0; k < 100; ++k) {
    const double m = k * kDt;
    const bool a = (k / 5) % 2 == 0;
    summary.AddGuidance(Guidance(1, m, m, a ? std::vector<std::uint16_t>{2} : std::vector<std::uint16_t>{}));
    summary.AddGuidance(Guidance(2, m, m, a ? std::vector<std::uint16_t>{1} : std::vector<std::uint16_t>{3}));
    summary.AddGuidance(Guidance(3, m, m, {}));
  }
  const nlohmann::json s = summary.ToJson();
  const nlohmann::json& n = s["network"];
  ASSERT_TRUE(n["measured_mu"].is_number()) << n.dump(2);
  EXPECT_NEAR(n["measured_mu"].get<double>(), 0.05 / 0.3 * PathLambda2(1.0, 0.5), kExact);
  // From the tick after every vehicle follows (tick 0: what is sent there is usable at tick 1).
  EXPECT_NEAR(n["measured_interval"].get<double>(), 0.99, kExact);
  EXPECT_EQ(n["measured_graph_pieces"].get<int>(), 20);
  EXPECT_NEAR(n["pe_mu"].get<double>(), 1.0, kExact);
}

// A vehicle that has not set off yet (start_delay) sends nothing: the measured interval starts
// once every vehicle follows its plan, so its wait is not read as a network fault.
TEST(RunSummaryTest, MeasuredMuStartsOnceEveryVehicleFollows) {
  const mission::Mission mission = MakeMission({1, 2});
  RunSummary summary(mission);
  for (int k = 0; k < 100; ++k) {
    const double m = k * kDt;
    const bool set_off = k >= 50;
    summary.AddGuidance(Guidance(1, m, m, set_off ? std::vector<std::uint16_t>{2} : std::vector<std::uint16_t>{}));
    GuidanceRow second = Guidance(2, m, set_off ? m - 0.5 : 0.0, set_off ? std::vector<std::uint16_t>{1} : std::vector<std::uint16_t>{});
    second.following = set_off;
    summary.AddGuidance(second);
  }
  const nlohmann::json n = summary.ToJson()["network"];
  ASSERT_TRUE(n["measured_mu"].is_number()) << n.dump(2);
  EXPECT_NEAR(n["measured_mu"].get<double>(), 1.0, kExact);  // the pair always heard each other since
  EXPECT_NEAR(n["measured_from"].get<double>(), kStart + 0.51, kExact);

  // A loss ends the measured interval: vehicle 2 silent from 0.8 s on, lost at 0.8 s.
  RunSummary lost(mission);
  for (int k = 0; k < 100; ++k) {
    const double m = k * kDt;
    lost.AddGuidance(Guidance(1, m, m, k < 80 ? std::vector<std::uint16_t>{2} : std::vector<std::uint16_t>{}));
    if (k < 80) lost.AddGuidance(Guidance(2, m, m, {1}));
  }
  lost.AddLost(2, kStart + 0.8);
  const nlohmann::json l = lost.ToJson()["network"];
  ASSERT_TRUE(l["measured_mu"].is_number()) << l.dump(2);
  EXPECT_NEAR(l["measured_mu"].get<double>(), 1.0, kExact);  // not 0: the silence after the loss is not counted
  EXPECT_NEAR(l["measured_interval"].get<double>(), 0.79, kExact);
}

TEST(RunSummaryTest, MeasuredMuIsNullWithoutGuidanceAfterMissionStart) {
  const mission::Mission mission = MakeMission({1, 2});
  RunSummary summary(mission);
  summary.AddGuidance(Guidance(1, -0.5, 0.0, {2}));
  summary.AddGuidance(Guidance(2, -0.5, 0.0, {1}));
  const nlohmann::json s = summary.ToJson();
  EXPECT_TRUE(s["network"]["measured_mu"].is_null()) << s["network"].dump(2);
  EXPECT_TRUE(s["network"]["pe_mu"].is_number());

  // With the same rows after the start, the always-connected pair measures μ = 1.
  RunSummary after(mission);
  for (int k = 0; k < 20; ++k) {
    after.AddGuidance(Guidance(1, k * kDt, k * kDt, {2}));
    after.AddGuidance(Guidance(2, k * kDt, k * kDt, {1}));
  }
  EXPECT_NEAR(after.ToJson()["network"]["measured_mu"].get<double>(), 1.0, kExact);
}

ObstacleRow Obstacle(std::uint16_t id, double mission_time, const Eigen::Vector3d& p, double radius) {
  ObstacleRow o;
  o.tick = TickAt(mission_time);
  o.t = kStart + mission_time;
  o.id = id;
  o.p_W = p;
  o.radius = radius;
  return o;
}

mission::ObstacleSpec ObstacleSpecOf(std::uint16_t id, double radius) {
  mission::ObstacleSpec o;
  o.id = id;
  o.radius = radius;
  return o;
}

const nlohmann::json& ObstacleEntry(const nlohmann::json& summary, int id) {
  for (const auto& o : summary["obstacles"]) {
    if (o["id"] == id) return o;
  }
  ADD_FAILURE() << "no obstacle " << id << " in " << summary.dump();
  static const nlohmann::json none;
  return none;
}

// Two vehicles along y = 0 and y = 10, a static obstacle beside the first, one that crosses
// near the second. Clearance = centre distance − radius at the SAME tick only: rows of an
// obstacle at other ticks, placed right on a vehicle's position of another tick, never count.
TEST(RunSummaryTest, ObstacleClearanceIsToTheSurfaceAtTheSameTick) {
  mission::Mission mission = MakeMission({1, 2});
  mission.obstacles = {ObstacleSpecOf(1, 0.5), ObstacleSpecOf(2, 1.0), ObstacleSpecOf(3, 0.2)};
  mission.avoidance.d_safe = 1.0;
  RunSummary summary(mission);
  for (int k = 0; k < 3; ++k) {
    const double t = 4.0 + k, x = 8.0 + 2.0 * k;
    summary.AddTruth(Truth(1, t, {x, 0, 2}));
    summary.AddTruth(Truth(2, t, {x, 10, 2}));
    summary.AddObstacle(Obstacle(1, t, {10, 2, 2}, 0.5));
  }
  summary.AddObstacle(Obstacle(2, 4.0, {12, 0, 2}, 1.0));    // vehicle 1's position at 6 s
  summary.AddObstacle(Obstacle(2, 5.0, {10, 8.2, 2}, 1.0));  // 1.8 m from vehicle 2: 0.8 m clear
  summary.AddObstacle(Obstacle(2, 5.0, {10, 8.2, 2}, 1.0));  // a duplicate row changes nothing
  summary.AddObstacle(Obstacle(2, 6.0, {20, 20, 2}, 1.0));
  summary.AddObstacle(Obstacle(2, 7.0, {12, 10, 2}, 1.0));   // vehicle 2's position at 6 s, no truth at 7 s
  const nlohmann::json s = summary.ToJson();

  ASSERT_TRUE(s["min_obstacle_distance"].is_number()) << s.dump(2);
  EXPECT_NEAR(s["min_obstacle_distance"].get<double>(), 0.8, kExact);
  EXPECT_EQ(s["min_obstacle_distance_at"]["vehicle"], 2);
  EXPECT_EQ(s["min_obstacle_distance_at"]["obstacle"], 2);
  EXPECT_NEAR(s["min_obstacle_distance_at"]["t"].get<double>(), kStart + 5.0, kExact);
  EXPECT_NEAR(s["min_obstacle_distance_at"]["centre_distance"].get<double>(), 1.8, kExact);
  EXPECT_EQ(s["obstacle_distance_measure"], "surface");
  EXPECT_EQ(s["obstacle_ticks_used"], 3);
  EXPECT_FALSE(s["verdicts"]["obstacle_clearance_ok"].get<bool>()) << "0.8 m < d_safe = 1 m";

  // Per vehicle: vehicle 1's nearest is the static obstacle, 2 m centre to centre at 5 s.
  EXPECT_NEAR(Vehicle(s, 1)["min_obstacle_distance"].get<double>(), 1.5, kExact);
  EXPECT_EQ(Vehicle(s, 1)["min_obstacle_distance_at"]["obstacle"], 1);
  EXPECT_NEAR(Vehicle(s, 1)["min_obstacle_distance_at"]["t"].get<double>(), kStart + 5.0, kExact);
  EXPECT_NEAR(Vehicle(s, 2)["min_obstacle_distance"].get<double>(), 0.8, kExact);

  // Per obstacle and vehicle.
  const nlohmann::json& o1 = ObstacleEntry(s, 1);
  EXPECT_NEAR(o1["min_clearance"].get<double>(), 1.5, kExact);
  EXPECT_EQ(o1["vehicle"], 1);
  EXPECT_EQ(o1["radius"], 0.5);
  ASSERT_EQ(o1["by_vehicle"].size(), 2u);
  EXPECT_EQ(o1["by_vehicle"][1]["vehicle"], 2);
  EXPECT_NEAR(o1["by_vehicle"][1]["min_clearance"].get<double>(), 7.5, kExact);  // 8 m at 5 s
  const nlohmann::json& o2 = ObstacleEntry(s, 2);
  ASSERT_EQ(o2["by_vehicle"].size(), 2u);
  EXPECT_NEAR(o2["by_vehicle"][0]["min_clearance"].get<double>(), 3.0, kExact);  // 4 m at 4 s
  EXPECT_NEAR(o2["by_vehicle"][1]["min_clearance"].get<double>(), 0.8, kExact);
  // Obstacle 3 never appeared: listed without figures.
  EXPECT_TRUE(ObstacleEntry(s, 3)["min_clearance"].is_null());
  EXPECT_TRUE(ObstacleEntry(s, 3)["by_vehicle"].empty());
}

// One vehicle that arrives, and an obstacle it flies through (inside it: negative clearance).
// The verdict fails the mission with avoidance on; a control run (avoidance off) reports it
// without failing.
TEST(RunSummaryTest, ObstacleClearanceVerdictCountsOnlyWithAvoidanceOn) {
  const auto run = [](bool avoidance, bool with_obstacle) {
    mission::Mission mission = MakeMission({1});
    if (with_obstacle) mission.obstacles = {ObstacleSpecOf(4, 0.5)};
    mission.avoidance.enabled = avoidance;
    mission.avoidance.d_safe = 1.0;
    RunSummary summary(mission);
    summary.SetTrajectory(1, Straight(kFrom, kTo, kT, Uniform(kT)));
    for (int k = 0; k <= 101; ++k) {
      const double t = 0.1 * k;
      summary.AddTruth(Truth(1, t, kFrom + (kTo - kFrom) * std::min(1.0, t / kT)));
      if (with_obstacle) summary.AddObstacle(Obstacle(4, t, {10, 0.2, 2}, 0.5));
    }
    summary.SetRunEnd(kStart + 10.1, true);
    return summary.ToJson();
  };
  const nlohmann::json on = run(true, true), off = run(false, true), none = run(true, false);
  EXPECT_NEAR(on["min_obstacle_distance"].get<double>(), 0.2 - 0.5, kExact) << "through it at 5 s";
  EXPECT_NEAR(on["min_obstacle_distance_at"]["t"].get<double>(), kStart + 5.0, kExact);
  EXPECT_FALSE(on["verdicts"]["obstacle_clearance_ok"].get<bool>());
  EXPECT_TRUE(on["verdicts"]["all_arrived"].get<bool>()) << on.dump(2);
  EXPECT_FALSE(on["verdicts"]["mission_ok"].get<bool>());
  EXPECT_FALSE(off["verdicts"]["obstacle_clearance_ok"].get<bool>());
  EXPECT_TRUE(off["verdicts"]["mission_ok"].get<bool>()) << "a control run reports, does not fail";
  EXPECT_FALSE(off["avoidance_enabled"].get<bool>());
  // No obstacles: no figures, no verdict, the mission as before.
  EXPECT_TRUE(none["min_obstacle_distance"].is_null());
  EXPECT_TRUE(none["min_obstacle_distance_at"].is_null());
  EXPECT_TRUE(none["verdicts"]["obstacle_clearance_ok"].is_null());
  EXPECT_TRUE(none["obstacles"].empty());
  EXPECT_TRUE(Vehicle(none, 1)["min_obstacle_distance"].is_null());
  EXPECT_TRUE(none["verdicts"]["mission_ok"].get<bool>());
}

// The road search. The road runs along +x from the origin; lanes 4 m apart, footprints 6 m
// wide: side by side, adjacent footprints overlap by 6 − 4 = 2 m. Every vehicle's plan: a 5 s
// transition from x = −20 to the lane's start, then a 10 s sweep to x = 40, at 4 m/s; so the
// sweep is mission time [5, 15], simulation time [6, 16].
constexpr double kLaneSpacing = 4.0, kFootprint = 6.0;
constexpr double kTransition = 5.0, kSweep = 10.0;
constexpr double kRoadSpeed = 4.0;

mission::Mission MakeRoadMission() {
  mission::Mission m = MakeMission({1, 2, 3});
  mission::RoadSpec road;
  road.centreline = {Eigen::Vector2d(0, 0), Eigen::Vector2d(60, 0)};
  road.altitude = 2.0;
  road.speed = kRoadSpeed;
  road.lateral_spacing = kLaneSpacing;
  road.footprint_width = kFootprint;
  m.road = road;
  return m;
}

/// Lane offset to the left (+y) of vehicle k (file order) of 3: −4, 0, 4.
double Lane(int k) { return (k - 1) * kLaneSpacing; }

planner::Trajectory RoadPlan(int k, std::vector<planner::Detour> detours = {}) {
  const Eigen::Vector3d a(-20, Lane(k), 2), b(0, Lane(k), 2), c(40, Lane(k), 2);
  return planner::Trajectory({StraightSegment(a, b, kTransition, Uniform(kTransition)),
                              StraightSegment(b, c, kSweep, Uniform(kSweep))},
                             std::move(detours));
}

planner::Detour DetourAt(double start, double duration) { return {start, duration, Eigen::Matrix3Xd::Zero(3, 6)}; }

/// Where vehicle k truly is at mission time m: along x at 4 m/s (on its lane's start at 5 s,
/// at its end at 15 s) `lag` behind; on its lane during the sweep, 2.5 times as far out
/// before and after it (the lanes' footprints 6 − 10 = −4 m apart: a failure if counted).
Eigen::Vector3d RoadPosition(int k, double m, double lag = 0.0) {
  const bool sweeping = m >= kTransition - 1e-9 && m <= kTransition + kSweep + 1e-9;
  return {kRoadSpeed * (m - kTransition) - lag, Lane(k) * (sweeping ? 1.0 : 2.5), 2.0};
}

constexpr double kRowStep = 0.1;  // [s] between the rows below
constexpr int kRows = 171;        // mission time 0 … 17 s
constexpr int kSweepRows = 101;   // mission time 5.0 … 15.0 s, both ends in

/// The fleet flown as RoadPosition says (vehicle `lagging`, if any, 5 m behind), every plan
/// and arrival recorded, the run completed at 17 s.
RunSummary FlyRoad(const mission::Mission& mission, int lagging = -1,
                   const std::vector<planner::Detour>& detours_of_3 = {}) {
  RunSummary summary(mission);
  for (int k = 0; k < 3; ++k) summary.SetTrajectory(static_cast<std::uint16_t>(k + 1), RoadPlan(k, k == 2 ? detours_of_3 : std::vector<planner::Detour>{}));
  for (int row = 0; row < kRows; ++row) {
    const double m = row * kRowStep;
    for (int k = 0; k < 3; ++k) {
      summary.AddTruth(Truth(static_cast<std::uint16_t>(k + 1), m, RoadPosition(k, m, k == lagging ? 5.0 : 0.0)));
    }
  }
  summary.SetRunEnd(kStart + 17.0, true);
  return summary;
}

const nlohmann::json& OverlapPair(const nlohmann::json& summary, int a, int b) {
  for (const auto& p : summary["footprint_overlap"]["pairs"]) {
    if (p["pair"] == nlohmann::json({a, b})) return p;
  }
  ADD_FAILURE() << "no pair " << a << "-" << b << " in " << summary["footprint_overlap"].dump(2);
  static const nlohmann::json none;
  return none;
}

TEST(RunSummaryTest, FootprintOverlapOfAFleetSideBySide) {
  const mission::Mission mission = MakeRoadMission();
  const nlohmann::json s = FlyRoad(mission).ToJson();
  const nlohmann::json& f = s["footprint_overlap"];
  ASSERT_TRUE(f.is_object()) << s.dump(2);
  EXPECT_NEAR(f["sweep_window"]["from"].get<double>(), kStart + kTransition, kExact);
  EXPECT_NEAR(f["sweep_window"]["to"].get<double>(), kStart + kTransition + kSweep, kExact);
  // Only the sweep counts: the transition and the time after the plan's end (lanes 10 m
  // apart, −4 m of overlap) do not.
  ASSERT_EQ(f["pairs"].size(), 2u);
  for (const auto& [a, b] : {std::pair{1, 2}, std::pair{2, 3}}) {
    const nlohmann::json& p = OverlapPair(s, a, b);
    EXPECT_EQ(p["ticks_used"].get<int>(), kSweepRows) << p.dump(2);
    EXPECT_NEAR(p["min"].get<double>(), kFootprint - kLaneSpacing, kExact);
    EXPECT_NEAR(p["mean"].get<double>(), kFootprint - kLaneSpacing, kExact);
    EXPECT_NEAR(p["fraction_positive"].get<double>(), 1.0, kExact);
    EXPECT_NEAR(p["excused_s"].get<double>(), 0.0, kExact);
    EXPECT_TRUE(p["excused_windows"].empty());
  }
  EXPECT_NEAR(f["min"].get<double>(), 2.0, kExact);
  EXPECT_EQ(f["ticks_used"].get<int>(), 2 * kSweepRows);
  EXPECT_NEAR(s["sweep_station_spread"]["max"].get<double>(), 0.0, kExact);
  EXPECT_EQ(s["sweep_station_spread"]["ticks_used"].get<int>(), kSweepRows);
  EXPECT_TRUE(s["verdicts"]["footprint_overlap_ok"].get<bool>());
  EXPECT_TRUE(s["verdicts"]["all_arrived"].get<bool>());
  EXPECT_TRUE(s["verdicts"]["mission_ok"].get<bool>());

  // Without a road: no figures, no verdict, the mission as before.
  const nlohmann::json plain = FlyRoad(MakeMission({1, 2, 3})).ToJson();
  EXPECT_TRUE(plain["footprint_overlap"].is_null());
  EXPECT_TRUE(plain["sweep_station_spread"].is_null());
  EXPECT_TRUE(plain["verdicts"]["footprint_overlap_ok"].is_null());
  EXPECT_TRUE(plain["verdicts"]["mission_ok"].get<bool>());
}

// The middle vehicle 5 m behind its neighbours: its footprint centres are √(4² + 5²) apart,
// more than the 6 m footprint: a gap in the coverage, and the mission fails on it alone.
TEST(RunSummaryTest, FootprintOverlapOfALaggingVehicleIsNegative) {
  const mission::Mission mission = MakeRoadMission();
  const nlohmann::json s = FlyRoad(mission, /*lagging=*/1).ToJson();
  const double gap = kFootprint - std::hypot(kLaneSpacing, 5.0);  // −0.403 m
  ASSERT_LT(gap, 0.0);
  for (const auto& [a, b] : {std::pair{1, 2}, std::pair{2, 3}}) {
    const nlohmann::json& p = OverlapPair(s, a, b);
    EXPECT_NEAR(p["min"].get<double>(), gap, kExact) << p.dump(2);
    EXPECT_NEAR(p["fraction_positive"].get<double>(), 0.0, kExact);
    EXPECT_NEAR(p["t"].get<double>(), kStart + kTransition, kExact);  // the first sweep row
  }
  EXPECT_NEAR(s["footprint_overlap"]["min"].get<double>(), gap, kExact);
  EXPECT_EQ(s["footprint_overlap"]["min_at"]["pair"], nlohmann::json({1, 2}));
  EXPECT_NEAR(s["sweep_station_spread"]["max"].get<double>(), 5.0, kExact);
  EXPECT_FALSE(s["verdicts"]["footprint_overlap_ok"].get<bool>());
  EXPECT_TRUE(s["verdicts"]["all_arrived"].get<bool>()) << "the lagging vehicle arrives, 1.25 s late";
  EXPECT_TRUE(s["verdicts"]["separation_ok"].get<bool>());
  EXPECT_FALSE(s["verdicts"]["mission_ok"].get<bool>());
}

// Vehicle 3 leaves its lane 8 m to the left for a point of interest over plan time [8, 10]
// (a detour of the planner's plan): pair 2–3 does not count there, pair 1–2 does throughout.
// A later replan (an avoidance detour of its own) adds no excused window.
TEST(RunSummaryTest, FootprintOverlapExcusesAPointOfInterestDetour) {
  const mission::Mission mission = MakeRoadMission();
  RunSummary summary(mission);
  const planner::Detour inspect = DetourAt(8.0, 2.0);
  for (int k = 0; k < 3; ++k) {
    summary.SetTrajectory(static_cast<std::uint16_t>(k + 1), RoadPlan(k, k == 2 ? std::vector{inspect} : std::vector<planner::Detour>{}));
  }
  summary.SetTrajectory(3, RoadPlan(2, {inspect, DetourAt(12.0, 1.0)}), RunSummary::PlanOrigin::kReplan);
  int excused_rows = 0;
  for (int row = 0; row < kRows; ++row) {
    const double m = row * kRowStep;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d p = RoadPosition(k, m);
      if (k == 2 && m >= 8.0 - 1e-9 && m <= 10.0 + 1e-9) {
        p.y() += 8.0;
        p.x() -= 3.0;  // and behind: out of the station spread too
        ++excused_rows;
      }
      summary.AddTruth(Truth(static_cast<std::uint16_t>(k + 1), m, p));
    }
  }
  ASSERT_EQ(excused_rows, 21);
  const nlohmann::json s = summary.ToJson();
  const nlohmann::json& p23 = OverlapPair(s, 2, 3);
  EXPECT_EQ(p23["ticks_used"].get<int>(), kSweepRows - excused_rows) << p23.dump(2);
  EXPECT_NEAR(p23["min"].get<double>(), kFootprint - kLaneSpacing, kExact);
  EXPECT_NEAR(p23["fraction_positive"].get<double>(), 1.0, kExact);
  EXPECT_NEAR(p23["excused_s"].get<double>(), 2.0, kExact);
  ASSERT_EQ(p23["excused_windows"].size(), 1u);
  EXPECT_EQ(p23["excused_windows"][0]["vehicle"], 3);
  EXPECT_NEAR(p23["excused_windows"][0]["from"].get<double>(), 8.0, kExact);  // planning time
  EXPECT_NEAR(p23["excused_windows"][0]["to"].get<double>(), 10.0, kExact);
  EXPECT_NEAR(p23["excused_windows"][0]["flown"]["from"].get<double>(), kStart + 8.0, kExact);  // simulation time
  EXPECT_NEAR(p23["excused_windows"][0]["flown"]["to"].get<double>(), kStart + 10.0, kExact);
  const nlohmann::json& p12 = OverlapPair(s, 1, 2);
  EXPECT_EQ(p12["ticks_used"].get<int>(), kSweepRows);
  EXPECT_NEAR(p12["excused_s"].get<double>(), 0.0, kExact);
  EXPECT_NEAR(s["sweep_station_spread"]["max"].get<double>(), 0.0, kExact);
  EXPECT_TRUE(s["verdicts"]["footprint_overlap_ok"].get<bool>());

  // The same rows without the planner's detour: the excursion counts, and fails.
  RunSummary unexcused(mission);
  for (int k = 0; k < 3; ++k) unexcused.SetTrajectory(static_cast<std::uint16_t>(k + 1), RoadPlan(k));
  unexcused.SetTrajectory(3, RoadPlan(2, {inspect}), RunSummary::PlanOrigin::kReplan);
  for (int row = 0; row < kRows; ++row) {
    const double m = row * kRowStep;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d p = RoadPosition(k, m);
      if (k == 2 && m >= 8.0 - 1e-9 && m <= 10.0 + 1e-9) p += Eigen::Vector3d(-3.0, 8.0, 0.0);
      unexcused.AddTruth(Truth(static_cast<std::uint16_t>(k + 1), m, p));
    }
  }
  const nlohmann::json u = unexcused.ToJson();
  EXPECT_NEAR(OverlapPair(u, 2, 3)["min"].get<double>(), kFootprint - std::hypot(3.0, 12.0), kExact) << u.dump(2);
  EXPECT_FALSE(u["verdicts"]["footprint_overlap_ok"].get<bool>());
}

// A speed adjustment (Eq. 30): the fleet flies its plan 1.25 times faster (γ = 1.25 t), so the
// sweep is mission time [4, 12] and vehicle 3's detour of planning time [8, 10] is flown over
// [6.4, 8]: the windows follow each vehicle's γ, not the mission time.
TEST(RunSummaryTest, FootprintOverlapFollowsTheVirtualTime) {
  const mission::Mission mission = MakeRoadMission();
  RunSummary summary(mission);
  const planner::Detour inspect = DetourAt(8.0, 2.0);
  for (int k = 0; k < 3; ++k) {
    summary.SetTrajectory(static_cast<std::uint16_t>(k + 1), RoadPlan(k, k == 2 ? std::vector{inspect} : std::vector<planner::Detour>{}));
  }
  constexpr double kPace = 1.25;
  int swept_rows = 0, excused_rows = 0;
  for (int row = 0; row < kRows; ++row) {
    const double m = row * kRowStep, gamma = kPace * m;
    const bool sweeping = gamma >= kTransition - 1e-9 && gamma <= kTransition + kSweep + 1e-9;
    const bool inspecting = gamma >= 8.0 - 1e-9 && gamma <= 10.0 + 1e-9;
    swept_rows += sweeping;
    excused_rows += inspecting;
    for (int k = 0; k < 3; ++k) {
      const auto id = static_cast<std::uint16_t>(k + 1);
      Eigen::Vector3d p = RoadPosition(k, gamma);  // where its plan is at γ
      if (k == 2 && inspecting) p += Eigen::Vector3d(-3.0, 8.0, 0.0);
      summary.AddTruth(Truth(id, m, p));
      summary.AddGuidance(Guidance(id, m, gamma));
    }
  }
  ASSERT_EQ(swept_rows, 81);   // mission time 4.0 … 12.0 s
  ASSERT_EQ(excused_rows, 17);  // mission time 6.4 … 8.0 s
  const nlohmann::json s = summary.ToJson();
  const nlohmann::json& f = s["footprint_overlap"];
  EXPECT_NEAR(f["sweep_window"]["from"].get<double>(), kStart + 4.0, kExact) << f.dump(2);
  EXPECT_NEAR(f["sweep_window"]["to"].get<double>(), kStart + 12.0, kExact);
  EXPECT_NEAR(f["sweep_plan_time"]["from"].get<double>(), kTransition, kExact);
  EXPECT_EQ(OverlapPair(s, 1, 2)["ticks_used"].get<int>(), swept_rows);
  EXPECT_EQ(OverlapPair(s, 2, 3)["ticks_used"].get<int>(), swept_rows - excused_rows);
  EXPECT_NEAR(OverlapPair(s, 2, 3)["excused_windows"][0]["flown"]["from"].get<double>(), kStart + 6.4, kExact);
  EXPECT_NEAR(OverlapPair(s, 2, 3)["excused_windows"][0]["flown"]["to"].get<double>(), kStart + 8.0, kExact);
  EXPECT_NEAR(f["min"].get<double>(), kFootprint - kLaneSpacing, kExact);
  EXPECT_TRUE(s["verdicts"]["footprint_overlap_ok"].get<bool>());
}

// Vehicle 1 lost at mission time 10 s drifts off (alive = false): pair 1–2 counts until then.
TEST(RunSummaryTest, FootprintOverlapCountsALostVehicleUntilItsLoss) {
  const mission::Mission mission = MakeRoadMission();
  RunSummary summary(mission);
  for (int k = 0; k < 3; ++k) summary.SetTrajectory(static_cast<std::uint16_t>(k + 1), RoadPlan(k));
  summary.AddLost(1, kStart + 10.0);
  for (int row = 0; row < kRows; ++row) {
    const double m = row * kRowStep;
    for (int k = 0; k < 3; ++k) {
      const bool lost = k == 0 && m >= 10.0 - 1e-9;
      Eigen::Vector3d p = RoadPosition(k, m);
      if (lost) p.y() -= 20.0;
      summary.AddTruth(Truth(static_cast<std::uint16_t>(k + 1), m, p, !lost));
    }
  }
  const nlohmann::json s = summary.ToJson();
  EXPECT_EQ(OverlapPair(s, 1, 2)["ticks_used"].get<int>(), 50) << "mission time 5.0 … 9.9 s";
  EXPECT_NEAR(OverlapPair(s, 1, 2)["min"].get<double>(), 2.0, kExact);
  EXPECT_EQ(OverlapPair(s, 2, 3)["ticks_used"].get<int>(), kSweepRows);
  EXPECT_TRUE(s["verdicts"]["footprint_overlap_ok"].get<bool>());
  EXPECT_FALSE(s["verdicts"]["mission_ok"].get<bool>()) << "a vehicle was lost";
}

// A road mission whose plan has no sweep (only the transition) shows no coverage: not ok.
TEST(RunSummaryTest, FootprintOverlapWithoutASweepIsNotOk) {
  const mission::Mission mission = MakeRoadMission();
  RunSummary summary(mission);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d a(-20, Lane(k), 2), b(0, Lane(k), 2);
    summary.SetTrajectory(static_cast<std::uint16_t>(k + 1), Straight(a, b, kTransition, Uniform(kTransition)));
    for (int row = 0; row < 60; ++row) summary.AddTruth(Truth(static_cast<std::uint16_t>(k + 1), row * kRowStep, a));
  }
  const nlohmann::json s = summary.ToJson();
  EXPECT_EQ(s["footprint_overlap"]["ticks_used"].get<int>(), 0) << s["footprint_overlap"].dump(2);
  EXPECT_TRUE(s["footprint_overlap"]["min"].is_null());
  EXPECT_FALSE(s["verdicts"]["footprint_overlap_ok"].get<bool>());
}

// The station along a bent centreline: the nearest leg, the first extended backwards and the
// last forwards.
TEST(RunSummaryTest, RoadStationProjectsOntoTheNearestLeg) {
  mission::RoadSpec road;
  road.centreline = {Eigen::Vector2d(0, 0), Eigen::Vector2d(10, 0), Eigen::Vector2d(10, 10)};
  EXPECT_NEAR(RoadStation(road, {5, -1}), 5.0, kExact);
  EXPECT_NEAR(RoadStation(road, {-2, 1}), -2.0, kExact);
  EXPECT_NEAR(RoadStation(road, {12, 4}), 14.0, kExact);   // 2 m from leg 2, √20 m from the corner
  EXPECT_NEAR(RoadStation(road, {10, 15}), 25.0, kExact);  // past the end
  EXPECT_NEAR(RoadStation(road, {8, 1}), 8.0, kExact);     // 1 m from leg 1, 2 m from leg 2
}

// Streaming: the figures of a run taken tick by tick, a short lag behind the newest row, are
// those of every tick taken at the end (flush lag ∞), on a run with a road, an obstacle, a
// switching graph, a replan that applies from a later tick and a loss; the buffer holds the lag
// only.
TEST(RunSummaryTest, StreamingGivesTheFiguresOfTakingEveryTickAtTheEnd) {
  mission::Mission mission = MakeRoadMission();
  mission.obstacles = {ObstacleSpecOf(4, 0.5)};
  mission.avoidance.enabled = true;
  constexpr double kShortLag = 0.25;
  RunSummary at_end(mission, std::numeric_limits<double>::infinity());
  RunSummary streamed(mission);
  RunSummary short_lag(mission, kShortLag);
  RunSummary* const all[] = {&at_end, &streamed, &short_lag};
  const planner::Detour inspect = DetourAt(8.0, 1.0);
  for (RunSummary* s : all) {
    for (int k = 0; k < 3; ++k) {
      s->SetTrajectory(static_cast<std::uint16_t>(k + 1), RoadPlan(k, k == 2 ? std::vector{inspect} : std::vector<planner::Detour>{}));
    }
  }
  std::size_t most_buffered = 0;
  const int ticks = static_cast<int>(std::lround(17.5 / kDt));
  for (int k = 0; k <= ticks; ++k) {
    const double m = -0.5 + k * kDt;
    const bool switch_a = (k / 37) % 2 == 0;
    for (RunSummary* s : all) {
      if (std::abs(m - 12.0) < 1e-9) {  // vehicle 3's replan, applying 0.5 s later
        s->SetTrajectory(3, RoadPlan(2, {inspect, DetourAt(13.0, 1.0)}), RunSummary::PlanOrigin::kReplan, TickAt(12.5));
      }
      if (std::abs(m - 14.0) < 1e-9) s->AddLost(1, kStart + m);
      for (int v = 0; v < 3; ++v) {
        const auto id = static_cast<std::uint16_t>(v + 1);
        const double wobble = 0.05 * std::sin(1.3 * m + v);
        TruthRow r = Truth(id, m, RoadPosition(v, m, 0.4 * v) + Eigen::Vector3d(0, wobble, wobble));
        r.v_W = Eigen::Vector3d(kRoadSpeed, wobble, 0);
        r.a_W = Eigen::Vector3d(0, 1.3 * wobble, 0);
        r.alive = !(id == 1 && m >= 14.0);
        s->AddTruth(r);
        std::vector<std::uint16_t> used;
        if (switch_a || v != 2) used = {static_cast<std::uint16_t>(v == 0 ? 2 : 1)};
        GuidanceRow g = Guidance(id, m, m - 0.1 * v * std::exp(-std::max(0.0, m)), used);
        g.following = m >= 0.2 * v;
        g.p_c_W = RoadPosition(v, m, 0.4 * v);
        s->AddGuidance(g);
      }
      s->AddObstacle(Obstacle(4, m, {10 + 0.5 * m, 1.0, 2}, 0.5));
    }
    most_buffered = std::max(most_buffered, short_lag.buffered_ticks());
  }
  for (RunSummary* s : all) s->SetRunEnd(kStart + 17.0, true);
  EXPECT_LE(most_buffered, static_cast<std::size_t>(kShortLag / kDt) + 2);
  EXPECT_EQ(at_end.buffered_ticks(), static_cast<std::size_t>(ticks + 1));
  const nlohmann::json expected = at_end.ToJson();
  ASSERT_GT(expected["coordination_ticks_used"].get<int>(), 1000) << expected.dump(2);
  ASSERT_TRUE(expected["network"]["measured_mu"].is_number()) << expected["network"].dump(2);
  ASSERT_TRUE(expected["min_obstacle_distance"].is_number());
  ASSERT_GT(expected["footprint_overlap"]["ticks_used"].get<int>(), 0);
  ASSERT_EQ(expected["vehicles_lost"].size(), 1u);
  EXPECT_EQ(streamed.ToJson(), expected) << streamed.ToJson().dump(2);
  EXPECT_EQ(short_lag.ToJson(), expected) << short_lag.ToJson().dump(2);
  EXPECT_EQ(short_lag.ToJson(), expected) << "ToJson again";
  EXPECT_EQ(short_lag.late_rows(), 0u);
}

// A row of a tick whose figures are already taken is counted and dropped, not folded in.
TEST(RunSummaryTest, ALateRowIsCountedAndDropped) {
  mission::Mission mission = MakeMission({1, 2});
  mission.E = 1.0;
  RunSummary summary(mission, 0.5);
  for (int k = 0; k <= 200; ++k) {
    const double m = k * kDt;
    summary.AddTruth(Truth(1, m, {0, 0, 2}));
    summary.AddTruth(Truth(2, m, {3, 0, 2}));
  }
  summary.AddTruth(Truth(2, 0.5, {0.1, 0, 2}));  // 1.5 s behind the newest: too late
  const nlohmann::json s = summary.ToJson();
  EXPECT_EQ(summary.late_rows(), 1u);
  EXPECT_EQ(s["late_rows"].get<int>(), 1);
  EXPECT_NEAR(s["min_inter_vehicle_distance"].get<double>(), 3.0, kExact) << s.dump(2);
  EXPECT_THROW(RunSummary(mission, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace fleet::sim
