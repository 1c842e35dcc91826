#include "vehicle/core/speed_adjustment.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

namespace fleet::vehicle {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr int kBisections = 100;         // size search; stops earlier at kHoldResolution
constexpr double kHoldResolution = 1e-6;  // [s]
constexpr double kLongestHold = 1e3;      // [s]: beyond any look-ahead
constexpr double kSeparationRounding = 1e-9;  // [s]: the closed form hits the target up to this

// Arrival-time separation (signed, vehicle minus obstacle) with this profile.
double SignedSeparation(const PaceProfile& profile, const CollisionPrediction& c, double t_now,
                        double gamma_now) {
  return ArrivalTime(profile, t_now, gamma_now, c.gamma_col) - c.t_col;
}

}  // namespace

double ArrivalTime(const PaceProfile& profile, double t_now, double gamma_now, double gamma_target) {
  double remaining = gamma_target - gamma_now;
  if (!(remaining > 0.0)) return t_now;
  const std::array<double, 4> breaks = {profile.t0, profile.t0 + profile.ramp,
                                        profile.t0 + profile.ramp + profile.hold, profile.End()};
  double t = t_now;
  for (std::size_t i = 0; i <= breaks.size(); ++i) {
    const double t_end = i < breaks.size() ? breaks[i] : kInfinity;
    if (!(t_end > t)) continue;
    // On (t, t_end) γ̈_d is constant: γ advances g τ + a τ²/2.
    const double g = profile.GammaDotD(t);
    const double a = std::isfinite(t_end) ? profile.GammaDDotD(0.5 * (t + t_end)) : 0.0;
    const double length = t_end - t;
    const double reach = std::isfinite(length) ? g * length + 0.5 * a * length * length : kInfinity;
    if (reach >= remaining) {
      // The root of a τ²/2 + g τ = remaining in its cancellation-free form.
      const double root = std::sqrt(std::max(0.0, g * g + 2.0 * a * remaining));
      const double denominator = g + root;
      if (!(denominator > 0.0)) return kInfinity;
      return t + std::min(length, 2.0 * remaining / denominator);
    }
    remaining -= reach;
    t = t_end;
  }
  return kInfinity;
}

bool ProfileResolves(const PaceProfile& active, const CollisionPrediction& c, double t_now,
                     double gamma_now, double t_sep) {
  if (c.is_static) return false;
  if (c.time_aligned_conflict && c.delta_t_v >= t_sep) return false;  // not a crossing: see PlanSpeedAdjustment
  return std::abs(ArrivalTime(active, t_now, gamma_now, c.gamma_col) - c.t_col) >= t_sep;
}

