#include "vehicle/core/onboard_stack.hpp"

#include <cmath>
#include <cstdio>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "config/parameters/parameter.hpp"
#include "vehicle/core/input_guard.hpp"

namespace fleet::vehicle {

namespace {

using params::FormatNumber;

// "t = 12.34 s" as the logs write times.
std::string At(double t) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "t = %.2f s", t);
  return buffer;
}

std::string Fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

std::string Signed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%+.*f", digits, value);
  return buffer;
}

}  // namespace

namespace {

// Runs `job` now; its result, or its exception, through the future.
template <class Job>
auto RunNow(Job&& job) {
  std::promise<decltype(job())> promise;
  try {
    promise.set_value(job());
  } catch (...) {
    promise.set_exception(std::current_exception());
  }
  return promise.get_future();
}

}  // namespace

std::future<DetourPlan> InlineDetourExecutor::Submit(ReplanJob job) {
  return RunNow([&job] { return job.Run(); });
}

std::future<DetourPlan> AsyncDetourExecutor::Submit(ReplanJob job) {
  return std::async(std::launch::async, [job = std::move(job)] { return job.Run(); });
}

std::future<TaskLeg> DetourExecutor::SubmitTask(std::function<TaskLeg()> job) { return RunNow(job); }

std::future<TaskLeg> AsyncDetourExecutor::SubmitTask(std::function<TaskLeg()> job) {
  return std::async(std::launch::async, std::move(job));
}

OnboardStack::OnboardStack(const OnboardParams& params, std::unique_ptr<DetourExecutor> executor, OnboardSink& sink)
    : params_(params),
      executor_(std::move(executor)),
      sink_(sink),
      core_(params.guidance),
      avoidance_(params.id, params.avoidance) {
  if (!executor_) throw std::invalid_argument("onboard stack: no detour executor");
  if (!core_.SetHoldPoint(params.hold_point)) throw std::invalid_argument("onboard stack: the hold point is not finite");
}

void OnboardStack::ReceivePlan(planner::Trajectory trajectory, std::uint32_t plan_id) {
  std::lock_guard<std::mutex> lock(inbox_mutex_);
  if (filed_plan_ && filed_plan_->plan_id >= plan_id) return;
  filed_plan_ = FiledPlan{std::move(trajectory), plan_id};
}

void OnboardStack::ReceiveFleetPlan(std::uint16_t vehicle_id, planner::Trajectory trajectory, std::uint32_t plan_id) {
  std::lock_guard<std::mutex> lock(inbox_mutex_);
  FiledPlan& slot = fleet_plans_[vehicle_id];
  if (slot.plan_id >= plan_id && !slot.trajectory.empty()) return;
  slot = FiledPlan{std::move(trajectory), plan_id};
  fleet_plans_changed_ = true;
}

bool OnboardStack::PrepareBeforeStart() {
  ApplyFiledPlan(-1.0);
  return core_.has_trajectory();
}

void OnboardStack::ApplyFiledPlan(double t) {
  std::optional<FiledPlan> filed;
  bool fleet_changed = false;
  {
    std::lock_guard<std::mutex> lock(inbox_mutex_);
    filed.swap(filed_plan_);
    std::swap(fleet_changed, fleet_plans_changed_);
  }
  if (fleet_changed && plan_id_ != 0) UpdateFleetPlans();
  if (!filed || filed->plan_id <= plan_id_) return;
  const double duration = filed->trajectory.duration();
  if (auto why = core_.SetTrajectory(std::move(filed->trajectory))) {
    sink_.Log(LogLevel::kError,
              "trajectory " + std::to_string(filed->plan_id) + " rejected, keeping the previous one: " + *why);
    sink_.Event(t, "trajectory_rejected", *why);
    return;
  }
  plan_id_ = filed->plan_id;
  ++plan_generation_;  // a detour still being computed on the old plan is dropped when due
  if (task_ && !task_future_.valid()) {  // a leg being planned is refused when due
    sink_.Event(t, "task_dropped", "task " + std::to_string(task_->id) + ": a new plan replaced the trajectory; its leg is not flown");
    task_.reset();
  }
  if (params_.avoid_obstacles) {
    avoidance_.SetTrajectory(core_.target().trajectory(), true);
    UpdateFleetPlans();
  }
  sink_.Log(LogLevel::kInfo, "trajectory " + std::to_string(plan_id_) + " received: " + FormatNumber(duration) + " s");
  sink_.Event(t, "trajectory_received", "plan " + std::to_string(plan_id_) + ", " + std::to_string(duration) + " s");
}

