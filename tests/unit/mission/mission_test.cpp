#include "config/loader/mission.hpp"

#include <unistd.h>

#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace fleet::mission {
namespace {

// Every section and field the loader accepts, none at its default value.
constexpr const char* kFullMission = R"(
mission:
  name: road_search
  deconfliction: spatial
  separation: {planning: 2.5, required: 1.25}
  cost: time
  plan: plans/road.json
vehicles:
  - id: 1
    start: {position: [0, 2.5, 1], speed: 0.5, course: 45, flight_path: -10}
    goal:  {position: [45, 60, 10], speed: 4, course: 0, flight_path: 5}
    limits: {v_d_max: 6, a_d_max: 4, v_max: 9, a_max: 11}
    initial_position: [0.5, 2.0, 0]
    route: [[45, 60, 10], [80, 60, 10], [120, 75, 10]]
  - id: 7
    start: {position: [0, -2.5, 1]}
    goal:
      position: [45, 55, 10]
      speed: 3
      course: ~
network:
  topology: {edges: [[1, 7]]}
  schedule:
    - {at: 0.0, topology: line}
    - {at: 4.0, topology: ring}
    - {at: 4.0, topology: {edges: [[7, 1]]}}
    - {at: 6.5, topology: all_to_all}
  switch_period: 10
  loss: 0.25
  delay_ticks: 3
  seed: 18446744073709551615
  neighbor_timeout: 0.75
  send_period: 0.06
obstacles:
  - {id: 1, radius: 0.5, position: [30, 40, 6], velocity: [0, -1.5, 0], appear_at: 8.0}
  - {id: 2, radius: 1.0, position: [100, 66, 10]}
avoidance: {detection_range: 20.0, d_safe: 1.5, t_sep: 3.0}
simulation:
  mode: realtime
  dt_ctrl: 0.02
  dt_phys: 0.002
  duration: 40
  end_margin: 4
  start_time: 2.5
  seed: 42
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
  delay: 0.03
  vehicle_timeout: 5
  startup_timeout: 60
  record_period: 0.1
  max_real_time_factor: 4
airframe:
  mass: 2.0
  inertia: [0.03, 0.031, 0.06]
  arm_length: 0.25
  thrust_coefficient: 9.0e-6
  drag_torque_coefficient: 1.4e-7
  motor_time_constant: 0.03
  rotor_speed_min: 0
  rotor_speed_max: 1200
  linear_drag: [0.2, 0.21, 0.0]
autopilot:
  rate_kp: [21, 22, 11]
  rate_ki: [5.5, 5.6, 2.5]
  rate_kd: [0.25, 0.26, 0.0]
  integral_limit: [2.5, 2.6, 1.5]
path_following: {kp: 4.5, kv: 3.6, k_R: 8.5, yaw_deg: 30, max_tilt_deg: 40, max_rate: 5}
coordination: {a: 1.5, b: 2.5, epsilon: 0.6, alpha_gain: 0.0, enabled: false}
)";

// The smallest valid mission: only the required fields.
constexpr const char* kTwoVehicles = R"(
vehicles:
  - id: 1
    start: {position: [0, 0, 1]}
    goal: {position: [10, 0, 1]}
  - id: 2
    start: {position: [0, 5, 1]}
    goal: {position: [10, 5, 1]}
)";

Mission Parse(const std::string& text) { return ParseMission(text, "m.yaml"); }

// The message of the MissionError `text` raises, or "" (a failed expectation) when it parses.
std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const MissionError& e) {
    return e.what();
  }
  ADD_FAILURE() << "parsed without error:\n" << text;
  return "";
}

