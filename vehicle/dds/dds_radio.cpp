#include "vehicle/dds/dds_radio.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <spdlog/spdlog.h>

#include "idl/transport/process.hpp"
#include "idl/transport/profiles.hpp"
#include "idl/transport/topics.hpp"
#include "idl/transport/validate.hpp"
#include "vehicle/core/input_guard.hpp"
#include "vehicle/dds/sender_filter.hpp"

namespace fleet::vehicle {

namespace {

// Lockstep: how long to wait for a neighbour's message the fault model delivers. It only runs
// out when the real network lost the packet (BEST_EFFORT); the message then counts as dropped.
constexpr auto kNeighbourWait = std::chrono::milliseconds(100);
constexpr std::size_t kMaxLatencySamples = 1 << 20;
constexpr std::size_t kMaxFilterParameters = 100;  // DDS allows %0 … %99
constexpr const char* kFilterName = "fleet/coordination/neighbours";
// Messages kept for later ticks, per vehicle of the mission: far more than a tick's worth even in
// realtime (a stall of kRadioTicksAheadRealtime ticks is dropped by the newest-tick rule first).
constexpr std::size_t kInboxPerVehicle = 64;

// Never this vehicle's own samples: the reader shares the writer's participant, so Fast DDS
// would deliver them intra-process, inside the write call (the listener on the sender's thread).
eprosima::fastdds::dds::ContentFilteredTopic* MakeFilter(dds_edge::Participant& participant, std::uint16_t own_id) {
  return participant.GetFilteredTopic<fleet::CoordinationStatePubSubType>(
      kFilterName, dds_edge::kCoordinationTopic, SenderSet::kEveryoneBut, {std::to_string(own_id)},
      kSenderFilterClass, &SenderFilterFactory::Instance());
}

}  // namespace

bool DdsRadioHasOwnParticipant(bool lockstep) {
  return lockstep || dds_edge::Profiles::Process().RadioNeedsOwnParticipant();
}

DdsRadio::DdsRadio(dds_edge::Participant& participant, bool own_participant, const mission::Mission& mission,
                   std::uint16_t own_id)
    : mission_(mission),
      id_(own_id),
      start_tick_(std::llround(mission.simulation.start_time / mission.simulation.dt_ctrl)),
      own_participant_(own_participant),
      // Every other vehicle until the first Listen narrows it.
      filter_(MakeFilter(participant, own_id)),
      senders_([&mission] {
        std::vector<std::uint16_t> ids;
        for (const mission::VehicleSpec& v : mission.vehicles) ids.push_back(v.id);
        return ids;
      }()),
      writer_(participant, dds_edge::kCoordinationTopic),
      // Every vehicle's partition; a state's sender must be the vehicle of the partition it came on.
      reader_(participant, dds_edge::kCoordinationTopic, filter_,
              dds_edge::From<fleet::CoordinationState>{
                  {dds_edge::kAnyVehiclePartition},
                  [](const fleet::CoordinationState& m, const std::string& partition) {
                    return dds_edge::CheckVehicleOrigin(m.sender(), "sender", partition);
                  }},
              dds_edge::ValidateSample<fleet::CoordinationState>,
              [this](const fleet::CoordinationState& m) { OnCoordination(m); }) {
  for (const mission::VehicleSpec& v : mission.vehicles) {
    if (v.id == own_id) continue;
    peer_names_.push_back(dds_edge::VehicleParticipantName(v.id));
    peer_radio_names_.push_back(dds_edge::RadioParticipantName(v.id));
  }
  inbox_.reserve(4 * mission.vehicles.size());
  max_inbox_ = kInboxPerVehicle * mission.vehicles.size();
  listening_.reserve(mission.vehicles.size());
  filter_parameters_.reserve(mission.vehicles.size());
}

bool DdsRadio::Connected() const {
  return dds_edge::UnmatchedUnderEither(writer_, peer_names_, peer_radio_names_).empty() &&
         dds_edge::UnmatchedUnderEither(reader_, peer_names_, peer_radio_names_).empty();
}

void DdsRadio::Listen(const std::vector<std::uint16_t>& senders, bool all) {
  if (all == listening_all_ && (all || senders == listening_)) return;
  filter_parameters_.clear();
  const char* expression = SenderSet::kOneOf;
  if (all || senders.size() >= kMaxFilterParameters) {
    expression = SenderSet::kEveryoneBut;
    filter_parameters_.push_back(std::to_string(id_));
  } else {
    for (const std::uint16_t sender : senders) filter_parameters_.push_back(std::to_string(sender));  // none: nobody
  }
  if (filter_->set_filter_expression(expression, filter_parameters_) != ReturnCode_t::RETCODE_OK) {
    spdlog::warn("{}: cannot set the filter '{}'; receiving as before", kFilterName, expression);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);  // LatencyReport reads them
  listening_all_ = all;
  listening_.assign(senders.begin(), senders.end());
  spdlog::debug("coordination: receiving {} ({})", all ? "every other vehicle" : std::to_string(senders.size()) + " neighbour(s)", expression);
}

void DdsRadio::OnCoordination(const fleet::CoordinationState& message) {
  const std::uint64_t arrived_ns = dds_edge::MonotonicNs();  // first: the figure is the network's, not ours
  if (message.sender() == id_) return;  // our own sample (the filter keeps them out)
  if (realtime_.load(std::memory_order_relaxed)) {
    thread_local bool raised = false;  // per delivery thread (one per locator)
    if (!raised) {
      raised = true;
      dds_edge::SetRealtimePriority(dds_edge::kRadioPriority, "coordination radio listener");
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (!senders_.Contains(message.sender())) {
    rejections_.Reject("sender " + std::to_string(message.sender()) + " is not in the mission");
    return;
  }
  // Kept for a later tick only if it can be of one soon (CheckArrivalTick), and only so many: a
  // flood, or a forged far-future tick, would grow the inbox and the newest tick for ever.
  if (auto why = CheckArrivalTick(message.tick(), newest_k_, lockstep_)) {
    rejections_.Reject("from vehicle " + std::to_string(message.sender()) + ": " + *why);
    return;
  }
  if (inbox_.size() >= max_inbox_) {
    rejections_.Reject("from vehicle " + std::to_string(message.sender()) + ": the inbox holds " +
                       std::to_string(inbox_.size()) + " messages already");
    return;
  }
  inbox_.push_back(RadioMessage{message.sender(), message.tick(), message.gamma(), message.gamma_dot(),
                                PaceRequest{message.pace_origin(), message.pace_epoch(),
                                            PaceProfile{message.pace_t0(), message.pace_accel(), message.pace_ramp(),
                                                        message.pace_hold()}}});
  if (latencies_us_.size() < kMaxLatencySamples && message.sent_ns() > 0) {
    latencies_us_.push_back(static_cast<double>(arrived_ns - message.sent_ns()) * 1e-3);
  }
  auto& newest = newest_tick_[message.sender()];
  newest = std::max(newest, message.tick());
  arrived_.notify_one();
}

void DdsRadio::Send(std::uint64_t k, const OutgoingState& state, fleet::VehicleCommand&) {
  // Reused: constructing a CoordinationState registers its TypeObject (idl/CMakeLists.txt).
  fleet::CoordinationState& message = outgoing_;
  message.sender(id_);
  message.tick(k);
  message.gamma(state.time.gamma);
  message.gamma_dot(state.time.gamma_dot);
  message.gamma_d(state.gamma_d);
  message.gamma_dot_d(state.gamma_dot_d);
  message.pace_origin(state.pace.origin);
  message.pace_epoch(state.pace.epoch);
  message.pace_t0(state.pace.profile.t0);
  message.pace_accel(state.pace.profile.accel);
  message.pace_ramp(state.pace.profile.ramp);
  message.pace_hold(state.pace.profile.hold);
  const std::uint64_t sent_ns = dds_edge::MonotonicNs();
  message.sent_ns(sent_ns);
  writer_.Write(message);
  // What the write call itself costs (serialisation, the send): part of every latency figure.
  const std::uint64_t written_ns = dds_edge::MonotonicNs();
  std::lock_guard<std::mutex> lock(mutex_);
  if (write_us_.size() < kMaxLatencySamples) write_us_.push_back(static_cast<double>(written_ns - sent_ns) * 1e-3);
}

void DdsRadio::Receive(std::uint64_t k, double t, const fleet::SimTick& tick, const std::vector<std::uint16_t>& awaited,
                       std::vector<RadioMessage>& out) {
  std::unique_lock<std::mutex> lock(mutex_);
  newest_k_ = std::max(newest_k_, k);
  lockstep_ = tick.lockstep();
  if (!awaited.empty() && k > 0) {
    const auto deadline = std::chrono::steady_clock::now() + kNeighbourWait;
    for (const std::uint16_t j : awaited) {
      const bool got = arrived_.wait_until(lock, deadline, [&] {
        const auto it = newest_tick_.find(j);
        return it != newest_tick_.end() && it->second + 1 >= k;
      });
      if (!got && ++late_messages_ % 100 == 1) {
        spdlog::warn("t = {:.2f} s: no coordination message of tick {} from vehicle {} (lost by the network; "
                     "{} so far)", t, k - 1, j, late_messages_);
      }
    }
  }
  // Messages of earlier ticks only: a faster neighbour's tick-k message waits for the next tick.
  auto keep = std::partition(inbox_.begin(), inbox_.end(), [&](const RadioMessage& msg) { return msg.tick >= k; });
  out.insert(out.end(), keep, inbox_.end());
  inbox_.erase(keep, inbox_.end());
}

std::string DdsRadio::LatencyReport() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (latencies_us_.empty()) return "no messages";
  const auto quantiles = [](std::vector<double> sorted, std::ostringstream& out) {
    std::sort(sorted.begin(), sorted.end());
    const auto at = [&](double q) { return sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))]; };
    out << "p50 = " << at(0.5) << " us, p99 = " << at(0.99) << " us";
  };
  std::ostringstream out;
  out.precision(1);
  out << std::fixed << "n = " << latencies_us_.size() << ", ";
  quantiles(latencies_us_, out);
  if (!write_us_.empty()) {
    out << " (the sender's write call: ";
    quantiles(write_us_, out);
    out << ")";
  }
  out << "; receiving from " << (listening_all_ ? "every vehicle" : std::to_string(listening_.size()) + " vehicle(s)");
  return out.str();
}

}  // namespace fleet::vehicle
