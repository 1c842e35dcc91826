#pragma once
/// Which run a process belongs to, so that runs sharing a DDS domain cannot cross-talk.
///
/// A run's identity is "<mission hash>-<nonce>" (MissionHash of the mission file, then 8 random
/// hex digits), chosen by the launcher and given to every process in $FLEET_RUN_ID. The
/// partitions a participant's writers and readers use are scoped to it: the role partition
/// "vehicle_3" is "vehicle_3@<run>" on the wire (ScopedPartition), so DDS never matches a writer of
/// one run with a reader of another, and lockstep, readiness and the records stay each run's own.
/// A participant that discovers a writer of another run says so once (DiscoveryListener). The tools
/// that join a running mission (fault, task, view) find its run by the mission's hash (FindRuns).
/// Without a run identity (a process started by hand without $FLEET_RUN_ID) partitions are the
/// bare role names, as before. The default partition (ROS 2 twins) is never scoped.

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fleet::dds_edge {

/// The environment variable that carries the run identity.
inline constexpr const char* kRunIdEnv = "FLEET_RUN_ID";
/// The separator between a role partition and its run.
inline constexpr char kRunSeparator = '@';

/// The first 8 hex digits of the SHA-256 of the file's bytes. Throws DdsError when unreadable.
std::string MissionHash(const std::filesystem::path& mission_file);

/// Why `run` cannot be a run identity ([0-9a-z-], 1 to 40 characters), or nullopt.
std::optional<std::string> CheckRunId(const std::string& run);

/// The process's run: set by SetProcessRun, else $FLEET_RUN_ID (checked: throws DdsError), else empty.
const std::string& ProcessRun();
/// Sets the process's run (a tool that found the run it joins). Call before the first participant.
void SetProcessRun(std::string run);

/// "<partition>@<run>", or the partition itself when `run` or `partition` is empty.
std::string ScopedPartition(const std::string& partition, const std::string& run);

/// A wire partition split into its role partition and its run (empty when unscoped).
struct PartitionScope {
  std::string partition;
  std::string run;
};
PartitionScope SplitPartition(const std::string& wire);

/// The mission hash of a run identity (its part before the first '-'), or empty.
std::string MissionHashOfRun(const std::string& run);

struct Identity;  // participant.hpp

/// The runs whose writers are on `domain` now, as their partitions show, listening to discovery as
/// `identity` (its credentials, with DDS-Security on) for up to `listen`; it returns earlier once a
/// run of `mission_hash` (non-empty) has been seen for a while. Throws DdsError.
std::vector<std::string> FindRuns(int domain, const Identity& identity, const std::string& mission_hash,
                                  std::chrono::milliseconds listen);

/// The Discovery Server's UDP port on 127.0.0.1 without $FLEET_DISCOVERY_PORT: this + domain
/// (scripts/launch.py starts the server there, DISCOVERY_PORT_BASE).
inline constexpr int kDiscoveryPortBase = 5100;

/// A run that discovers through a Discovery Server (run_mission.sh starts one for a large fleet)
/// is invisible to a participant with simple discovery. When $ROS_DISCOVERY_SERVER is unset and a
/// socket is bound on 127.0.0.1 at the run's server port ($FLEET_DISCOVERY_PORT, else
/// kDiscoveryPortBase + domain), sets $ROS_DISCOVERY_SERVER to it, so that the participants this
/// process makes afterwards are the server's clients. The server's address, or none. Throws
/// DdsError on a bad $FLEET_DISCOVERY_PORT.
std::optional<std::string> JoinDiscoveryServer(int domain);

/// The run a tool joins on `domain` and makes the process's (SetProcessRun): `run` when given
/// (checked), else $FLEET_RUN_ID, else the one run of the mission (its hash) on the domain, or
/// without a mission the one run on the domain (FindRuns). Throws DdsError naming the runs it saw
/// when there is none or more than one. Joins the run's Discovery Server first (JoinDiscoveryServer).
std::string JoinRun(int domain, const Identity& identity, const std::optional<std::filesystem::path>& mission_file,
                    const std::optional<std::string>& run, std::chrono::milliseconds listen);

}  // namespace fleet::dds_edge