void OnboardStack::ReceiveTask(Task task, std::string refused) {
  std::lock_guard<std::mutex> lock(inbox_mutex_);
  tasks_filed_.push_back(FiledTask{std::move(task), std::move(refused)});
}

std::vector<planner::Trajectory> OnboardStack::FleetPlans(std::vector<std::uint16_t>* ids) const {
  // The others' plans of the plan this vehicle flies (one plan id: the same γ for all).
  std::vector<planner::Trajectory> others;
  std::lock_guard<std::mutex> lock(inbox_mutex_);
  for (const auto& [id, plan] : fleet_plans_) {
    if (plan.plan_id != plan_id_ || id == params_.id) continue;
    others.push_back(plan.trajectory);
    if (ids != nullptr) ids->push_back(id);
  }
  return others;
}

void OnboardStack::UpdateFleetPlans() {
  if (!params_.keep_fleet_plans) return;
  avoidance_.SetFleetPlans(FleetPlans(nullptr));
}

bool OnboardStack::BeginTick(double t, double mission_start) {
  ApplyFiledPlan(t);
  pace_before_ = pace_.held();
  return core_.Started(t, mission_start);
}

GuidanceOutput OnboardStack::Step(const OnboardInput& in) {
  const double t = in.t;
  GuidanceInput input;
  input.t = t;
  input.mission_start = in.mission_start;
  input.state = in.state;
  input.state_age = in.state_age;
  input.neighbours = in.neighbours;
  const bool started = core_.Started(t, in.mission_start);
  if (params_.avoid_obstacles) StepAvoidance(in, started);
  StepTasks(in, started);
  previous_t_ = t;
  pace_.Expire(t);
  ReportPace(t, pace_before_);
  input.gamma_dot_d = pace_.GammaDotD(t);
  input.gamma_ddot_d = pace_.GammaDDotD(t);
  // A stop in force decelerates at its own γ̈, beyond the pace-shaping bound (StopGuard).
  if (pace_.Holds(t) && pace_.held().profile.IsStop()) input.gamma_ddot_bound = -pace_.held().profile.accel;

  const GuidanceOutput out = core_.Step(input);
  ReportTransitions(t, out);
  return out;
}

void OnboardStack::StepAvoidance(const OnboardInput& in, bool started) {
  const double t = in.t;
  if (in.tracks != nullptr) {
    for (const ObstacleTrack& o : *in.tracks) {
      if (auto why = TickGuard::CheckTrack(o.t, t)) {
        sink_.TrackRejected("obstacle " + std::to_string(o.id) + ": " + *why);
        continue;
      }
      avoidance_.Track(o);
    }
  }
  ApplyDueReplan(in);
  // While a detour or a task's leg is computed on the trajectory flown, nothing else changes it
  // (one change at a time), but tracking and the StopGuard run on.
  if (started && core_.has_trajectory()) {
    const bool may_act = !replan_future_.valid() && !task_future_.valid();
    std::optional<ReplanJob> job = avoidance_.Step(in.tick, t, core_.virtual_time().gamma, pace_, may_act);
    if (job) {
      replan_apply_tick_ = job->apply_tick;
      replan_obstacle_ = job->obstacle;
      replan_gamma_start_min_ = job->gamma_start_min;
      replan_generation_ = plan_generation_;
      replan_late_reported_ = false;
      try {
        replan_future_ = executor_->Submit(std::move(*job));
      } catch (const std::exception& e) {  // no thread to be had: nothing flies differently
        avoidance_.ReplanDone(replan_obstacle_, t, false, std::string("cannot start the detour job: ") + e.what());
      }
    }
  }
  for (const AvoidanceNotice& n : avoidance_.TakeNotices()) {
    sink_.Log(LogLevel::kInfo, At(n.t) + ": " + n.event + ": " + n.detail);
    sink_.Event(n.t, n.event, n.detail);
  }
}

