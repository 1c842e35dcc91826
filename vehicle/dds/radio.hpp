#pragma once
/// How coordination messages travel between vehicles (docs/faults.md, "How the messages
/// travel"): one interface, two transports, the same receiver-side fault model behind both
/// (CoordinationReceiver, in CoordinationLink).
///   WorldRadio (lockstep): the state of tick k goes to the simulator with the command of tick k
///     and comes back to every vehicle with tick k + 1 — O(N) samples per tick, no second wait,
///     reproducible from the seed.
///   DdsRadio (realtime, hardware): peer to peer on fleet/coordination, BEST_EFFORT.

#include <cstdint>
#include <string>
#include <vector>

#include "fleet/lockstep.h"
#include "vehicle/core/radio_message.hpp"
#include "vehicle/core/shared_pace.hpp"
#include "vehicle/core/virtual_target.hpp"

namespace fleet::vehicle {

/// What a vehicle sends once a tick: its virtual time and the shared pace it holds.
struct OutgoingState {
  VirtualTime time;
  double gamma_d = 0.0;      ///< [s]
  double gamma_dot_d = 1.0;  ///< [-]
  PaceRequest pace;
};

class Radio {
 public:
  virtual ~Radio() = default;

  /// Hands this vehicle's state of tick k to the network; `command` is the command of tick k,
  /// not yet written (the world radio carries the state in it).
  virtual void Send(std::uint64_t k, const OutgoingState& state, fleet::VehicleCommand& command) = 0;

  /// Appends to `out` the neighbours' messages of ticks before k that reached this vehicle by
  /// tick k. `awaited`: in lockstep, the neighbours whose tick k − 1 message the fault model
  /// delivers (a transport that can lose packets waits a little for them; the world radio
  /// cannot lose any). `t` [s] is for logs.
  virtual void Receive(std::uint64_t k, double t, const fleet::SimTick& tick,
                       const std::vector<std::uint16_t>& awaited, std::vector<RadioMessage>& out) = 0;

  /// Whether Receive uses `awaited` (computing it costs a pass over the neighbours).
  virtual bool Waits(bool lockstep) const = 0;

  /// "n = …, p50 = … µs, p99 = … µs" of the one-way delivery latency, or why there is none.
  virtual std::string LatencyReport() = 0;

  /// Whether the radio can stop receiving vehicles that are not neighbours (Listen).
  virtual bool Filters() const { return false; }

  /// The senders whose messages this vehicle may use in the ticks around now (every link into
  /// it that the fault model has up: only those can be delivered); `all`: every other vehicle.
  /// A radio that Filters() stops receiving the others; the fault model still decides delivery.
  virtual void Listen(const std::vector<std::uint16_t>& senders, bool all) {
    (void)senders;
    (void)all;
  }

  /// Realtime clock: the radio's delivery threads may run at realtime priority.
  virtual void SetRealtime() {}

  /// Messages the radio itself refused so far (validation, unknown senders, too far ahead).
  virtual std::uint64_t rejected() const { return 0; }

  /// Whether the radio can reach the fleet: a vehicle reports itself ready only then.
  virtual bool Connected() const { return true; }
};

}  // namespace fleet::vehicle
