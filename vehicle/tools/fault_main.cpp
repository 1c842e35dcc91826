// fleet_fault: publishes one communication-fault command to the vehicles of a running mission.
// scripts/inject_fault.sh is the friendly front end. Exit status: 0 every vehicle acknowledged
// it (applied), 1 error (e.g. a malformed mission file, no vehicle listening), 2 bad arguments
// (any command-line error, e.g. an unknown option or a --mission file that does not exist, or
// arguments that do not make a command), 3 some vehicle did not acknowledge it in time (named).
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "fleet/coordination.h"
#include "fleet/coordinationPubSubTypes.h"
#include "fleet/status.h"
#include "fleet/statusPubSubTypes.h"
#include "idl/transport/domain.hpp"
#include "idl/transport/participant.hpp"
#include "idl/transport/process.hpp"
#include "idl/transport/validate.hpp"
#include "config/loader/mission.hpp"

namespace {

/// Exit status of bad arguments: a command-line error, or arguments that do not make a command.
constexpr int kExitBadArguments = 2;

/// "1-2,2-3" → links (both directions when `both`, since the fault model's links are per direction).
std::vector<fleet::Link> ParseLinks(const std::string& text, bool both) {
  std::vector<fleet::Link> links;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    unsigned from = 0, to = 0;
    char dash = 0;
    std::stringstream pair(item);
    if (!(pair >> from >> dash >> to) || dash != '-' || from == 0 || to == 0 || from > 65535 || to > 65535 ||
        from == to) {
      throw CLI::ValidationError("--links", "'" + item + "' is not a link FROM-TO between two vehicle ids");
    }
    fleet::Link link;
    link.from(static_cast<std::uint16_t>(from));
    link.to(static_cast<std::uint16_t>(to));
    links.push_back(link);
    if (both) {
      std::swap(from, to);
      link.from(static_cast<std::uint16_t>(from));
      link.to(static_cast<std::uint16_t>(to));
      links.push_back(link);
    }
  }
  return links;
}

// Who listens to a fault command: the vehicles whose fault reader matched the tool's writer, and
// whether each of them has its event writer matched to the tool's reader too (an acknowledgement
// on the volatile event topic written before that match would be lost).
struct Listeners {
  int listening = 0;
  bool acknowledging = false;
};

// Without the fleet's list: by counts.
template <class FaultWriter, class EventReader>
Listeners CountListeners(const FaultWriter& faults, const EventReader& acks) {
  const int listening = faults.matched();
  return {listening, acks.matched() >= listening};
}