void OnboardStack::ApplyDueReplan(const OnboardInput& in) {
  if (!replan_future_.valid() || in.tick < replan_apply_tick_) return;
  const double t = in.t;
  if (!in.lockstep && replan_future_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
    if (!replan_late_reported_) {
      sink_.Log(LogLevel::kWarn, At(t) + ": the detour due at tick " + std::to_string(replan_apply_tick_) +
                                     " is not computed yet; flying the current trajectory");
      sink_.Event(t, "replan_late", "detour due at tick " + std::to_string(replan_apply_tick_) + " not ready");
      replan_late_reported_ = true;
    }
    return;
  }
  // Lockstep waits here for the job: the detour is applied at its stated tick in every run.
  DetourPlan plan;
  try {
    plan = replan_future_.get();
  } catch (const std::exception& e) {
    avoidance_.ReplanDone(replan_obstacle_, t, false, std::string("the detour job failed: ") + e.what());
    return;
  }
  if (replan_generation_ != plan_generation_) {
    avoidance_.ReplanDone(replan_obstacle_, t, false, "a new plan arrived while the detour was computed on the old one");
    return;
  }
  if (!plan.trajectory) {
    sink_.Log(LogLevel::kError,
              At(t) + ": no detour around obstacle " + std::to_string(replan_obstacle_) + ": " + plan.why);
    avoidance_.ReplanDone(replan_obstacle_, t, false, plan.why);
    return;
  }
  if (!(core_.virtual_time().gamma < plan.detour.start) || !(core_.virtual_time().gamma < replan_gamma_start_min_)) {
    const std::string why = "the target passed the detour's start or the point it was planned from (gamma " +
                            std::to_string(core_.virtual_time().gamma) + " s, detour from " +
                            std::to_string(plan.detour.start) + " s, planned for gamma < " +
                            std::to_string(replan_gamma_start_min_) + " s)";
    avoidance_.ReplanDone(replan_obstacle_, t, false, why);
    return;
  }
  if (auto why = core_.SetTrajectory(*plan.trajectory)) {
    avoidance_.ReplanDone(replan_obstacle_, t, false, "the detour was refused: " + *why);
    return;
  }
  ++replans_;
  avoidance_.SetTrajectory(core_.target().trajectory(), false);
  std::ostringstream detail;
  detail.precision(4);
  detail << "obstacle " << replan_obstacle_ << ": detour " << replans_ << " applied at tick " << in.tick
         << " over trajectory time [" << plan.detour.start << ", " << plan.detour.start + plan.detour.duration
         << "] s; certified: clearance >= " << plan.clearance_lower << " m, |dp| <= " << plan.deviation_bound
         << " m, |dv| <= " << plan.velocity_deviation_bound << " m/s, |da| <= " << plan.acceleration_deviation_bound
         << " m/s^2, speed <= " << plan.speed_bound << " m/s, acceleration <= " << plan.acceleration_bound << " m/s^2";
  sink_.Log(LogLevel::kInfo, At(t) + ": replan: " + detail.str());
  sink_.Event(t, "replan", detail.str());
  avoidance_.ReplanDone(replan_obstacle_, t, true, detail.str(), &plan.detour);
  sink_.Replanned(in.tick, *plan.trajectory);
}

