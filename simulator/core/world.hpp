#pragma once
/// The simulated world without DDS: every vehicle's body, rate autopilot and sensors, the
/// obstacles and their sensing, the external disturbances, the command each vehicle flies and its
/// age, the autopilot's failsafe decision and position hold, and "advance one control period".
/// The simulator's DDS edge (simulator/dds/sim_node) only carries its inputs and outputs — plain
/// structs: commands in; a tick's measured states with their obstacle tracks, the truth and the
/// events out — and owns the clock (sim_clock.hpp). Plain C++ with Eigen; time is tick k, t_k = k dt_ctrl.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "simulator/core/command_check.hpp"
#include "simulator/core/obstacle_field.hpp"
#include "simulator/core/position_hold.hpp"
#include "simulator/core/quadrotor.hpp"
#include "simulator/core/sensor_model.hpp"
#include "simulator/core/sim_specs.hpp"
#include "simulator/core/thrust_rate_command.hpp"

namespace fleet::sim {

/// One vehicle as the mission gives it.
struct WorldVehicleSpec {
  std::uint16_t id = 0;                                        ///< unique
  AirframeSpec airframe;                                       ///< the simulated airframe
  Eigen::Vector3d initial_position = Eigen::Vector3d::Zero();  ///< spawn point, in hover [m]
  CommandBounds command_bounds;                                ///< what any of its commands can be
};

/// Everything the world is made of (the edge fills it from the mission).
struct WorldSpec {
  std::vector<WorldVehicleSpec> vehicles;
  AutopilotSpec autopilot;
  double dt_ctrl = 0.01;  ///< control period [s]
  double dt_phys = 0.001;  ///< physics step [s]
  std::uint64_t seed = 1;  ///< of every sensor's noise stream
  NoiseSpec noise;
  double delay = 0.0;  ///< state measurement delay [s]
  std::vector<ObstacleSpec> obstacles;
  ObstacleSensingSpec obstacle_sensing;
  std::vector<DisturbanceSpec> disturbances;
  /// A live vehicle whose newest command is older than this [s] is held on its autopilot's
  /// failsafe (simulation.overrun_budget). In lockstep every live vehicle's command answers the
  /// tick it flies (age 0), so only the realtime clock lets commands go stale.
  double overrun_budget = 0.03;
  PositionHoldGains hold;  ///< the autopilot's failsafe position hold
};

/// Where a vehicle is in the run.
enum class VehicleStatus {
  kLive,  ///< flies its commands (or its failsafe hold when they are stale)
  kLate,  ///< not in the run yet (late_vehicles: proceed): held where it was spawned until Join
  kLost,  ///< out of the run: its autopilot flies hover thrust and zero rates (loss of offboard link)
};

/// What one live vehicle is told at a tick.
struct VehicleMeasurement {
  std::size_t index = 0;  ///< the vehicle's index (mission order)
  std::uint16_t id = 0;
  MeasuredState state;      ///< noise and delay applied
  double t_measured = 0.0;  ///< when it was taken: t_k − age_ticks dt_ctrl [s]
  std::vector<ObstacleTrack> tracks;  ///< what its obstacle sensor reports, from its TRUE position at t_k
};

/// One vehicle's true state.
struct VehicleTruth {
  std::uint16_t id = 0;
  RigidBodyState state;
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();  ///< mean acceleration over the last period [m/s²]
  bool live = false;
};

enum class WorldEventKind {
  kOverrun,             ///< a live vehicle's commands went stale: its autopilot holds position
  kOverrunEnded,        ///< fresh commands again: it flies them
  kDisturbanceApplied,  ///< the external force on it changed to a non-zero force_W
  kDisturbanceEnded,    ///< ... to zero
  kObstaclesSensed,     ///< the set of obstacles it senses changed (obstacle_ids, mission order)
};

/// Something the edge reports (log and `events.csv`); allocated only when it happens.
struct WorldEvent {
  WorldEventKind kind = WorldEventKind::kOverrun;
  std::size_t vehicle = 0;  ///< index
  double t = 0.0;           ///< [s]
  double command_age = 0.0;                                ///< kOverrun: its newest command's age [s]
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();       ///< kDisturbance*: the force now [N]
  std::vector<std::uint16_t> obstacle_ids;                 ///< kObstaclesSensed
};

/// Per tick k the edge calls, in this order: Measure(k) (publish it), Fly(i, …) with each live
/// vehicle's answer, then (truth of t_k recorded) AdvancePeriod(k), which decides the failsafe
/// of every vehicle, applies the disturbances and integrates dt_ctrl with RK4 at dt_phys. The
/// sequence of calls fixes the result: a lockstep run is reproducible from its seed. Not
/// thread-safe (the edge holds its lock). Allocates nothing per tick once running, except for
/// an event.
class World {
 public:
  /// Throws std::invalid_argument on an invalid airframe, autopilot, noise, obstacle or sensing
  /// spec, a repeated vehicle id, or a non-positive dt or budget (start-up).
  explicit World(const WorldSpec& spec);

