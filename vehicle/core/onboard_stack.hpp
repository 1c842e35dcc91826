#pragma once
/// The vehicle's onboard stack, DDS-free: one object that takes a tick in (the measured state, the
/// obstacle tracks sensed, the neighbours' virtual times, the plans received) and gives a command,
/// its guidance record and events out. It wires the guidance core, the fleet's shared pace,
/// collision avoidance and the detour job; the DDS node (vehicle/dds/vehicle_node.hpp) only
/// converts samples and talks to the coordination link. Tests drive this class as fleet_vehicle
/// does.
///
/// A tick is two calls, because the coordination link sits between them:
///   BeginTick(t, mission_start)   → whether the mission has started for this vehicle;
///   (the link delivers the neighbours' messages: their γ_j, and pace requests into pace())
///   Step(input)                   → the command (GuidanceOutput), events through the sink.
///
/// Detours are computed by a DetourExecutor (injected): synchronously in lockstep, so that a
/// detour is applied at its stated tick in every run; on a worker thread in realtime, off the
/// control path.

#include <cstdint>
#include <functional>
#include <future>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/trajectory.hpp"
#include "vehicle/core/avoidance_supervisor.hpp"
#include "vehicle/core/guidance_core.hpp"
#include "vehicle/core/obstacle_tracker.hpp"
#include "vehicle/core/shared_pace.hpp"
#include "vehicle/core/task_leg.hpp"

namespace fleet::vehicle {

/// Runs detour jobs (ReplanJob::Run, a pure function of the job) and hands back their result.
class DetourExecutor {
 public:
  virtual ~DetourExecutor() = default;
  /// The job's result, or its exception, through the future. May throw when it cannot start the
  /// job at all (no thread to be had): the detour is then refused, and nothing flies differently.
  virtual std::future<DetourPlan> Submit(ReplanJob job) = 0;
  /// A task's leg (PlanTaskLeg, a pure function of its inputs), the same way; by default on the
  /// calling thread.
  virtual std::future<TaskLeg> SubmitTask(std::function<TaskLeg()> job);
};

/// Runs the job at once, on the calling thread (lockstep: the same tick in every run).
class InlineDetourExecutor final : public DetourExecutor {
 public:
  std::future<DetourPlan> Submit(ReplanJob job) override;
};

/// Runs the job on a thread of its own (realtime: the certified checks take up to a millisecond).
class AsyncDetourExecutor final : public DetourExecutor {
 public:
  std::future<DetourPlan> Submit(ReplanJob job) override;
  std::future<TaskLeg> SubmitTask(std::function<TaskLeg()> job) override;
};

enum class LogLevel { kInfo, kWarn, kError };

/// Where the stack's events and log lines go (the DDS node publishes and logs them).
class OnboardSink {
 public:
  virtual ~OnboardSink() = default;
  /// An event for events.csv (fleet/event).
  virtual void Event(double t, const std::string& event, const std::string& detail) = 0;
  virtual void Log(LogLevel level, const std::string& message) = 0;
  /// An obstacle track refused by the tick checks (input_guard.hpp), with the reason.
  virtual void TrackRejected(const std::string& why) = 0;
  /// A detour was applied at `tick`: the trajectory now flown (for the record, plan_<tick>.json).
  virtual void Replanned(std::uint64_t tick, const planner::Trajectory& flown) = 0;
};

struct OnboardParams {
  std::uint16_t id = 0;
  GuidanceParams guidance;
  AvoidanceParams avoidance;
  /// Hovered until the mission starts (exact, unlike a noisy measurement): the spawn point.
  Eigen::Vector3d hold_point = Eigen::Vector3d::Zero();
  /// The mission has obstacles: collision avoidance runs (else it costs nothing).
  bool avoid_obstacles = false;
  /// Keep the other vehicles' plans (temporal deconfliction: a detour may use the free space).
  bool keep_fleet_plans = false;
  /// Tasks given in flight (task_leg.hpp): how their legs are planned and certified.
  TaskLegParams tasks;
  /// The vehicles of the mission, this one included: a task's leg is certified against all the
  /// others' plans, so it is refused while some are unknown.
  std::size_t fleet_size = 1;
};

/// One tick's input besides the neighbours' messages.
struct OnboardInput {
  std::uint64_t tick = 0;
  double t = 0.0;              ///< simulation time [s]
  double mission_start = 0.0;  ///< [s]
  bool lockstep = true;        ///< the detour due waits for its job in lockstep only
  const VehicleState* state = nullptr;  ///< own measured state; null: none this tick
  double state_age = 0.0;               ///< [s]
  /// The obstacle tracks sensed with the state (present ones), checked here against t.
  const std::vector<ObstacleTrack>* tracks = nullptr;
  GammaSpan neighbours;  ///< the neighbours' γ_j usable at this tick (empty before the start)
};

class OnboardStack {
 public:
  /// Throws std::invalid_argument for invalid parameters (the cores' own checks).
  OnboardStack(const OnboardParams& params, std::unique_ptr<DetourExecutor> executor, OnboardSink& sink);

