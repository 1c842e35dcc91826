#include "vehicle/world_radio.hpp"

namespace fleet::vehicle {

void WorldRadio::Send(std::uint64_t k, const VirtualTime& time, fleet::VehicleCommand& command) {
  fleet::RadioState& radio = command.radio();
  radio.valid(true);
  radio.tick(k);
  radio.gamma(time.gamma);
  radio.gamma_dot(time.gamma_dot);
}

void WorldRadio::Receive(std::uint64_t k, double, const fleet::SimTick& tick, const std::vector<std::uint16_t>&,
                         std::vector<RadioMessage>& out) {
  for (const fleet::MeasuredState& s : tick.states()) {
    const fleet::RadioState& r = s.radio();
    if (s.vehicle_id() == own_id_ || !r.valid() || r.tick() >= k) continue;
    out.push_back(RadioMessage{s.vehicle_id(), r.tick(), r.gamma(), r.gamma_dot()});
  }
}

}  // namespace fleet::vehicle
