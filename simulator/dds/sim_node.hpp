#pragma once
/// The simulator's DDS edge: owns the clock (lockstep or realtime), publishes ticks with the
/// measured states and the truth for the recorder, collects the vehicles' commands, integrates.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "fleet/lockstep.h"
#include "fleet/lockstepPubSubTypes.h"
#include "fleet/status.h"
#include "fleet/statusPubSubTypes.h"
#include "fleet/trajectory.h"
#include "fleet/trajectoryPubSubTypes.h"
#include "idl/transport/participant.hpp"
#include "idl/transport/rejection_log.hpp"
#include "config/loader/mission.hpp"
#include "simulator/core/command_check.hpp"
#include "simulator/core/obstacle_field.hpp"
#include "simulator/core/quadrotor.hpp"
#include "simulator/core/sensor_model.hpp"
#include "vehicle/core/path_following_controller.hpp"

namespace fleet::sim {

struct SimOptions {
  bool wait_for_recorder = false;   ///< do not tick before a recorder reads the truth topic
  std::optional<std::string> stats_file;  ///< JSON with the measured real-time factor
  // Test faults: packets lost on the best-effort lockstep topics (the first copy only).
  std::vector<std::uint64_t> drop_ticks;     ///< ticks whose first write is skipped
  std::vector<std::uint64_t> drop_commands;  ///< ticks whose first answer of each vehicle is dropped
};

class SimNode {
 public:
  SimNode(const mission::Mission& mission, int domain_id, SimOptions options);

  /// Runs the whole simulation; 0 when it ran to its end, 1 when it could not start, 130 when
  /// stopped by a signal, dds_edge::kExitRejoin when a DDS-Security handshake hung before the
  /// start (main() makes the node again: Participant::StuckHandshakes).
  int Run(const std::atomic<bool>& stop);

 private:
  struct Vehicle {
    std::uint16_t id;
    Quadrotor body;
    SensorModel sensors;
    bool alive = true;
    ThrustRateCommand command;          ///< applied during the next period
    std::optional<fleet::GuidanceRecord> guidance;  ///< sent with the command, forwarded to the recorder
    Eigen::Vector3d a_W = Eigen::Vector3d::Zero();  ///< acceleration over the last period
    Eigen::Vector3d disturbance_W = Eigen::Vector3d::Zero();  ///< external force now applied [N]
    fleet::RadioState radio;  ///< world radio: its coordination state, delivered with the next tick
    vehicle::PathFollowingController failsafe;        ///< the autopilot's position hold (overrun)
    std::optional<Eigen::Vector3d> hold_point_W;      ///< held while its commands are stale
    std::uint64_t overruns = 0;
    /// Its obstacle sensor; only when the mission has obstacles (else nothing changes).
    std::optional<ObstacleSensor> obstacle_sensor;
    std::vector<std::uint16_t> sensed_ids;  ///< the obstacles it sensed at the last tick (an event on change)
    CommandBounds command_bounds;           ///< what any of its commands can be (command_check.hpp)
    /// simulation.late_vehicles: proceed: not ready at the start; its autopilot holds it where it
    /// was spawned (hold_point_W) until it says it is ready, then it joins at the next tick.
    bool waiting_to_join = false;
    bool join_ready = false;  ///< its newest status says ready (guarded by mutex_)
  };

  // Listener side (guarded by mutex_).
  void OnCommand(const fleet::VehicleCommand& command);
  void OnStatus(const fleet::VehicleStatus& status);
  void OnTrajectory(const fleet::Trajectory& trajectory);

  bool WaitUntilReady(const std::atomic<bool>& stop);
  bool rejoin_ = false;  ///< WaitUntilReady gave up on a hung handshake
  // The clock, all with mutex_ held. BeginTick publishes tick k (lockstep: and awaits every live
  // vehicle's answer); EndTick applies the commands, records, integrates one period and, in
  // lockstep, begins the next tick.
  void BeginTick();
  void EndTick();
  /// Lockstep: the vehicles that did not answer the current tick within vehicle_timeout.
  void DeclareSilentLost();
  /// Realtime: a vehicle whose newest command is older than the overrun budget is held on its
  /// autopilot's failsafe (position hold where it went stale), with an `overrun` event.
  void HoldOverrunVehicles(double t);
  /// The autopilot's failsafe: v's command holds v.hold_point_W, from v's own true state.
  void HoldPosition(Vehicle& v);
  /// With simulation.late_vehicles: proceed, a vehicle not ready by startup_timeout.
  void StartWithoutVehicle(Vehicle& v);
  /// Late vehicles that are ready now join: live, and awaited from this tick on.
  void JoinLateVehicles(double t);
  /// Realtime: the vehicles whose newest command is older than vehicle_timeout.
  void DeclareLongSilentLost(double t);
  void DeclareLost(Vehicle& vehicle, double t, const std::string& reason);
  void PublishTick(std::uint64_t k, double t, bool final_tick);
  /// The set of obstacles vehicle v senses changed: remembered, logged and an `obstacles_sensed` event.
  void ReportSensed(Vehicle& v, const std::vector<ObstacleTrack>& tracks, double t);
  /// Writes the current tick message again, unchanged (the lockstep topics are best effort).
  void ResendTick(std::chrono::steady_clock::time_point now);
  /// After the final tick: resends it until every live vehicle answered it, or a timeout.
  void AwaitFinalAcks(std::unique_lock<std::mutex>& lock, const std::atomic<bool>& stop);
  /// Appends every vehicle's state at tick k to the truth batch, and the true state of every
  /// obstacle present at t; writes the batch when full.
  void RecordTruth(std::uint64_t k, double t);
  void FlushTruth();
  void PublishEvent(double t, const std::string& event, const std::string& detail);
  void WriteStats(double rtf, double sim_seconds, double wall_seconds) const;

