#include "vehicle/core/input_guard.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fleet::vehicle {

namespace {

// |a − b| within the tolerance of rounding relative to their size.
bool Close(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); }

// The reason's text, made only when a sample is refused (a stream may allocate).
template <class... Parts>
std::string Say(const Parts&... parts) {
  std::ostringstream out;
  (out << ... << parts);
  return out.str();
}

}  // namespace

std::optional<std::string> CheckArrivalTick(std::uint64_t message_tick, std::uint64_t k, bool lockstep) {
  const std::uint64_t ahead = lockstep ? kRadioTicksAheadLockstep : kRadioTicksAheadRealtime;
  if (message_tick > k && message_tick - k > ahead) {
    return Say("from the future: of tick ", message_tick, ", this vehicle is at tick ", k, " (at most ", ahead,
               " ahead)");
  }
  return std::nullopt;
}

TickGuard::TickGuard(const InputGuardParams& params) : params_(params), index_(params.vehicle_ids) {}

std::optional<std::string> TickGuard::Check(const TickHeader& tick, const std::vector<std::uint16_t>& live,
                                            const std::vector<std::uint16_t>& state_ids, double now_s,
                                            TickKind& kind) const {
  if (!std::isfinite(tick.t) || !std::isfinite(tick.mission_start)) return std::string("t is not finite");
  const double expected_t = static_cast<double>(tick.k) * params_.dt_ctrl;
  if (!Close(tick.t, expected_t)) {
    return Say("tick ", tick.k, " at t = ", tick.t, " s (tick x dt_ctrl = ", expected_t, " s)");
  }
  if (!(tick.t <= kMaxSimulationTime)) {
    return Say("t = ", tick.t, " s (at most ", kMaxSimulationTime, " s)");
  }
  if (!Close(tick.mission_start, params_.start_time)) {
    return Say("mission_start = ", tick.mission_start, " s (the mission's start_time is ", params_.start_time, " s)");
  }
  if (newest_ && tick.lockstep != lockstep_) {
    return std::string("the clock mode changed (") + (lockstep_ ? "lockstep" : "realtime") + " so far)";
  }
  int previous = -1;
  bool own_live = false;
  for (const std::uint16_t id : live) {
    const int slot = index_.Of(id);
    if (slot < 0) {
      return Say("live vehicle ", id, " is not in the mission");
    }
    if (slot <= previous) {
      return Say("live vehicle ", id, " out of mission order, or listed twice");
    }
    previous = slot;
    own_live = own_live || id == params_.own_id;
  }
  if (state_ids.size() != live.size()) {
    return Say(state_ids.size(), " states for ", live.size(), " live vehicles");
  }
  for (std::size_t i = 0; i < live.size(); ++i) {
    if (state_ids[i] != live[i]) {
      return Say("states[", i, "] is vehicle ", state_ids[i], "'s, live[", i, "] is ", live[i]);
    }
  }
  kind = TickKind::kNew;
  if (!newest_) return std::nullopt;
  if (tick.k < *newest_) {
    return Say("stale: tick ", tick.k, " is older than tick ", *newest_, ", acted on already");
  }
  if (tick.k == *newest_) {
    kind = TickKind::kRepeat;
    return std::nullopt;
  }
  const std::uint64_t jump = tick.k - *newest_;
  if (lockstep_) {
    // The clock waits for this vehicle: it skips ahead only once the run ended or without it.
    if (jump > 1 && !tick.final_tick && own_live) {
      return Say("from the future: tick ", tick.k, " after tick ", *newest_,
                 " (lockstep: the clock waits for this vehicle)");
    }
    return std::nullopt;
  }
  const double wall = std::max(0.0, now_s - newest_wall_s_);
  const double allowed = 1.5 * wall / params_.dt_ctrl + static_cast<double>(kRealtimeTickSlack);
  if (static_cast<double>(jump) > allowed) {
    return Say("from the future: tick ", tick.k, " ", jump, " ticks after tick ", *newest_, ", ", wall,
               " s of wall time later");
  }
  return std::nullopt;
}

void TickGuard::Accept(const TickHeader& tick, double now_s) {
  if (!newest_) lockstep_ = tick.lockstep;
  newest_ = tick.k;
  newest_wall_s_ = now_s;
}

std::optional<std::string> TickGuard::CheckTrack(double t_track, double t_tick) {
  if (!std::isfinite(t_track)) return std::string("t is not finite");
  if (t_track > t_tick + 1e-9 * std::max(1.0, std::abs(t_tick))) {
    return Say("from the future: measured at t = ", t_track, " s, after the tick's ", t_tick, " s");
  }
  if (t_track < t_tick - kMaxTrackAge) {
    return Say("stale: measured at t = ", t_track, " s, more than ", kMaxTrackAge, " s before the tick's ", t_tick,
               " s");
  }
  return std::nullopt;
}

