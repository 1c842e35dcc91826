#include "vehicle/core/shared_pace.hpp"

#include <cmath>
#include <tuple>

namespace fleet::vehicle {

namespace {

bool Finite(const PaceProfile& p) {
  return std::isfinite(p.t0) && std::isfinite(p.accel) && std::isfinite(p.ramp) && std::isfinite(p.hold) &&
         p.ramp >= 0.0 && p.hold >= 0.0;
}

}  // namespace

bool Precedes(const PaceRequest& a, const PaceRequest& b) {
  if (a.origin == b.origin) return a.epoch > b.epoch;  // an origin's later word replaces its earlier
  const bool a_stop = a.profile.IsStop();
  const bool b_stop = b.profile.IsStop();
  if (a_stop != b_stop) return a_stop;
  if (a_stop) {
    // Two stops: the one that holds the fleet longer.
    return std::make_tuple(-a.profile.HoldEnd(), a.origin) < std::make_tuple(-b.profile.HoldEnd(), b.origin);
  }
  return std::make_tuple(a.profile.t0, a.origin) < std::make_tuple(b.profile.t0, b.origin);
}

bool SharedPace::Stale(const PaceRequest& request) {
  for (auto& [origin, epoch] : newest_epoch_) {
    if (origin != request.origin) continue;
    if (request.epoch < epoch) return true;
    epoch = request.epoch;
    return false;
  }
  newest_epoch_.emplace_back(request.origin, request.epoch);
  return false;
}

bool SharedPace::Offer(const PaceRequest& request, double t) {
  if (!request.valid() || !Finite(request.profile) || t >= request.profile.End()) return false;
  if (Stale(request)) return false;
  Expire(t);
  if (held_.valid() && !Precedes(request, held_)) return false;
  const bool same_as_last = SameRequest(request, last_winner_);
  const bool overlaps_last = request.profile.t0 < last_winner_.profile.End() && last_winner_.profile.t0 < request.profile.End();
  if (!request.profile.IsStop() && last_winner_.valid() && !same_as_last && overlaps_last &&
      Precedes(last_winner_, request)) {
    return false;  // an adjustment that lost to the last winner while both were in force
  }
  if (same_as_last && !held_.valid()) return false;  // that one has ended here already
  if (held_.valid()) {
    // Replaced while in force: the part of its shift already flown is kept in γ_d (the new one
    // starts from plain time at its t0; a jump in γ_d, which nothing integrates).
    past_shift_ += held_.profile.Offset(t);
  }
  held_ = request;
  last_winner_ = request;
  return true;
}

void SharedPace::Expire(double t) {
  if (held_.valid() && t >= held_.profile.End()) {
    past_shift_ += held_.profile.TotalShift();
    held_ = PaceRequest{};
  }
}

}  // namespace fleet::vehicle
