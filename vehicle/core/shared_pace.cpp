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
  return std::make_tuple(a.profile.t0, a.origin, a.epoch) < std::make_tuple(b.profile.t0, b.origin, b.epoch);
}

bool SharedPace::Offer(const PaceRequest& request, double t) {
  if (!request.valid() || !Finite(request.profile) || t >= request.profile.End()) return false;
  Expire(t);
  if (held_.valid() && !Precedes(request, held_)) return false;
  if (held_.valid()) {
    // Replaced while in force: the part of its shift already flown is kept in γ_d (the new one
    // starts from plain time at its t0; a jump in γ_d, which nothing integrates).
    past_shift_ += held_.profile.Offset(t);
  }
  held_ = request;
  return true;
}

void SharedPace::Expire(double t) {
  if (held_.valid() && t >= held_.profile.End()) {
    past_shift_ += held_.profile.TotalShift();
    held_ = PaceRequest{};
  }
}

}  // namespace fleet::vehicle