TEST(MissionTest, FullMissionParsesEveryField) {
  const Mission m = ParseMission(kFullMission, "/missions/m.yaml");
  EXPECT_EQ(m.file, std::filesystem::path("/missions/m.yaml"));
  EXPECT_EQ(m.name, "road_search");
  EXPECT_EQ(m.deconfliction, Deconfliction::kSpatial);
  EXPECT_EQ(m.E_d, 2.5);
  EXPECT_EQ(m.E, 1.25);
  EXPECT_EQ(m.cost, Cost::kTime);
  ASSERT_TRUE(m.plan.has_value());
  EXPECT_EQ(*m.plan, std::filesystem::path("/missions/plans/road.json"));

  ASSERT_EQ(m.vehicles.size(), 2u);
  const VehicleSpec& v1 = m.vehicles[0];
  EXPECT_EQ(v1.id, 1);
  EXPECT_EQ(v1.start.position, Eigen::Vector3d(0, 2.5, 1));
  EXPECT_EQ(v1.start.speed, 0.5);
  ASSERT_TRUE(v1.start.course_deg.has_value());
  EXPECT_EQ(*v1.start.course_deg, 45.0);
  EXPECT_EQ(v1.start.flight_path_deg, -10.0);
  EXPECT_EQ(v1.goal.position, Eigen::Vector3d(45, 60, 10));
  EXPECT_EQ(v1.goal.speed, 4.0);
  ASSERT_TRUE(v1.goal.course_deg.has_value());
  EXPECT_EQ(*v1.goal.course_deg, 0.0);
  EXPECT_EQ(v1.goal.flight_path_deg, 5.0);
  EXPECT_EQ(v1.limits.v_d_max, 6.0);
  EXPECT_EQ(v1.limits.a_d_max, 4.0);
  EXPECT_EQ(v1.limits.v_max, 9.0);
  EXPECT_EQ(v1.limits.a_max, 11.0);
  EXPECT_EQ(v1.initial_position, Eigen::Vector3d(0.5, 2.0, 0));
  ASSERT_EQ(v1.route.size(), 3u);
  EXPECT_EQ(v1.route[2], Eigen::Vector3d(120, 75, 10));

  const VehicleSpec& v7 = m.vehicles[1];
  EXPECT_EQ(v7.id, 7);
  EXPECT_EQ(v7.goal.speed, 3.0);
  EXPECT_FALSE(v7.start.course_deg.has_value());
  EXPECT_FALSE(v7.goal.course_deg.has_value()) << "an explicit null course is free";
  EXPECT_EQ(v7.initial_position, v7.start.position);
  EXPECT_TRUE(v7.route.empty());

  EXPECT_EQ(m.network.topology.kind, Topology::Kind::kEdges);
  ASSERT_EQ(m.network.topology.edges.size(), 1u);
  EXPECT_EQ(m.network.topology.edges[0], std::make_pair(std::uint16_t{1}, std::uint16_t{7}));
  ASSERT_EQ(m.network.schedule.size(), 4u);
  EXPECT_EQ(m.network.schedule[0].at, 0.0);
  EXPECT_EQ(m.network.schedule[0].topology.kind, Topology::Kind::kLine);
  EXPECT_EQ(m.network.schedule[1].at, 4.0);
  EXPECT_EQ(m.network.schedule[1].topology.kind, Topology::Kind::kRing);
  EXPECT_EQ(m.network.schedule[2].topology.kind, Topology::Kind::kEdges);
  EXPECT_EQ(m.network.schedule[2].topology.edges.at(0), std::make_pair(std::uint16_t{7}, std::uint16_t{1}));
  EXPECT_EQ(m.network.schedule[3].at, 6.5);
  EXPECT_EQ(m.network.schedule[3].topology.kind, Topology::Kind::kAllToAll);
  EXPECT_EQ(m.network.switch_period, 10.0);
  EXPECT_EQ(m.network.loss, 0.25);
  EXPECT_EQ(m.network.delay_ticks, 3);
  EXPECT_EQ(m.network.seed, 18446744073709551615ull) << "a 64-bit seed must not pass through a double";
  EXPECT_EQ(m.network.neighbor_timeout, 0.75);
  EXPECT_EQ(m.network.send_period, 0.06);

  ASSERT_EQ(m.obstacles.size(), 2u);
  EXPECT_EQ(m.obstacles[0].id, 1);
  EXPECT_EQ(m.obstacles[0].radius, 0.5);
  EXPECT_EQ(m.obstacles[0].position, Eigen::Vector3d(30, 40, 6));
  EXPECT_EQ(m.obstacles[0].velocity, Eigen::Vector3d(0, -1.5, 0));
  EXPECT_EQ(m.obstacles[0].appear_at, 8.0);
  EXPECT_EQ(m.obstacles[1].id, 2);
  EXPECT_EQ(m.obstacles[1].velocity, Eigen::Vector3d::Zero()) << "static when no velocity";
  EXPECT_EQ(m.obstacles[1].appear_at, 0.0);

  EXPECT_EQ(m.obstacle_sensing.detection_range, 20.0);
  EXPECT_EQ(m.avoidance.d_safe, 1.5);
  EXPECT_EQ(m.avoidance.t_sep, 3.0);

  const SimulationSpec& s = m.simulation;
  EXPECT_EQ(s.mode, ClockMode::kRealtime);
  EXPECT_EQ(s.dt_ctrl, 0.02);
  EXPECT_EQ(s.dt_phys, 0.002);
  ASSERT_TRUE(s.duration.has_value());
  EXPECT_EQ(*s.duration, 40.0);
  EXPECT_EQ(s.end_margin, 4.0);
  EXPECT_EQ(s.start_time, 2.5);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.noise.position, 0.02);
  EXPECT_EQ(s.noise.velocity, 0.05);
  EXPECT_EQ(s.noise.attitude_deg, 0.5);
  EXPECT_EQ(s.noise.rate, 0.01);
  EXPECT_EQ(s.delay, 0.03);
  EXPECT_EQ(s.vehicle_timeout, 5.0);
  EXPECT_EQ(s.ClockTimeout(), 8.0);  // vehicle_timeout + 3 s when absent
  EXPECT_EQ(s.startup_timeout, 60.0);
  EXPECT_EQ(s.record_period, 0.1);
  EXPECT_EQ(s.max_real_time_factor, 4.0);

  const AirframeSpec& a = m.airframe;
  EXPECT_EQ(a.mass, 2.0);
  EXPECT_EQ(a.inertia, Eigen::Vector3d(0.03, 0.031, 0.06));
  EXPECT_EQ(a.arm_length, 0.25);
  EXPECT_EQ(a.thrust_coefficient, 9.0e-6);
  EXPECT_EQ(a.drag_torque_coefficient, 1.4e-7);
  EXPECT_EQ(a.motor_time_constant, 0.03);
  EXPECT_EQ(a.rotor_speed_min, 0.0);
  EXPECT_EQ(a.rotor_speed_max, 1200.0);
  EXPECT_EQ(a.linear_drag, Eigen::Vector3d(0.2, 0.21, 0.0));

  EXPECT_EQ(m.autopilot.rate_kp, Eigen::Vector3d(21, 22, 11));
  EXPECT_EQ(m.autopilot.rate_ki, Eigen::Vector3d(5.5, 5.6, 2.5));
  EXPECT_EQ(m.autopilot.rate_kd, Eigen::Vector3d(0.25, 0.26, 0.0));
  EXPECT_EQ(m.autopilot.integral_limit, Eigen::Vector3d(2.5, 2.6, 1.5));

  EXPECT_EQ(m.path_following.kp, 4.5);
  EXPECT_EQ(m.path_following.kv, 3.6);
  EXPECT_EQ(m.path_following.k_R, 8.5);
  EXPECT_EQ(m.path_following.yaw_deg, 30.0);
  EXPECT_EQ(m.path_following.max_tilt_deg, 40.0);
  EXPECT_EQ(m.path_following.max_rate, 5.0);

  EXPECT_EQ(m.coordination.a, 1.5);
  EXPECT_EQ(m.coordination.b, 2.5);
  EXPECT_EQ(m.coordination.epsilon, 0.6);
  EXPECT_EQ(m.coordination.alpha_gain, 0.0);
  EXPECT_FALSE(m.coordination.enabled);

  EXPECT_EQ(m.FindVehicle(7), &m.vehicles[1]);
  EXPECT_EQ(m.FindVehicle(1), &m.vehicles[0]);
  EXPECT_EQ(m.FindVehicle(2), nullptr);
}