// With it, by participant name (a count would also count a stranger with a vehicle's rights). A
// vehicle's fault reader is on its participant, or on its DDS radio's own (vehicle/dds/dds_radio.hpp).
template <class FaultWriter, class EventReader>
Listeners NameListeners(const FaultWriter& faults, const EventReader& acks, const std::vector<std::uint16_t>& ids) {
  std::vector<std::string> vehicles;
  std::vector<std::string> radios;
  for (const std::uint16_t id : ids) {
    vehicles.push_back(fleet::dds_edge::VehicleParticipantName(id));
    radios.push_back(fleet::dds_edge::RadioParticipantName(id));
  }
  const std::vector<std::size_t> deaf = fleet::dds_edge::UnmatchedUnderEither(faults, vehicles, radios);
  const std::vector<std::string> no_event_writer = acks.unmatched(vehicles);
  Listeners out{0, true};
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (std::find(deaf.begin(), deaf.end(), i) != deaf.end()) continue;
    ++out.listening;
    if (std::find(no_event_writer.begin(), no_event_writer.end(), vehicles[i]) != no_event_writer.end()) {
      out.acknowledging = false;
    }
  }
  out.acknowledging = out.acknowledging && out.listening > 0;  // nobody of the fleet yet
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fleet_fault: change the vehicles' communication faults while a mission flies"};
  std::string kind;
  double loss = 0.0;
  int delay_ticks = 0;
  double at = -1.0;
  std::string links_text;
  std::string topology;
  bool one_way = false;
  std::optional<int> domain;
  int expect = 1;
  std::string mission_file;
  double ack_timeout = 10.0;
  std::string log_level = "info";
  app.add_option("kind", kind, "loss | cut | restore | topology | delay")
      ->required()
      ->check(CLI::IsMember({"loss", "cut", "restore", "topology", "delay"}));
  app.add_option("--loss", loss, "drop probability for `loss`")->check(CLI::Range(0.0, 1.0));
  app.add_option("--delay-ticks", delay_ticks, "delivery delay for `delay` [control ticks]")->check(CLI::NonNegativeNumber);
  app.add_option("--links", links_text, "links FROM-TO[,FROM-TO...] (default: all; edges for `topology edges`)");
  app.add_flag("--one-way", one_way, "apply to the given direction only (default: both directions)");
  app.add_option("--topology", topology, "for `topology`: all_to_all | ring | line | edges")
      ->check(CLI::IsMember({"all_to_all", "ring", "line", "edges"}));
  app.add_option("--at", at, "simulation time to apply it [s] (default: the next tick)");
  app.add_option("--expect", expect, "wait for this many vehicles to receive it (default 1)")->check(CLI::PositiveNumber);
  app.add_option("--mission", mission_file,
                 "the running mission: every one of its vehicles must acknowledge the command (else: --expect of them)")
      ->check(CLI::ExistingFile);
  app.add_option("--ack-timeout", ack_timeout, "wall seconds to wait for the vehicles' acknowledgements (default 10)")
      ->check(CLI::PositiveNumber);
  app.add_option("--domain", domain, "DDS domain id (default: $FLEET_DOMAIN, else 0)");
  std::optional<std::string> run;
  fleet::dds_edge::AddRunOption(app, run);
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off");
  app.footer("Exit status: 0 every vehicle acknowledged the command, or --help/--version; 1 error (e.g. a "
             "malformed mission file, no vehicle listening); 2 bad arguments (a command-line error, e.g. a "
             "--mission file that does not exist, or arguments that do not make a command); 3 some vehicle did "
             "not acknowledge it in time (named).");
  if (const int rc = fleet::dds_edge::ParseCommandLine(app, argc, argv, kExitBadArguments); rc >= 0) return rc;

  try {
    fleet::dds_edge::InitLogging("fault", log_level);
    fleet::dds_edge::InstallStopHandlers();
    fleet::FaultCommand command;
    command.command_id(std::random_device{}());
    command.apply_at(at);
    command.loss(kind == "cut" ? 1.0 : loss);
    command.delay_ticks(delay_ticks);
    command.topology(topology);
    command.links(ParseLinks(links_text, !one_way));
    if (kind == "loss") command.kind(fleet::FAULT_LOSS);
    if (kind == "cut") command.kind(fleet::FAULT_CUT);
    if (kind == "restore") command.kind(fleet::FAULT_RESTORE);
    if (kind == "delay") command.kind(fleet::FAULT_DELAY);
    if (kind == "topology") {
      if (topology.empty()) throw CLI::ValidationError("--topology", "required for `topology`");
      if (topology == "edges" && command.links().empty()) throw CLI::ValidationError("--links", "required for `topology edges`");
      command.kind(fleet::FAULT_TOPOLOGY);
    }
    if ((kind == "cut" || kind == "restore") && command.links().empty()) {
      throw CLI::ValidationError("--links", "required for `" + kind + "`");
    }
    if (auto why = fleet::dds_edge::Validate(command)) throw std::invalid_argument(*why);

    std::vector<std::uint16_t> fleet_ids;  // who must acknowledge; empty: any `expect` of them
    std::optional<std::filesystem::path> security_pki;  // the mission's security.pki, if any
    if (!mission_file.empty()) {
      const fleet::mission::Mission mission = fleet::mission::LoadMission(mission_file);
      for (const auto& v : mission.vehicles) fleet_ids.push_back(v.id);
      expect = static_cast<int>(fleet_ids.size());
      security_pki = mission.security_pki;
    }
    // Each vehicle reports "fault_applied" with "command <id>: ..." when it applies the command.
    std::mutex acks_mutex;
    std::condition_variable acks_changed;
    std::set<std::uint16_t> acknowledged;
    const std::string ack_prefix = "command " + std::to_string(command.command_id()) + ":";
    const auto on_event = [&](const fleet::Event& e) {
      const std::string source = e.source().to_string();
      if (e.event() != "fault_applied" || source.rfind("vehicle", 0) != 0 ||
          e.detail().to_string().rfind(ack_prefix, 0) != 0) {
        return;
      }
      const int id = std::atoi(source.c_str() + 7);
      if (id <= 0 || id > 65535) return;
      std::lock_guard<std::mutex> lock(acks_mutex);
      acknowledged.insert(static_cast<std::uint16_t>(id));
      acks_changed.notify_all();
    };
    using EventReader = fleet::dds_edge::Reader<fleet::Event, fleet::EventPubSubType>;
    using FaultWriter = fleet::dds_edge::Writer<fleet::FaultCommand, fleet::FaultCommandPubSubType>;
    using EventWriter = fleet::dds_edge::Writer<fleet::Event, fleet::EventPubSubType>;
    // With the fleet's list, one listener is enough to send: the acknowledgements name the rest.
    const int listeners = fleet_ids.empty() ? expect : 1;
    const int domain_id = fleet::dds_edge::ResolveDomainId(domain);
    const std::string joined = fleet::dds_edge::JoinRun(
        domain_id, fleet::dds_edge::Identity(fleet::dds_edge::kFaultToolIdentity, security_pki),
        mission_file.empty() ? std::nullopt : std::optional<std::filesystem::path>(mission_file), run,
        std::chrono::seconds(10));
    spdlog::debug("joining run {} on domain {}", joined, domain_id);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    std::unique_ptr<fleet::dds_edge::Participant> participant;
    std::unique_ptr<EventReader> acks;
    std::unique_ptr<FaultWriter> writer_ptr;
    std::unique_ptr<EventWriter> events_ptr;
    // The vehicles' participants (all of them without a fleet list) whose hung handshakes matter.
    const std::set<std::string> fleet =
        fleet_ids.empty() ? std::set<std::string>{} : fleet::dds_edge::FleetParticipantNames(fleet_ids);
    const int everyone = fleet_ids.empty() ? expect : static_cast<int>(fleet_ids.size());
    // The acknowledgements travel on the (volatile) event topic: be matched to the event writer
    // of every vehicle that listens before sending, or an early acknowledgement is lost. A vehicle
    // of the list that does not fly never matches: once the listeners have stopped coming (none
    // new for kSettle, no DDS-Security handshake under way), every one of them matched is enough.
    constexpr auto kSettle = std::chrono::milliseconds(500);
    for (int attempt = 1;; ++attempt) {
      acks.reset();
      writer_ptr.reset();
      events_ptr.reset();
      participant = std::make_unique<fleet::dds_edge::Participant>(
          domain_id, "fault", fleet::dds_edge::ParticipantRole::kMain,
          fleet::dds_edge::Identity(fleet::dds_edge::kFaultToolIdentity, security_pki));
      acks = std::make_unique<EventReader>(*participant, fleet::dds_edge::kEventTopic,
                                           fleet::dds_edge::EventsFrom({fleet::dds_edge::kAnyVehiclePartition}),
                                           fleet::dds_edge::ValidateSample<fleet::Event>, on_event);
      writer_ptr = std::make_unique<FaultWriter>(*participant, fleet::dds_edge::kFaultTopic);
      events_ptr = std::make_unique<EventWriter>(*participant, fleet::dds_edge::kEventTopic);
      participant->Enable();
      // DDS-Security, Fast DDS 2.9.1: a hung handshake (Participant::StuckHandshakes): join again.
      const auto stuck = [&] {
        return attempt < fleet::dds_edge::kMaxRejoins && !participant->StuckHandshakes(fleet).empty();
      };
      bool rejoin = false;
      while (writer_ptr->matched() < listeners && !rejoin) {
        if (fleet::dds_edge::StopRequested().load() || std::chrono::steady_clock::now() > deadline) {
          spdlog::error("no vehicle is listening on domain {} (is a mission running?)", domain_id);
          return 1;
        }
        rejoin = stuck();
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      const auto match_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      int listening = writer_ptr->matched();
      auto listening_since = std::chrono::steady_clock::now();
      while (!rejoin && std::chrono::steady_clock::now() < match_deadline && !fleet::dds_edge::StopRequested().load()) {
        const auto now = std::chrono::steady_clock::now();
        const Listeners seen = fleet_ids.empty() ? CountListeners(*writer_ptr, *acks)
                                                 : NameListeners(*writer_ptr, *acks, fleet_ids);
        if (seen.listening != listening) {
          listening = seen.listening;
          listening_since = now;
        }
        if (seen.listening >= everyone && seen.acknowledging) break;
        if (seen.acknowledging && now - listening_since >= kSettle && participant->PendingHandshakes(fleet).empty()) {
          break;
        }
        rejoin = stuck();
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (!rejoin) break;
      spdlog::warn("DDS-Security: a handshake hangs (Fast DDS 2.9.1); joining the domain again");
    }
    auto& writer = *writer_ptr;
    auto& events = *events_ptr;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (!writer.Write(command)) return 1;
    std::ostringstream detail;
    detail << kind << " loss=" << command.loss() << " delay_ticks=" << delay_ticks << " topology=" << topology
           << " links=" << (links_text.empty() ? "all" : links_text) << (one_way ? " (one way)" : "")
           << " at=" << (at < 0 ? std::string("next tick") : std::to_string(at));
    fleet::Event event;
    event.t(-1.0);
    event.source("fault_tool");
    event.event("fault_sent");
    event.detail(detail.str());
    events.WaitForMatches(1, std::chrono::seconds(2), fleet::dds_edge::StopRequested());
    events.Write(event);
    writer.WaitForAcknowledgments(std::chrono::seconds(5));
    events.WaitForAcknowledgments(std::chrono::seconds(2));
    spdlog::info("fault command {} sent: {}", command.command_id(), detail.str());
    // Every vehicle acknowledges when it applies it (at its next tick, or at --at): wait for all,
    // and name the ones that did not (TRANSIENT_LOCAL: a late joiner still gets it meanwhile).
    const auto all_in = [&] {
      if (fleet_ids.empty()) return static_cast<int>(acknowledged.size()) >= expect;
      return std::all_of(fleet_ids.begin(), fleet_ids.end(), [&](std::uint16_t id) { return acknowledged.count(id) > 0; });
    };
    std::unique_lock<std::mutex> lock(acks_mutex);
    acks_changed.wait_for(lock, std::chrono::duration<double>(ack_timeout), all_in);
    std::string applied, missing;
    for (std::uint16_t id : acknowledged) applied += (applied.empty() ? "" : ", ") + std::to_string(id);
    for (std::uint16_t id : fleet_ids) {
      if (!acknowledged.count(id)) missing += (missing.empty() ? "" : ", ") + std::to_string(id);
    }
    if (!all_in()) {
      spdlog::error("fault command {}: not acknowledged within {} s by {} (applied by: {})", command.command_id(),
                    ack_timeout,
                    missing.empty() ? std::to_string(expect - static_cast<int>(acknowledged.size())) + " of " +
                                          std::to_string(expect) + " vehicles"
                                    : "vehicles " + missing,
                    applied.empty() ? "none" : applied);
      return 3;
    }
    spdlog::info("fault command {} applied by vehicles {}", command.command_id(), applied);
    return 0;
  } catch (const CLI::Error& e) {
    spdlog::error("{}", e.what());
    return kExitBadArguments;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
