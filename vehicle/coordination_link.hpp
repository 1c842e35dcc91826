#pragma once
/// The vehicle's coordination edge: publishes its own virtual time once a tick (BEST_EFFORT),
/// receives its neighbours', passes every message through the receiver-side fault model, keeps
/// the neighbour table, and applies fault commands at their tick.

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "fleet/coordination.h"
#include "fleet/coordinationPubSubTypes.h"
#include "idl/dds/participant.hpp"
#include "planner/mission/mission.hpp"
#include "vehicle/core/coordination_law.hpp"
#include "vehicle/core/coordination_receiver.hpp"

namespace fleet::vehicle {

class CoordinationLink {
 public:
  using EventSink = std::function<void(double t, const std::string& event, const std::string& detail)>;

  /// The link has its own participant on UDP (the radio), so a dead neighbour cannot stall it.
  /// Throws std::invalid_argument when the mission's network section cannot make a fault model,
  /// dds_edge::DdsError when DDS entities cannot be made.
  CoordinationLink(int domain_id, const mission::Mission& mission, std::uint16_t id, EventSink publish_event);

  /// Before the law runs at simulation tick k (mission tick m = k − k_start ≥ 0): applies the
  /// fault commands due, waits in lockstep for the messages of tick k − 1 that the fault model
  /// delivers from the live neighbours (DESIGN.md, "Time"), files what was delivered and returns
  /// the fresh neighbour γ_j at m (their ids: used_ids()). The view is valid until the next call.
  GammaSpan Gather(std::uint64_t k, double t, const std::vector<std::uint16_t>& live, bool lockstep);
  const std::vector<std::uint16_t>& used_ids() const { return receiver_.used_ids(); }

  /// Sends this vehicle's virtual time for tick k.
  void Publish(std::uint64_t k, const VirtualTime& time);

  /// At simulation tick k before this vehicle sets off (start_delay): drops the messages that
  /// can no longer be fresh, so that the first Gather files the neighbours' newest messages
  /// rather than a backlog that overflows the neighbour table.
  void DiscardStale(std::uint64_t k);

  /// Mission tick of simulation tick k (negative before the mission starts).
  std::int64_t MissionTick(std::uint64_t k) const { return static_cast<std::int64_t>(k) - start_tick_; }

  /// "n = …, p50 = … µs, p99 = … µs" of the one-way delivery latency of the neighbours' messages
  /// (sender and receiver share the host's monotonic clock), or "no messages".
  std::string LatencyReport();

 private:
  struct Message {
    std::uint16_t sender = 0;
    std::uint64_t tick = 0;  // simulation tick it was sent at
    double gamma = 0.0;
    double gamma_dot = 1.0;
  };

  void OnCoordination(const fleet::CoordinationState& message);
  void OnFault(const fleet::FaultCommand& command);
  /// Applies one fault command to the model from mission tick m; returns what it did.
  std::string Apply(const fleet::FaultCommand& command, std::uint64_t m);

  const mission::Mission& mission_;
  const std::uint16_t id_;
  const std::int64_t start_tick_;
  EventSink publish_event_;
  CoordinationReceiver receiver_;
  std::uint64_t late_messages_ = 0;    // awaited messages the real network lost (lockstep)
  std::uint64_t unknown_senders_ = 0;  // messages from ids the mission does not name

  std::mutex mutex_;  // guards everything the listeners fill
  std::condition_variable arrived_;
  std::vector<Message> inbox_;
  std::map<std::uint16_t, std::uint64_t> newest_tick_;  // newest tick received per sender
  std::vector<double> latencies_us_;                    // bounded: kMaxLatencySamples
  std::vector<fleet::FaultCommand> pending_faults_;

  dds_edge::Participant participant_;
  dds_edge::Writer<fleet::CoordinationState, fleet::CoordinationStatePubSubType> writer_;
  dds_edge::Reader<fleet::CoordinationState, fleet::CoordinationStatePubSubType> reader_;
  dds_edge::Reader<fleet::FaultCommand, fleet::FaultCommandPubSubType> fault_reader_;
};

}  // namespace fleet::vehicle