SpeedAdjustmentPlan PlanSpeedAdjustment(const CollisionPrediction& c, double t_now,
                                        double gamma_now, const SpeedAdjustmentParams& p) {
  SpeedAdjustmentPlan plan;
  plan.profile.t0 = t_now;
  std::ostringstream why;
  if (c.is_static) {
    plan.why = "static obstacle: a time separation cannot clear it (replan)";
    return plan;
  }
  const VirtualTimeLimits& limits = p.limits;
  if (!std::isfinite(t_now) || !std::isfinite(gamma_now) || !std::isfinite(c.gamma_col) ||
      !std::isfinite(c.t_col) || !(p.t_sep > 0.0) || !(p.margin >= 0.0) ||
      !(p.accel_fraction > 0.0 && p.accel_fraction <= 1.0) ||
      !(p.range_fraction > 0.0 && p.range_fraction <= 1.0) || !(limits.gamma_ddot_max > 0.0)) {
    plan.why = "bad input: non-finite state or parameters out of range";
    return plan;
  }
  // (γ_col − γ) − (t_col − t): > 0 the vehicle passes p_col after the obstacle.
  const double separation_now = (c.gamma_col - gamma_now) - (c.t_col - t_now);
  const double target = p.t_sep + p.margin;
  if (std::abs(separation_now) >= target && c.time_aligned_conflict) {
    plan.why = "the paths' crossing is already t_sep apart, yet at gamma_dot = 1 the obstacle comes within "
               "d_safe (it moves along or beside the path): a time separation at the crossing does not "
               "clear it (replan)";
    return plan;
  }
  if (std::abs(separation_now) >= target) {
    plan.feasible = plan.preferable = true;
    plan.separation_after = std::abs(separation_now);
    plan.t_arrive = t_now + (c.gamma_col - gamma_now);
    return plan;
  }
  const int preferred = separation_now >= 0.0 ? 1 : -1;  // Eq. (30)'s sign: +1 slow down

  // One direction: +1 slows the mission (arrive later), −1 speeds it up.
  const auto attempt = [&](int direction, std::ostringstream& reason) {
    SpeedAdjustmentPlan out;
    out.profile.t0 = t_now;
    const double delta_t_vpref = p.t_sep - direction * separation_now;  // Eq. (29)
    out.shift_needed = direction * delta_t_vpref;
    out.preferable = p.t_sep >= delta_t_vpref;
    const char* name = direction > 0 ? "slowing down" : "speeding up";
    const double range = p.range_fraction *
                         (direction > 0 ? 1.0 - limits.gamma_dot_min : limits.gamma_dot_max - 1.0);
    const double accel = p.accel_fraction * limits.gamma_ddot_max;
    if (!(range > 0.0)) {
      reason << name << ": no room (gamma_dot limits [" << limits.gamma_dot_min << ", "
             << limits.gamma_dot_max << "])";
      return out;
    }
    const double needed = target - direction * separation_now;  // arrival change aimed for [s]
    const double ramp_full = range / accel;
    out.profile.accel = -direction * accel;
    // Smallest profile that accrues the shift before it ends: accel·ramp·(ramp + hold) = needed
    // (a shorter ramp and no hold when that suffices).
    if (needed <= accel * ramp_full * ramp_full) {
      out.profile.ramp = std::sqrt(needed / accel);
      out.profile.hold = 0.0;
    } else {
      out.profile.ramp = ramp_full;
      out.profile.hold = needed / (accel * ramp_full) - ramp_full;
    }
    const auto achieved = [&](const PaceProfile& profile) {
      return direction * SignedSeparation(profile, c, t_now, gamma_now);
    };
    // The profiles of size x: a ramp of x (no hold) up to ramp_full, then a hold of
    // x − ramp_full. |γ̇_d − 1| grows pointwise with x, so the separation does too.
    const auto sized = [&](double x) {
      PaceProfile profile = out.profile;
      profile.ramp = std::min(x, ramp_full);
      profile.hold = std::max(0.0, x - ramp_full);
      return profile;
    };
    if (achieved(out.profile) < target - kSeparationRounding) {
      // The vehicle reaches γ_col before that profile is over: search the size.
      const double largest = ramp_full + kLongestHold;
      const double best = achieved(sized(largest));
      if (!(best >= target)) {
        reason << name << ": the vehicle reaches the collision point (gamma_col " << c.gamma_col
               << " s) before |gamma_dot_d - 1| <= " << range << " at |gamma_ddot_d| <= " << accel
               << " can separate it by " << target << " s (at most " << std::max(best, 0.0)
               << " s)";
        return out;
      }
      double low = out.profile.ramp + out.profile.hold;  // the closed form's size: too small
      double high = largest;
      for (int i = 0; i < kBisections && high - low > kHoldResolution; ++i) {
        const double middle = 0.5 * (low + high);
        (achieved(sized(middle)) >= target ? high : low) = middle;
      }
      out.profile = sized(high);
    }
    const double g_extreme = 1.0 + out.profile.accel * out.profile.ramp;
    if (g_extreme < limits.gamma_dot_min - 1e-12 || g_extreme > limits.gamma_dot_max + 1e-12) {
      reason << name << ": gamma_dot_d " << g_extreme << " leaves the limits";  // cannot happen
      return out;
    }
    out.t_arrive = ArrivalTime(out.profile, t_now, gamma_now, c.gamma_col);
    out.separation_after = std::abs(out.t_arrive - c.t_col);
    out.feasible = true;
    if (!out.preferable) {
      reason << name << " needs an arrival change of " << delta_t_vpref << " s > t_sep " << p.t_sep
             << " s (Eq. 29)";
    }
    return out;
  };

  std::ostringstream first_reason;
  plan = attempt(preferred, first_reason);
  if (plan.feasible) {
    plan.why = first_reason.str();
    return plan;
  }
  std::ostringstream second_reason;
  SpeedAdjustmentPlan other = attempt(-preferred, second_reason);
  if (other.feasible) {
    other.why = first_reason.str() + "; " + second_reason.str();
    return other;
  }
  plan.why = first_reason.str() + "; " + second_reason.str();
  return plan;
}

}  // namespace fleet::vehicle
