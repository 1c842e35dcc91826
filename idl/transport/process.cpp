#include "idl/transport/process.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <stdexcept>

#include <CLI/CLI.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace fleet::dds_edge {

namespace {
std::atomic<bool> g_stop{false};
extern "C" void OnStopSignal(int) { g_stop.store(true); }
}  // namespace

std::atomic<bool>& StopRequested() { return g_stop; }

const char* Version() { return FLEET_VERSION; }

int ParseCommandLine(CLI::App& app, int argc, char** argv, int bad_input_exit) {
  // The usage line and --version say "fleet_planner", not the path it was started by.
  if (app.get_name().empty() && argc > 0 && argv[0] != nullptr) {
    app.name(std::filesystem::path(argv[0]).filename().string());
  }
  app.set_version_flag("--version", app.get_name() + " " + Version(), "print the name and version and exit");
  try {
    app.parse(argc, argv);
    return -1;
  } catch (const CLI::ParseError& e) {
    // --help and --version: their text on stdout, exit 0; an error: CLI11's message, which names
    // the option, value or file, and the hint to run with --help, on stderr.
    const int cli_exit = app.exit(e, std::cout, std::cerr);
    return cli_exit == 0 ? 0 : bad_input_exit;
  }
}

void AddRunOption(CLI::App& app, std::optional<std::string>& run) {
  app.add_option("--run", run,
                 "the run to join (run_mission.sh prints its identity and writes it to RUNDIR/run_id; default: "
                 "$FLEET_RUN_ID, else the one run of --mission on the domain)");
}

void InstallStopHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  // When the launcher dies (even by SIGKILL) this process is told to stop: no orphans.
  prctl(PR_SET_PDEATHSIG, SIGTERM);
}

void InitLogging(const std::string& name, const std::string& level) {
  const auto parsed = spdlog::level::from_str(level);
  if (parsed == spdlog::level::off && level != "off") {
    throw std::invalid_argument("--log-level = '" + level + "' (must be trace|debug|info|warn|error|off)");
  }
  auto logger = spdlog::stderr_color_mt(name);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(parsed);
  spdlog::flush_every(std::chrono::seconds(1));
  // Fast DDS's own log (stdout): errors only, unless FLEET_FASTDDS_LOG=warning (e.g. to watch
  // DDS-Security refuse a participant) or info (only a debug build of Fast DDS logs info).
  if (const char* fastdds = std::getenv("FLEET_FASTDDS_LOG"); fastdds != nullptr) {
    using eprosima::fastdds::dds::Log;
    const std::string kind(fastdds);
    if (kind == "warning") Log::SetVerbosity(Log::Kind::Warning);
    else if (kind == "info") Log::SetVerbosity(Log::Kind::Info);
    else if (kind == "error") Log::SetVerbosity(Log::Kind::Error);
    else throw std::invalid_argument("FLEET_FASTDDS_LOG = '" + kind + "' (must be error|warning|info)");
  }
}

std::uint64_t MonotonicNs() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
}

bool SetRealtimePriority(int priority, const char* what) {
  static const bool enabled = [] {
    const char* env = std::getenv("FLEET_RT_PRIORITY");
    return env == nullptr || std::string(env) != "0";
  }();
  if (!enabled) return false;
  sched_param param{};
  param.sched_priority = priority;
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (error != 0) {
    static std::atomic<bool> warned{false};
    if (!warned.exchange(true)) {
      spdlog::info("{}: cannot run at realtime priority {} ({}); latencies will suffer on a loaded host", what,
                   priority, std::strerror(error));
    }
    return false;
  }
  spdlog::debug("{}: SCHED_FIFO priority {}", what, priority);
  return true;
}

}  // namespace fleet::dds_edge
