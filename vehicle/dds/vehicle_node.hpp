#pragma once
/// The vehicle's DDS adapter: receives its trajectory and the simulator's ticks, converts them for
/// the onboard stack (vehicle/core/onboard_stack.hpp, which holds all the vehicle's logic), runs it
/// once per tick and answers with its thrust + body-rate command and guidance record; publishes
/// its events, readiness and detours.

#include <atomic>
#include <condition_variable>
#include <cstdint>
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
#include "fleet/task.h"
#include "fleet/taskPubSubTypes.h"
#include "fleet/trajectory.h"
#include "fleet/trajectoryPubSubTypes.h"
#include "idl/transport/participant.hpp"
#include "idl/transport/rejection_log.hpp"
#include "config/loader/mission.hpp"
#include "vehicle/dds/coordination_link.hpp"
#include "vehicle/core/input_guard.hpp"
#include "vehicle/core/onboard_stack.hpp"

namespace fleet::vehicle {

class VehicleNode final : private OnboardSink {
 public:
  /// Throws mission::MissionError for an id the mission does not name, dds_edge::DdsError when
  /// DDS entities cannot be made.
  /// `radio`: how coordination messages travel (the world radio in lockstep, DDS in realtime).
  /// `stall_at`: a test's fault — at the first tick at or after this simulation time [s] the
  /// tick handler sleeps `stall_for` [s], as an overloaded machine would make it.
  VehicleNode(const mission::Mission& mission, std::uint16_t id, int domain_id, RadioKind radio,
              std::optional<double> stall_at = std::nullopt, double stall_for = 0.0);

  /// Runs until the simulator's final tick (0), until `stop` (0), or until the simulator
  /// declares this vehicle lost (2); dds_edge::kExitRejoin when a DDS-Security handshake hung
  /// before the clock started (main() makes the node again: Participant::StuckHandshakes).
  int Run(const std::atomic<bool>& stop);

  // The DDS listeners' entry points (tests call them directly): a trajectory, a tick. A tick
  // first passes the TickGuard (input_guard.hpp): a refused one is counted and logged, and
  // changes nothing.
  void OnTrajectory(const fleet::Trajectory& message);
  void OnTick(const fleet::SimTick& tick);
  /// A task from fleet/task: this vehicle's are filed into the stack (planned at their tick).
  void OnTask(const fleet::TaskCommand& command);
  /// The task reader's origin check: only the ground station may task a vehicle. A task for this
  /// vehicle from any other partition is refused with the reason (answered at the next tick).
  std::optional<std::string> CheckTaskOrigin(const fleet::TaskCommand& command, const std::string& partition);
  /// task_received: the ground station's tool knows the vehicle heard it (the answer comes at its tick).
  void AcknowledgeTask(const fleet::TaskCommand& command);

  /// The trajectory reader's validator: the sample on its own (dds_edge::Validate), and this
  /// vehicle's against the mission (mission::CheckReceivedPlan). Another vehicle's plan passes
  /// (OnTrajectory ignores it).
  std::optional<std::string> CheckTrajectory(const fleet::Trajectory& message) const;

  /// Samples refused by the vehicle's own checks so far (ticks, obstacle tracks).
  std::uint64_t rejected_ticks() const { return tick_rejections_.count(); }
  std::uint64_t rejected_tracks() const { return track_rejections_.count(); }

 private:
  /// Handles one tick (guidance_mutex_ held); returns false when the run is over for this vehicle.
  bool Step(const fleet::SimTick& tick, int& exit_code);
  /// This vehicle's position in the tick's live list (and states), or nullopt when it is not live.
  std::optional<std::size_t> OwnSlot(const fleet::SimTick& tick);
  /// The final tick is answered (with its tick number) so the simulator knows it arrived.
  void AnswerFinalTick(const fleet::SimTick& tick);
  /// The guidance record sent with every command (the simulator forwards it to the recorder);
  /// `out` null: the waiting record of the start-up handshake.
  void FillGuidance(fleet::GuidanceRecord& guidance, std::uint64_t tick, double t, const GuidanceOutput* out) const;
  /// Realtime: the age of the tick being handled against the overrun budget (events on the edges).
  void CheckTickAge(const fleet::SimTick& tick);
  /// Before the clock runs: whether this vehicle holds a valid trajectory (start-up handshake).
  void PublishReadiness();
  void PublishEvent(double t, const std::string& event, const std::string& detail);

