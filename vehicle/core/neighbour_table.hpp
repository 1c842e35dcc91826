#pragma once
/// The receiver's table of neighbour virtual times: what each sender last delivered, when it
/// becomes usable (delay), and whether it is still fresh (docs/faults.md;
/// network.neighbor_timeout of the mission file).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "vehicle/core/coordination_law.hpp"
#include "vehicle/core/vehicle_index.hpp"

namespace fleet::vehicle {

/// How a neighbour's γ_j is brought to the receiving tick.
enum class AgeCompensation {
  /// γ_j + γ̇_j (k − k_s) dt_ctrl, k_s the tick at which γ_j was valid. Without it every
  /// message is (delay + 1) ticks old in lockstep and Σ_j (γ_i − γ_j) carries a bias of
  /// n_i γ̇ (delay + 1) dt_ctrl, which slows the whole fleet to
  /// γ̇ = b / (b + a n_i (delay + 1) dt_ctrl) instead of 1 (n_i neighbours of vehicle i).
  kExtrapolate,
  kNone,  ///< γ_j as received (the article's law, which assumes no delay)
};

enum class RecordStatus {
  kOk,             ///< stored (pending until its usable tick)
  kUnknownSender,  ///< not one of the sender ids given at construction
  kNotFinite,      ///< γ_j not finite: discarded (γ̇_j non-finite is accepted, see Fresh)
  kQueueFull,      ///< max_pending messages of this sender not yet usable: discarded
  kDuplicate,      ///< a sample of this sender with the same stamp is already held: discarded
};

/// Per-sender store of delivered coordination messages, fixed capacity (no allocation after
/// construction). Per receiver and tick k:
///   on a message delivered by the fault model:  Record(from, γ_j, γ̇_j, k_s, usable_tick)
///   before the law runs:                        Fresh(k) → the γ_j to use at tick k
/// A sample becomes usable at its usable_tick (NetworkFaultModel::UsableTick). Of the usable
/// samples of a sender the one with the latest stamp is kept. A sender is fresh at k if it
/// delivered something usable at some tick u ≤ k with (k − u) dt_ctrl ≤ neighbor_timeout;
/// a sender silent for longer is dropped from the sum until it delivers again.
class NeighbourTable {
 public:
  static constexpr std::size_t kDefaultMaxPending = 64;

  /// sender_ids: the possible senders (unique). dt_ctrl [s] > 0, neighbor_timeout [s] > 0;
  /// max_pending ≥ 1 not-yet-usable samples per sender (≥ delay + 1 for lockstep traffic, one
  /// message per tick). Throws std::invalid_argument on bad arguments.
  NeighbourTable(std::vector<std::uint16_t> sender_ids, double dt_ctrl, double neighbor_timeout,
                 std::size_t max_pending = kDefaultMaxPending,
                 AgeCompensation compensation = AgeCompensation::kExtrapolate);

  /// Stores a delivered message: γ_j [s] and γ̇_j [-] valid at tick stamp_tick, usable by this
  /// receiver from usable_tick on. Does not allocate.
  RecordStatus Record(std::uint16_t from, double gamma, double gamma_dot, std::uint64_t stamp_tick,
                      std::uint64_t usable_tick);

  /// The γ_j of every fresh sender at tick k, age-compensated as chosen (a non-finite γ̇_j is
  /// used as 0 age, i.e. raw γ_j). Ticks passed to Fresh must not decrease. The view (and
  /// fresh_ids()) stays valid until the next call. Does not allocate.
  GammaSpan Fresh(std::uint64_t tick);

  /// The ids matching the last Fresh() result, same order.
  const std::uint16_t* fresh_ids() const { return fresh_ids_.data(); }
  std::size_t fresh_count() const { return fresh_count_; }

  /// Forgets everything from one sender (e.g. declared lost) / from all.
  void Forget(std::uint16_t id);
  void Clear();

  /// The timeout in whole ticks: fresh iff k − u ≤ timeout_ticks().
  std::uint64_t timeout_ticks() const { return timeout_ticks_; }
  const std::vector<std::uint16_t>& sender_ids() const { return sender_ids_; }

 private:
  struct Sample {
    double gamma = 0.0;
    double gamma_dot = 0.0;
    std::uint64_t stamp_tick = 0;
    std::uint64_t usable_tick = 0;
  };
  struct Sender {
    bool has_latest = false;
    Sample latest;                      // usable sample with the latest stamp
    std::uint64_t last_delivery = 0;    // latest usable tick of a promoted sample
    std::size_t pending_count = 0;      // samples in pending_[offset, offset + count)
  };
  int IndexOf(std::uint16_t id) const { return index_.Of(id); }

  std::vector<std::uint16_t> sender_ids_;
  VehicleIndex index_;  // sender id → position in sender_ids_, O(1)
  double dt_ctrl_;
  std::uint64_t timeout_ticks_;
  std::size_t max_pending_;
  AgeCompensation compensation_;
  std::vector<Sender> senders_;
  std::vector<Sample> pending_;  // max_pending_ slots per sender
  std::vector<double> fresh_gammas_;
  std::vector<std::uint16_t> fresh_ids_;
  std::size_t fresh_count_ = 0;
};

}  // namespace fleet::vehicle
