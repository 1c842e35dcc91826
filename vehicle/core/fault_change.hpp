#pragma once
/// A fault command (fleet/fault, scripts/inject_fault.sh) applied to a vehicle's receiver-side
/// fault model, without DDS: the edge converts the sample (coordination_link.cpp) after the sample
/// validator (idl/transport/validate.hpp) has passed it; this applies it and says what it did.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "vehicle/core/network_fault_model.hpp"

namespace fleet::vehicle {

struct FaultChange {
  enum class Kind { kLoss, kCut, kRestore, kTopology, kDelay };
  Kind kind = Kind::kLoss;
  double loss = 0.0;                                          ///< kLoss: [0, 1]
  std::int64_t delay_ticks = 0;                               ///< kDelay: ≥ 0
  std::string topology;                                       ///< kTopology: all_to_all | ring | line | edges
  std::vector<std::pair<std::uint16_t, std::uint16_t>> links; ///< (from, to); kLoss: empty means every link
};

/// Applies `change` to `network` from mission tick m. `max_delay_ticks`: the largest delay the
/// vehicle's neighbour table holds. Returns what it did ("loss 0.5 on 1->2"), or why it refused
/// ("rejected (...): an unknown vehicle, or a value out of range"), in which case the model may be
/// partly changed only for the links that were known (as each link is applied on its own).
std::string ApplyFaultChange(NetworkFaultModel& network, const FaultChange& change, std::uint64_t m,
                             std::int64_t max_delay_ticks);

}  // namespace fleet::vehicle
