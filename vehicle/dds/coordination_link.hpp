#pragma once
/// The vehicle's coordination edge: hands its own virtual time to the radio once a tick, takes
/// the neighbours' from it, passes every message through the receiver-side fault model into the
/// neighbour table (CoordinationReceiver), and applies fault commands at their tick.

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "fleet/coordination.h"
#include "fleet/coordinationPubSubTypes.h"
#include "idl/transport/participant.hpp"
#include "idl/transport/rejection_log.hpp"
#include "config/loader/mission.hpp"
#include "vehicle/core/coordination_law.hpp"
#include "vehicle/core/coordination_receiver.hpp"
#include "vehicle/core/input_guard.hpp"
#include "vehicle/dds/radio.hpp"

namespace fleet::vehicle {

/// Which transport the coordination messages take (radio.hpp).
enum class RadioKind {
  kWorld,  ///< with the simulator's ticks (lockstep)
  kDds,    ///< peer to peer on fleet/coordination (realtime, hardware)
};

class CoordinationLink {
 public:
  using EventSink = std::function<void(double t, const std::string& event, const std::string& detail)>;

  /// The radio's topics (fleet/coordination for the DDS radio, and the fault commands) join
  /// `vehicle_participant` (not enabled yet): one participant per vehicle, half the discovery
  /// traffic of two. Only a DDS radio may get a participant of its own, on UDP
  /// (`own_radio_participant`: DdsRadioHasOwnParticipant, dds_radio.hpp).
  /// Throws std::invalid_argument when the mission's network section cannot make a fault model,
  /// dds_edge::DdsError when DDS entities cannot be made.
  /// `pace`: the vehicle's shared pace, offered every delivered neighbour's request (it must
  /// outlive the link, as must `vehicle_participant`).
  CoordinationLink(int domain_id, dds_edge::Participant& vehicle_participant, bool own_radio_participant,
                   const mission::Mission& mission, std::uint16_t id, RadioKind kind, SharedPace& pace,
                   EventSink publish_event);

  /// Before the law runs at simulation tick k (mission tick m = k − k_start ≥ 0): applies the
  /// fault commands due, takes the neighbours' messages of earlier ticks from the radio (the
  /// world radio: those `tick` carries; the DDS radio in lockstep waits for the tick k − 1
  /// messages the fault model delivers from the live neighbours), files what the fault model
  /// delivers and returns the fresh neighbour γ_j at m (their ids: used_ids()). The view is
  /// valid until the next call.
  GammaSpan Gather(std::uint64_t k, double t, const fleet::SimTick& tick, const std::vector<std::uint16_t>& live);
  const std::vector<std::uint16_t>& used_ids() const { return receiver_.used_ids(); }

  /// This vehicle's virtual time and shared pace for tick k, to the radio (the world radio puts
  /// it in `command`, the command of tick k, not yet written).
  void Send(std::uint64_t k, const OutgoingState& state, fleet::VehicleCommand& command);

  /// At a tick before this vehicle sets off (start_delay): what the radio brought is dropped,
  /// so the first Gather files the neighbours' newest messages rather than a backlog.
  void Idle(std::uint64_t k, double t, const fleet::SimTick& tick);

  /// Whether the vehicles send their coordination state at simulation tick k (network.send_period).
  bool SendsAt(std::uint64_t k) const { return k % send_every_ == 0; }

  /// Mission tick of simulation tick k (negative before the mission starts).
  std::int64_t MissionTick(std::uint64_t k) const { return static_cast<std::int64_t>(k) - start_tick_; }

  /// The radio's one-way delivery latency report.
  std::string LatencyReport();

  /// Whether the radio reaches the fleet (Radio::Connected).
  bool Connected() const { return radio_->Connected(); }
  /// The radio participant's hung DDS-Security handshakes (dds_edge::Participant::StuckHandshakes);
  /// none when the radio is on the vehicle's participant (its owner asks that one).
  std::vector<std::string> StuckHandshakes(const std::set<std::string>& names) const {
    return radio_participant_ ? radio_participant_->StuckHandshakes(names) : std::vector<std::string>{};
  }

  /// Realtime clock: the radio's delivery threads may run at realtime priority.
  void SetRealtime() { radio_->SetRealtime(); }

  /// Neighbour messages and fault commands refused so far (by the validators, the
  /// CoordinationGuard and the radio).
  std::uint64_t rejected() const {
    return rejections_.count() + fault_reader_.rejected() + radio_->rejected();
  }

 private:
  void OnFault(const fleet::FaultCommand& command);
  /// Applies one fault command to the model from mission tick m; returns what it did.
  std::string Apply(const fleet::FaultCommand& command, std::uint64_t m);
  /// Tells a filtering radio the senders whose links into this vehicle are up at some mission
  /// tick within kListenWindow of m (a margin for neighbours a tick ahead or behind, and for a
  /// schedule's switch).
  void UpdateListening(std::uint64_t m);

  const mission::Mission& mission_;
  const std::uint16_t id_;
  const std::int64_t start_tick_;
  const std::uint64_t send_every_;  ///< network.send_period in control ticks, ≥ 1
  EventSink publish_event_;
  SharedPace& pace_;
  CoordinationReceiver receiver_;
  CoordinationGuard guard_;  // every neighbour message against the mission, before it is used
  dds_edge::RejectionLog rejections_{"coordination messages (guard)"};
  std::vector<RadioMessage> delivered_;    // this tick's messages (reserved: no allocation per tick)
  std::vector<std::uint16_t> awaited_;
  std::vector<std::uint16_t> listen_;      // UpdateListening's scratch (reserved)

  std::mutex mutex_;  // guards the pending fault commands
  std::vector<fleet::FaultCommand> pending_faults_;

  std::unique_ptr<dds_edge::Participant> radio_participant_;  // the DDS radio's own, if it needs one
  dds_edge::Participant& participant_;  // the radio's, else the vehicle's
  std::unique_ptr<Radio> radio_;  // after the participant its entities live on
  dds_edge::Reader<fleet::FaultCommand, fleet::FaultCommandPubSubType> fault_reader_;
};

}  // namespace fleet::vehicle