void OnboardStack::StepTasks(const OnboardInput& in, bool started) {
  ApplyDueTask(in);
  if (task_ && !task_future_.valid() && core_.virtual_time().gamma >= task_end_) {
    sink_.Event(in.t, "task_done", "task " + std::to_string(task_->id) + ": " + ToString(task_->kind) +
                                       " leg flown, back on the lane at gamma = " + std::to_string(task_end_) + " s");
    task_.reset();
  }
  std::vector<FiledTask> due;
  {
    std::lock_guard<std::mutex> lock(inbox_mutex_);
    if (tasks_filed_.empty()) return;
    for (auto it = tasks_filed_.begin(); it != tasks_filed_.end();) {
      if (!it->refused.empty() || it->task.apply_at < 0.0 || in.t >= it->task.apply_at - 1e-9) {
        due.push_back(std::move(*it));
        it = tasks_filed_.erase(it);
      } else {
        ++it;
      }
    }
  }
  for (FiledTask& filed : due) {
    const Task& task = filed.task;
    if (!filed.refused.empty()) {
      RefuseTask(in.t, task.id, filed.refused);
      continue;
    }
    // One snapshot of the others' plans: the one counted is the one certified against.
    std::vector<std::uint16_t> ids;
    std::vector<planner::Trajectory> others = FleetPlans(&ids);
    if (auto why = TaskRefusal(task, in, started, others.size())) {
      RefuseTask(in.t, task.id, *why);
      continue;
    }
    // The target runs at most γ̇_max until the apply tick: the leg begins after that.
    const double lead = params_.tasks.settings.lead;
    const std::uint64_t lead_ticks = TicksAhead(lead, params_.avoidance.dt_ctrl);
    const double gamma = core_.virtual_time().gamma;
    const double gamma_low = gamma + params_.avoidance.own_gamma_dot_max * (lead_ticks + 1) * params_.avoidance.dt_ctrl;
    std::vector<ObstaclePrediction> obstacles;
    if (params_.avoid_obstacles) obstacles = avoidance_.predictions();
    std::optional<PaceProfile> pace;
    if (pace_.Holds(in.t)) pace = pace_.held().profile;
    auto job = [trajectory = core_.target().trajectory(), gamma_low, gamma, t = in.t, task, params = params_.tasks,
                others = std::move(others), obstacles = std::move(obstacles), pace, ids = std::move(ids)] {
      return PlanTaskLeg(trajectory, gamma_low, gamma, t, task, params, others, obstacles, pace ? &*pace : nullptr,
                         ids);
    };
    task_ = task;
    task_apply_tick_ = in.tick + lead_ticks;
    task_generation_ = plan_generation_ + replans_;
    try {
      task_future_ = executor_->SubmitTask(std::move(job));
    } catch (const std::exception& e) {  // no thread to be had: nothing flies differently
      task_.reset();
      RefuseTask(in.t, task.id, std::string("cannot start planning its leg: ") + e.what());
      continue;
    }
    sink_.Log(LogLevel::kInfo, At(in.t) + ": task " + std::to_string(task.id) + " (" + ToString(task.kind) +
                                   "): planning its leg at tick " + std::to_string(in.tick) + ", applied at tick " +
                                   std::to_string(task_apply_tick_));
  }
}

std::optional<std::string> OnboardStack::TaskRefusal(const Task& task, const OnboardInput& in, bool started,
                                                     std::size_t known) const {
  if (task.vehicle != params_.id) return "it is for vehicle " + std::to_string(task.vehicle);
  if (task.apply_at >= 0.0 && previous_t_ >= task.apply_at - 1e-9) {
    return "it arrived after its tick (t = " + Fixed(task.apply_at, 2) + " s; now t = " + Fixed(in.t, 2) +
           " s): send it with a later --at";
  }
  if (task_) {
    return "task " + std::to_string(task_->id) + " is in progress" +
           (task_future_.valid() ? std::string(" (its leg is being planned)")
                                 : " until gamma = " + Fixed(task_end_, 2) + " s");
  }
  if (!started || !core_.has_trajectory()) return "the vehicle is not flying its mission yet";
  if (replan_future_.valid()) return "an avoidance detour is being planned (obstacle " + std::to_string(replan_obstacle_) + ")";
  if (known + 1 < params_.fleet_size) {
    return "the plans of " + std::to_string(params_.fleet_size - 1 - known) + " of the other " +
           std::to_string(params_.fleet_size - 1) + " vehicles are not known: the leg cannot be certified against them";
  }
  return std::nullopt;
}

