#pragma once
/// The DDS radio (realtime, hardware): peer to peer on fleet/coordination. See radio.hpp.

#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <vector>

#include "fleet/coordination.h"
#include "fleet/coordinationPubSubTypes.h"
#include "idl/dds/participant.hpp"
#include "planner/mission/mission.hpp"
#include "vehicle/radio.hpp"

namespace fleet::vehicle {

class DdsRadio final : public Radio {
 public:
  /// Writer and reader on `participant` (the vehicle's radio participant, UDP). Throws
  /// dds_edge::DdsError when they cannot be made.
  DdsRadio(dds_edge::Participant& participant, const mission::Mission& mission, std::uint16_t own_id);

  void Send(std::uint64_t k, const VirtualTime& time, fleet::VehicleCommand& command) override;
  /// In lockstep waits up to kNeighbourWait for the awaited tick k − 1 messages (BEST_EFFORT:
  /// one may be lost, it then counts as dropped); in realtime takes what has arrived.
  void Receive(std::uint64_t k, double t, const fleet::SimTick& tick, const std::vector<std::uint16_t>& awaited,
               std::vector<RadioMessage>& out) override;
  bool Waits(bool lockstep) const override { return lockstep; }
  std::string LatencyReport() override;

 private:
  void OnCoordination(const fleet::CoordinationState& message);

  const mission::Mission& mission_;
  const std::uint16_t id_;
  const std::int64_t start_tick_;

  std::mutex mutex_;  // guards what the listener fills
  std::condition_variable arrived_;
  std::vector<RadioMessage> inbox_;
  std::map<std::uint16_t, std::uint64_t> newest_tick_;  // newest tick received per sender
  std::vector<double> latencies_us_;                    // bounded
  std::uint64_t late_messages_ = 0;                     // awaited messages the real network lost
  std::uint64_t unknown_senders_ = 0;                   // messages from ids the mission does not name

  dds_edge::Writer<fleet::CoordinationState, fleet::CoordinationStatePubSubType> writer_;
  dds_edge::Reader<fleet::CoordinationState, fleet::CoordinationStatePubSubType> reader_;
};

}  // namespace fleet::vehicle
