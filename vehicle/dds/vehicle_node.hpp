#pragma once
/// The vehicle's DDS edge: receives its trajectory and the simulator's ticks, runs the guidance
/// core once per tick and answers with a thrust + body-rate command and a status.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <future>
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
#include "vehicle/dds/coordination_link.hpp"
#include "vehicle/core/avoidance_supervisor.hpp"
#include "vehicle/core/guidance_core.hpp"
#include "vehicle/core/input_guard.hpp"
#include "vehicle/core/shared_pace.hpp"

namespace fleet::vehicle {

class VehicleNode {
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

  /// The trajectory reader's validator: the sample on its own (dds_edge::Validate), and this
  /// vehicle's against the mission (mission::CheckReceivedPlan). Another vehicle's plan passes
  /// (OnTrajectory ignores it).
  std::optional<std::string> CheckTrajectory(const fleet::Trajectory& message) const;

  /// Samples refused by the vehicle's own checks so far (ticks, obstacle tracks).
  std::uint64_t rejected_ticks() const { return tick_rejections_.count(); }
  std::uint64_t rejected_tracks() const { return track_rejections_.count(); }

 private:
  struct PendingTrajectory {
    planner::Trajectory trajectory;
    std::uint32_t plan_id = 0;
  };

  void ApplyPendingTrajectory(double t);
  /// Hands the others' plans of the plan flown to the avoidance (guidance_mutex_ held).
  void UpdateFleetPlans();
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
  /// Logs and events on the edges of the core's flags (once each, not every tick).
  void ReportTransitions(double t, const GuidanceOutput& out);
  /// Before the clock runs: whether this vehicle holds a valid trajectory (start-up handshake).
  void PublishReadiness();
  /// Collision avoidance at one tick: files the tracks this vehicle senses, applies a detour that
  /// is due, runs the supervisor (which may start a detour job), publishes its notices.
  void StepAvoidance(const fleet::SimTick& tick, const fleet::MeasuredState* own, bool started);
  /// A detour due at this tick: waits for it in lockstep (the same tick every run), applies it if
  /// the target has not reached its start, announces it (event, fleet/replan).
  void ApplyDueReplan(const fleet::SimTick& tick);
  /// Logs (and, for another vehicle's request, an event) when the pace request held changed.
  void ReportPace(double t, const PaceRequest& before);
  void PublishEvent(double t, const std::string& event, const std::string& detail);

  const mission::Mission& mission_;
  const mission::VehicleSpec& spec_;
  const std::uint16_t id_;
  const std::string name_;
  // The DDS radio on a participant of its own (DdsRadioHasOwnParticipant), decided once.
  const bool own_radio_participant_;
  const std::set<std::string> fleet_names_;  // the fleet's participants (StuckHandshakes)

  // Guidance state, guarded by guidance_mutex_ (ticks arrive on the DDS delivery thread).
  std::mutex guidance_mutex_;
  GuidanceCore core_;
  SharedPace pace_;  // the fleet's desired pace (speed adjustment, Eq. 30), relayed by the link
  AvoidanceSupervisor avoidance_;
  // The detour being computed off the control path, applied at replan_apply_tick_.
  std::future<DetourPlan> replan_future_;
  std::uint64_t replan_apply_tick_ = 0;
  std::uint16_t replan_obstacle_ = 0;
  double replan_gamma_start_min_ = 0.0;   // the target must not have passed this when it is applied
  std::uint32_t plan_generation_ = 0;     // counts the planner's plans applied
  std::uint32_t replan_generation_ = 0;   // the plan the pending detour was computed on
  bool replan_late_reported_ = false;
  std::uint32_t replans_ = 0;
  bool warned_no_trajectory_ = false;
  bool warned_no_state_ = false;
  bool overrun_ = false;              // realtime: the tick being handled is older than the budget
  bool realtime_priority_ = false;    // realtime: the tick thread's priority was set
  std::optional<double> stall_at_;    // test fault: sleep once at this simulation time
  double stall_for_ = 0.0;
  std::uint32_t plan_id_ = 0;
  double mission_start_ = 0.0;        // of the current tick (γ_d in the record)
  GuidanceMode last_mode_ = GuidanceMode::kWaiting;
  std::vector<std::uint16_t> live_;   // live vehicles of the current tick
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

  // The pending trajectory, filled by its listener (lock order: guidance_mutex_, then mutex_).
  std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<PendingTrajectory> pending_trajectory_;
  // The other vehicles' plans (newest each), for sizing detours by the free space.
  std::map<std::uint16_t, PendingTrajectory> fleet_plans_;
  bool fleet_plans_changed_ = false;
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
  std::unique_ptr<CoordinationLink> coordination_;  // null when coordination is off
  dds_edge::Reader<fleet::SimTick, fleet::SimTickPubSubType> tick_reader_;
};

}  // namespace fleet::vehicle
