#pragma once
/// What every process does the same way: its command line (exit codes, --version), logging
/// set-up, a clean stop on SIGINT/SIGTERM, and the clock that stamps samples whose age a
/// receiver measures.

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

namespace CLI {
class App;  // CLI11 (<CLI/CLI.hpp>): the caller builds the App it passes to ParseCommandLine
}  // namespace CLI

namespace fleet::dds_edge {

/// The project's version, `project(fleet VERSION ...)` in the top-level CMakeLists.txt.
const char* Version();

/// Parses a process's command line with `app` (its options declared), before anything else
/// runs: no logging, no DDS. Adds `--version`, which prints "<name> <Version()>" on stdout; the
/// name is the app's, else (and then the app's too) the file name of argv[0]. Returns -1 when
/// main() goes on, else the exit status main() returns at once:
/// - 0 after --help (the help on stdout) or --version;
/// - `bad_input_exit` after any command-line error (an unknown option, a missing required one,
///   a value that does not convert or fails its check, such as a file that does not exist):
///   CLI11's message naming the problem, and "Run with --help for more information.", on stderr.
int ParseCommandLine(CLI::App& app, int argc, char** argv, int bad_input_exit);

/// Adds the option `--run ID` of the tools that join a running mission (fault, task, view): the
/// run to join (run_identity.hpp, JoinRun), else the mission's one run on the domain.
void AddRunOption(CLI::App& app, std::optional<std::string>& run);

/// Set by SIGINT/SIGTERM (the handler only stores to this atomic).
std::atomic<bool>& StopRequested();

/// Installs the SIGINT/SIGTERM handlers, and asks for SIGTERM when the parent process dies.
void InstallStopHandlers();

/// spdlog default logger named `name` on stderr at `level` (trace|debug|info|warn|error|off);
/// Fast DDS's own log at $FLEET_FASTDDS_LOG (error, the default, warning or info).
/// Throws std::invalid_argument on an unknown level.
void InitLogging(const std::string& name, const std::string& level);

/// The host's monotonic clock [ns]: stamps a sample so that a receiver on the same host (on
/// hardware: a synchronised clock) can measure its age.
std::uint64_t MonotonicNs();

/// Realtime thread priorities (SCHED_FIFO, 1 = lowest … 99): on a loaded 2-core host a woken
/// thread under the default policy waited milliseconds for a core behind compilers and the
/// other vehicles (coordination latency p99 1–4.6 ms; docs/results.md).
/// kTickPriority: a vehicle's tick handler in realtime; kRadioPriority: its radio's listener,
/// above the tick handler so that a neighbour's message is filed while the vehicle computes.
inline constexpr int kTickPriority = 10;
inline constexpr int kRadioPriority = 20;

/// Puts the calling thread on SCHED_FIFO at `priority`; false (and one log line per process at
/// info) without the privilege (CAP_SYS_NICE or an rtprio limit), which changes nothing else.
/// FLEET_RT_PRIORITY=0 turns it off.
bool SetRealtimePriority(int priority, const char* what);

}  // namespace fleet::dds_edge