void OnboardStack::ApplyDueTask(const OnboardInput& in) {
  if (!task_future_.valid() || in.tick < task_apply_tick_) return;
  if (!in.lockstep && task_future_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
  const std::uint32_t id = task_->id;
  TaskLeg leg;
  try {
    leg = task_future_.get();
  } catch (const std::exception& e) {
    task_.reset();
    RefuseTask(in.t, id, std::string("planning its leg failed: ") + e.what());
    return;
  }
  const auto refuse = [&](const std::string& why) {
    task_.reset();
    RefuseTask(in.t, id, why);
  };
  if (task_generation_ != plan_generation_ + replans_) {
    refuse("the trajectory changed while its leg was planned (a new plan or a detour)");
    return;
  }
  if (!leg.trajectory) {
    refuse(leg.why);
    return;
  }
  if (!(core_.virtual_time().gamma < leg.detour.start)) {
    refuse("the target passed the leg's start (gamma " + Fixed(core_.virtual_time().gamma, 3) + " s, leg from " +
           Fixed(leg.detour.start, 3) + " s)");
    return;
  }
  if (auto why = core_.SetTrajectory(*leg.trajectory)) {
    refuse("its leg was refused by the guidance: " + *why);
    return;
  }
  if (params_.avoid_obstacles) avoidance_.SetTrajectory(core_.target().trajectory(), false);
  task_end_ = leg.detour.start + leg.detour.duration;
  std::ostringstream detail;
  detail.precision(4);
  detail << "task " << id << ": " << ToString(task_->kind) << " leg applied at tick " << in.tick
         << " over trajectory time [" << leg.detour.start << ", " << task_end_ << "] s; certified: ";
  if (task_->kind == TaskKind::kInspect) {
    detail << "passes " << leg.pass_distance << " m from the point at " << leg.closest_time << " s";
  } else {
    detail << "footprint covers " << 100.0 * leg.coverage << " % of the road";
  }
  detail << ", speed <= " << leg.speed_bound << " m/s, acceleration <= " << leg.acceleration_bound
         << " m/s^2, off the lane <= " << leg.max_offset << " m";
  if (std::isfinite(leg.obstacle_clearance)) detail << ", obstacles >= " << leg.obstacle_clearance << " m";
  sink_.Log(LogLevel::kInfo, At(in.t) + ": " + detail.str());
  sink_.Event(in.t, "task_accepted", detail.str());
  sink_.Replanned(in.tick, *leg.trajectory);
}

void OnboardStack::RefuseTask(double t, std::uint32_t id, const std::string& why) {
  sink_.Log(LogLevel::kWarn, At(t) + ": task " + std::to_string(id) + " refused: " + why);
  sink_.Event(t, "task_refused", "task " + std::to_string(id) + ": " + why);
}

void OnboardStack::ReportPace(double t, const PaceRequest& before) {
  const PaceRequest& now = pace_.held();
  if (SameRequest(now, before)) return;
  if (!now.valid()) {
    sink_.Log(LogLevel::kInfo, At(t) + ": speed adjustment of vehicle " + std::to_string(before.origin) + " (epoch " +
                                   std::to_string(before.epoch) + ") ended");
    return;
  }
  const PaceProfile& p = now.profile;
  sink_.Log(LogLevel::kInfo, At(t) + ": pace of vehicle " + std::to_string(now.origin) + " (epoch " +
                                 std::to_string(now.epoch) + "): gamma_ddot_d = " + Signed(p.accel, 3) +
                                 " 1/s from t = " + Fixed(p.t0, 2) + " s, ramp " + Fixed(p.ramp, 2) + " s, hold " +
                                 Fixed(p.hold, 2) + " s");
  if (now.origin != params_.id) {
    sink_.Event(t, "pace_adopted",
                "speed adjustment of vehicle " + std::to_string(now.origin) + " epoch " + std::to_string(now.epoch) +
                    ": gamma_dot_d to " + std::to_string(1.0 + p.accel * p.ramp) + " from t = " + std::to_string(p.t0));
  }
}

void OnboardStack::ReportTransitions(double t, const GuidanceOutput& out) {
  if (out.missing_trajectory && !warned_no_trajectory_) {
    sink_.Log(LogLevel::kError, At(t) + ": mission started but no valid trajectory: holding position");
    sink_.Event(t, "no_trajectory", "mission started without a valid trajectory; hovering");
    warned_no_trajectory_ = true;
  }
  if (out.missing_state != warned_no_state_) {
    if (out.missing_state) {
      sink_.Log(LogLevel::kWarn, At(t) + ": no measured state for vehicle " + std::to_string(params_.id) + ", hovering");
    } else {
      sink_.Log(LogLevel::kInfo, At(t) + ": measured state back");
    }
    warned_no_state_ = out.missing_state;
  }
  if (out.arrived_now) sink_.Event(t, "arrived", "target at the plan's end, gamma = " + std::to_string(out.time.gamma));
  if (out.mode == GuidanceMode::kFailsafe && last_mode_ != GuidanceMode::kFailsafe && !out.missing_state) {
    sink_.Log(LogLevel::kWarn, At(t) + ": invalid guidance input, failsafe hover");
  }
  last_mode_ = out.mode;
}

}  // namespace fleet::vehicle
