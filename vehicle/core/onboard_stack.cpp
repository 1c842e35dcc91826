#include "vehicle/core/onboard_stack.hpp"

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

std::future<DetourPlan> InlineDetourExecutor::Submit(ReplanJob job) {
  std::promise<DetourPlan> promise;
  try {
    promise.set_value(job.Run());
  } catch (...) {
    promise.set_exception(std::current_exception());
  }
  return promise.get_future();
}

std::future<DetourPlan> AsyncDetourExecutor::Submit(ReplanJob job) {
  return std::async(std::launch::async, [job = std::move(job)] { return job.Run(); });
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
  if (!params_.keep_fleet_plans) return;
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
  if (params_.avoid_obstacles) {
    avoidance_.SetTrajectory(core_.target().trajectory(), true);
    UpdateFleetPlans();
  }
  sink_.Log(LogLevel::kInfo, "trajectory " + std::to_string(plan_id_) + " received: " + FormatNumber(duration) + " s");
  sink_.Event(t, "trajectory_received", "plan " + std::to_string(plan_id_) + ", " + std::to_string(duration) + " s");
}

void OnboardStack::UpdateFleetPlans() {
  // The others' plans of the plan this vehicle flies (one plan id: the same γ for all).
  std::vector<planner::Trajectory> others;
  {
    std::lock_guard<std::mutex> lock(inbox_mutex_);
    for (const auto& [id, plan] : fleet_plans_) {
      if (plan.plan_id == plan_id_) others.push_back(plan.trajectory);
    }
  }
  avoidance_.SetFleetPlans(std::move(others));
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
  if (started && core_.has_trajectory() && !replan_future_.valid()) {
    std::optional<ReplanJob> job = avoidance_.Step(in.tick, t, core_.virtual_time().gamma, pace_);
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
