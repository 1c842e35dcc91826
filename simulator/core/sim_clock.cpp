#include "simulator/core/sim_clock.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fleet::sim {

WallClock::duration WallSeconds(double seconds) {
  return std::chrono::duration_cast<WallClock::duration>(std::chrono::duration<double>(seconds));
}

TickClock::TickClock(double dt_ctrl, double steady_from, WallClock::duration resend_after)
    : dt_ctrl_(dt_ctrl), steady_from_(steady_from), resend_after_(resend_after) {
  if (!std::isfinite(dt_ctrl_) || !(dt_ctrl_ > 0.0)) {
    throw std::invalid_argument("TickClock: dt_ctrl = " + std::to_string(dt_ctrl_) + " (must be finite and > 0)");
  }
}

void TickClock::Start(std::uint64_t ticks, WallClock::time_point now) {
  ticks_ = ticks;
  k_ = 0;
  finished_ = false;  // the run has at least tick 0 (Next ends it)
  wall_start_ = now;
  next_progress_ = now + std::chrono::seconds(1);
  steady_ = false;
}

void TickClock::BeginTick(WallClock::time_point now) {
  if (!steady_ && t() >= steady_from_) {
    steady_ = true;
    steady_wall_start_ = now;
    steady_tick_ = k_;
  }
}

bool TickClock::Next() {
  ++k_;
  if (k_ >= ticks_) finished_ = true;
  return !finished_;
}

bool TickClock::ProgressDue(WallClock::time_point now) {
  if (now < next_progress_) return false;
  next_progress_ = now + std::chrono::seconds(1);
  return true;
}

double TickClock::WallSecondsSince(WallClock::time_point now) const {
  return std::chrono::duration<double>(now - wall_start_).count();
}

RealTimeFactor TickClock::Rate(WallClock::time_point end) const {
  RealTimeFactor r;
  r.run_wall_seconds = WallSecondsSince(end);
  r.sim_seconds = t();
  r.wall_seconds = r.run_wall_seconds;
  if (steady_ && k_ > steady_tick_) {  // the steady part only: start-up excluded
    r.sim_seconds = static_cast<double>(k_ - steady_tick_) * dt_ctrl_;
    r.wall_seconds = std::chrono::duration<double>(end - steady_wall_start_).count();
  }
  r.factor = r.sim_seconds / std::max(r.wall_seconds, 1e-9);
  return r;
}

LockstepClock::LockstepClock(std::size_t vehicles, double dt_ctrl, double steady_from, const Timing& timing)
    : TickClock(dt_ctrl, steady_from, timing.resend_after),
      vehicle_timeout_(WallSeconds(timing.vehicle_timeout)),
      max_real_time_factor_(timing.max_real_time_factor),
      poll_(timing.poll),
      awaiting_(vehicles, false) {}

bool LockstepClock::Answer(std::size_t i) {
  if (i >= awaiting_.size() || !awaiting_[i]) return false;
  awaiting_[i] = false;
  return --awaited_ == 0;
}

LockstepClock::Then LockstepClock::End() {
  std::fill(awaiting_.begin(), awaiting_.end(), false);
  awaited_ = 0;
  if (!Next()) return Then::kFinished;
  if (!(max_real_time_factor_ > 0.0)) return Then::kBegin;
  due_ = wall_start() + WallSeconds(t() / max_real_time_factor_);
  paused_ = true;
  return Then::kPause;
}

WallClock::time_point LockstepClock::WakeAt(WallClock::time_point now) const {
  if (paused_) return std::min(due_, now + poll_);
  return std::min({deadline_, ResendAt(), now + poll_});
}

RealtimeClock::RealtimeClock(double dt_ctrl, double steady_from, WallClock::duration resend_after)
    : TickClock(dt_ctrl, steady_from, resend_after) {}

WallClock::time_point RealtimeClock::PeriodEnd() const { return wall_start() + WallSeconds(t() + dt_ctrl()); }

bool RealtimeClock::EndPeriod(WallClock::time_point now) {
  const bool late = now - PeriodEnd() > std::chrono::duration<double>(dt_ctrl());
  if (late) ++late_ticks_;
  return late;
}

}  // namespace fleet::sim
