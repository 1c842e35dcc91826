#pragma once
/// The fleet's desired pace γ̇_d as shared state (docs/faults.md): a speed
/// adjustment (Eq. 30) is a request — who asked, an epoch, the γ̈_d profile — that every vehicle
/// holds and relays in its coordination message, so it crosses topology-limited, lossy links.
///
/// Merge rule (one order, so every vehicle settles on the same request whatever the order
/// messages arrive in):
///   - one origin's newer epoch replaces its older one (how a vehicle releases the fleet from a
///     stop it asked for, or shortens a request), and an older epoch than one already seen from
///     that origin is stale and ignored;
///   - a stop (PaceProfile::IsStop: γ̇_d → 0, the last-resort layer's request, StopGuard) wins
///     over any speed adjustment and is never refused by one;
///   - between two stops, the one holding the fleet longer (the later HoldEnd) wins: stops start
///     from the γ̇_d in force (StopGuard backdates their t0), so the later one is at least as
///     conservative at every time; a released stop gives way to a stop still needed;
///   - between two speed adjustments, the least (t0, origin) wins — the earliest to act; an
///     adjustment that lost to the last winner while both were in force is not taken back once
///     the winner ends (a relayed copy of it must not come back).
/// A request whose profile has ended is dropped. A vehicle asks for a speed adjustment only
/// while it holds no request of its own in force. A vehicle whose request loses checks whether
/// the winner also separates it from its obstacle; if not, it replans (AvoidanceSupervisor), and
/// its StopGuard stops the fleet if the pace in force would take it into an obstacle.

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "vehicle/core/pace_profile.hpp"

namespace fleet::vehicle {

struct PaceRequest {
  std::uint16_t origin = 0;  ///< the vehicle that asked; 0: no request
  std::uint32_t epoch = 0;   ///< that vehicle's request counter, from 1
  PaceProfile profile;

  bool valid() const { return origin != 0; }
};

/// Whether a and b are the same request: one origin's epoch names it.
inline bool SameRequest(const PaceRequest& a, const PaceRequest& b) {
  return a.origin == b.origin && a.epoch == b.epoch;
}

/// Whether a wins over b (both valid), by the merge rule above.
bool Precedes(const PaceRequest& a, const PaceRequest& b);

class SharedPace {
 public:
  /// Room for the epochs of this many origins without allocating on the tick.
  static constexpr std::size_t kReservedOrigins = 128;
  SharedPace() { newest_epoch_.reserve(kReservedOrigins); }

  /// Offers a request (a neighbour's relayed one, or this vehicle's own) at simulation time t:
  /// ignored if invalid, not finite, ended by t, or older than an epoch seen from its origin;
  /// held if nothing is held or it precedes the held one. Returns whether it is now the one held
  /// (and was not before). Allocates only the first time an origin is seen.
  bool Offer(const PaceRequest& request, double t);

  /// Drops the held request once its profile has ended (its shift stays in γ_d).
  void Expire(double t);

  /// The request held (invalid when none).
  const PaceRequest& held() const { return held_; }
  bool Holds(double t) const { return held_.valid() && t < held_.profile.End(); }
  /// Whether a stop in force holds the fleet at γ̇_d = 0 at t (ramped down, not yet released).
  bool Stopped(double t) const {
    return Holds(t) && held_.profile.IsStop() && GammaDotD(t) <= PaceProfile::kStopRate;
  }

  /// γ̇_d(t) and γ̈_d(t) of the held request (1 and 0 without one).
  double GammaDotD(double t) const { return held_.valid() ? held_.profile.GammaDotD(t) : 1.0; }
  double GammaDDotD(double t) const { return held_.valid() ? held_.profile.GammaDDotD(t) : 0.0; }
  /// γ_d(t) = (t − mission_start) + the shifts of the requests held so far [s].
  double GammaD(double t, double mission_start) const {
    return (t - mission_start) + past_shift_ + (held_.valid() ? held_.profile.Offset(t) : 0.0);
  }

 private:
  /// Whether an epoch newer than request's was seen from its origin (and notes this one).
  bool Stale(const PaceRequest& request);

  PaceRequest held_;
  std::vector<std::pair<std::uint16_t, std::uint32_t>> newest_epoch_;  // per origin seen
  PaceRequest last_winner_;  // the newest request held, kept after it ends
  double past_shift_ = 0.0;  // shifts of the requests that ended
};

}  // namespace fleet::vehicle
