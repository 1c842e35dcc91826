#include "vehicle/coordination_link.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <spdlog/spdlog.h>

#include "idl/dds/validate.hpp"
#include "vehicle/core/guidance_core.hpp"

namespace fleet::vehicle {

namespace {

// Lockstep: how long to wait for a neighbour's message the fault model delivers. It only runs
// out when the real network lost the packet (BEST_EFFORT); the message then counts as dropped.
constexpr auto kNeighbourWait = std::chrono::milliseconds(100);
constexpr std::size_t kMaxLatencySamples = 1 << 20;

std::uint64_t MonotonicNs() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
}

std::vector<std::uint16_t> VehicleIds(const mission::Mission& mission) {
  std::vector<std::uint16_t> ids;
  for (const auto& v : mission.vehicles) ids.push_back(v.id);
  return ids;
}

std::string LinksText(const fleet::FaultCommand& command) {
  if (command.links().empty()) return "all links";
  std::string text;
  for (const auto& l : command.links()) text += (text.empty() ? "" : ",") + std::to_string(l.from()) + "->" + std::to_string(l.to());
  return text;
}

}  // namespace

CoordinationLink::CoordinationLink(int domain_id, const mission::Mission& mission, std::uint16_t id,
                                   EventSink publish_event)
    : mission_(mission),
      id_(id),
      start_tick_(std::llround(mission.simulation.start_time / mission.simulation.dt_ctrl)),
      publish_event_(std::move(publish_event)),
      receiver_(mission.network, VehicleIds(mission), id, mission.simulation.dt_ctrl),
      participant_(domain_id, "vehicle" + std::to_string(id) + "_radio", dds_edge::Transport::kUdp),
      writer_(participant_, dds_edge::kCoordinationTopic),
      reader_(participant_, dds_edge::kCoordinationTopic, dds_edge::ValidateSample<fleet::CoordinationState>,
              [this](const fleet::CoordinationState& m) { OnCoordination(m); }),
      fault_reader_(participant_, dds_edge::kFaultTopic, dds_edge::ValidateSample<fleet::FaultCommand>,
                    [this](const fleet::FaultCommand& c) { OnFault(c); }) {
  inbox_.reserve(4 * mission.vehicles.size());
}

void CoordinationLink::OnCoordination(const fleet::CoordinationState& message) {
  if (message.sender() == id_) return;  // our own sample
  std::lock_guard<std::mutex> lock(mutex_);
  if (mission_.FindVehicle(message.sender()) == nullptr) {
    if (++unknown_senders_ <= 3) spdlog::warn("coordination message from unknown vehicle {} ignored", message.sender());
    return;
  }
  inbox_.push_back(Message{message.sender(), message.tick(), message.gamma(), message.gamma_dot()});
  if (latencies_us_.size() < kMaxLatencySamples && message.sent_ns() > 0) {
    latencies_us_.push_back(static_cast<double>(MonotonicNs() - message.sent_ns()) * 1e-3);
  }
  auto& newest = newest_tick_[message.sender()];
  newest = std::max(newest, message.tick());
  arrived_.notify_one();
}

void CoordinationLink::OnFault(const fleet::FaultCommand& command) {
  std::lock_guard<std::mutex> lock(mutex_);
  pending_faults_.push_back(command);
}

std::string CoordinationLink::Apply(const fleet::FaultCommand& c, std::uint64_t m) {
  std::ostringstream what;
  bool ok = true;
  switch (c.kind()) {
    case fleet::FAULT_LOSS:
      if (c.links().empty()) {
        ok = receiver_.network().SetLoss(c.loss(), m);
      } else {
        for (const auto& l : c.links()) ok = receiver_.network().SetLinkLoss(l.from(), l.to(), c.loss(), m) && ok;
      }
      what << "loss " << c.loss() << " on " << LinksText(c);
      break;
    case fleet::FAULT_CUT:
      for (const auto& l : c.links()) ok = receiver_.network().CutLink(l.from(), l.to(), m) && ok;
      what << "cut " << LinksText(c);
      break;
    case fleet::FAULT_RESTORE:
      for (const auto& l : c.links()) ok = receiver_.network().RestoreLink(l.from(), l.to(), m) && ok;
      what << "restored " << LinksText(c);
      break;
    case fleet::FAULT_TOPOLOGY: {
      mission::Topology topology;
      const std::string name = c.topology().to_string();
      if (name == "ring") topology.kind = mission::Topology::Kind::kRing;
      else if (name == "line") topology.kind = mission::Topology::Kind::kLine;
      else if (name == "edges") {
        topology.kind = mission::Topology::Kind::kEdges;
        for (const auto& l : c.links()) topology.edges.emplace_back(l.from(), l.to());
      } else {
        topology.kind = mission::Topology::Kind::kAllToAll;
      }
      ok = receiver_.network().SetTopology(topology, m);
      what << "topology " << name << (name == "edges" ? " " + LinksText(c) : "");
      break;
    }
    case fleet::FAULT_DELAY:
      ok = c.delay_ticks() + 1 <= static_cast<long>(NeighbourTable::kDefaultMaxPending) &&
           receiver_.network().SetDelay(static_cast<int>(c.delay_ticks()), m);
      what << "delay " << c.delay_ticks() << " ticks";
      break;
  }
  if (!ok) return "rejected (" + what.str() + "): an unknown vehicle, or a value out of range";
  return what.str();
}

