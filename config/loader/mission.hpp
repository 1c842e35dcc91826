#pragma once
/// The mission file (YAML): one loader shared by every process. See docs/mission_file.md.
///
/// LoadMission validates the whole file and throws MissionError whose message names the file,
/// the key, the value and the allowed range, e.g.
///   "m.yaml: vehicles[2].limits.v_d_max = -3 (must be > 0)".

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/limits.hpp"
#include "simulator/core/sim_specs.hpp"
#include "simulator/core/obstacle_field.hpp"
#include "vehicle/core/avoidance_settings.hpp"
#include "vehicle/core/task_settings.hpp"
#include "vehicle/core/coordination_law.hpp"
#include "vehicle/core/network_spec.hpp"
#include "vehicle/core/path_following_controller.hpp"

namespace fleet::mission {

class MissionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A boundary condition of Eq. (7). Angles in degrees, as in the file.
struct BoundaryState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m], world frame
  double speed = 0.0;                                  ///< [m/s], ≥ 0
  std::optional<double> course_deg;                    ///< heading in x–y, CCW from +x; absent: free
  double flight_path_deg = 0.0;                        ///< angle above the x–y plane, (−90, 90)
  /// The state is reached with zero acceleration (straight and at constant speed), as the road
  /// sweep begins: the planner holds a(T_d) = 0 exactly (C² join with the sweep's first segment).
  bool zero_acceleration = false;
};

/// Dynamic limits (Eq. 8): the planner's and the guidance's own type.
using Limits = planner::Limits;
// The simulator's own parameter types, filled from `airframe:`, `autopilot:`, `simulation.noise`
// and `disturbances:`.
using AirframeSpec = sim::AirframeSpec;
using AutopilotSpec = sim::AutopilotSpec;
using NoiseSpec = sim::NoiseSpec;
using DisturbanceSpec = sim::DisturbanceSpec;


struct VehicleSpec {
  std::uint16_t id = 0;  ///< ≥ 1, unique
  BoundaryState start;
  BoundaryState goal;
  Limits limits;
  Eigen::Vector3d initial_position = Eigen::Vector3d::Zero();  ///< spawn point (default: start.position)
  std::vector<Eigen::Vector3d> route;  ///< optional follow-on way points after the goal
  /// This vehicle sets off this long after the mission start [s], ≥ 0 (a late take-off
  /// clearance): it holds its spawn point and its γ stays 0 until then.
  double start_delay = 0.0;
  /// The simulated airframe of this vehicle: the fleet's `airframe:` with this vehicle's
  /// `airframe:` keys over it (the simulator's truth; the vehicle believes `vehicle_model:`).
  AirframeSpec airframe;
};

enum class Deconfliction { kTemporal, kSpatial };
enum class Cost { kLength, kTime };

// The network section fills the fault model's own types.
using Topology = vehicle::Topology;
using ScheduleEntry = vehicle::ScheduleEntry;
using NetworkSpec = vehicle::NetworkSpec;

struct ObstacleSpec {
  std::uint16_t id = 0;
  double radius = 0.0;                                  ///< [m], > 0
  Eigen::Vector3d position = Eigen::Vector3d::Zero();   ///< at appear_at [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();   ///< constant [m/s]
  double appear_at = 0.0;                               ///< [s], ≥ 0
};


/// Collision avoidance ("Collision Avoidance Strategies", Eqs. 27–31): the vehicle's settings
/// (`avoidance:` but the sensor's keys) and the simulated sensor (`avoidance.detection_range`,
/// `avoidance.track_noise`), each its core's own type.
using AvoidanceSpec = vehicle::AvoidanceSettings;
using ObstacleSensingSpec = sim::ObstacleSensingSpec;


/// The road the fleet sweeps side by side (the article's road search). Vehicle k of the file
/// (k = 0, 1, …) flies the lane offset (k − (N−1)/2) · lateral_spacing to the LEFT of the
/// centreline (looking along the road): the first vehicle is the rightmost. Each vehicle's
/// transition goal is the start of its lane (at `altitude`, course along the first leg, at
/// `speed`, with zero acceleration); a goal given in the file must agree with it.
struct RoadSpec {
  std::vector<Eigen::Vector2d> centreline;  ///< ground polyline [m], ≥ 2 distinct points
  double altitude = 10.0;         ///< sweep height [m]
  double speed = 4.0;             ///< sweep speed along the centreline [m/s], > 0
  double lateral_spacing = 3.0;   ///< between adjacent lanes [m], ≥ E_d
  double footprint_width = 6.0;   ///< a camera's footprint across the track on the ground [m]
  /// Road width to cover [m]; 0: not checked. When set, the lanes' footprints must span it:
  /// (N − 1) lateral_spacing + footprint_width ≥ width.
  double width = 0.0;
  double max_turn_deg = 120.0;    ///< a corner turning more than this is refused [deg]
};

