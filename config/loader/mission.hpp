#pragma once
/// The mission file (YAML): one loader shared by every process. See DESIGN.md, "Mission file".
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
#include "vehicle/core/network_spec.hpp"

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


/// Bounds on how far a replanned detour may deviate from the original trajectory (Eq. 31):
/// |p_new − p_d| < Δp, |v_new − v_d| < Δv, |a_new − a_d| < Δa. Planning with E_d ≥ E + Δp keeps
/// the other vehicles safe without telling them.
struct DeviationSpec {
  double position = 1.0;      ///< Δp [m], > 0: the bound when the other vehicles' plans are unknown
  /// The bound with the others' plans known (temporal deconfliction) [m], > 0: a detour then
  /// takes at most half the free space towards each other vehicle (vehicle/core/detour_planner.hpp).
  double position_with_plans = 3.5;
  double velocity = 2.0;      ///< Δv [m/s], > 0
  double acceleration = 2.0;  ///< Δa [m/s²], > 0
};

/// Collision avoidance ("Collision Avoidance Strategies", Eqs. 27–31).
struct AvoidanceSpec {
  bool enabled = true;            ///< false: no detection (a control run flies into the obstacles)
  double detection_range = 15.0;  ///< d_s [m] (Eq. 27): obstacles sensed within it
  double d_safe = 1.0;            ///< clearance required between a vehicle and an obstacle's surface [m]
  double t_sep = 2.0;             ///< desired minimum virtual-time separation at the collision point [s] (Eq. 28)
  double horizon = 20.0;          ///< obstacle prediction horizon [s]
  DeviationSpec max_deviation;    ///< Δp, Δv, Δa of a detour
  /// Speed adjustment flies γ̈_d = ± this fraction of γ̈_max (Eq. 30), so that the consensus
  /// term keeps the rest of the saturation band; in (0, 1].
  double pace_accel_fraction = 0.7;
  /// γ̇_d moves at most this fraction of the way from 1 to γ̇_min or γ̇_max; in (0, 1).
  double pace_range_fraction = 0.8;
  double replan_lead = 0.5;       ///< a detour is applied this long after its detection [s], > 0
  double track_noise_position = 0.05;  ///< σ of a sensed obstacle position [m], ≥ 0
  double track_noise_velocity = 0.05;  ///< σ of a sensed obstacle velocity [m/s], ≥ 0
};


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
};


/// Outer-loop path-following controller gains (geometric controller on SO(3)).
struct PathFollowingSpec {
  double kp = 4.0;        ///< position gain [1/s²]
  double kv = 3.5;        ///< velocity gain [1/s]
  double k_R = 8.0;       ///< attitude gain → body-rate command [1/s]
  double yaw_deg = 0.0;   ///< constant heading held by the vehicle
  double max_tilt_deg = 45.0;   ///< thrust-vector tilt limit
  double max_rate = 6.0;        ///< body-rate command limit, on the vector's magnitude [rad/s]
  double ki = 2.0;              ///< integral gain on e_p [1/s³]; < kp kv for stability
  double integral_limit = 5.0;  ///< |ki ∫e_p| at most this [m/s²] (anti-windup)
  double integral_zone = 1.0;   ///< integrate only while |e_p| is below this [m] (anti-windup)
};

/// Time-coordination gains of Eq. (24).
struct CoordinationSpec {
  /// Consensus gain [1/s²]. A mode of Laplacian eigenvalue λ decays like the roots of
  /// s² + b s + a λ: with a = 2, b = 3 the line of 3 (λ = 1, 3) has its slowest mode at −1/s
  /// (roots −1, −2), all-to-all (λ = 3) decays at b/2 = 1.5/s.
  double a = 2.0;
  double b = 3.0;        ///< speed-tracking gain [1/s]
  double epsilon = 0.5;  ///< ε in ᾱ(e_p) [m/s]
  double alpha_gain = 1.0;  ///< scale of the along-track correction ᾱ
  bool enabled = true;
};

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
  SimulationSpec simulation;
  AirframeSpec airframe;
  VehicleModelSpec vehicle_model;  ///< defaults to the airframe's values
  AutopilotSpec autopilot;
  PathFollowingSpec path_following;
  CoordinationSpec coordination;
  /// `security: {pki: DIR}`: fly with DDS-Security, every process's credentials in this PKI
  /// (scripts/make_fleet_pki.sh), resolved relative to the file. $FLEET_SECURITY_DIR overrides it.
  std::optional<std::filesystem::path> security_pki;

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

/// The loader's bounds on sizes a process must hold in memory or count in: every time [s]; every
/// position coordinate (and obstacle radius) [m]; network.delay_ticks, and simulation.delay in
/// control periods; the control period dt_ctrl [s], and dt_ctrl / dt_phys physics steps per period.
inline constexpr double kMaxMissionSeconds = 1e6;
inline constexpr double kMaxMissionCoordinate = 1e7;
inline constexpr std::uint64_t kMaxDelayTicks = 10000;
inline constexpr double kMinControlPeriod = 1e-4;
inline constexpr double kMaxControlPeriod = 1.0;
inline constexpr double kMaxPhysicsSteps = 1e4;
/// Obstacle velocity components [m/s], avoidance.detection_range [m], disturbance force components [N].
inline constexpr double kMaxObstacleSpeed = 1e3;
inline constexpr double kMaxDetectionRange = 1e5;
inline constexpr double kMaxDisturbanceForce = 1e6;

/// Loads and validates a mission file. Throws MissionError naming file, key, value and range.
Mission LoadMission(const std::filesystem::path& file);

/// Parses mission YAML text; `origin` names it in messages and anchors relative paths.
Mission ParseMission(const std::string& yaml_text, const std::filesystem::path& origin);

}  // namespace fleet::mission
