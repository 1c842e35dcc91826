// fleet_recorder: writes a mission's run directory from the DDS traffic.
// Exit status: 0 recorded (summary.json written), 1 bad input or error.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "idl/transport/domain.hpp"
#include "idl/transport/participant.hpp"
#include "idl/transport/process.hpp"
#include "config/loader/mission.hpp"
#include "simulator/recorder/recorder_node.hpp"

namespace {
/// Exit status of bad input (a command-line error; a malformed file, and any other error, is 1 too).
constexpr int kExitBadInput = 1;
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fleet_recorder: records a run into a run directory"};
  std::string mission_file;
  std::string out_dir;
  std::optional<int> domain;
  std::string log_level = "info";
  app.add_option("--mission", mission_file, "mission file (YAML)")->required()->check(CLI::ExistingFile);
  app.add_option("--out", out_dir, "run directory")->required();
  app.add_option("--domain", domain, "DDS domain id (default: $FLEET_DOMAIN, else 0)");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off");
  app.footer("Exit status: 0 recorded (summary.json written), or --help/--version; 1 bad input (a command-line "
             "error, a missing or malformed file) or error (e.g. a file of the run directory cannot be written).");
  if (const int rc = fleet::dds_edge::ParseCommandLine(app, argc, argv, kExitBadInput); rc >= 0) return rc;

  try {
    fleet::dds_edge::InitLogging("recorder", log_level);
    fleet::dds_edge::InstallStopHandlers();
    const fleet::mission::Mission mission = fleet::mission::LoadMission(mission_file);
    for (int attempt = 1;; ++attempt) {
      fleet::sim::RecorderNode node(mission, out_dir, fleet::dds_edge::ResolveDomainId(domain));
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
