// fleet_vehicle: one vehicle's onboard guidance process.
// Exit status: 0 the simulator's final tick or SIGINT/SIGTERM, 1 bad input or error, 2 the
// simulator declared this vehicle lost.
#include <cstdlib>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "idl/transport/domain.hpp"
#include "idl/transport/process.hpp"
#include "config/loader/mission.hpp"
#include "vehicle/dds/vehicle_node.hpp"

namespace {
/// Exit status of bad input (a command-line error; a malformed file, and any other error, is 1 too).
constexpr int kExitBadInput = 1;
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fleet_vehicle: path following of a virtual target for one vehicle"};
  std::string mission_file;
  int id = 0;
  std::optional<int> domain;
  std::string log_level = "info";
  app.add_option("--mission", mission_file, "mission file (YAML)")->required()->check(CLI::ExistingFile);
  app.add_option("--id", id, "this vehicle's id in the mission")->required()->check(CLI::Range(1, 65535));
  app.add_option("--domain", domain, "DDS domain id (default: $FLEET_DOMAIN, else 0)");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off");
  bool realtime = false;
  bool lockstep_flag = false;
  std::string radio_name;
  auto* realtime_option =
      app.add_flag("--realtime", realtime, "the simulator runs the realtime clock (overrides simulation.mode)");
  app.add_flag("--lockstep", lockstep_flag, "the simulator runs the lockstep clock (overrides simulation.mode)")
      ->excludes(realtime_option);
  app.add_option("--radio", radio_name,
                 "how coordination messages travel: world (with the simulator's ticks; default in lockstep) "
                 "or dds (peer to peer; default in realtime)")
      ->check(CLI::IsMember({"world", "dds"}));
  std::vector<double> stall;
  app.add_option("--stall", stall, "test fault: AT SECONDS — at simulation time AT the tick handler sleeps SECONDS")
      ->expected(2);
  app.footer("Exit status: 0 the simulator's final tick or SIGINT/SIGTERM, or --help/--version; 1 bad input (a "
             "command-line error, a missing or malformed file) or error; 2 the simulator declared this vehicle lost.");
  if (const int rc = fleet::dds_edge::ParseCommandLine(app, argc, argv, kExitBadInput); rc >= 0) return rc;

  try {
    fleet::dds_edge::InitLogging("vehicle" + std::to_string(id), log_level);
    fleet::dds_edge::InstallStopHandlers();
    fleet::mission::Mission mission = fleet::mission::LoadMission(mission_file);
    // As the simulator's --mode: the clock decides the default radio and where a DDS radio lives.
    if (realtime) mission.simulation.mode = fleet::mission::ClockMode::kRealtime;
    if (lockstep_flag) mission.simulation.mode = fleet::mission::ClockMode::kLockstep;
    const bool lockstep = mission.simulation.mode == fleet::mission::ClockMode::kLockstep;
    const std::string radio = radio_name.empty() ? (lockstep ? "world" : "dds") : radio_name;
    spdlog::info("coordination radio: {}", radio);
    // A DDS radio meets the other vehicles: it announces itself to all, not to the ground only.
    if (radio != "world") ::unsetenv("FLEET_DISCOVERY_PEERS");
    for (int attempt = 1;; ++attempt) {
      fleet::vehicle::VehicleNode node(mission, static_cast<std::uint16_t>(id),
                                       fleet::dds_edge::ResolveDomainId(domain),
                                       radio == "world" ? fleet::vehicle::RadioKind::kWorld
                                                        : fleet::vehicle::RadioKind::kDds,
                                       stall.empty() ? std::nullopt : std::optional<double>(stall[0]),
                                       stall.empty() ? 0.0 : stall[1]);
      const int rc = node.Run(fleet::dds_edge::StopRequested());
      if (rc != fleet::dds_edge::kExitRejoin) return rc;
      if (attempt >= fleet::dds_edge::kMaxRejoins) {
        spdlog::error("DDS-Security: handshakes still hang after {} attempts", attempt);
        return 1;
      }
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
