#include "vehicle/core/coordination_receiver.hpp"

#include <algorithm>

namespace fleet::vehicle {

namespace {

std::vector<std::uint16_t> Others(std::vector<std::uint16_t> ids, std::uint16_t own_id) {
  ids.erase(std::remove(ids.begin(), ids.end(), own_id), ids.end());
  return ids;
}

}  // namespace

CoordinationReceiver::CoordinationReceiver(const NetworkSpec& network, const std::vector<std::uint16_t>& vehicle_ids,
                                           std::uint16_t own_id, double dt_ctrl, AgeCompensation compensation)
    : own_id_(own_id),
      network_(network, vehicle_ids, dt_ctrl),
      neighbours_(Others(vehicle_ids, own_id), dt_ctrl, network.neighbor_timeout,
                  std::max<std::size_t>(NeighbourTable::kDefaultMaxPending,
                                        static_cast<std::size_t>(network_.max_delay_ticks()) + 2),
                  compensation) {
  used_ids_.reserve(vehicle_ids.size());
  used_gammas_.reserve(vehicle_ids.size());
  live_mask_.assign(vehicle_ids.size(), 0);
}

bool CoordinationReceiver::Offer(std::uint16_t from, double gamma, double gamma_dot, std::uint64_t s) {
  if (from == own_id_ || !Delivers(from, s)) return false;  // dropped by the fault model
  return neighbours_.Record(from, gamma, gamma_dot, s, network_.UsableTick(s)) == RecordStatus::kOk;
}

GammaSpan CoordinationReceiver::Usable(std::uint64_t m, const std::vector<std::uint16_t>& live) {
  const GammaSpan fresh = neighbours_.Fresh(m);
  used_ids_.clear();
  used_gammas_.clear();
  // Membership by a mask over the mission's vehicles: O(N) per tick, not a scan per neighbour.
  for (const std::uint16_t j : live) {
    if (const int index = network_.IndexOf(j); index >= 0) live_mask_[static_cast<std::size_t>(index)] = 1;
  }
  for (std::size_t i = 0; i < fresh.size(); ++i) {
    const std::uint16_t j = neighbours_.fresh_ids()[i];
    const int index = network_.IndexOf(j);
    if (index < 0 || live_mask_[static_cast<std::size_t>(index)] == 0) continue;  // lost: out of the sum at once
    used_ids_.push_back(j);
    used_gammas_.push_back(fresh[i]);
  }
  for (const std::uint16_t j : live) {
    if (const int index = network_.IndexOf(j); index >= 0) live_mask_[static_cast<std::size_t>(index)] = 0;
  }
  return GammaSpan(used_gammas_);
}

}  // namespace fleet::vehicle
