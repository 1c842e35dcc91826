#pragma once
/// The simulator's clocks, without DDS: the tick count and the run's wall-clock figures both
/// share (TickClock), the lockstep clock that ends a tick when every live vehicle answered it or
/// the silent ones timed out (LockstepClock), and the realtime clock that paces the periods on
/// the wall clock and counts the periods it ended late (RealtimeClock). docs/architecture.md,
/// "Time". The wall time is passed in (`now`): the clocks neither sleep nor read the time, so
/// they are tested on made-up times. Not thread-safe (the edge holds its lock).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace fleet::sim {

using WallClock = std::chrono::steady_clock;

/// The seconds `seconds` as a wall-clock duration.
WallClock::duration WallSeconds(double seconds);

/// The real-time factor of a run: simulated over wall seconds, of its steady part when it has one.
struct RealTimeFactor {
  double factor = 0.0;        ///< sim_seconds / wall_seconds
  double sim_seconds = 0.0;   ///< [s] of simulated time it was measured over
  double wall_seconds = 0.0;  ///< [s] of wall time it was measured over
  double run_wall_seconds = 0.0;  ///< [s] of wall time from Start to the end
};

/// Tick k of a run of `ticks` periods of dt_ctrl, t_k = k dt_ctrl; the wall time the run began
/// and the once-a-second progress report. The steady part of the run, over which the real-time
/// factor is measured, begins at the first tick with t_k ≥ steady_from (start-up excluded).
class TickClock {
 public:
  /// Throws std::invalid_argument unless dt_ctrl is finite and > 0.
  TickClock(double dt_ctrl, double steady_from, WallClock::duration resend_after);

  /// The run begins at wall time `now` with tick 0 of `ticks`.
  void Start(std::uint64_t ticks, WallClock::time_point now);

  std::uint64_t k() const { return k_; }
  std::uint64_t ticks() const { return ticks_; }
  double t() const { return static_cast<double>(k_) * dt_ctrl_; }  ///< t_k [s]
  double dt_ctrl() const { return dt_ctrl_; }
  double duration() const { return static_cast<double>(ticks_) * dt_ctrl_; }  ///< [s]
  WallClock::time_point wall_start() const { return wall_start_; }
  bool finished() const { return finished_; }
  /// No tick ends after this (the run is over, or stopped).
  void Finish() { finished_ = true; }

  /// At the beginning of every tick: starts the steady part once t_k ≥ steady_from.
  void BeginTick(WallClock::time_point now);
  /// The current tick ended: k + 1. True while the run has ticks left, else finished.
  bool Next();

  /// The current tick's message was written (or written again) at `now`.
  void Sent(WallClock::time_point now) { sent_at_ = now; }
  WallClock::time_point sent_at() const { return sent_at_; }
  /// When an unanswered tick is written again (the lockstep topics are best effort).
  WallClock::time_point ResendAt() const { return sent_at_ + resend_after_; }

  /// True once a second of wall time (then not again for a second).
  bool ProgressDue(WallClock::time_point now);
  /// Wall seconds since Start.
  double WallSecondsSince(WallClock::time_point now) const;

  /// The run's real-time factor when it ended at wall time `end`, at the current tick.
  RealTimeFactor Rate(WallClock::time_point end) const;

 private:
  double dt_ctrl_;
  double steady_from_;
  WallClock::duration resend_after_;
  std::uint64_t k_ = 0;
  std::uint64_t ticks_ = 0;
  bool finished_ = false;
  WallClock::time_point wall_start_{}, next_progress_{}, sent_at_{};
  bool steady_ = false;
  WallClock::time_point steady_wall_start_{};
  std::uint64_t steady_tick_ = 0;
};

/// Lockstep: tick k is published, then awaited — it ends when every vehicle live at its
/// beginning answered it (Answer), or when vehicle_timeout has passed (TimedOut: the edge
/// declares the silent ones lost, then ends it). An unanswered tick is written again every
/// resend_after. With max_real_time_factor > 0 the next tick waits until t_{k+1} / factor wall
/// seconds after the start (paced); else it begins at once.
class LockstepClock : public TickClock {
 public:
  struct Timing {
    double vehicle_timeout = 2.0;        ///< [s] of wall time a tick waits for its answers
    double max_real_time_factor = 0.0;   ///< 0: as fast as the vehicles answer
    WallClock::duration resend_after = std::chrono::milliseconds(50);
    WallClock::duration poll = std::chrono::milliseconds(20);  ///< the watcher wakes at least this often
  };
  /// What follows the end of a tick.
  enum class Then {
    kFinished,  ///< that was the last tick
    kBegin,     ///< begin the next tick now
    kPause,     ///< the next tick begins at due() (paced)
  };

  LockstepClock(std::size_t vehicles, double dt_ctrl, double steady_from, const Timing& timing);

  /// Tick k begins at `now`: vehicle i is awaited iff live(i).
  template <class Live>
  void Await(WallClock::time_point now, Live&& live) {
    BeginTick(now);
    awaited_ = 0;
    for (std::size_t i = 0; i < awaiting_.size(); ++i) {
      awaiting_[i] = live(i);
      awaited_ += awaiting_[i] ? 1 : 0;
    }
    deadline_ = now + vehicle_timeout_;
  }
  /// Vehicle i answered the current tick. True when that was the last answer awaited: the tick
  /// is complete (false for a vehicle not awaited, or answering twice).
  bool Answer(std::size_t i);
  bool awaiting(std::size_t i) const { return awaiting_[i]; }
  std::size_t awaited() const { return awaited_; }
  /// Answers are missing and vehicle_timeout has passed since the tick began.
  bool TimedOut(WallClock::time_point now) const { return awaited_ > 0 && now >= deadline_; }
  /// Answers are missing and the tick was written resend_after ago.
  bool ResendDue(WallClock::time_point now) const { return awaited_ > 0 && now >= ResendAt(); }

  /// The tick ended (every answer in, or the silent declared lost): k + 1, and what follows.
  Then End();
  /// Paced: the wall time the next tick is due; Resume once it has come.
  bool paused() const { return paused_; }
  WallClock::time_point due() const { return due_; }
  void Resume() { paused_ = false; }

  /// When the watching thread must look again: the next due, timeout or resend, at most a poll away.
  WallClock::time_point WakeAt(WallClock::time_point now) const;

 private:
  WallClock::duration vehicle_timeout_;
  double max_real_time_factor_;
  WallClock::duration poll_;
  std::vector<bool> awaiting_;  ///< by vehicle index
  std::size_t awaited_ = 0;
  WallClock::time_point deadline_{};
  bool paused_ = false;
  WallClock::time_point due_{};
};

/// Realtime: period k runs from wall_start + t_k to PeriodEnd() = wall_start + t_{k+1}, whatever
/// the vehicles do; the edge sleeps until then and applies the newest commands. A period that
/// ends (EndPeriod) more than one dt_ctrl after it was due was ended late by the clock itself: an
/// overloaded host (late_ticks).
class RealtimeClock : public TickClock {
 public:
  RealtimeClock(double dt_ctrl, double steady_from, WallClock::duration resend_after);

  /// The wall time the current period ends.
  WallClock::time_point PeriodEnd() const;
  /// The current period ended at `now`: counts it when late; true if it was.
  bool EndPeriod(WallClock::time_point now);
  std::uint64_t late_ticks() const { return late_ticks_; }

 private:
  std::uint64_t late_ticks_ = 0;
};

}  // namespace fleet::sim
