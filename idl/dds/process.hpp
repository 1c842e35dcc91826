#pragma once
/// What every process does the same way: logging set-up, a clean stop on SIGINT/SIGTERM, and
/// the clock that stamps samples whose age a receiver measures.

#include <atomic>
#include <cstdint>
#include <string>

namespace fleet::dds_edge {

/// Set by SIGINT/SIGTERM (the handler only stores to this atomic).
std::atomic<bool>& StopRequested();

/// Installs the SIGINT/SIGTERM handlers, and asks for SIGTERM when the parent process dies.
void InstallStopHandlers();

/// spdlog default logger named `name` on stderr at `level` (trace|debug|info|warn|error|off).
/// Throws std::invalid_argument on an unknown level.
void InitLogging(const std::string& name, const std::string& level);

/// The host's monotonic clock [ns]: stamps a sample so that a receiver on the same host (on
/// hardware: a synchronised clock) can measure its age.
std::uint64_t MonotonicNs();

}  // namespace fleet::dds_edge
