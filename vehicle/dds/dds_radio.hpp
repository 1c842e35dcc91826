#pragma once
/// The DDS radio (realtime, hardware): peer to peer on fleet/coordination. See radio.hpp.
///
/// Sent once: the coordination readers' profile (config/dds/fleet.xml) puts them on one multicast
/// group, so a state goes out in one datagram whatever the number of neighbours. Received from
/// neighbours only: the reader sits on a content filter on `sender` (sender_filter.hpp, not
/// DDS-SQL) that Listen updates when the topology changes (every other vehicle when all are
/// linked). Fast DDS evaluates the filter on the reader side for a multicast reader, before the
/// listener (a non-neighbour's message wakes no listener), and on the writer side for a unicast
/// one (nothing sent).
/// Latency: the listener stamps the arrival first thing; in realtime its thread runs at
/// dds_edge::kRadioPriority, above the vehicle's own tick handler.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <vector>

#include "fleet/coordination.h"
#include "fleet/coordinationPubSubTypes.h"
#include "idl/transport/participant.hpp"
#include "idl/transport/rejection_log.hpp"
#include "config/loader/mission.hpp"
#include "vehicle/core/vehicle_index.hpp"
#include "vehicle/dds/radio.hpp"

namespace fleet::vehicle {

/// Whether a DDS radio gets a participant of its own (decided once per vehicle, from its clock
/// mode and the process's profiles): in lockstep, where the radio waits for the neighbours'
/// messages inside the tick handler, so they must come on receive threads other than the tick's;
/// and where the radio's participant profile differs from the vehicle's
/// (dds_edge::Profiles::RadioNeedsOwnParticipant: the shm set). Otherwise the radio shares the
/// vehicle's participant: one participant per vehicle, half the discovery traffic of two.
bool DdsRadioHasOwnParticipant(bool lockstep);

class DdsRadio final : public Radio {
 public:
  /// Writer and reader on `participant`: the radio's own (`own_participant`), or the vehicle's
  /// (DdsRadioHasOwnParticipant). Throws dds_edge::DdsError when they cannot be made.
  DdsRadio(dds_edge::Participant& participant, bool own_participant, const mission::Mission& mission,
           std::uint16_t own_id);

  void Send(std::uint64_t k, const OutgoingState& state, fleet::VehicleCommand& command) override;
  /// In lockstep waits up to kNeighbourWait for the awaited tick k − 1 messages (BEST_EFFORT:
  /// one may be lost, it then counts as dropped); in realtime takes what has arrived, as it does
  /// on lockstep ticks when it shares the vehicle's participant (a vehicle launched as realtime
  /// into a lockstep run: waiting could hold the very thread its messages come on).
  void Receive(std::uint64_t k, double t, const fleet::SimTick& tick, const std::vector<std::uint16_t>& awaited,
               std::vector<RadioMessage>& out) override;
  bool Waits(bool lockstep) const override { return lockstep && own_participant_; }
  /// Matched to every other vehicle's radio, both ways, by participant name (a peer's radio may
  /// be on its own participant or on its vehicle's: either counts): a count of matches
  /// would also count a stranger with the rights of a vehicle (a compromised one) in place of a
  /// radio that never matched. With DDS-Security a handshake can hang: the vehicle then stays
  /// not ready and joins the domain again (StuckHandshakes).
  bool Connected() const override;
  std::string LatencyReport() override;
  bool Filters() const override { return true; }
  void Listen(const std::vector<std::uint16_t>& senders, bool all) override;
  void SetRealtime() override { realtime_.store(true); }
  std::uint64_t rejected() const override { return rejections_.count() + reader_.rejected(); }

 private:
  void OnCoordination(const fleet::CoordinationState& message);

  const mission::Mission& mission_;
  const std::uint16_t id_;
  const std::int64_t start_tick_;
  const bool own_participant_;

  std::mutex mutex_;  // guards what the listener fills
  std::condition_variable arrived_;
  std::vector<RadioMessage> inbox_;
  std::map<std::uint16_t, std::uint64_t> newest_tick_;  // newest tick received per sender
  std::vector<double> latencies_us_;                    // bounded
  std::vector<double> write_us_;                        // this vehicle's write calls, bounded
  std::uint64_t late_messages_ = 0;                     // awaited messages the real network lost
  std::uint64_t newest_k_ = 0;                          // the newest tick Receive was called at
  bool lockstep_ = true;                                // that tick's clock mode
  std::size_t max_inbox_ = 0;                           // the inbox's bound (a flood is dropped)
  // Messages from ids the mission does not name, too far ahead, or beyond the inbox's bound.
  dds_edge::RejectionLog rejections_{"fleet/coordination (radio)"};
  std::atomic<bool> realtime_{false};

  // The filter's current senders (Listen, on the tick thread).
  bool listening_all_ = true;
  std::vector<std::uint16_t> listening_;
  std::vector<std::string> filter_parameters_;

  eprosima::fastdds::dds::ContentFilteredTopic* filter_;  // owned by the participant

  fleet::CoordinationState outgoing_;  // the tick's own state, reused
  VehicleIndex senders_;               // the mission's vehicles, O(1) membership
  // The other vehicles' participants, and their radios' own, by index alike.
  std::vector<std::string> peer_names_;
  std::vector<std::string> peer_radio_names_;
  dds_edge::Writer<fleet::CoordinationState, fleet::CoordinationStatePubSubType> writer_;
  dds_edge::Reader<fleet::CoordinationState, fleet::CoordinationStatePubSubType> reader_;
};

}  // namespace fleet::vehicle