TEST(MissionTest, DefaultsApplyToAbsentFields) {
  const Mission m = Parse(kTwoVehicles);
  // The expected values are the header's defaults, read from default-constructed structs.
  const Mission d;
  EXPECT_EQ(m.name, "");
  EXPECT_EQ(m.deconfliction, d.deconfliction);
  EXPECT_EQ(m.E_d, d.E_d);
  EXPECT_EQ(m.E, d.E);
  EXPECT_EQ(m.cost, d.cost);
  EXPECT_FALSE(m.plan.has_value());

  ASSERT_EQ(m.vehicles.size(), 2u);
  const VehicleSpec& v = m.vehicles[1];
  const VehicleSpec dv;
  EXPECT_EQ(v.id, 2);
  EXPECT_EQ(v.start.speed, dv.start.speed);
  EXPECT_FALSE(v.start.course_deg.has_value());
  EXPECT_EQ(v.start.flight_path_deg, dv.start.flight_path_deg);
  EXPECT_EQ(v.limits.v_d_max, dv.limits.v_d_max);
  EXPECT_EQ(v.limits.a_d_max, dv.limits.a_d_max);
  EXPECT_EQ(v.limits.v_max, dv.limits.v_max);
  EXPECT_EQ(v.limits.a_max, dv.limits.a_max);
  EXPECT_EQ(v.initial_position, Eigen::Vector3d(0, 5, 1)) << "defaults to start.position";
  EXPECT_TRUE(v.route.empty());

  EXPECT_EQ(m.network.topology.kind, Topology::Kind::kAllToAll);
  EXPECT_TRUE(m.network.schedule.empty());
  EXPECT_EQ(m.network.switch_period, d.network.switch_period);
  EXPECT_EQ(m.network.loss, d.network.loss);
  EXPECT_EQ(m.network.delay_ticks, d.network.delay_ticks);
  EXPECT_EQ(m.network.seed, d.network.seed);
  EXPECT_EQ(m.network.neighbor_timeout, d.network.neighbor_timeout);
  EXPECT_EQ(m.network.send_period, 0.0);  // every control tick
  EXPECT_TRUE(m.obstacles.empty());
  EXPECT_EQ(m.obstacle_sensing.detection_range, d.obstacle_sensing.detection_range);
  EXPECT_EQ(m.avoidance.d_safe, d.avoidance.d_safe);
  EXPECT_EQ(m.avoidance.t_sep, d.avoidance.t_sep);

  EXPECT_EQ(m.simulation.mode, d.simulation.mode);
  EXPECT_EQ(m.simulation.dt_ctrl, d.simulation.dt_ctrl);
  EXPECT_EQ(m.simulation.dt_phys, d.simulation.dt_phys);
  EXPECT_FALSE(m.simulation.duration.has_value());
  EXPECT_EQ(m.simulation.end_margin, d.simulation.end_margin);
  EXPECT_EQ(m.simulation.start_time, d.simulation.start_time);
  EXPECT_EQ(m.simulation.seed, d.simulation.seed);
  EXPECT_EQ(m.simulation.noise.position, d.simulation.noise.position);
  EXPECT_EQ(m.simulation.delay, d.simulation.delay);
  EXPECT_EQ(m.simulation.vehicle_timeout, d.simulation.vehicle_timeout);
  EXPECT_EQ(m.simulation.startup_timeout, d.simulation.startup_timeout);
  EXPECT_EQ(m.simulation.record_period, d.simulation.record_period);

  EXPECT_EQ(m.airframe.mass, d.airframe.mass);
  EXPECT_EQ(m.airframe.inertia, d.airframe.inertia);
  EXPECT_EQ(m.airframe.rotor_speed_max, d.airframe.rotor_speed_max);
  EXPECT_EQ(m.airframe.linear_drag, d.airframe.linear_drag);
  EXPECT_EQ(m.autopilot.rate_kp, d.autopilot.rate_kp);
  EXPECT_EQ(m.autopilot.rate_kd, d.autopilot.rate_kd);
  EXPECT_EQ(m.path_following.kp, d.path_following.kp);
  EXPECT_EQ(m.path_following.max_tilt_deg, d.path_following.max_tilt_deg);
  EXPECT_EQ(m.coordination.a, d.coordination.a);
  EXPECT_EQ(m.coordination.epsilon, d.coordination.epsilon);
  EXPECT_EQ(m.coordination.enabled, d.coordination.enabled);
}

TEST(MissionTest, EmptySectionsReadAsDefaults) {
  const Mission m = Parse(std::string(kTwoVehicles) + "network:\nobstacles:\nsimulation:\n  noise:\n");
  EXPECT_EQ(m.network.topology.kind, Topology::Kind::kAllToAll);
  EXPECT_TRUE(m.obstacles.empty());
  EXPECT_EQ(m.simulation.dt_ctrl, SimulationSpec{}.dt_ctrl);
}

TEST(MissionTest, LateVehiclesWaitByDefaultOrProceed) {
  EXPECT_EQ(Parse(kTwoVehicles).simulation.late_vehicles, LateVehicles::kWait);
  EXPECT_EQ(Parse(std::string(kTwoVehicles) + "simulation: {late_vehicles: wait}").simulation.late_vehicles,
            LateVehicles::kWait);
  EXPECT_EQ(Parse(std::string(kTwoVehicles) + "simulation: {late_vehicles: proceed}").simulation.late_vehicles,
            LateVehicles::kProceed);
}

TEST(MissionTest, ControlPeriodMayBeAnyIntegerMultipleOfThePhysicsStep) {
  // 0.01 / 0.001 and 0.03 / 0.001 are not exact in binary; they must still pass.
  for (const char* periods : {"{dt_ctrl: 0.01, dt_phys: 0.001}", "{dt_ctrl: 0.03, dt_phys: 0.001}",
                              "{dt_ctrl: 0.001, dt_phys: 0.001}", "{dt_ctrl: 0.1, dt_phys: 0.0001}"}) {
    EXPECT_NO_THROW(Parse(std::string(kTwoVehicles) + "simulation: " + periods)) << periods;
  }
}

TEST(MissionTest, PlanPathIsResolvedRelativeToTheMissionFile) {
  const std::string text = std::string(kTwoVehicles) + "mission: {plan: ../plans/p.json}\n";
  EXPECT_EQ(*ParseMission(text, "/a/b/m.yaml").plan, std::filesystem::path("/a/plans/p.json"));
  const std::string absolute = std::string(kTwoVehicles) + "mission: {plan: /data/p.json}\n";
  EXPECT_EQ(*ParseMission(absolute, "/a/b/m.yaml").plan, std::filesystem::path("/data/p.json"));
  // A relative origin is anchored at the working directory.
  const Mission m = ParseMission(text, "m.yaml");
  EXPECT_TRUE(m.file.is_absolute());
  EXPECT_EQ(*m.plan, (std::filesystem::current_path().parent_path() / "plans/p.json").lexically_normal());
}

struct BadCase {
  const char* name;
  std::string yaml;
  std::string expected;  // a substring of the message, after "m.yaml: "
};

std::ostream& operator<<(std::ostream& os, const BadCase& c) { return os << c.name; }

// One vehicle whose fields the bad cases vary; `limits` and `goal` can be overridden.
std::string OneVehicle(const std::string& start = "{position: [0, 0, 1]}",
                       const std::string& goal = "{position: [10, 0, 1]}", const std::string& extra = "") {
  return "vehicles:\n  - id: 1\n    start: " + start + "\n    goal: " + goal + "\n" + extra;
}

const std::string kBase = kTwoVehicles;