GammaSpan CoordinationLink::Gather(std::uint64_t k, double t, const std::vector<std::uint16_t>& live, bool lockstep) {
  const std::int64_t m_signed = MissionTick(k);
  const std::uint64_t m = static_cast<std::uint64_t>(std::max<std::int64_t>(0, m_signed));
  std::vector<fleet::FaultCommand> faults;
  std::vector<Message> delivered;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    faults.swap(pending_faults_);
    if (lockstep && k > 0) {
      // Wait for the message of tick k − 1 of every live neighbour whose link delivers it.
      const auto deadline = std::chrono::steady_clock::now() + kNeighbourWait;
      for (std::uint16_t j : live) {
        if (j == id_ || m_signed < 1 || !receiver_.Delivers(j, m - 1)) continue;
        const double t_sent = static_cast<double>(k - 1) * mission_.simulation.dt_ctrl;
        if (const auto* spec = mission_.FindVehicle(j);
            spec && !HasSetOff(t_sent, mission_.simulation.start_time, spec->start_delay)) {
          continue;  // j had not set off at tick k − 1 (start_delay): it sent nothing
        }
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
    auto keep = std::partition(inbox_.begin(), inbox_.end(), [&](const Message& msg) { return msg.tick >= k; });
    delivered.assign(keep, inbox_.end());
    inbox_.erase(keep, inbox_.end());
  }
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
    publish_event_(std::max(t, at), "fault_applied", what);
  }
  std::sort(delivered.begin(), delivered.end(), [](const Message& a, const Message& b) {
    return a.tick != b.tick ? a.tick < b.tick : a.sender < b.sender;  // same order every run
  });
  for (const Message& msg : delivered) {
    const std::int64_t sent = MissionTick(msg.tick);
    if (sent < 0) continue;  // before the mission: γ is 0 anyway
    if (receiver_.Stale(static_cast<std::uint64_t>(sent), m)) continue;  // could not be used any more
    receiver_.Offer(msg.sender, msg.gamma, msg.gamma_dot, static_cast<std::uint64_t>(sent));
  }
  return receiver_.Usable(m, live);
}

void CoordinationLink::Publish(std::uint64_t k, const VirtualTime& time) {
  fleet::CoordinationState message;
  message.sender(id_);
  message.tick(k);
  message.gamma(time.gamma);
  message.gamma_dot(time.gamma_dot);
  // γ_d: the mission's planned pace (γ̇_d = 1) since the start.
  message.gamma_d(static_cast<double>(std::max<std::int64_t>(0, MissionTick(k))) * mission_.simulation.dt_ctrl);
  message.gamma_dot_d(1.0);
  message.sent_ns(MonotonicNs());
  writer_.Write(message);
}

void CoordinationLink::DiscardStale(std::uint64_t k) {
  const std::int64_t m = MissionTick(k);
  std::lock_guard<std::mutex> lock(mutex_);
  inbox_.erase(std::remove_if(inbox_.begin(), inbox_.end(),
                              [&](const Message& msg) {
                                const std::int64_t s = MissionTick(msg.tick);
                                return s < 0 || (m >= 0 && receiver_.Stale(static_cast<std::uint64_t>(s),
                                                                            static_cast<std::uint64_t>(m)));
                              }),
               inbox_.end());
}

std::string CoordinationLink::LatencyReport() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (latencies_us_.empty()) return "no messages";
  std::vector<double> sorted = latencies_us_;
  std::sort(sorted.begin(), sorted.end());
  const auto at = [&](double q) { return sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))]; };
  std::ostringstream out;
  out.precision(1);
  out << std::fixed << "n = " << sorted.size() << ", p50 = " << at(0.5) << " us, p99 = " << at(0.99) << " us";
  return out.str();
}

}  // namespace fleet::vehicle