/// A point a vehicle leaves its lane to inspect, then re-converges to its lane in time with the
/// fleet (which does not stop): an additive detour that passes within `radius` of the point.
struct PointOfInterestSpec {
  std::uint16_t id = 0;        ///< ≥ 1, unique
  std::uint16_t vehicle = 0;   ///< who inspects it
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m]
  double radius = 1.0;         ///< pass at most this far from it [m], > 0
};

enum class ClockMode { kLockstep, kRealtime };
/// What the simulator does with a vehicle not ready by startup_timeout: kWait declares it lost
/// (the run goes on without it); kProceed starts the run without it, holds it hovering where it
/// was spawned, and lets it join the run when it is ready (it then flies its plan from its start).
enum class LateVehicles { kWait, kProceed };

struct SimulationSpec {
  ClockMode mode = ClockMode::kLockstep;
  double dt_ctrl = 0.01;                 ///< control period [s]
  double dt_phys = 0.001;                ///< physics step [s]; dt_ctrl must be a multiple
  std::optional<double> duration;        ///< [s]; default: planned mission time + end_margin
  double end_margin = 3.0;               ///< [s] flown after the plan's end when duration is absent
  double start_time = 1.0;               ///< mission start (γ = 0) in simulation time [s]; hover before
  std::uint64_t seed = 1;
  NoiseSpec noise;
  double delay = 0.0;                    ///< state transmission delay [s], ≥ 0
  double vehicle_timeout = 2.0;          ///< lockstep: wall seconds of silence before "lost"
  double startup_timeout = 30.0;         ///< wall seconds to wait for every vehicle to be ready
  LateVehicles late_vehicles = LateVehicles::kWait;  ///< a vehicle not ready by startup_timeout
  /// Wall seconds without a tick, once the clock runs, after which a vehicle (and the recorder)
  /// takes the simulator for gone and stops; > vehicle_timeout (a lockstep tick may wait that long
  /// for a slow vehicle). Default: vehicle_timeout + 3 s.
  std::optional<double> clock_timeout;
  double ClockTimeout() const { return clock_timeout.value_or(vehicle_timeout + 3.0); }
  double record_period = 0.0;            ///< recorder row period [s]; 0: every control tick
  /// Realtime: a command or a tick older than this is an overrun [s] (default: 3 control periods);
  /// the vehicle's autopilot then holds its position instead of flying on stale commands.
  std::optional<double> overrun_budget;
  double OverrunBudget() const { return overrun_budget.value_or(3.0 * dt_ctrl); }
  /// Lockstep: never faster than this many times real time (to watch a run, or to inject
  /// faults by hand while it flies); 0: as fast as the processes answer. Changes no result.
  double max_real_time_factor = 0.0;
};


/// The vehicle's own belief of its airframe, used by its guidance (mass, thrust limit, drag
/// feed-forward). The file's `vehicle_model:` section; every key it leaves out takes the
/// `airframe:` value, so by default the vehicle knows the simulated airframe exactly.
struct VehicleModelSpec {
  double mass = AirframeSpec{}.mass;                                ///< [kg]
  double thrust_coefficient = AirframeSpec{}.thrust_coefficient;    ///< k_f [N/(rad/s)²]
  double rotor_speed_max = AirframeSpec{}.rotor_speed_max;          ///< [rad/s]
  Eigen::Vector3d linear_drag = AirframeSpec{}.linear_drag;         ///< body frame [N s/m]

  double MaxThrust() const { return sim::QuadrotorMaxThrust(thrust_coefficient, rotor_speed_max); }
};


/// The path follower's gains (`path_following:`) and the coordination law's (`coordination:`),
/// the vehicle core's own types.
using PathFollowingSpec = vehicle::PathFollowingGains;
using CoordinationSpec = vehicle::CoordinationGains;