CoordinationGuard::CoordinationGuard(const InputGuardParams& params) : params_(params), index_(params.vehicle_ids) {
  if (params_.vehicle_limits.size() != params_.vehicle_ids.size()) {
    throw std::invalid_argument("CoordinationGuard: one VirtualTimeLimits per vehicle id");
  }
}

std::optional<std::string> CoordinationGuard::Check(const RadioMessage& message, std::uint64_t k) const {
  const int slot = index_.Of(message.sender);
  if (slot < 0) {
    return Say("sender ", message.sender, " is not in the mission");
  }
  if (message.sender == params_.own_id) return std::string("sender is this vehicle");
  if (message.tick >= k) {
    return Say("from the future: of tick ", message.tick, ", at tick ", k);
  }
  const VirtualTimeLimits& limits = params_.vehicle_limits[static_cast<std::size_t>(slot)];
  if (!std::isfinite(message.gamma) || !std::isfinite(message.gamma_dot)) {
    return std::string("gamma or gamma_dot is not finite");
  }
  // Since the start at most γ̇_max a second (Eq. 17), one period of rounding to spare.
  const double elapsed = std::max(0.0, static_cast<double>(message.tick) * params_.dt_ctrl - params_.start_time);
  const double gamma_max =
      limits.gamma_dot_max * (elapsed + params_.dt_ctrl) * (1.0 + kGuardTolerance) + kGuardTolerance;
  if (!(message.gamma >= -kGuardTolerance && message.gamma <= gamma_max)) {
    return Say("gamma = ", message.gamma, " s (vehicle ", message.sender, " can be in [0, ", gamma_max,
               "] s at tick ", message.tick, ")");
  }
  if (!(message.gamma_dot >= limits.gamma_dot_min - kGuardTolerance &&
        message.gamma_dot <= limits.gamma_dot_max * (1.0 + kGuardTolerance) + kGuardTolerance)) {
    return Say("gamma_dot = ", message.gamma_dot, " (vehicle ", message.sender, "'s limits: [",
               limits.gamma_dot_min, ", ", limits.gamma_dot_max, "])");
  }
  if (message.pace.valid()) {
    if (auto pace = CheckPace(message.pace, message.tick)) return "pace request: " + *pace;
  }
  return std::nullopt;
}

std::optional<std::string> CoordinationGuard::CheckPace(const PaceRequest& pace, std::uint64_t sent_tick) const {
  if (!index_.Contains(pace.origin)) {
    return Say("origin ", pace.origin, " is not in the mission");
  }
  const PaceProfile& p = pace.profile;
  if (!std::isfinite(p.t0) || !std::isfinite(p.accel) || !std::isfinite(p.ramp) || !std::isfinite(p.hold) ||
      p.ramp < 0.0 || p.hold < 0.0) {
    return std::string("not finite, or a negative ramp or hold");
  }
  const VirtualTimeLimits& fleet = params_.fleet_limits;
  const double accel_limit = p.IsStop() ? std::max(fleet.gamma_ddot_max, params_.stop_gamma_ddot) : fleet.gamma_ddot_max;
  if (!(std::abs(p.accel) <= accel_limit * (1.0 + kGuardTolerance))) {
    return Say("gamma_ddot_d = ", p.accel, " 1/s (the fleet's limit is ", accel_limit, " 1/s)");
  }
  const double peak = 1.0 + p.accel * p.ramp;
  if (!(peak >= fleet.gamma_dot_min - kGuardTolerance &&
        peak <= fleet.gamma_dot_max * (1.0 + kGuardTolerance) + kGuardTolerance)) {
    return Say("gamma_dot_d to ", peak, " (the fleet's limits: [", fleet.gamma_dot_min, ", ", fleet.gamma_dot_max,
               "])");
  }
  const double longest = params_.max_hold * (1.0 + kGuardTolerance) + kGuardTolerance;
  if (!(p.hold <= longest && p.ramp <= longest)) {
    return Say("ramp ", p.ramp, " s, hold ", p.hold, " s (at most ", params_.max_hold, " s)");
  }
  const double t_sent = static_cast<double>(sent_tick) * params_.dt_ctrl;
  const double slack = params_.dt_ctrl + kGuardTolerance * std::max(1.0, std::abs(t_sent));
  if (!(p.t0 <= t_sent + slack && p.t0 >= params_.start_time - slack)) {
    return Say("starts at t0 = ", p.t0, " s (sent at ", t_sent, " s, the mission starts at ", params_.start_time,
               " s)");
  }
  return std::nullopt;
}

}  // namespace fleet::vehicle
