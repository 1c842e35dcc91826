#pragma once
/// The world radio (lockstep): radio propagation is part of the simulated world. See radio.hpp.

#include <cstdint>

#include "vehicle/dds/radio.hpp"

namespace fleet::vehicle {

class WorldRadio final : public Radio {
 public:
  explicit WorldRadio(std::uint16_t own_id) : own_id_(own_id) {}

  void Send(std::uint64_t k, const OutgoingState& state, fleet::VehicleCommand& command) override;
  void Receive(std::uint64_t k, double t, const fleet::SimTick& tick, const std::vector<std::uint16_t>& awaited,
               std::vector<RadioMessage>& out) override;
  bool Waits(bool) const override { return false; }
  std::string LatencyReport() override { return "none: the world radio travels with the clock's ticks"; }

 private:
  std::uint16_t own_id_;
};

}  // namespace fleet::vehicle