  // OnboardSink: the stack's events, logs, refused tracks and detours.
  void Event(double t, const std::string& event, const std::string& detail) override { PublishEvent(t, event, detail); }
  void Log(LogLevel level, const std::string& message) override;
  void TrackRejected(const std::string& why) override { track_rejections_.Reject(why); }
  void Replanned(std::uint64_t tick, const planner::Trajectory& flown) override;

  const mission::Mission& mission_;
  const mission::VehicleSpec& spec_;
  const std::uint16_t id_;
  const std::string name_;
  // The DDS radio on a participant of its own (DdsRadioHasOwnParticipant), decided once.
  const bool own_radio_participant_;
  const std::set<std::string> fleet_names_;  // the fleet's participants (StuckHandshakes)

  // The onboard stack, guarded by guidance_mutex_ (ticks arrive on the DDS delivery thread;
  // plans are filed into it from the listener thread, which it guards itself).
  std::mutex guidance_mutex_;
  OnboardStack stack_;
  bool overrun_ = false;              // realtime: the tick being handled is older than the budget
  bool realtime_priority_ = false;    // realtime: the tick thread's priority was set
  std::optional<double> stall_at_;    // test fault: sleep once at this simulation time
  double stall_for_ = 0.0;
  double mission_start_ = 0.0;        // of the current tick (γ_d in the record)
  std::vector<std::uint16_t> live_;   // live vehicles of the current tick
  std::vector<ObstacleTrack> tracks_;  // the current tick's tracks, converted (reserved)
  // The answer to the newest tick, reused every tick (no allocation) and written again when the
  // simulator repeats that tick (the lockstep topics are best effort: the first copy was lost).
  fleet::VehicleCommand command_;
  std::optional<std::uint64_t> answered_tick_;
  bool joined_ = false;          ///< a tick listed this vehicle live (guidance_mutex_)
  bool waiting_logged_ = false;  ///< said once that the run started without it
  std::size_t own_slot_ = 0;  // this vehicle's position in the last tick's live list
  // The tick checks against the mission and the ticks acted on (guarded by guidance_mutex_).
  TickGuard tick_guard_;
  std::vector<std::uint16_t> state_ids_;  // a tick's state ids (reserved: no allocation per tick)
  dds_edge::RejectionLog tick_rejections_{"fleet/sim_tick (tick checks)"};
  dds_edge::RejectionLog track_rejections_{"fleet/sim_tick (obstacle tracks)"};

  // Wakes Run when a plan arrives or the run ends.
  std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<bool> ticking_{false};   // the first tick has arrived
  // Steady-clock time of the newest tick [ns]: the simulator owns the clock, so a silence longer
  // than simulation.clock_timeout means it is gone (killed, crashed, cut off).
  std::atomic<std::int64_t> last_tick_ns_{0};
  std::atomic<double> last_tick_t_{0.0};  // its simulation time [s]
  std::atomic<bool> finished_{false};  // final tick, or this vehicle was declared lost
  std::atomic<int> exit_code_{0};

  // DDS entities are declared last so they are destroyed first (readers before the data their
  // listeners touch; the participant after its readers and writers).
  dds_edge::Participant participant_;
  dds_edge::Writer<fleet::VehicleCommand, fleet::VehicleCommandPubSubType> command_writer_;
  dds_edge::Writer<fleet::VehicleStatus, fleet::VehicleStatusPubSubType> status_writer_;
  dds_edge::Writer<fleet::Event, fleet::EventPubSubType> event_writer_;
  dds_edge::Writer<fleet::Trajectory, fleet::TrajectoryPubSubType> replan_writer_;
  dds_edge::Reader<fleet::Trajectory, fleet::TrajectoryPubSubType> trajectory_reader_;
  dds_edge::Reader<fleet::TaskCommand, fleet::TaskCommandPubSubType> task_reader_;
  std::unique_ptr<CoordinationLink> coordination_;  // null when coordination is off
  dds_edge::Reader<fleet::SimTick, fleet::SimTickPubSubType> tick_reader_;
};

}  // namespace fleet::vehicle
