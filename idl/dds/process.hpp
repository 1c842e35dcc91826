#pragma once
/// What every process does the same way: logging set-up and a clean stop on SIGINT/SIGTERM.

#include <atomic>
#include <string>

namespace fleet::dds_edge {

/// Set by SIGINT/SIGTERM (the handler only stores to this atomic).
std::atomic<bool>& StopRequested();

/// Installs the SIGINT/SIGTERM handlers, and asks for SIGTERM when the parent process dies.
void InstallStopHandlers();

/// spdlog default logger named `name` on stderr at `level` (trace|debug|info|warn|error|off).
/// Throws std::invalid_argument on an unknown level.
void InitLogging(const std::string& name, const std::string& level);

}  // namespace fleet::dds_edge