  std::size_t size() const { return vehicles_.size(); }
  std::optional<std::size_t> IndexOf(std::uint16_t id) const;
  std::uint16_t id(std::size_t i) const { return vehicles_[i].id; }
  VehicleStatus status(std::size_t i) const { return vehicles_[i].status; }
  bool live(std::size_t i) const { return vehicles_[i].status == VehicleStatus::kLive; }
  std::size_t live_count() const { return live_count_; }
  std::size_t late_count() const { return late_count_; }
  const CommandBounds& command_bounds(std::size_t i) const { return vehicles_[i].command_bounds; }
  const ObstacleField& obstacles() const { return obstacle_field_; }
  double dt_ctrl() const { return dt_ctrl_; }
  double TickTime(std::uint64_t k) const { return static_cast<double>(k) * dt_ctrl_; }

  // Lifecycle. A vehicle starts live.
  /// Live → lost; false if it was not live (nothing changes then: a late vehicle stays late).
  bool DeclareLost(std::size_t i);
  /// Live → late: the run starts without it; its autopilot holds it where it is now, at its heading.
  void StartLate(std::size_t i);
  /// Late → live: it flies its commands from this tick on.
  void Join(std::size_t i);

  // The tick.
  /// Tick k's measurement of every live vehicle, in index order. Call once per tick (each call
  /// draws the sensors' noise); valid until the next call. Emits kObstaclesSensed.
  const std::vector<VehicleMeasurement>& Measure(std::uint64_t k);
  /// Vehicle i's command answering tick `tick`: flown from the next period on, until another
  /// comes. Its age at tick k is (k − tick) dt_ctrl.
  void Fly(std::size_t i, std::uint64_t tick, const ThrustRateCommand& command);
  /// One control period from t_k: the failsafe decision of every vehicle (kOverrun,
  /// kOverrunEnded), the disturbances at t_k (kDisturbance*), then RK4.
  void AdvancePeriod(std::uint64_t k);

  // Output.
  VehicleTruth Truth(std::size_t i) const;
  /// The true states of the obstacles present at t_k (mission order); valid until the next call.
  const std::vector<ObstacleState>& ObstaclesAt(std::uint64_t k);
  /// The events since ClearEvents, in the order they happened.
  const std::vector<WorldEvent>& events() const { return events_; }
  void ClearEvents() { events_.clear(); }

  // The failsafe, as of the last AdvancePeriod.
  /// The command its autopilot flew: the vehicle's, its failsafe hold's, or hover (lost).
  const ThrustRateCommand& flown(std::size_t i) const { return vehicles_[i].flown; }
  /// The age of the live vehicle's newest command [s]; none before its first or when not live.
  std::optional<double> command_age(std::size_t i) const { return vehicles_[i].command_age; }
  /// Whether its autopilot holds position and heading (stale commands, or late).
  bool held(std::size_t i) const { return vehicles_[i].hold_point_W.has_value(); }
  std::uint64_t overruns(std::size_t i) const { return vehicles_[i].overruns; }  ///< episodes
  std::uint64_t overruns() const { return overruns_; }                           ///< all vehicles
  std::uint64_t held_ticks() const { return held_ticks_; }  ///< live vehicle-periods flown on the hold

 private:
  struct Vehicle {
    std::uint16_t id;
    Quadrotor body;
    SensorModel sensors;
    PositionHold hold;                              ///< its autopilot's failsafe, on its own airframe
    CommandBounds command_bounds;
    std::optional<ObstacleSensor> obstacle_sensor;  ///< only when the world has obstacles
    VehicleStatus status = VehicleStatus::kLive;
    ThrustRateCommand command;                      ///< its newest command (hover at the start)
    std::optional<std::uint64_t> command_tick;      ///< the tick it answered; none before the first
    std::optional<double> command_age;
    std::optional<Eigen::Vector3d> hold_point_W;    ///< held here while stale or late
    double hold_yaw = 0.0;                          ///< at this heading [rad]
    ThrustRateCommand flown;                        ///< what the autopilot flew in the last period
    Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
    Eigen::Vector3d disturbance_W = Eigen::Vector3d::Zero();  ///< the external force now applied [N]
    std::vector<std::uint16_t> sensed_ids;          ///< the obstacles it sensed at the last tick
    std::uint64_t overruns = 0;
  };

  /// The failsafe decision for vehicle v at tick k: the command its autopilot flies this period.
  ThrustRateCommand Autopilot(std::size_t i, std::uint64_t k, double t);
  /// Its failsafe holds it from now on where it is, at the heading it has.
  static void HoldHere(Vehicle& v);
  static ThrustRateCommand Hold(const Vehicle& v);
  /// kObstaclesSensed when the tracks' ids differ from the last tick's.
  void NoteSensed(std::size_t i, const std::vector<ObstacleTrack>& tracks, double t);
  void ApplyDisturbance(std::size_t i, double t);

  double dt_ctrl_;
  double dt_phys_;
  double overrun_budget_;
  ObstacleField obstacle_field_;
  std::vector<DisturbanceSpec> disturbances_;
  std::vector<Vehicle> vehicles_;
  std::map<std::uint16_t, std::size_t> index_of_;
  std::size_t live_count_ = 0;
  std::size_t late_count_ = 0;
  std::uint64_t overruns_ = 0;
  std::uint64_t held_ticks_ = 0;
  std::vector<VehicleMeasurement> measurements_;
  std::vector<ObstacleState> obstacle_states_;
  std::vector<WorldEvent> events_;
};

}  // namespace fleet::sim
