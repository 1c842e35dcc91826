#include "vehicle/dds/world_radio.hpp"

namespace fleet::vehicle {

void WorldRadio::Send(std::uint64_t k, const OutgoingState& state, fleet::VehicleCommand& command) {
  fleet::RadioState& radio = command.radio();
  radio.valid(true);
  radio.tick(k);
  radio.gamma(state.time.gamma);
  radio.gamma_dot(state.time.gamma_dot);
  fleet::PaceShare& pace = radio.pace();
  pace.origin(state.pace.origin);
  pace.epoch(state.pace.epoch);
  pace.t0(state.pace.profile.t0);
  pace.accel(state.pace.profile.accel);
  pace.ramp(state.pace.profile.ramp);
  pace.hold(state.pace.profile.hold);
}

void WorldRadio::Receive(std::uint64_t k, double, const fleet::SimTick& tick, const std::vector<std::uint16_t>&,
                         std::vector<RadioMessage>& out) {
  for (const fleet::MeasuredState& s : tick.states()) {
    const fleet::RadioState& r = s.radio();
    if (s.vehicle_id() == own_id_ || !r.valid() || r.tick() >= k) continue;
    const fleet::PaceShare& p = r.pace();
    out.push_back(RadioMessage{s.vehicle_id(), r.tick(), r.gamma(), r.gamma_dot(),
                               PaceRequest{p.origin(), p.epoch(), PaceProfile{p.t0(), p.accel(), p.ramp(), p.hold()}}});
  }
}

}  // namespace fleet::vehicle
