#include "vehicle/dds/coordination_link.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <spdlog/spdlog.h>

#include "idl/transport/validate.hpp"
#include "vehicle/dds/dds_radio.hpp"
#include "config/loader/vehicle_params.hpp"
#include "vehicle/dds/world_radio.hpp"
#include "vehicle/core/fault_change.hpp"
#include "vehicle/core/guidance_core.hpp"

namespace fleet::vehicle {

namespace {

constexpr std::uint64_t kListenWindow = 10;  // mission ticks each side of now (UpdateListening)

std::vector<std::uint16_t> VehicleIds(const mission::Mission& mission) {
  std::vector<std::uint16_t> ids;
  for (const auto& v : mission.vehicles) ids.push_back(v.id);
  return ids;
}

}  // namespace

CoordinationLink::CoordinationLink(int domain_id, dds_edge::Participant& vehicle_participant,
                                   bool own_radio_participant, const mission::Mission& mission, std::uint16_t id,
                                   RadioKind kind, SharedPace& pace, EventSink publish_event)
    : mission_(mission),
      id_(id),
      start_tick_(std::llround(mission.simulation.start_time / mission.simulation.dt_ctrl)),
      send_every_(static_cast<std::uint64_t>(
          std::max(1LL, std::llround(mission.network.send_period / mission.simulation.dt_ctrl)))),
      publish_event_(std::move(publish_event)),
      pace_(pace),
      receiver_(mission.network, VehicleIds(mission), id, mission.simulation.dt_ctrl),
      guard_(InputGuardParamsFor(mission, id)),
      // The vehicle's identity, as its main participant's.
      radio_participant_(kind == RadioKind::kDds && own_radio_participant
                             ? std::make_unique<dds_edge::Participant>(
                                   domain_id, dds_edge::RadioParticipantName(id), dds_edge::ParticipantRole::kRadio,
                                   dds_edge::Identity(dds_edge::VehicleIdentity(id), mission.security_pki))
                             : nullptr),
      participant_(radio_participant_ ? *radio_participant_ : vehicle_participant),
      radio_(kind == RadioKind::kWorld ? std::unique_ptr<Radio>(std::make_unique<WorldRadio>(id))
                                       : std::unique_ptr<Radio>(std::make_unique<DdsRadio>(
                                             participant_, radio_participant_ != nullptr, mission, id))),
      fault_reader_(participant_, dds_edge::kFaultTopic,
                    dds_edge::FromRole<fleet::FaultCommand>(dds_edge::kFaultToolIdentity),
                    dds_edge::ValidateSample<fleet::FaultCommand>,
                    [this](const fleet::FaultCommand& c) { OnFault(c); }) {
  delivered_.reserve(4 * mission.vehicles.size());
  awaited_.reserve(mission.vehicles.size());
  listen_.reserve(mission.vehicles.size());
  // The radio's joins the domain with its writer and readers; the vehicle's is enabled by its owner.
  if (radio_participant_) radio_participant_->Enable();
}

void CoordinationLink::UpdateListening(std::uint64_t m) {
  if (!radio_->Filters()) return;
  const NetworkFaultModel& network = receiver_.network();
  listen_.clear();
  const std::uint64_t first = m > kListenWindow ? m - kListenWindow : 0;
  for (const std::uint16_t j : network.vehicle_ids()) {
    if (j == id_) continue;
    for (std::uint64_t s = first; s <= m + kListenWindow; ++s) {
      if (network.LinkUp(j, id_, s)) {
        listen_.push_back(j);
        break;
      }
    }
  }
  radio_->Listen(listen_, listen_.size() + 1 == network.vehicle_ids().size());
}

void CoordinationLink::OnFault(const fleet::FaultCommand& command) {
  std::lock_guard<std::mutex> lock(mutex_);
  pending_faults_.push_back(command);
}

std::string CoordinationLink::Apply(const fleet::FaultCommand& c, std::uint64_t m) {
  FaultChange change;
  switch (c.kind()) {  // in range: the sample validator refused any other value
    case fleet::FAULT_LOSS: change.kind = FaultChange::Kind::kLoss; break;
    case fleet::FAULT_CUT: change.kind = FaultChange::Kind::kCut; break;
    case fleet::FAULT_RESTORE: change.kind = FaultChange::Kind::kRestore; break;
    case fleet::FAULT_TOPOLOGY: change.kind = FaultChange::Kind::kTopology; break;
    case fleet::FAULT_DELAY: change.kind = FaultChange::Kind::kDelay; break;
  }
  change.loss = c.loss();
  change.delay_ticks = c.delay_ticks();
  change.topology = c.topology().to_string();
  for (const auto& l : c.links()) change.links.emplace_back(l.from(), l.to());
  // The neighbour table holds kDefaultMaxPending messages per neighbour: at most one less of delay.
  return ApplyFaultChange(receiver_.network(), change, m,
                          static_cast<std::int64_t>(NeighbourTable::kDefaultMaxPending) - 1);
}

GammaSpan CoordinationLink::Gather(std::uint64_t k, double t, const fleet::SimTick& tick,
                                  const std::vector<std::uint16_t>& live) {
  const std::int64_t m_signed = MissionTick(k);
  const std::uint64_t m = static_cast<std::uint64_t>(std::max<std::int64_t>(0, m_signed));
  std::vector<fleet::FaultCommand> faults;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    faults.swap(pending_faults_);
  }
  awaited_.clear();
  if (radio_->Waits(tick.lockstep()) && m_signed >= 1 && SendsAt(k - 1)) {
    // The tick k − 1 messages of the live neighbours that had set off and whose link delivers.
    const double t_sent = static_cast<double>(k - 1) * mission_.simulation.dt_ctrl;
    for (const std::uint16_t j : live) {
      const int index = receiver_.network().IndexOf(j);  // the network lists the mission's vehicles in order
      if (j == id_ || index < 0 || !receiver_.Delivers(j, m - 1)) continue;
      const double start_delay = mission_.vehicles[static_cast<std::size_t>(index)].start_delay;
      if (HasSetOff(t_sent, mission_.simulation.start_time, start_delay)) awaited_.push_back(j);
    }
  }
  delivered_.clear();
  radio_->Receive(k, t, tick, awaited_, delivered_);
  for (const fleet::FaultCommand& c : faults) {
    // At its time when it names one (and arrived in time), else now.
    std::uint64_t from = m;
    if (c.apply_at() >= 0.0) {
      const auto due = std::llround(std::ceil((c.apply_at() - mission_.simulation.start_time) /
                                              mission_.simulation.dt_ctrl - 1e-9));
      from = static_cast<std::uint64_t>(std::max<long long>(static_cast<long long>(m), std::max(0LL, due)));
    }
    const std::string what = Apply(c, from);
    const double at = mission_.simulation.start_time + static_cast<double>(from) * mission_.simulation.dt_ctrl;
    spdlog::info("fault command {} applied from t = {:.2f} s: {}", c.command_id(), at, what);
    // "command <id>: ..." is the acknowledgement the fault tool waits for.
    publish_event_(std::max(t, at), "fault_applied", "command " + std::to_string(c.command_id()) + ": " + what);
  }
  UpdateListening(m);
  std::sort(delivered_.begin(), delivered_.end(), [](const RadioMessage& a, const RadioMessage& b) {
    return a.tick != b.tick ? a.tick < b.tick : a.sender < b.sender;  // same order every run
  });
  for (const RadioMessage& msg : delivered_) {
    if (auto why = guard_.Check(msg, k)) {  // never reaches the law, the pace or the table
      rejections_.Reject("from vehicle " + std::to_string(msg.sender) + ": " + *why);
      continue;
    }
    const std::int64_t sent = MissionTick(msg.tick);
    if (sent < 0) continue;  // before the mission: γ is 0 anyway
    // The relayed pace request rides on the message: it arrives when the fault model delivers it.
    if (msg.pace.valid() && receiver_.Delivers(msg.sender, static_cast<std::uint64_t>(sent))) pace_.Offer(msg.pace, t);
    if (receiver_.Stale(static_cast<std::uint64_t>(sent), m)) continue;  // could not be used any more
    receiver_.Offer(msg.sender, msg.gamma, msg.gamma_dot, static_cast<std::uint64_t>(sent));
  }
  return receiver_.Usable(m, live);
}

void CoordinationLink::Send(std::uint64_t k, const OutgoingState& state, fleet::VehicleCommand& command) {
  if (!SendsAt(k)) {
    command.radio().valid(false);  // the world radio carries nothing of this vehicle this tick
    return;
  }
  radio_->Send(k, state, command);
}

void CoordinationLink::Idle(std::uint64_t k, double t, const fleet::SimTick& tick) {
  delivered_.clear();
  awaited_.clear();
  radio_->Receive(k, t, tick, awaited_, delivered_);  // and dropped: this vehicle has not set off
}

std::string CoordinationLink::LatencyReport() { return radio_->LatencyReport(); }

}  // namespace fleet::vehicle