std::vector<BadCase> BadCases() {
  return {
      {"NegativePlanningSpeed",
       kBase + "  - id: 3\n    start: {position: [0, 9, 1]}\n    goal: {position: [9, 9, 1]}\n"
               "    limits: {v_d_max: -3}\n",
       "vehicles[2].limits.v_d_max = -3 (must be > 0)"},
      {"PlanningSpeedNotBelowPhysical", OneVehicle("{position: [0, 0, 1]}", "{position: [1, 0, 0]}",
                                                   "    limits: {v_d_max: 12}\n"),
       "vehicles[0].limits.v_d_max = 12 (must be < v_max = 10)"},
      {"PlanningAccelerationNotBelowPhysical",
       OneVehicle("{position: [0, 0, 1]}", "{position: [1, 0, 0]}", "    limits: {a_d_max: 5, a_max: 5}\n"),
       "vehicles[0].limits.a_d_max = 5 (must be < a_max = 5)"},
      {"NegativeStartSpeed", OneVehicle("{position: [0, 0, 1], speed: -1}"),
       "vehicles[0].start.speed = -1 (must be >= 0)"},
      {"GoalSpeedAbovePlanningLimit", OneVehicle("{position: [0, 0, 1]}", "{position: [1, 0, 0], speed: 7}"),
       "vehicles[0].goal.speed = 7 (must be <= limits.v_d_max = 6.76)"},
      {"FlightPathVertical", OneVehicle("{position: [0, 0, 1]}", "{position: [1, 0, 0], flight_path: 90}"),
       "vehicles[0].goal.flight_path = 90 (must be in (-90, 90))"},
      {"StringForNumber", OneVehicle("{position: [0, 0, 1], speed: fast}"),
       "vehicles[0].start.speed = fast (expected a number)"},
      {"QuotedNumber", OneVehicle("{position: [0, 0, 1], speed: \"2\"}"),
       "vehicles[0].start.speed = \"2\" (expected a number, got a quoted string)"},
      {"ListForNumber", OneVehicle("{position: [0, 0, 1], course: [1, 2]}"),
       "vehicles[0].start.course: expected a number, got a list"},
      {"NullForNumber", OneVehicle("{position: [0, 0, 1], speed: }"),
       "vehicles[0].start.speed: expected a number, got nothing (null)"},
      {"VectorOfTwo", OneVehicle("{position: [0, 0]}"), "vehicles[0].start.position: expected 3 numbers, got 2"},
      {"VectorNotAList", OneVehicle("{position: 5}"),
       "vehicles[0].start.position: expected 3 numbers, got \"5\""},
      {"VectorNotFinite", OneVehicle("{position: [0, 0, .nan]}"),
       "vehicles[0].start.position[2] = .nan (must be finite)"},
      {"InfiniteNumber", OneVehicle("{position: [0, 0, 1], course: .inf}"),
       "vehicles[0].start.course = .inf (must be finite)"},
      {"RouteItemShort", OneVehicle("{position: [0, 0, 1]}", "{position: [1, 0, 0]}", "    route: [[1, 0, 0], [2, 0]]\n"),
       "vehicles[0].route[1]: expected 3 numbers, got 2"},
      {"MissingId", "vehicles:\n  - start: {position: [0, 0, 1]}\n    goal: {position: [1, 0, 0]}\n",
       "vehicles[0].id: missing (required)"},
      {"MissingGoalPosition", OneVehicle("{position: [0, 0, 1]}", "{speed: 1}"),
       "vehicles[0].goal.position: missing (required)"},
      {"MissingStart", "vehicles:\n  - {id: 1, goal: {position: [1, 0, 0]}}\n", "vehicles[0].start: missing (required)"},
      {"IdZero", "vehicles:\n  - {id: 0, start: {position: [0, 0, 1]}, goal: {position: [1, 0, 0]}}\n",
       "vehicles[0].id = 0 (must be an integer in [1, 65535])"},
      {"IdTooLarge", "vehicles:\n  - {id: 65536, start: {position: [0, 0, 1]}, goal: {position: [1, 0, 0]}}\n",
       "vehicles[0].id = 65536 (must be an integer in [1, 65535])"},
      {"IdFraction", "vehicles:\n  - {id: 1.5, start: {position: [0, 0, 1]}, goal: {position: [1, 0, 0]}}\n",
       "vehicles[0].id = 1.5 (must be an integer in [1, 65535])"},
      {"IdDuplicate",
       "vehicles:\n  - {id: 4, start: {position: [0, 0, 1]}, goal: {position: [1, 0, 0]}}\n"
       "  - {id: 4, start: {position: [0, 1, 1]}, goal: {position: [1, 1, 0]}}\n",
       "vehicles[1].id = 4 (must be unique: vehicles[0] has it too)"},
      {"VehiclesEmpty", "vehicles: []\n", "vehicles: must list at least one vehicle"},
      {"VehiclesMissing", "mission: {name: x}\n", "vehicles: missing (required)"},
      {"VehiclesNotAList", "vehicles: {id: 1}\n", "vehicles: expected a list, got a map"},
      {"LimitsNotAMap", OneVehicle("{position: [0, 0, 1]}", "{position: [1, 0, 0]}", "    limits: [1, 2]\n"),
       "vehicles[0].limits: expected a map, got a list"},
      {"DuplicateKey", OneVehicle("{position: [0, 0, 1]}", "{position: [1, 0, 0]}", "    id: 2\n"),
       "vehicles[0].id: duplicate key"},
      {"SeparationPlanningBelowRequired", kBase + "mission: {separation: {planning: 0.5, required: 1}}\n",
       "mission.separation.planning = 0.5 (must be >= required = 1)"},
      {"SeparationRequiredZero", kBase + "mission: {separation: {required: 0}}\n",
       "mission.separation.required = 0 (must be > 0)"},
      {"DeconflictionUnknown", kBase + "mission: {deconfliction: tempral}\n",
       "mission.deconfliction = tempral (must be one of: temporal, spatial)"},
      {"CostUnknown", kBase + "mission: {cost: energy}\n", "mission.cost = energy (must be one of: length, time)"},
      {"PlanEmpty", kBase + "mission: {plan: ''}\n", "mission.plan: expected a file name, got an empty string"},
      {"LossAboveOne", kBase + "network: {loss: 1.5}\n", "network.loss = 1.5 (must be in [0, 1])"},
      {"DelayTicksNegative", kBase + "network: {delay_ticks: -1}\n",
       "network.delay_ticks = -1 (must be an integer in [0, 10000])"},
      {"DelayTicksFraction", kBase + "network: {delay_ticks: 0.5}\n",
       "network.delay_ticks = 0.5 (must be an integer in [0, 10000])"},
      {"SeedNegative", kBase + "network: {seed: -4}\n", "network.seed = -4 (must be an integer >= 0)"},
      {"NeighborTimeoutZero", kBase + "network: {neighbor_timeout: 0}\n",
       "network.neighbor_timeout = 0 (must be in (0, 1e+06])"},
      {"SendPeriodNegative", kBase + "network: {send_period: -0.05}\n",
       "network.send_period = -0.05 (must be in [0, 1e+06])"},
      {"SendPeriodNotWholeTicks", kBase + "network: {send_period: 0.025}\n",
       "network.send_period = 0.025 (must be a whole number of control periods, simulation.dt_ctrl = 0.01)"},
      {"SendPeriodBelowOneTick", kBase + "network: {send_period: 0.004}\n",
       "network.send_period = 0.004 (must be a whole number of control periods, simulation.dt_ctrl = 0.01)"},
      {"SendPeriodOutlastsNeighbours", kBase + "network: {send_period: 0.5, delay_ticks: 2}\n",
       "network.send_period = 0.5 (with delay_ticks = 2 a message can be 0.53 s old: must be < "
       "network.neighbor_timeout = 0.5)"},
      {"TopologyUnknown", kBase + "network: {topology: star}\n",
       "network.topology = star (must be one of: all_to_all, ring, line, {edges: [[i, j], ...]})"},
      {"TopologyMapWithoutEdges", kBase + "network: {topology: {}}\n", "network.topology.edges: missing (required)"},
      {"EdgeUnknownVehicle", kBase + "network: {topology: {edges: [[1, 7]]}}\n",
       "network.topology.edges[0][1] = 7 (no vehicle has this id)"},
      {"EdgeSelfLoop", kBase + "network: {topology: {edges: [[1, 2], [2, 2]]}}\n",
       "network.topology.edges[1] = [2, 2] (a link must join two different vehicles)"},
      {"EdgeOfThree", kBase + "network: {topology: {edges: [[1, 2, 1]]}}\n",
       "network.topology.edges[0]: expected a pair of vehicle ids [i, j], got 3 values"},
      {"ScheduleDecreasing",
       kBase + "network:\n  schedule:\n    - {at: 4, topology: line}\n    - {at: 2, topology: ring}\n",
       "network.schedule[1].at = 2 (must be >= schedule[0].at = 4)"},
      {"ScheduleNegative", kBase + "network: {schedule: [{at: -1, topology: line}]}\n",
       "network.schedule[0].at = -1 (must be in [0, 1e+06])"},
      {"ScheduleWithoutTopology", kBase + "network: {schedule: [{at: 1}]}\n",
       "network.schedule[0].topology: missing (required)"},
      {"ScheduleEdgeUnknownVehicle", kBase + "network: {schedule: [{at: 0, topology: {edges: [[9, 1]]}}]}\n",
       "network.schedule[0].topology.edges[0][0] = 9 (no vehicle has this id)"},
      {"SwitchPeriodNegative", kBase + "network: {switch_period: -1}\n",
       "network.switch_period = -1 (must be in [0, 1e+06])"},
      {"ObstacleRadiusZero",
       kBase + "obstacles:\n  - {id: 1, radius: 1, position: [0, 0, 0]}\n  - {id: 2, radius: 0, position: [0, 0, 0]}\n",
       "obstacles[1].radius = 0 (must be in (0, 1e+07])"},
      {"ObstacleIdDuplicate",
       kBase + "obstacles:\n  - {id: 3, radius: 1, position: [0, 0, 0]}\n  - {id: 3, radius: 1, position: [1, 0, 0]}\n",
       "obstacles[1].id = 3 (must be unique: obstacles[0] has it too)"},
      {"ObstacleIdZero", kBase + "obstacles: [{id: 0, radius: 1, position: [0, 0, 0]}]\n",
       "obstacles[0].id = 0 (must be an integer in [1, 65535])"},
      {"ObstacleAppearNegative", kBase + "obstacles: [{id: 1, radius: 1, position: [0, 0, 0], appear_at: -2}]\n",
       "obstacles[0].appear_at = -2 (must be in [0, 1e+06])"},
      {"ObstacleWithoutPosition", kBase + "obstacles: [{id: 1, radius: 1}]\n",
       "obstacles[0].position: missing (required)"},
      {"AvoidanceRangeZero", kBase + "avoidance: {detection_range: 0}\n",
       "avoidance.detection_range = 0 (must be in (0, 1e+05])"},
      {"AvoidanceDeviationUnknownKey", kBase + "avoidance: {max_deviation: {speed: 1}}\n",
       "avoidance.max_deviation.speed: unknown key (expected one of: position, position_with_plans, velocity, acceleration)"},
      {"AvoidancePaceFractionZero", kBase + "avoidance: {pace_accel_fraction: 0}\n",
       "avoidance.pace_accel_fraction = 0 (must be in (0, 1])"},
      {"AvoidanceTrackNoiseNegative", kBase + "avoidance: {track_noise: {velocity: -1}}\n",
       "avoidance.track_noise.velocity = -1 (must be >= 0)"},
      {"DetourWiderThanSeparationMargin",
       kBase + "obstacles: [{id: 1, radius: 1, position: [0, 0, 0]}]\navoidance: {max_deviation: {position: 1.5}}\n",
       "avoidance.max_deviation.position = 1.5 (must be <= mission.separation.planning - required = 1: a detour "
       "must keep E from the others)"},
      {"ControlNotMultipleOfPhysics", kBase + "simulation: {dt_ctrl: 0.0105, dt_phys: 0.001}\n",
       "simulation.dt_ctrl = 0.0105 (must be an integer multiple of dt_phys = 0.001)"},
      {"ControlShorterThanPhysics", kBase + "simulation: {dt_ctrl: 0.001, dt_phys: 0.002}\n",
       "simulation.dt_ctrl = 0.001 (must be an integer multiple of dt_phys = 0.002)"},
      {"PhysicsStepZero", kBase + "simulation: {dt_phys: 0}\n", "simulation.dt_phys = 0 (must be > 0)"},
      {"DurationZero", kBase + "simulation: {duration: 0}\n", "simulation.duration = 0 (must be in (0, 1e+06])"},
      {"NoiseNegative", kBase + "simulation: {noise: {rate: -0.1}}\n", "simulation.noise.rate = -0.1 (must be >= 0)"},
      {"DelayNegative", kBase + "simulation: {delay: -0.01}\n", "simulation.delay = -0.01 (must be in [0, 1e+06])"},
      {"VehicleTimeoutZero", kBase + "simulation: {vehicle_timeout: 0}\n",
       "simulation.vehicle_timeout = 0 (must be in (0, 1e+06])"},
      {"ClockTimeoutNotAboveVehicleTimeout", kBase + "simulation: {vehicle_timeout: 4, clock_timeout: 3}\n",
       "simulation.clock_timeout = 3 (must be > vehicle_timeout = 4: a lockstep tick may wait that long)"},
      {"StartupTimeoutNegative", kBase + "simulation: {startup_timeout: -5}\n",
       "simulation.startup_timeout = -5 (must be in (0, 1e+06])"},
      {"MaxRealTimeFactorNegative", kBase + "simulation: {max_real_time_factor: -1}\n",
       "simulation.max_real_time_factor = -1 (must be >= 0)"},
      {"ModeUnknown", kBase + "simulation: {mode: fast}\n", "simulation.mode = fast (must be one of: lockstep, realtime)"},
      {"LateVehiclesUnknown", kBase + "simulation: {late_vehicles: skip}\n",
       "simulation.late_vehicles = skip (must be one of: wait, proceed)"},
      {"MassZero", kBase + "airframe: {mass: 0}\n", "airframe.mass = 0 (must be > 0)"},
      {"InertiaComponentZero", kBase + "airframe: {inertia: [0.03, 0, 0.05]}\n",
       "airframe.inertia[1] = 0 (must be > 0)"},
      {"RotorSpeedRangeEmpty", kBase + "airframe: {rotor_speed_min: 900, rotor_speed_max: 900}\n",
       "airframe.rotor_speed_min = 900 (must be < rotor_speed_max = 900)"},
      {"AutopilotGainNegative", kBase + "autopilot: {rate_kd: [0.1, -0.1, 0]}\n",
       "autopilot.rate_kd[1] = -0.1 (must be >= 0)"},
      {"TiltLimitNinety", kBase + "path_following: {max_tilt_deg: 90}\n",
       "path_following.max_tilt_deg = 90 (must be in (0, 90))"},
      {"CoordinationEnabledNotBool", kBase + "coordination: {enabled: maybe}\n",
       "coordination.enabled = maybe (expected true or false)"},
      {"CoordinationGainZero", kBase + "coordination: {b: 0}\n", "coordination.b = 0 (must be > 0)"},
      {"IntegralGainUnstable", kBase + "path_following: {kp: 4, kv: 3.5, ki: 14}\n",
       "path_following.ki = 14 (must be < kp kv = 14)"},
      {"IntegralLimitNegative", kBase + "path_following: {integral_limit: -1}\n",
       "path_following.integral_limit = -1 (must be >= 0)"},
      {"DisturbanceUnknownVehicle", kBase + "disturbances: [{vehicle: 9, at: 1, duration: 1, force: [1, 0, 0]}]\n",
       "disturbances[0].vehicle = 9 (no vehicle has this id)"},
      {"DisturbanceDurationZero", kBase + "disturbances: [{vehicle: 1, at: 1, duration: 0, force: [1, 0, 0]}]\n",
       "disturbances[0].duration = 0 (must be in (0, 1e+06])"},
      {"DisturbanceWithoutForce", kBase + "disturbances: [{vehicle: 1, at: 1, duration: 2}]\n",
       "disturbances[0].force: missing (required)"},
      {"OverrunBudgetZero", kBase + "simulation: {overrun_budget: 0}\n", "simulation.overrun_budget = 0 (must be in (0, 1e+06])"},
      {"VehicleModelMassZero", kBase + "vehicle_model: {mass: 0}\n", "vehicle_model.mass = 0 (must be > 0)"},
      {"VehicleModelUnknownKey", kBase + "vehicle_model: {inertia: [1, 1, 1]}\n",
       "vehicle_model.inertia: unknown key (expected one of: mass, thrust_coefficient, rotor_speed_max, linear_drag)"},
      {"VehicleModelTooWeak", kBase + "vehicle_model: {mass: 5, rotor_speed_max: 300}\n",
       "vehicle_model: 4 thrust_coefficient rotor_speed_max^2 = 3.06"},  // N, must exceed m g = 49 N
      // Found fuzzing the loader (tests/fuzz/regressions/fuzz_mission): accepted, these made a
      // process crash or its arithmetic undefined.
      {"SeedTwoToThe64", kBase + "network: {seed: 1.8446744073709552e19}\n",
       "network.seed = 1.8446744073709552e19 (must be an integer >= 0)"},  // 2^64: no uint64
      {"NeighborTimeoutHuge", kBase + "network: {neighbor_timeout: 1e300}\n",
       "network.neighbor_timeout = 1e300 (must be in (0, 1e+06])"},  // ticks overflowed
      {"DelayTicksHuge", kBase + "network: {delay_ticks: 2000000000}\n",
       "network.delay_ticks = 2000000000 (must be an integer in [0, 10000])"},  // out of memory
      {"SensorDelayTooManyTicks", kBase + "simulation: {delay: 200}\n",
       "simulation.delay = 200 (at most 10000 control periods dt_ctrl = 0.01)"},  // out of memory
      {"VehicleTimeoutHuge", kBase + "simulation: {vehicle_timeout: 1e300}\n",
       "simulation.vehicle_timeout = 1e300 (must be in (0, 1e+06])"},  // the wall clock overflowed
      {"ReplanLeadHuge", kBase + "avoidance: {replan_lead: 1e20}\n",
       "avoidance.replan_lead = 1e20 (must be in (0, 1e+06])"},
      {"ControlPeriodTooLong", kBase + "simulation: {dt_ctrl: 2, dt_phys: 1}\n",
       "simulation.dt_ctrl = 2 (must be in [1e-04, 1])"},
      {"PhysicsStepsTooMany", kBase + "simulation: {dt_ctrl: 1, dt_phys: 0.00001}\n",
       "simulation.dt_phys = 1e-05 (at most 10000 physics steps per control period dt_ctrl = 1)"},
      {"PositionTooFar", OneVehicle("{position: [0, 2e7, 1]}", "{position: [1, 0, 0]}", ""),
       "vehicles[0].start.position[1] = 2e7 (must be in [-1e+07, 1e+07])"},
      {"ScheduleEntryNeverApplies", kBase + "network: {schedule: [{at: 5, topology: line}], switch_period: 2}\n",
       "network.schedule[0].at = 5 (must be < switch_period = 2, else it never applies)"},  // vehicles threw
      // The simulator's tracks and states of these would be refused by every vehicle's validator.
      {"ObstacleTooFast", kBase + "obstacles: [{id: 1, radius: 1, position: [0, 0, 0], velocity: [0, 7e307, 0]}]\n",
       "obstacles[0].velocity[1] = 7e307 (must be in [-1000, 1000])"},
      {"DisturbanceTooStrong", kBase + "disturbances: [{vehicle: 1, at: 1, duration: 1, force: [1e300, 0, 0]}]\n",
       "disturbances[0].force[0] = 1e300 (must be in [-1e+06, 1e+06])"},
      {"DetectionRangeHuge", kBase + "avoidance: {detection_range: 1e9}\n",
       "avoidance.detection_range = 1e9 (must be in (0, 1e+05])"},
  };
}

class BadMissionTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadMissionTest, MessageNamesTheKeyPath) {
  const BadCase& c = GetParam();
  const std::string message = ErrorOf(c.yaml);
  EXPECT_EQ(message.rfind("m.yaml: ", 0), 0u) << message;
  EXPECT_NE(message.find("m.yaml: " + c.expected), std::string::npos)
      << "message:  " << message << "\nexpected: m.yaml: " << c.expected;
}

INSTANTIATE_TEST_SUITE_P(Table, BadMissionTest, ::testing::ValuesIn(BadCases()),
                         [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

TEST(MissionTest, DisturbancesAndTheVehicleModelParse) {
  const Mission m = Parse(kBase + "disturbances: [{vehicle: 2, at: 3.5, duration: 1.5, force: [-20, 0, 1]}]\n"
                                  "airframe: {mass: 2.0}\nvehicle_model: {linear_drag: [0.2, 0.2, 0.2]}\n");
  ASSERT_EQ(m.disturbances.size(), 1u);
  EXPECT_EQ(m.disturbances[0].vehicle, 2);
  EXPECT_EQ(m.disturbances[0].at, 3.5);
  EXPECT_EQ(m.disturbances[0].duration, 1.5);
  EXPECT_EQ(m.disturbances[0].force_W, Eigen::Vector3d(-20, 0, 1));
  EXPECT_EQ(m.vehicle_model.mass, 2.0);  // from the airframe
  EXPECT_EQ(m.vehicle_model.linear_drag, Eigen::Vector3d(0.2, 0.2, 0.2));
  EXPECT_EQ(m.vehicle_model.rotor_speed_max, m.airframe.rotor_speed_max);
}

TEST(MissionTest, OverrunBudgetDefaultsToThreeControlPeriods) {
  EXPECT_DOUBLE_EQ(Parse(kBase + "simulation: {dt_ctrl: 0.02, dt_phys: 0.002}\n").simulation.OverrunBudget(), 0.06);
  EXPECT_DOUBLE_EQ(Parse(kBase + "simulation: {overrun_budget: 0.1}\n").simulation.OverrunBudget(), 0.1);
}

TEST(MissionTest, AVehiclesOwnAirframeAndStartDelayOverrideTheFleets) {
  const Mission m = Parse(kBase + "airframe: {mass: 2.0, linear_drag: [0.2, 0.2, 0.3]}\n");
  EXPECT_EQ(m.vehicles[0].airframe.mass, 2.0);  // the fleet's, by default
  EXPECT_EQ(m.vehicles[0].start_delay, 0.0);
  const Mission own = Parse(OneVehicle("{position: [0, 0, 1]}", "{position: [1, 0, 0]}",
                                       "    airframe: {linear_drag: [1, 1, 1]}\n    start_delay: 2.5\n") +
                            "airframe: {mass: 2.0}\n");
  EXPECT_EQ(own.vehicles[0].airframe.linear_drag, Eigen::Vector3d(1, 1, 1));
  EXPECT_EQ(own.vehicles[0].airframe.mass, 2.0);  // the rest from the fleet's airframe
  EXPECT_EQ(own.vehicles[0].start_delay, 2.5);
  EXPECT_NE(ErrorOf(OneVehicle("{position: [0, 0, 1]}", "{position: [1, 0, 0]}", "    start_delay: -1\n"))
                .find("vehicles[0].start_delay = -1 (must be in [0, 1e+06])"),
            std::string::npos);
}

TEST(MissionTest, MessageFormatIsExact) {
  const std::string text = kBase + "  - id: 3\n    start: {position: [0, 9, 1]}\n    goal: {position: [9, 9, 1]}\n"
                                   "    limits: {v_d_max: -3}\n";
  EXPECT_EQ(ErrorOf(text), "m.yaml: vehicles[2].limits.v_d_max = -3 (must be > 0)");
}

TEST(MissionTest, SecurityPkiIsResolvedBesideTheFile) {
  EXPECT_FALSE(ParseMission(kBase, "/data/m.yaml").security_pki.has_value());
  const Mission relative = ParseMission(kBase + "security: {pki: pki/fleet}\n", "/data/missions/m.yaml");
  ASSERT_TRUE(relative.security_pki.has_value());
  EXPECT_EQ(relative.security_pki->string(), "/data/missions/pki/fleet");
  const Mission absolute = ParseMission(kBase + "security: {pki: /etc/fleet/pki}\n", "/data/missions/m.yaml");
  EXPECT_EQ(absolute.security_pki->string(), "/etc/fleet/pki");
  EXPECT_EQ(ErrorOf(kBase + "security: {pki: ''}\n"),
            "m.yaml: security.pki: expected a directory (scripts/make_fleet_pki.sh makes one), got an empty string");
  EXPECT_EQ(ErrorOf(kBase + "security: {}\n"), "m.yaml: security.pki: missing (required)");
  EXPECT_EQ(ErrorOf(kBase + "security: {pky: x}\n"), "m.yaml: security.pky: unknown key (expected one of: pki)");
}

TEST(MissionTest, DdsProfileIsRead) {
  EXPECT_FALSE(ParseMission(kBase, "/data/m.yaml").dds_profile.has_value());
  EXPECT_EQ(ParseMission(kBase + "dds: {profile: ros2}\n", "/data/m.yaml").dds_profile, std::optional<std::string>("ros2"));
  EXPECT_EQ(ErrorOf(kBase + "dds: {profile: ''}\n"),
            "m.yaml: dds.profile: expected a profile set of config/dds/fleet.xml (e.g. ros2, shm), got an empty string");
  EXPECT_EQ(ErrorOf(kBase + "dds: {}\n"), "m.yaml: dds.profile: missing (required)");
  EXPECT_EQ(ErrorOf(kBase + "dds: {naming: ros2}\n"), "m.yaml: dds.naming: unknown key (expected one of: profile)");
}

TEST(MissionTest, TaskSettingsAreReadAndRangeChecked) {
  const Mission defaults = Parse(kBase);
  EXPECT_EQ(defaults.tasks.lead, vehicle::TaskSettings{}.lead);
  EXPECT_EQ(defaults.tasks.coverage, vehicle::TaskSettings{}.coverage);
  const Mission set = Parse(kBase + "tasks: {lead: 0.3, coverage: 0.9, track_margin: 0.4, speed_fraction: 0.8}\n");
  EXPECT_EQ(set.tasks.lead, 0.3);
  EXPECT_EQ(set.tasks.coverage, 0.9);
  EXPECT_EQ(set.tasks.track_margin, 0.4);
  EXPECT_EQ(set.tasks.speed_fraction, 0.8);
  EXPECT_NE(ErrorOf(kBase + "tasks: {coverage: 1.5}\n").find("tasks.coverage"), std::string::npos);
  EXPECT_NE(ErrorOf(kBase + "tasks: {lead: 0}\n").find("tasks.lead"), std::string::npos);
}

TEST(MissionTest, UnknownKeysAreErrorsAtEveryLevel) {
  EXPECT_EQ(ErrorOf(OneVehicle("{position: [0, 0, 1]}", "{position: [1, 0, 0]}", "    limts: {v_d_max: 5}\n")),
            "m.yaml: vehicles[0].limts: unknown key (expected one of: id, start, goal, limits, initial_position, "
            "route, airframe, start_delay)");
  EXPECT_EQ(ErrorOf(kBase + "simulaton: {dt_ctrl: 0.01}\n"),
            "m.yaml: simulaton: unknown key (expected one of: mission, vehicles, network, road, points_of_interest, obstacles, "
            "disturbances, avoidance, tasks, simulation, airframe, vehicle_model, autopilot, path_following, "
            "coordination, security, dds)");
  EXPECT_EQ(ErrorOf(kBase + "simulation: {noise: {positon: 0.1}}\n"),
            "m.yaml: simulation.noise.positon: unknown key (expected one of: position, velocity, attitude_deg, rate)");
  EXPECT_EQ(ErrorOf(OneVehicle("{position: [0, 0, 1], sped: 2}")),
            "m.yaml: vehicles[0].start.sped: unknown key (expected one of: position, speed, course, flight_path)");
  EXPECT_EQ(ErrorOf(kBase + "network: {topology: {edge: [[1, 2]]}}\n"),
            "m.yaml: network.topology.edge: unknown key (expected one of: edges)");
  EXPECT_EQ(ErrorOf(kBase + "network: {schedule: [{at: 0, topology: ring, period: 3}]}\n"),
            "m.yaml: network.schedule[0].period: unknown key (expected one of: at, topology)");
  EXPECT_EQ(ErrorOf(kBase + "obstacles: [{id: 1, radius: 1, position: [0, 0, 0], speed: 1}]\n"),
            "m.yaml: obstacles[0].speed: unknown key (expected one of: id, radius, position, velocity, appear_at)");
  EXPECT_EQ(ErrorOf(kBase + "mission: {separations: {planning: 2}}\n"),
            "m.yaml: mission.separations: unknown key (expected one of: name, deconfliction, separation, cost, plan)");
}

TEST(MissionTest, SyntaxErrorNamesLineAndColumn) {
  // Line 5 is indented one column too deep.
  const std::string text = "mission:\n  name: x\nvehicles:\n  - id: 1\n     start: {position: [0, 0, 1]}\n";
  const std::string message = ErrorOf(text);
  EXPECT_EQ(message.rfind("m.yaml: YAML syntax error at line 5, column ", 0), 0u) << message;
  // An unclosed flow map is reported where the parser gives up: the next line.
  EXPECT_NE(ErrorOf("vehicles:\n  - id: 1\n    start: {position: [0, 0, 1]\n    goal: {position: [1, 0, 0]}\n")
                .find("m.yaml: YAML syntax error at line 4"),
            std::string::npos);
}

TEST(MissionTest, EmptyOrNonMapDocumentIsRejected) {
  EXPECT_NE(ErrorOf("").find("m.yaml: the file is empty"), std::string::npos);
  EXPECT_NE(ErrorOf("# only a comment\n").find("m.yaml: the file is empty"), std::string::npos);
  EXPECT_EQ(ErrorOf("- 1\n- 2\n"), "m.yaml: document: expected a map, got a list");
}

TEST(MissionTest, ToStringGivesTheFileSpelling) {
  EXPECT_EQ(ToString(Deconfliction::kTemporal), "temporal");
  EXPECT_EQ(ToString(Deconfliction::kSpatial), "spatial");
  EXPECT_EQ(ToString(Cost::kLength), "length");
  EXPECT_EQ(ToString(Cost::kTime), "time");
  EXPECT_EQ(ToString(ClockMode::kLockstep), "lockstep");
  EXPECT_EQ(ToString(ClockMode::kRealtime), "realtime");
}

class MissionFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("fleet_mission_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  std::filesystem::path Write(const std::string& name, const std::string& text) {
    const std::filesystem::path file = dir_ / name;
    std::ofstream(file) << text;
    return file;
  }
  std::filesystem::path dir_;
};

TEST_F(MissionFileTest, LoadsAFileAndResolvesThePlanBesideIt) {
  const auto file = Write("m.yaml", std::string(kTwoVehicles) + "mission: {name: from_file, plan: p.json}\n");
  const Mission m = LoadMission(file);
  EXPECT_EQ(m.name, "from_file");
  EXPECT_EQ(m.file, file);
  EXPECT_EQ(*m.plan, dir_ / "p.json");
  EXPECT_EQ(m.vehicles.size(), 2u);
}

TEST_F(MissionFileTest, ErrorsNameTheFile) {
  const auto file = Write("bad.yaml", std::string(kTwoVehicles) + "network: {loss: -0.5}\n");
  try {
    LoadMission(file);
    FAIL() << "loaded a bad mission";
  } catch (const MissionError& e) {
    EXPECT_EQ(std::string(e.what()), file.string() + ": network.loss = -0.5 (must be in [0, 1])");
  }
}

TEST_F(MissionFileTest, MissingFileCannotOpen) {
  const auto file = dir_ / "absent.yaml";
  try {
    LoadMission(file);
    FAIL() << "loaded a missing file";
  } catch (const MissionError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(file.string() + ": cannot open", 0), 0u) << e.what();
  }
  EXPECT_THROW(LoadMission(dir_), MissionError);
}

}  // namespace
}  // namespace fleet::mission

