#pragma once
/// What a vehicle checks, against its mission, of every sample before it may reach a control law
/// (docs/architecture.md, "Validation of received samples"). The DDS edge first validates each sample on its own
/// (idl/transport/validate.hpp: finite numbers, sizes, ids ≠ 0, quaternion norms); these guards add what
/// needs the mission and the vehicle's history, in plain C++ (the edge converts):
///   TickGuard — the simulator's clock: the tick's time is its number × dt_ctrl, the mission start
///     and the clock mode are the mission's, the live vehicles are the mission's in mission order
///     (so known and unique) with one state each, in that order; no tick older than the newest one
///     acted on (a repeat of it is answered again), and none from the future: in lockstep the clock
///     waits for this vehicle, so after tick k comes k + 1 — a later one only once the run has ended
///     or without this vehicle (declared lost); in realtime no further ahead than the wall clock
///     since the last tick allows. Obstacle tracks are of the tick's time (kMaxTrackAge).
///   CoordinationGuard — a neighbour's coordination message (both radios): from another vehicle of
///     the mission, of an earlier tick, with a γ and γ̇ that vehicle can have reached (0 ≤ γ ≤
///     γ̇_max (t − start), γ̇_min ≤ γ̇ ≤ γ̇_max, its own limits, Eq. 17), and a relayed pace request
///     (Eq. 30) that a vehicle of the mission can have made: in the fleet's γ̇ and γ̈ limits, started
///     by the message's time, holding no longer than the avoidance's hold_time.
/// A rejected sample changes nothing (the guards keep no state from it); the edge counts it and
/// logs it, rate-limited. No allocation unless a sample is rejected (the reason's text).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vehicle/core/coordination_law.hpp"
#include "vehicle/core/radio_message.hpp"
#include "vehicle/core/vehicle_index.hpp"

namespace fleet::vehicle {

struct InputGuardParams {
  std::uint16_t own_id = 0;
  std::vector<std::uint16_t> vehicle_ids;          ///< the mission's, in mission order
  std::vector<VirtualTimeLimits> vehicle_limits;   ///< each vehicle's own (Eq. 17, 19), same order
  VirtualTimeLimits fleet_limits;                  ///< the tightest: pace requests are planned in them
  double dt_ctrl = 0.01;                           ///< [s]
  double start_time = 0.0;                         ///< simulation.start_time: γ = 0 [s]
  double max_hold = 3600.0;                        ///< the longest hold a pace request asks [s]
  /// |γ̈_d| a stop (PaceProfile::IsStop) may ask [1/s]: the StopGuard's, above γ̈_max.
  double stop_gamma_ddot = 0.0;
};

/// Relative tolerance of the plausibility bounds (far above rounding, far below a real excess).
inline constexpr double kGuardTolerance = 1e-6;
/// An obstacle track more than this older than its tick is stale [s] (the tracker fits 1 s).
inline constexpr double kMaxTrackAge = 1.0;
/// No simulation runs longer than this [s]: the first tick's time is bounded by it.
inline constexpr double kMaxSimulationTime = 1e7;
/// Realtime: a tick may be this many periods further ahead than the wall time since the newest
/// one acted on (delivery jitter, a burst after a stall), besides 1.5 × that wall time.
inline constexpr std::uint64_t kRealtimeTickSlack = 10;

/// A neighbour message further ahead of this vehicle's newest tick than this is not even filed
/// (DDS radio): in lockstep a neighbour is at most a tick ahead (the clock waits for everybody),
/// in realtime a stalled vehicle may fall behind by this much.
inline constexpr std::uint64_t kRadioTicksAheadLockstep = 2;
inline constexpr std::uint64_t kRadioTicksAheadRealtime = 100;

/// Why a message of tick `message_tick`, arriving while this vehicle's newest tick is k, is too
/// far ahead to be kept for later, or nullopt.
std::optional<std::string> CheckArrivalTick(std::uint64_t message_tick, std::uint64_t k, bool lockstep);

/// The clock fields of a tick (fleet::SimTick at the edge).
struct TickHeader {
  std::uint64_t k = 0;
  double t = 0.0;              ///< [s]
  double mission_start = 0.0;  ///< [s]
  bool lockstep = true;
  bool final_tick = false;
};

enum class TickKind { kNew, kRepeat };

class TickGuard {
 public:
  /// Throws std::invalid_argument when the ids repeat (the mission loader refuses that anyway).
  explicit TickGuard(const InputGuardParams& params);

  /// Why the tick is unusable, or nullopt with `kind` set: kNew (act on it, then Accept) or kRepeat
  /// (the newest tick acted on, again: answer it as before). `live`: the tick's live ids;
  /// `state_ids`: its states' vehicle ids in order; `now_s`: a monotonic wall clock [s].
  std::optional<std::string> Check(const TickHeader& tick, const std::vector<std::uint16_t>& live,
                                   const std::vector<std::uint16_t>& state_ids, double now_s, TickKind& kind) const;
  /// Remembers a kNew tick as the newest acted on.
  void Accept(const TickHeader& tick, double now_s);

  /// Why an obstacle track of a tick at t_tick is unusable (not of the tick's time), or nullopt.
  static std::optional<std::string> CheckTrack(double t_track, double t_tick);

  std::optional<std::uint64_t> newest() const { return newest_; }

 private:
  InputGuardParams params_;
  VehicleIndex index_;
  std::optional<std::uint64_t> newest_;
  double newest_wall_s_ = 0.0;
  bool lockstep_ = true;  // the clock mode of the first tick acted on
};

class CoordinationGuard {
 public:
  /// Throws std::invalid_argument when the ids repeat or the limits do not match them.
  explicit CoordinationGuard(const InputGuardParams& params);

  /// Why a neighbour's message is unusable at this vehicle's tick k, or nullopt.
  std::optional<std::string> Check(const RadioMessage& message, std::uint64_t k) const;
  /// The pace request part alone (origin, limits, times), sent with a message of tick `sent_tick`.
  std::optional<std::string> CheckPace(const PaceRequest& pace, std::uint64_t sent_tick) const;

  bool Known(std::uint16_t id) const { return index_.Contains(id); }

 private:
  InputGuardParams params_;
  VehicleIndex index_;
};

}  // namespace fleet::vehicle
