#pragma once
/// Receiver-side communication fault model of the coordination links (docs/faults.md; the
/// `network:` section of the mission file): which message i → j of which tick
/// is delivered, and from which tick the receiver may use it. Seeded and deterministic.

#include <cstdint>
#include <vector>

#include "vehicle/core/network_spec.hpp"
#include "vehicle/core/vehicle_index.hpp"

namespace fleet::vehicle {

/// Decides, per directed link from → to and per send tick k (time k · dt_ctrl, mission time
/// when tick 0 is the mission start), whether a coordination message is delivered:
///
///   Delivered = topology(k) links from and to  AND  link not cut at k  AND  u ≥ p(from, to, k),
///   u = LossDraw(seed, from, to, k) ∈ [0, 1),
///
/// a pure function of its arguments and of the configuration (spec + runtime changes), so every
/// receiver decides identically in every run whatever the arrival order of messages.
///
/// Topology at tick k (time t = k dt_ctrl): without a schedule, network.topology. With one:
/// t' = t (switch_period = 0) or t mod switch_period (> 0); the last entry with at ≤ t' (later
/// entries win on equal at); before the first entry, network.topology. The schedule therefore
/// restarts from the base topology at every cycle. (A relative tolerance of 1e-6 dt_ctrl makes
/// t = 400 · 0.01 count as 4.0.)
///
/// Delay: a message sent at tick k is usable by the receiver from tick
///   UsableTick(k) = k + DelayTicks(k) + 1,
/// the + 1 being the lockstep exchange: a vehicle computing tick k waits for the messages of
/// tick k − 1 (docs/architecture.md, "Time"). With delay 0 the message of tick k is used at k + 1.
///
/// Runtime changes (fault commands) are kept as a list keyed by the tick they take effect
/// from; the state at tick k applies, in order of tick (then of the calls), every change with
/// from_tick ≤ k. Queries are therefore pure functions of the tick too, also for ticks before
/// a change arrived (which is what lets every vehicle apply a command consistently if the
/// command names its effective tick). A query costs O(number of changes); no allocation.
/// Setters return false (and change nothing) on a bad argument; they may allocate.
/// Links are directed: CutLink(1, 2) stops 1 → 2 only; call both ways for a cut cable.
class NetworkFaultModel {
 public:
  /// Throws std::invalid_argument on: dt_ctrl not finite and > 0; duplicate vehicle ids;
  /// loss outside [0, 1]; delay_ticks < 0; neighbor_timeout not > 0; switch_period < 0;
  /// schedule times negative, decreasing, or ≥ switch_period (> 0: they would never apply);
  /// a topology naming an unknown vehicle or a self-link.
  NetworkFaultModel(const NetworkSpec& spec, std::vector<std::uint16_t> vehicle_ids,
                    double dt_ctrl);

  /// Whether the message from → to sent at tick `tick` is delivered. false for from == to
  /// or an unknown id.
  bool Delivered(std::uint16_t from, std::uint16_t to, std::uint64_t tick) const;

  /// Topology and cuts only (no loss draw): could from → to deliver at `tick`?
  bool LinkUp(std::uint16_t from, std::uint16_t to, std::uint64_t tick) const;

  /// The drop probability of from → to at `tick` (spec.loss, SetLoss, SetLinkLoss). NaN for an
  /// unknown id.
  double LinkLoss(std::uint16_t from, std::uint16_t to, std::uint64_t tick) const;

  /// The loss draw u ∈ [0, 1): SplitMix64 finaliser chained over seed, (from, to) and tick,
  /// top 53 bits. The message is dropped iff u < p.
  static double LossDraw(std::uint64_t seed, std::uint16_t from, std::uint16_t to,
                         std::uint64_t tick);

  /// The delay in ticks of a message sent at `sent_tick` (spec.delay_ticks, SetDelay).
  int DelayTicks(std::uint64_t sent_tick) const;
  /// sent_tick + DelayTicks(sent_tick) + 1: the first tick the receiver may use it.
  std::uint64_t UsableTick(std::uint64_t sent_tick) const;
  /// The largest delay configured so far (to size a NeighbourTable's queue: delay + 1).
  int max_delay_ticks() const { return max_delay_ticks_; }

  /// The senders j whose link j → id is up at `tick` (LinkUp), in vehicle_ids order.
  /// Allocates (logs and tests).
  std::vector<std::uint16_t> Neighbours(std::uint16_t id, std::uint64_t tick) const;

  // Runtime changes, effective for every tick ≥ from_tick.
  /// Every link's drop probability to p ∈ [0, 1] (clears earlier SetLinkLoss values).
  bool SetLoss(double p, std::uint64_t from_tick);
  /// One directed link's drop probability to p ∈ [0, 1].
  bool SetLinkLoss(std::uint16_t from, std::uint16_t to, double p, std::uint64_t from_tick);
  /// Blocks from → to regardless of topology and loss, until RestoreLink.
  bool CutLink(std::uint16_t from, std::uint16_t to, std::uint64_t from_tick);
  /// Undoes CutLink (the topology and loss still apply).
  bool RestoreLink(std::uint16_t from, std::uint16_t to, std::uint64_t from_tick);
  /// Replaces the topology, and the whole schedule with it.
  bool SetTopology(const Topology& topology, std::uint64_t from_tick);
  /// Sets the delay to ticks ≥ 0 for messages sent from from_tick on.
  bool SetDelay(int ticks, std::uint64_t from_tick);

  const std::vector<std::uint16_t>& vehicle_ids() const { return vehicle_ids_; }
  /// Position of `id` in vehicle_ids() (O(1)), or -1 for an id the network does not know.
  int IndexOf(std::uint16_t id) const { return index_.Of(id); }
  double dt_ctrl() const { return dt_ctrl_; }
  double neighbor_timeout() const { return spec_.neighbor_timeout; }
  std::uint64_t seed() const { return spec_.seed; }
  const NetworkSpec& spec() const { return spec_; }

 private:
  enum class ChangeKind { kLoss, kLinkLoss, kCut, kRestore, kTopology, kDelay };
  struct Change {
    std::uint64_t tick = 0;
    ChangeKind kind = ChangeKind::kLoss;
    int from = -1;        // vehicle index
    int to = -1;
    double value = 0.0;   // loss
    int integer = 0;      // delay, or topology index
  };
  struct LinkState {
    bool up = false;
    double loss = 0.0;
  };

  int ScheduledTopology(std::uint64_t tick) const;  // index into adjacency_
  LinkState Link(int from, int to, std::uint64_t tick) const;
  void AddChange(const Change& change);
  bool Adjacent(int topology, int from, int to) const {
    return adjacency_[topology][static_cast<std::size_t>(from) * vehicle_ids_.size() +
                                static_cast<std::size_t>(to)] != 0;
  }

  NetworkSpec spec_;
  std::vector<std::uint16_t> vehicle_ids_;
  VehicleIndex index_;  // id → position in vehicle_ids_, O(1)
  double dt_ctrl_;
  // adjacency_[0]: spec.topology; [1 + i]: schedule entry i; then SetTopology ones. N×N, 0/1.
  std::vector<std::vector<unsigned char>> adjacency_;
  std::vector<Change> changes_;  // sorted by tick, stable
  int max_delay_ticks_ = 0;
};

}  // namespace fleet::vehicle
