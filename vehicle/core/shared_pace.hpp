#pragma once
/// The fleet's desired pace γ̇_d as shared state (DESIGN.md, "Communication faults"): a speed
/// adjustment (Eq. 30) is a request — who asked, an epoch, the γ̈_d profile — that every vehicle
/// holds and relays in its coordination message, so it crosses topology-limited, lossy links.
///
/// Merge rule (one total order, so every vehicle settles on the same request whatever the order
/// messages arrive in): among the requests in force, the least by (t0, origin, −epoch) wins — the
/// earliest to act; for one t0 and origin the newer epoch, which is how a vehicle releases the
/// fleet from a hold it asked for (the same profile, its hold cut short). A request whose profile has ended is dropped, and a stale copy relayed after
/// its end is ignored; so is a request that lost to the last winner while both were in force
/// (a relayed copy of it must not come back once the winner ends). A vehicle asks only while it holds no request of its own in force, so two
/// requests of one origin are never in force together. A vehicle whose request loses checks
/// whether the winner also separates it from its obstacle; if not (conflicting needs), it
/// replans instead (AvoidanceSupervisor).

#include <cstdint>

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

/// Whether a wins over b (both valid): least (t0, origin, −epoch).
bool Precedes(const PaceRequest& a, const PaceRequest& b);

class SharedPace {
 public:
  /// Offers a request (a neighbour's relayed one, or this vehicle's own) at simulation time t:
  /// ignored if invalid, not finite, or ended by t; held if nothing is held or it precedes the
  /// held one. Returns whether it is now the one held (and was not before).
  bool Offer(const PaceRequest& request, double t);

  /// Drops the held request once its profile has ended (its shift stays in γ_d).
  void Expire(double t);

  /// The request held (invalid when none).
  const PaceRequest& held() const { return held_; }
  bool Holds(double t) const { return held_.valid() && t < held_.profile.End(); }

  /// γ̇_d(t) and γ̈_d(t) of the held request (1 and 0 without one).
  double GammaDotD(double t) const { return held_.valid() ? held_.profile.GammaDotD(t) : 1.0; }
  double GammaDDotD(double t) const { return held_.valid() ? held_.profile.GammaDDotD(t) : 0.0; }
  /// γ_d(t) = (t − mission_start) + the shifts of the requests held so far [s].
  double GammaD(double t, double mission_start) const {
    return (t - mission_start) + past_shift_ + (held_.valid() ? held_.profile.Offset(t) : 0.0);
  }

 private:
  PaceRequest held_;
  PaceRequest last_winner_;  // the newest request held, kept after it ends
  double past_shift_ = 0.0;  // shifts of the requests that ended
};

}  // namespace fleet::vehicle