  // Plans arrive on another thread (the DDS listener): filed here, applied at the next tick.
  /// This vehicle's plan; an older or equal plan id than the newest filed is ignored.
  void ReceivePlan(planner::Trajectory trajectory, std::uint32_t plan_id);
  /// Another vehicle's plan (kept for tasks; given to avoidance only with keep_fleet_plans).
  void ReceiveFleetPlan(std::uint16_t vehicle_id, planner::Trajectory trajectory, std::uint32_t plan_id);
  /// A task for this vehicle from the ground station, planned at its tick (Task::apply_at) and
  /// answered through the sink (task_accepted, task_refused with the reason). `refused`: the edge
  /// refuses it already (not from the ground station): the answer says why, at the next tick.
  void ReceiveTask(Task task, std::string refused = {});

  /// Before the clock runs: applies a plan filed, says whether the vehicle holds a trajectory.
  bool PrepareBeforeStart();

  /// The first half of a tick: applies a plan filed, notes the pace in force, and says whether
  /// the mission has started for this vehicle (the coordination link gathers only then).
  bool BeginTick(double t, double mission_start);
  /// The second half: avoidance (tracks, a due detour, the supervisor), the shared pace, the
  /// guidance core. Events and logs through the sink.
  GuidanceOutput Step(const OnboardInput& input);

  /// The fleet's desired pace (the coordination link relays its requests into it).
  SharedPace& pace() { return pace_; }
  const SharedPace& pace() const { return pace_; }
  std::uint32_t plan_id() const { return plan_id_; }
  bool has_trajectory() const { return core_.has_trajectory(); }
  std::uint16_t avoiding() const { return avoidance_.avoiding(); }
  std::uint32_t replans() const { return replans_; }
  /// The task whose leg is planned or flown now (0: none).
  std::uint32_t task_in_progress() const { return task_ ? task_->id : 0; }

 private:
  struct FiledPlan {
    planner::Trajectory trajectory;
    std::uint32_t plan_id = 0;
  };

  void ApplyFiledPlan(double t);
  void UpdateFleetPlans();
  void StepAvoidance(const OnboardInput& input, bool started);
  void ApplyDueReplan(const OnboardInput& input);
  void StepTasks(const OnboardInput& input, bool started);
  /// Why `task`, due now, cannot be planned (nullopt: it can).
  /// `known`: the others' plans of this plan id at hand.
  std::optional<std::string> TaskRefusal(const Task& task, const OnboardInput& input, bool started,
                                         std::size_t known) const;
  void ApplyDueTask(const OnboardInput& input);
  void RefuseTask(double t, std::uint32_t id, const std::string& why);
  /// The others' plans of the plan this vehicle flies, and their ids.
  std::vector<planner::Trajectory> FleetPlans(std::vector<std::uint16_t>* ids) const;
  void ReportPace(double t, const PaceRequest& before);
  void ReportTransitions(double t, const GuidanceOutput& out);

  const OnboardParams params_;
  std::unique_ptr<DetourExecutor> executor_;
  OnboardSink& sink_;
  GuidanceCore core_;
  SharedPace pace_;
  AvoidanceSupervisor avoidance_;

  // The detour being computed, applied at replan_apply_tick_.
  std::future<DetourPlan> replan_future_;
  std::uint64_t replan_apply_tick_ = 0;
  std::uint16_t replan_obstacle_ = 0;
  double replan_gamma_start_min_ = 0.0;  // the target must not have passed this when it is applied
  std::uint32_t plan_generation_ = 0;    // counts the planner's plans applied
  std::uint32_t replan_generation_ = 0;  // the plan the pending detour was computed on
  bool replan_late_reported_ = false;
  std::uint32_t replans_ = 0;
  std::uint32_t plan_id_ = 0;
  PaceRequest pace_before_;  // the pace in force at BeginTick (reported when it changed)
  // The task being planned (task_future_ valid) or flown (its leg ends at task_end_ [s]).
  std::optional<Task> task_;
  std::future<TaskLeg> task_future_;
  std::uint64_t task_apply_tick_ = 0;
  double task_end_ = 0.0;
  std::uint32_t task_generation_ = 0;  // plan_generation_ + replans_ when the leg was asked
  double previous_t_ = -std::numeric_limits<double>::infinity();  // the last Step's time [s]
  bool warned_no_trajectory_ = false;
  bool warned_no_state_ = false;
  GuidanceMode last_mode_ = GuidanceMode::kWaiting;

  // Plans filed by the listener thread (guarded by inbox_mutex_).
  mutable std::mutex inbox_mutex_;
  std::optional<FiledPlan> filed_plan_;
  std::map<std::uint16_t, FiledPlan> fleet_plans_;  // newest each
  bool fleet_plans_changed_ = false;
  struct FiledTask {
    Task task;
    std::string refused;
  };
  std::vector<FiledTask> tasks_filed_;
};

}  // namespace fleet::vehicle
