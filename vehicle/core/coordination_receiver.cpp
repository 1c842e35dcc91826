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
}

bool CoordinationReceiver::Offer(std::uint16_t from, double gamma, double gamma_dot, std::uint64_t s) {
  if (from == own_id_ || !Delivers(from, s)) return false;  // dropped by the fault model
  return neighbours_.Record(from, gamma, gamma_dot, s, network_.UsableTick(s)) == RecordStatus::kOk;
}

GammaSpan CoordinationReceiver::Usable(std::uint64_t m, const std::vector<std::uint16_t>& live) {
  const GammaSpan fresh = neighbours_.Fresh(m);
  used_ids_.clear();
  used_gammas_.clear();
  for (std::size_t i = 0; i < fresh.size(); ++i) {
    const std::uint16_t j = neighbours_.fresh_ids()[i];
    if (std::find(live.begin(), live.end(), j) == live.end()) continue;  // lost: out of the sum at once
    used_ids_.push_back(j);
    used_gammas_.push_back(fresh[i]);
  }
  return GammaSpan(used_gammas_);
}

}  // namespace fleet::vehicle