struct Mission {
  std::filesystem::path file;  ///< the file loaded (absolute)
  std::string name;
  Deconfliction deconfliction = Deconfliction::kTemporal;
  double E_d = 2.0;  ///< planning separation [m]
  double E = 1.0;    ///< required separation [m]
  Cost cost = Cost::kLength;
  std::optional<std::filesystem::path> plan;  ///< mission.plan, resolved relative to the file

  std::vector<VehicleSpec> vehicles;
  NetworkSpec network;
  std::optional<RoadSpec> road;  ///< a road-search mission: lanes derived from it (`road:`)
  std::vector<PointOfInterestSpec> points_of_interest;
  std::vector<ObstacleSpec> obstacles;
  std::vector<DisturbanceSpec> disturbances;
  AvoidanceSpec avoidance;
  vehicle::TaskSettings tasks;  ///< `tasks:`: how the vehicles plan the tasks given in flight
  ObstacleSensingSpec obstacle_sensing;  ///< the vehicles' obstacle sensor (`avoidance.detection_range`, `.track_noise`)
  SimulationSpec simulation;
  AirframeSpec airframe;
  VehicleModelSpec vehicle_model;  ///< defaults to the airframe's values
  AutopilotSpec autopilot;
  PathFollowingSpec path_following;
  CoordinationSpec coordination;
  /// `security: {pki: DIR}`: fly with DDS-Security, every process's credentials in this PKI
  /// (scripts/make_fleet_pki.sh), resolved relative to the file. $FLEET_SECURITY_DIR overrides it.
  std::optional<std::filesystem::path> security_pki;
  /// `dds: {profile: NAME}`: the Fast DDS profile set every process of the run uses (config/dds/fleet.xml;
  /// "ros2": the fleet also seen by ROS 2 tools, docs/ros2.md). The launcher applies it; --dds-profile and
  /// $FLEET_DDS_PROFILE override it.
  std::optional<std::string> dds_profile;

  /// The vehicle with this id, or nullptr.
  const VehicleSpec* FindVehicle(std::uint16_t id) const;
};

/// Lateral offset of the lane of the vehicle at `index` (file order) among `count` [m], to the
/// left of the road's direction.
double LaneOffset(const RoadSpec& road, std::size_t index, std::size_t count);

/// Unit direction of centreline leg k (k < centreline.size() − 1), and its left normal.
Eigen::Vector2d RoadDirection(const RoadSpec& road, std::size_t leg);
Eigen::Vector2d LeftNormal(const Eigen::Vector2d& direction);

/// The start of a lane: road.centreline[0] + offset × the first leg's left normal, at the altitude.
Eigen::Vector3d LaneStart(const RoadSpec& road, double offset);
/// The end of a lane: the last centreline point + offset × the last leg's left normal.
Eigen::Vector3d LaneEnd(const RoadSpec& road, double offset);

/// The file spelling of each choice: "temporal"/"spatial", "length"/"time", "lockstep"/"realtime".
std::string ToString(Deconfliction deconfliction);
std::string ToString(Cost cost);
std::string ToString(ClockMode mode);

/// The loader's bounds on sizes a process must hold in memory or count in: every position
/// coordinate (and obstacle radius) [m]; network.delay_ticks, and simulation.delay in control
/// periods; the control period dt_ctrl [s], and dt_ctrl / dt_phys physics steps per period. (Every
/// time is at most params::kMaxMissionSeconds, the sensor's range at most sim::kMaxDetectionRange.)
inline constexpr double kMaxMissionCoordinate = 1e7;
inline constexpr std::uint64_t kMaxDelayTicks = 10000;
inline constexpr double kMinControlPeriod = 1e-4;
inline constexpr double kMaxControlPeriod = 1.0;
inline constexpr double kMaxPhysicsSteps = 1e4;
/// Obstacle velocity components [m/s], disturbance force components [N].
inline constexpr double kMaxObstacleSpeed = 1e3;
inline constexpr double kMaxDisturbanceForce = 1e6;

/// Loads and validates a mission file. Throws MissionError naming file, key, value and range.
Mission LoadMission(const std::filesystem::path& file);

/// Parses mission YAML text; `origin` names it in messages and anchors relative paths.
Mission ParseMission(const std::string& yaml_text, const std::filesystem::path& origin);

}  // namespace fleet::mission
