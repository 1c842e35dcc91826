#pragma once
/// The last-resort layer of collision avoidance: it owns the invariant "no vehicle within d_safe
/// of a sensed obstacle's surface" and nothing overrides it.
///
/// Every tick, against every tracked obstacle's prediction, it certifies the clearance of the
/// motion the vehicle will fly — the trajectory it flies, at the pace in force (PaceMotion) — by
/// subdivision in time (MotionClearance). Nothing is sampled.
///
/// If the motion comes within d_safe + radius + margin, and a stop begun one tick later (plus the
/// reaction time) would too, the vehicle stops the fleet now: a stop request, γ̇_d → 0 at the
/// deceleration its limits allow (stop_gamma_ddot, from Eq. 19 at γ̇ ≤ 1 — not the pace-shaping
/// bound of speed adjustment), held until released. A stop wins over every speed adjustment in
/// the shared pace, and a later stop over an earlier one (SharedPace), so it is never refused.
/// Where stopping would leave the vehicle closer than flying on (an obstacle coming at it along
/// its path), it does not stop; the detour is the way out, and a notice says so once.
/// A stop of its own is released as soon as the motion of the release (γ̇_d back to 1) is
/// certified clear of every obstacle: after a detour is applied, or once the obstacle has gone.
///
/// Plain C++, no DDS; does not allocate on the tick path once its notices have room.

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "vehicle/core/avoidance_settings.hpp"
#include "planner/trajectory/trajectory.hpp"
#include "planner/trajectory/trajectory_curves.hpp"
#include "vehicle/core/motion_clearance.hpp"
#include "vehicle/core/obstacle_tracker.hpp"
#include "vehicle/core/pace_profile.hpp"
#include "vehicle/core/shared_pace.hpp"

namespace fleet::vehicle {

struct StopGuardParams {
  /// |γ̈| of a stop [1/s], > 0: the fleet's least (a_max − a_d_max)/v_d_max, the γ̈ Eq. (19)
  /// leaves at γ̇ ≤ 1 (AvoidanceParamsFor computes it from every vehicle's limits).
  double stop_gamma_ddot = 1.14;
  double d_safe = AvoidanceSettings{}.d_safe;  ///< clearance required to an obstacle's surface [m]
  /// Kept beyond d_safe [m], ≥ 0: path-following error, the vehicle's lag behind its stopping
  /// target, the obstacle track's noise. With release_margin and the tolerance it stays below the
  /// detours' own margin (DetourParams::margin), so that a certified detour is flown, not stopped.
  double margin = 0.2;
  /// A stop decided now acts this late [s], ≥ 0 (sensor delay, the command's tick).
  double reaction = 0.1;
  double dt_ctrl = 0.01;    ///< the tick [s], > 0: a stop can be decided again one tick later
  double horizon = AvoidanceSettings{}.horizon;  ///< clearance of a stop, a release or a pace certified this far ahead [s], > 0
  /// Flying on is certified over the reaction, a tick, the stop's own duration and this much
  /// more [s]: a threat further ahead leaves time to stop later.
  double lookahead = 2.0;
  double tolerance = 0.02;  ///< of the certified clearances [m], > 0
  double hold = 3600.0;     ///< a stop holds this long unless released [s]
  /// A stop is released when the release motion clears d_safe + margin by this much more [m],
  /// ≥ 0. No more is needed against chatter: once released, a stop comes back only at the last
  /// tick it is needed.
  double release_margin = 0.0;
};

/// Something the guard did, for events.csv.
struct GuardNotice {
  double t = 0.0;
  std::string event;  ///< avoidance_stop, avoidance_stop_released, avoidance_stop_not_safer
  std::string detail;
};

class StopGuard {
 public:
  /// `epoch`: the vehicle's request counter, shared with its other requests (one origin, one
  /// sequence of epochs).
  StopGuard(std::uint16_t own_id, const StopGuardParams& params, std::uint32_t& epoch);

  /// One tick at time t, the target at γ on `trajectory` (its pieces `curves`), against the
  /// obstacles predicted this tick. Offers a stop or its release to `pace`.
  void Step(double t, double gamma, const planner::TrajectoryCurves& curves, const planner::Trajectory& trajectory,
            const std::vector<ObstaclePrediction>& obstacles, SharedPace& pace);

  /// Whether the pace held is this vehicle's stop, not released.
  bool Stopping(const SharedPace& pace) const;

  /// Whether `profile` (nullptr: γ̇_d = 1), flown from (t, γ), keeps d_safe + margin from the
  /// obstacle over the horizon (what a vehicle checks before it adopts or asks a pace).
  bool PaceClear(double t, double gamma, const PaceProfile* profile, const planner::TrajectoryCurves& curves,
                 const planner::Trajectory& trajectory, const ObstaclePrediction& obstacle) const;

  /// Whether flying on came within d_safe + margin of this obstacle within the look-ahead at the
  /// last Step: a threat too close for the usual settling and replan lead.
  bool Threatened(std::uint16_t obstacle) const {
    return std::find(threatened_.begin(), threatened_.end(), obstacle) != threatened_.end();
  }

  std::vector<GuardNotice>& notices() { return notices_; }
  const StopGuardParams& params() const { return params_; }

 private:
  double Required(const ObstaclePrediction& o) const { return params_.d_safe + o.radius + params_.margin; }

  std::uint16_t own_id_;
  StopGuardParams params_;
  std::uint32_t& epoch_;
  std::uint32_t stop_epoch_ = 0;  // the epoch of this vehicle's stop not released yet; 0: none
  std::vector<std::uint16_t> not_safer_noticed_;  // obstacles told about (once each)
  std::vector<std::uint16_t> threatened_;         // Threatened, at the last Step
  std::vector<GuardNotice> notices_;
};

}  // namespace fleet::vehicle
