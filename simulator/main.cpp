// fleet_sim: the world and its clock — 6DOF multirotors, autopilots, sensors — over DDS.
// Exit status: 0 the simulation ran to its end, 1 bad input or error (it could not start), 130
// stopped by SIGINT/SIGTERM.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "idl/transport/domain.hpp"
#include "idl/transport/participant.hpp"
#include "idl/transport/process.hpp"
#include "config/loader/mission.hpp"
#include "simulator/dds/sim_node.hpp"

namespace {
/// Exit status of bad input (a command-line error; a malformed file, and any other error, is 1 too).
constexpr int kExitBadInput = 1;
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fleet_sim: simulates the vehicles of a mission and owns its clock"};
  std::string mission_file;
  std::optional<int> domain;
  std::string log_level = "info";
  std::string mode;
  fleet::sim::SimOptions options;
  app.add_option("--mission", mission_file, "mission file (YAML)")->required()->check(CLI::ExistingFile);
  app.add_option("--domain", domain, "DDS domain id (default: $FLEET_DOMAIN, else 0)");
  app.add_option("--mode", mode, "override simulation.mode")->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_flag("--wait-for-recorder", options.wait_for_recorder, "start only when a recorder listens");
  app.add_option("--stats", options.stats_file, "write the measured real-time factor to this JSON file");
  app.add_option("--drop-tick", options.drop_ticks,
                 "test fault (repeatable): the first copy of lockstep tick K is lost");
  app.add_option("--drop-command", options.drop_commands,
                 "test fault (repeatable): the first copy of every vehicle's answer to tick K is lost");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off");
  app.footer("Exit status: 0 the simulation ran to its end, or --help/--version; 1 bad input (a command-line "
             "error, a missing or malformed file) or error (it could not start); 130 stopped by SIGINT/SIGTERM.");
  if (const int rc = fleet::dds_edge::ParseCommandLine(app, argc, argv, kExitBadInput); rc >= 0) return rc;

  try {
    fleet::dds_edge::InitLogging("sim", log_level);
    fleet::dds_edge::InstallStopHandlers();
    fleet::mission::Mission mission = fleet::mission::LoadMission(mission_file);
    if (!mode.empty()) {
      mission.simulation.mode =
          mode == "realtime" ? fleet::mission::ClockMode::kRealtime : fleet::mission::ClockMode::kLockstep;
    }
    for (int attempt = 1;; ++attempt) {
      fleet::sim::SimNode node(mission, fleet::dds_edge::ResolveDomainId(domain), options);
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
