#pragma once
/// One vehicle's receiving side of the coordination network: every neighbour message goes
/// through the receiver-side fault model (delivered or dropped, delayed) into the neighbour
/// table, and the law gets the γ_j of the live neighbours that are fresh at its tick
/// (docs/faults.md). The one wiring of NetworkFaultModel and NeighbourTable:
/// the DDS link and the test fleets both use it.

#include <cstdint>
#include <vector>

#include "vehicle/core/coordination_law.hpp"
#include "vehicle/core/neighbour_table.hpp"
#include "vehicle/core/network_fault_model.hpp"
#include "vehicle/core/network_spec.hpp"

namespace fleet::vehicle {

class CoordinationReceiver {
 public:
  /// vehicle_ids: every vehicle of the mission (own_id among them). dt_ctrl [s] > 0. Throws
  /// std::invalid_argument when `network` cannot make a fault model. Allocates here only.
  CoordinationReceiver(const NetworkSpec& network, const std::vector<std::uint16_t>& vehicle_ids,
                       std::uint16_t own_id, double dt_ctrl,
                       AgeCompensation compensation = AgeCompensation::kExtrapolate);

  /// Whether the fault model delivers from's message of mission tick s to this vehicle.
  bool Delivers(std::uint16_t from, std::uint64_t s) const { return network_.Delivered(from, own_id_, s); }

  /// A neighbour's (γ_j, γ̇_j) of mission tick s: filed, usable from the tick the model's delay
  /// gives, if the model delivers it; returns whether it was filed. Does not allocate.
  bool Offer(std::uint16_t from, double gamma, double gamma_dot, std::uint64_t s);

  /// Whether a message of mission tick s can no longer be fresh at mission tick m (usable from
  /// UsableTick(s), fresh for neighbor_timeout after that): offering it would only crowd the
  /// neighbour table. A function of the ticks alone, so dropping such messages keeps runs
  /// reproducible.
  bool Stale(std::uint64_t s, std::uint64_t m) const {
    return m > network_.UsableTick(s) + neighbours_.timeout_ticks();
  }

  /// The γ_j fresh at mission tick m of the neighbours in `live` (ids in any order); their ids
  /// are used_ids(), same order. The view is valid until the next call. Does not allocate.
  GammaSpan Usable(std::uint64_t m, const std::vector<std::uint16_t>& live);
  const std::vector<std::uint16_t>& used_ids() const { return used_ids_; }

  /// The fault model, for fault commands applied at run time.
  NetworkFaultModel& network() { return network_; }
  const NetworkFaultModel& network() const { return network_; }
  std::uint16_t own_id() const { return own_id_; }

 private:
  std::uint16_t own_id_;
  NetworkFaultModel network_;
  NeighbourTable neighbours_;
  std::vector<std::uint16_t> used_ids_;
  std::vector<double> used_gammas_;
  std::vector<char> live_mask_;  // by mission index, set for the duration of Usable()
};

}  // namespace fleet::vehicle
