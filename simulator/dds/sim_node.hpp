#pragma once
/// The simulator's DDS edge: carries the world (simulator/core/world.hpp) and its clock
/// (simulator/core/sim_clock.hpp) over DDS — publishes ticks with the measured states and the
/// truth for the recorder, collects the vehicles' commands, and runs the start-up handshake.

#include <atomic>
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
#include "simulator/core/sim_clock.hpp"
#include "simulator/core/thrust_rate_command.hpp"
#include "simulator/core/world.hpp"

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
  /// The newest command received from a vehicle (guarded by mutex_).
  struct CommandSlot {
    std::optional<std::uint64_t> tick;  ///< tick of the newest command received
    ThrustRateCommand command;
    fleet::GuidanceRecord guidance;
    fleet::RadioState radio;
    WallClock::time_point received;
  };
  /// What the edge keeps of vehicle i beside the world (by vehicle index, guarded by mutex_).
  struct Link {
    CommandSlot slot;
    bool ready = false;  ///< its newest status says ready (start-up; a late vehicle's join)
    std::optional<fleet::GuidanceRecord> guidance;  ///< sent with the command flown, forwarded to the recorder
    fleet::RadioState radio;  ///< world radio: its coordination state, delivered with the next tick
    bool final_acked = false;  ///< answered the final tick
  };
  /// Start-up: who is ready, has a plan, and is matched, at one look.
  struct Readiness {
    std::vector<std::size_t> missing;  ///< vehicles not ready (indices)
    std::size_t with_plan = 0;         ///< vehicles whose plan the simulator holds
    std::set<std::string> unmatched;   ///< ready vehicles whose tick reader or command writer is not matched
    bool recorder = false;             ///< a recorder holds every plan (or none is awaited)
  };

  /// The tick and truth messages get their room once (the tick path does not allocate).
  void ReserveMessages();

  // Listener side (each takes mutex_).
  void OnCommand(const fleet::VehicleCommand& command);
  void OnRecorderEvent(const fleet::Event& event);
  void OnStatus(const fleet::VehicleStatus& status);
  void OnTrajectory(const fleet::Trajectory& trajectory);

  // Stage 1, the start-up handshake: every vehicle ready with its plan and matched, the recorder
  // ready; at startup_timeout the missing are lost or start late.
  bool WaitUntilReady(const std::atomic<bool>& stop);
  bool HandshakeHangs(const std::set<std::string>& fleet_names);
  Readiness LookAtReadiness();
  /// Past startup_timeout: false (cannot start), true (start without the missing), or nullopt
  /// (keep waiting for the ready vehicles' readers and writers).
  std::optional<bool> StartAfterTimeout(const Readiness& r);
  void ReportWaiting(const Readiness& r) const;
  /// After a failed start-up: run_end, and the exit status.
  int NotStarted(const std::atomic<bool>& stop);
  /// With simulation.late_vehicles: proceed, a vehicle not ready by startup_timeout.
  void StartWithoutVehicle(std::size_t i);
  /// The run's length from the plans; the start-up readers dropped; run_start; the clock started.
  void BeginRun();

  // Stage 2, the run loop, with mutex_ held. BeginTick publishes tick k (lockstep: and awaits
  // every live vehicle's answer); EndTick flies the commands, records, advances the world one
  // period and moves the clock on (lockstep: begins the next tick, unless paced).
  void RunLockstep(const std::atomic<bool>& stop);
  void RunRealtime(const std::atomic<bool>& stop);
  void BeginTick();
  void EndTick();
  /// The commands that answer tick k (lockstep: exactly k; realtime: the newest) go to the world.
  void ApplyCommands(std::uint64_t k);
  /// Late vehicles that are ready now join: live, and awaited from this tick on.
  void JoinLateVehicles();
  /// Lockstep: the vehicles that did not answer the current tick within vehicle_timeout.
  void DeclareSilentLost();
  /// Realtime: the vehicles whose newest command is older than vehicle_timeout.
  void DeclareLongSilentLost();
  void DeclareLost(std::size_t i, double t, const std::string& reason);
  /// Publishes the current tick: the measured states of the live vehicles and their tracks.
  void PublishTick(bool final_tick);
  /// Writes the current tick message again, unchanged (the lockstep topics are best effort).
  void ResendTick(WallClock::time_point now);
  /// The world's events (overruns, disturbances, obstacles sensed): logged and published.
  void PublishWorldEvents();
  void ReportProgress(double t);
  /// Appends every vehicle's state at tick k to the truth batch, and the true state of every
  /// obstacle present at t_k; writes the batch when full.
  void RecordTruth(std::uint64_t k);
  void FlushTruth();

  // Stage 3, shutdown: the final tick (acknowledged), run_end, the figures.
  int Shutdown(const std::atomic<bool>& stop);
  /// After the final tick: resends it until every live vehicle answered it, or a timeout.
  void AwaitFinalAcks(std::unique_lock<std::mutex>& lock, const std::atomic<bool>& stop);
  void WriteStats(const RealTimeFactor& rate) const;

  void PublishEvent(double t, const std::string& event, const std::string& detail);
  /// Test fault: whether this copy is lost (once per tick and vehicle index; npos: the tick).
  bool DropOnce(const std::vector<std::uint64_t>& ticks, std::uint64_t k, std::size_t index);

  const mission::Mission& mission_;
  SimOptions options_;
  std::uint64_t record_every_ = 1;

  std::mutex mutex_;  ///< guards the world, the clock and the links
  std::condition_variable clock_done_;
  World world_;
  // The clock: one of the two, and clock_ pointing at it.
  std::optional<LockstepClock> lockstep_;
  std::optional<RealtimeClock> realtime_;
  TickClock* clock_ = nullptr;
  std::vector<Link> links_;  ///< by vehicle index (made before the participant is enabled)

  bool rejoin_ = false;          ///< WaitUntilReady gave up on a hung handshake
  bool fleet_lost_ = false;      ///< lockstep: the run ended because no vehicle was left
  bool recorder_ready_ = false;  ///< the recorder holds every vehicle's plan
  std::map<std::uint16_t, double> plan_durations_;
  std::uint64_t unknown_commands_ = 0;
  std::vector<double> command_ages_;  ///< realtime: age of every command applied [s]
  std::uint64_t resent_ticks_ = 0;    ///< ticks written again (lost tick or command)
  std::optional<std::uint64_t> final_tick_;  ///< set once the final tick is out
  std::size_t final_acks_ = 0;
  std::set<std::pair<std::uint64_t, std::size_t>> dropped_;  ///< test faults done: (tick, vehicle index or npos)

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