  const mission::Mission& mission_;
  SimOptions options_;
  ObstacleField obstacle_field_;                  ///< the mission's obstacles (may be empty)
  std::vector<ObstacleState> obstacle_states_;    ///< RecordTruth's scratch, reserved
  std::vector<Vehicle> vehicles_;
  std::map<std::uint16_t, std::size_t> index_of_;
  std::uint64_t record_every_ = 1;
  std::size_t live_count_ = 0;
  std::size_t late_count_ = 0;  ///< vehicles waiting to join (late_vehicles: proceed)

  struct CommandSlot {
    std::optional<std::uint64_t> tick;  ///< tick of the newest command received
    ThrustRateCommand command;
    fleet::GuidanceRecord guidance;
    fleet::RadioState radio;
    std::chrono::steady_clock::time_point received;
  };
  struct ClockState {
    std::uint64_t k = 0;             ///< current tick
    std::uint64_t ticks = 0;         ///< ticks in the run
    double duration = 0.0;           ///< [s]
    bool finished = false;
    std::chrono::steady_clock::time_point wall_start, next_progress, deadline;
    std::chrono::steady_clock::time_point sent_at;  ///< last write of the current tick
    bool paused = false;                            ///< paced lockstep: the next tick waits for `due`
    std::chrono::steady_clock::time_point due;
    std::optional<std::chrono::steady_clock::time_point> steady_wall_start;  ///< real-time factor from here
    std::uint64_t steady_tick = 0;
  };

  std::mutex mutex_;                      ///< guards the clock, the vehicles and the slots
  std::condition_variable clock_done_;
  ClockState clock_;
  std::vector<CommandSlot> slots_;        ///< by vehicle index
  std::size_t awaited_count_ = 0;         ///< live vehicles that have not answered it yet
  std::vector<bool> awaiting_;            ///< by vehicle index: still to answer awaited_tick_
  std::vector<bool> ready_;               ///< by vehicle index
  bool recorder_ready_ = false;           ///< the recorder holds every vehicle's plan
  std::map<std::uint16_t, double> plan_durations_;
  std::uint64_t unknown_commands_ = 0;
  std::vector<double> command_ages_;      ///< realtime: age of every command applied [s]
  std::uint64_t overruns_ = 0;            ///< overrun episodes, all vehicles
  std::uint64_t held_ticks_ = 0;          ///< vehicle-ticks flown on the failsafe hold
  std::uint64_t late_ticks_ = 0;          ///< realtime: ticks the clock itself ended late
  std::uint64_t resent_ticks_ = 0;        ///< lockstep: ticks written again (lost tick or command)
  std::optional<std::uint64_t> final_tick_;  ///< set once the final tick is out
  std::vector<bool> final_acked_;         ///< by vehicle index: answered the final tick
  std::size_t final_acks_ = 0;
  std::set<std::pair<std::uint64_t, std::size_t>> dropped_;  ///< test faults done: (tick, vehicle index or npos)
  /// Test fault: whether this copy is lost (once per tick and vehicle index; npos: the tick).
  bool DropOnce(const std::vector<std::uint64_t>& ticks, std::uint64_t k, std::size_t index);

  /// Commands refused by CheckCommand (from the future, beyond what a vehicle can ask).
  dds_edge::RejectionLog command_rejections_{"fleet/vehicle_command (command checks)"};

  fleet::SimTick tick_message_;   ///< reused every tick
  fleet::SimTruth truth_message_;  ///< the batch being filled
  int truth_batch_ticks_ = 0;

  dds_edge::Participant participant_;
  dds_edge::Writer<fleet::SimTick, fleet::SimTickPubSubType> tick_writer_;
  dds_edge::Writer<fleet::SimTruth, fleet::SimTruthPubSubType> truth_writer_;
  dds_edge::Writer<fleet::Event, fleet::EventPubSubType> event_writer_;
  dds_edge::Reader<fleet::VehicleCommand, fleet::VehicleCommandPubSubType> command_reader_;
  // Read only during the start-up handshake, then deleted: per-tick statuses are for the recorder.
  std::unique_ptr<dds_edge::Reader<fleet::VehicleStatus, fleet::VehicleStatusPubSubType>> status_reader_;
  // Also only during start-up: the recorder's "recorder_ready" (it holds every plan).
  std::unique_ptr<dds_edge::Reader<fleet::Event, fleet::EventPubSubType>> event_reader_;
  dds_edge::Reader<fleet::Trajectory, fleet::TrajectoryPubSubType> trajectory_reader_;
};

}  // namespace fleet::sim