namespace fleet::mission {
namespace {

// A road search: three vehicles whose goals come from their lanes.
const std::string kRoadMission =
    "mission: {separation: {planning: 2.0, required: 1.0}}\n"
    "vehicles:\n"
    "  - {id: 1, start: {position: [0, 2.5, 1]}}\n"
    "  - {id: 2, start: {position: [5, 5, 1]}}\n"
    "  - {id: 3, start: {position: [3, 1, 1]}}\n"
    "road: {centreline: [[45, 63], [125, 63], [125, 120]], altitude: 10, speed: 4, lateral_spacing: 3, "
    "footprint_width: 6}\n";

TEST(MissionRoadTest, GoalsAreTheLaneStartsFromRightToLeft) {
  const Mission m = ParseMission(kRoadMission, "m.yaml");
  ASSERT_TRUE(m.road);
  ASSERT_EQ(m.road->centreline.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const BoundaryState& g = m.vehicles[i].goal;
    EXPECT_NEAR((g.position - Eigen::Vector3d(45, 60 + 3.0 * i, 10)).norm(), 0.0, 1e-12);
    EXPECT_EQ(g.speed, 4.0);
    ASSERT_TRUE(g.course_deg);
    EXPECT_NEAR(*g.course_deg, 0.0, 1e-12);
    EXPECT_TRUE(g.zero_acceleration);
  }
  EXPECT_NEAR((LaneEnd(*m.road, LaneOffset(*m.road, 0, 3)) - Eigen::Vector3d(128, 120, 10)).norm(), 0.0, 1e-12);
}

TEST(MissionRoadTest, AGivenGoalMustAgreeWithItsLane) {
  std::string text = kRoadMission;
  text.replace(text.find("{id: 2, start: {position: [5, 5, 1]}}"), 37,
               "{id: 2, start: {position: [5, 5, 1]}, goal: {position: [45, 66, 10], speed: 4}}");
  EXPECT_EQ(ErrorOf(text), "m.yaml: vehicles[1].goal.position = [45, 66, 10] (must be the start of its lane, "
                           "[45, 63, 10], or absent: road.centreline[0] + 0 m to the left, at road.altitude)");
  std::string agree = kRoadMission;
  agree.replace(agree.find("{id: 2, start: {position: [5, 5, 1]}}"), 37,
                "{id: 2, start: {position: [5, 5, 1]}, goal: {position: [45, 63, 10], speed: 4, course: 0}}");
  EXPECT_NO_THROW(ParseMission(agree, "m.yaml"));
}

TEST(MissionRoadTest, BadRoadsNameTheProblem) {
  EXPECT_NE(ErrorOf(kRoadMission + "points_of_interest: [{id: 1, vehicle: 9, position: [1, 2, 3]}]\n")
                .find("points_of_interest[0].vehicle = 9 (no vehicle has this id)"),
            std::string::npos);
  std::string narrow = kRoadMission;
  narrow.replace(narrow.find("lateral_spacing: 3"), 18, "lateral_spacing: 1.5");
  EXPECT_NE(ErrorOf(narrow).find("road.lateral_spacing = 1.5 (must be >= mission.separation.planning = 2"),
            std::string::npos);
  std::string hairpin = kRoadMission;
  hairpin.replace(hairpin.find("[125, 120]"), 10, "[45, 64]");
  EXPECT_NE(ErrorOf(hairpin).find("road.centreline[1]: the road turns 179.3 deg here (must be <= road.max_turn_deg = 120)"),
            std::string::npos)
      << ErrorOf(hairpin);
  std::string three_d = kRoadMission;
  three_d.replace(three_d.find("[125, 63]"), 9, "[125, 63, 10]");
  EXPECT_NE(ErrorOf(three_d).find("road.centreline[1]: expected a ground point [x, y]"), std::string::npos);
  std::string wide = kRoadMission;
  wide.replace(wide.find("footprint_width: 6}"), 19, "footprint_width: 6, width: 20}");
  EXPECT_NE(ErrorOf(wide).find("road.width = 20 (the 3 lanes' footprints span only"), std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kTwoVehicles) + "points_of_interest: [{id: 1, vehicle: 1, position: [1, 2, 3]}]\n").find("needs a road"),
            std::string::npos);
}

}  // namespace
}  // namespace fleet::mission
