#pragma once
/// The desired pace of a speed adjustment (Eq. 30) as a finite profile of γ̈_d: a ramp of γ̈_d =
/// accel for `ramp` seconds, a hold at γ̇_d = 1 + accel·ramp for `hold` seconds, a ramp back of
/// γ̈_d = −accel, then γ̇_d = 1 again. Eq. (30)'s bang (−γ̈_max s̄ sign(·)) and its return
/// k₁(1 − γ̇_d) become these ramps, so that every vehicle that holds the request computes the same
/// γ_d, γ̇_d, γ̈_d at any time from four numbers, however late the request reached it.

#include <algorithm>

namespace fleet::vehicle {

struct PaceProfile {
  double t0 = 0.0;     ///< simulation time the first ramp starts [s]
  double accel = 0.0;  ///< signed γ̈_d of the first ramp [1/s]: > 0 speeds the mission up
  double ramp = 0.0;   ///< duration of each ramp [s], ≥ 0
  double hold = 0.0;   ///< duration of the hold between them [s], ≥ 0

  /// When γ̇_d is back at 1 [s].
  double End() const { return t0 + 2.0 * ramp + hold; }
  /// When the ramp back starts [s].
  double HoldEnd() const { return t0 + ramp + hold; }
  /// A stop: γ̇_d ramps all the way down to 0 (a speed adjustment never does: its range stops
  /// short of γ̇_min). Told from the four numbers, so it needs no field of its own on the wire.
  bool IsStop() const { return accel < 0.0 && 1.0 + accel * ramp <= kStopRate; }
  static constexpr double kStopRate = 1e-9;  ///< γ̇_d at or below this is stopped [-]
  bool Active(double t) const { return t >= t0 && t < End(); }

  /// γ̈_d(t) [1/s].
  double GammaDDotD(double t) const {
    if (t < t0 || t >= End()) return 0.0;
    if (t < t0 + ramp) return accel;
    if (t < t0 + ramp + hold) return 0.0;
    return -accel;
  }

  /// γ̇_d(t) [-].
  double GammaDotD(double t) const { return 1.0 + accel * RampArea(t); }

  /// ∫_{t0}^{t} (γ̇_d − 1) dt [s]: how far the desired virtual time γ_d has moved from plain
  /// time; this is the shift a vehicle flying γ̇ = γ̇_d gains (or loses) by t.
  double Offset(double t) const {
    // accel × the integral of RampArea, piece by piece.
    const double s = std::clamp(t - t0, 0.0, 2.0 * ramp + hold);
    const double up = std::min(s, ramp);
    double area = 0.5 * up * up;                                // first ramp
    area += ramp * std::clamp(s - ramp, 0.0, hold);             // hold
    const double down = std::clamp(s - ramp - hold, 0.0, ramp);  // second ramp
    area += ramp * down - 0.5 * down * down;
    return accel * area;  // after the end γ̇_d = 1: the shift stays
  }

  /// The total shift once the profile has ended: accel · ramp · (ramp + hold) [s].
  double TotalShift() const { return accel * ramp * (ramp + hold); }

 private:
  /// (γ̇_d − 1) / accel at t: rises to `ramp`, holds, falls back to 0.
  double RampArea(double t) const {
    const double s = t - t0;
    if (s <= 0.0 || s >= 2.0 * ramp + hold) return 0.0;
    if (s < ramp) return s;
    if (s < ramp + hold) return ramp;
    return 2.0 * ramp + hold - s;
  }
};

}  // namespace fleet::vehicle
