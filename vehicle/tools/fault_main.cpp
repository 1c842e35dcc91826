// fleet_fault: publishes one communication-fault command to the vehicles of a running mission.
// scripts/inject_fault.sh is the friendly front end.
#include <chrono>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "fleet/coordination.h"
#include "fleet/coordinationPubSubTypes.h"
#include "fleet/status.h"
#include "fleet/statusPubSubTypes.h"
#include "idl/dds/domain.hpp"
#include "idl/dds/participant.hpp"
#include "idl/dds/process.hpp"
#include "idl/dds/validate.hpp"

namespace {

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
  app.add_option("--domain", domain, "DDS domain id (default: $FLEET_DOMAIN, else 0)");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off");
  CLI11_PARSE(app, argc, argv);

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

    const int domain_id = fleet::dds_edge::ResolveDomainId(domain);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    std::unique_ptr<fleet::dds_edge::Participant> participant;
    std::unique_ptr<fleet::dds_edge::Writer<fleet::FaultCommand, fleet::FaultCommandPubSubType>> writer_ptr;
    std::unique_ptr<fleet::dds_edge::Writer<fleet::Event, fleet::EventPubSubType>> events_ptr;
    for (int attempt = 1;; ++attempt) {
      writer_ptr.reset();
      events_ptr.reset();
      participant = std::make_unique<fleet::dds_edge::Participant>(
          domain_id, "fault", fleet::dds_edge::ParticipantRole::kMain,
          fleet::dds_edge::Identity(fleet::dds_edge::kFaultToolIdentity));
      writer_ptr = std::make_unique<fleet::dds_edge::Writer<fleet::FaultCommand, fleet::FaultCommandPubSubType>>(
          *participant, fleet::dds_edge::kFaultTopic);
      events_ptr = std::make_unique<fleet::dds_edge::Writer<fleet::Event, fleet::EventPubSubType>>(
          *participant, fleet::dds_edge::kEventTopic);
      participant->Enable();
      bool stuck = false;
      while (writer_ptr->matched() < expect && !stuck) {
        if (fleet::dds_edge::StopRequested().load() || std::chrono::steady_clock::now() > deadline) {
          spdlog::error("no vehicle is listening on domain {} (is a mission running?)", domain_id);
          return 1;
        }
        // DDS-Security, Fast DDS 2.9.1: a hung handshake (Participant::StuckHandshakes): join again.
        stuck = !participant->StuckHandshakes({}).empty() && attempt < fleet::dds_edge::kMaxRejoins;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (!stuck) break;
      spdlog::warn("DDS-Security: a handshake hangs (Fast DDS 2.9.1); joining the domain again");
    }
    auto& writer = *writer_ptr;
    auto& events = *events_ptr;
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
    // TRANSIENT_LOCAL: vehicles that join later still get it while this writer lives; linger briefly.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    return 0;
  } catch (const CLI::Error& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
