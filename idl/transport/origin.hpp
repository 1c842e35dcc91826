#pragma once
/// Who writes what, and where. Every process's writers publish in a DDS partition named after its
/// identity (planner, sim, recorder, fault_tool, ground, vehicle_<id>), and readers subscribe only to the
/// partitions of the roles that write their topic (config/security/permissions/ lists them).
/// With DDS-Security on, each identity's permissions allow it to write in its own partition only,
/// so the partition a sample came on names the process that wrote it. DDS permissions restrict
/// topics and partitions, not the ids inside a sample, so a receiver also checks that the id in
/// the payload (a command's vehicle_id, a coordination state's sender, an event's source) is the
/// one of the partition it came on, and rejects the sample otherwise. Security off, the same
/// partitions and checks run (what a sample says about its writer is then only a claim).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fleet/status.h"

namespace fleet::dds_edge {

/// The identities (and writer partitions) of the fleet's roles.
inline constexpr const char* kPlannerIdentity = "planner";
inline constexpr const char* kSimIdentity = "sim";
inline constexpr const char* kRecorderIdentity = "recorder";
inline constexpr const char* kFaultToolIdentity = "fault_tool";
/// The ground station: the only role that may task a vehicle in flight (fleet/task).
inline constexpr const char* kGroundIdentity = "ground";
/// Reader partition of every vehicle's writers (a wildcard: readers may use them).
inline constexpr const char* kAnyVehiclePartition = "vehicle_*";

/// "vehicle_<id>": vehicle `id`'s identity and the partition its writers publish in.
std::string VehicleIdentity(std::uint16_t id);
/// The vehicle id of a partition "vehicle_<id>" (1 … 65535, decimal, no leading zero), else nullopt.
std::optional<std::uint16_t> VehicleOfPartition(const std::string& partition);

using Partitions = std::vector<std::string>;

/// Why a sample cannot have come from a writer in `partition` (the only one its writer publishes
/// in), or nullopt. Runs on the DDS delivery thread: does not allocate unless it rejects.
template <class T>
using OriginCheck = std::function<std::optional<std::string>(const T&, const std::string& partition)>;

/// `payload_id` must be the vehicle of `partition` (`field` names the id in the message).
std::optional<std::string> CheckVehicleOrigin(std::uint16_t payload_id, const char* field, const std::string& partition);
/// An event's source must be the role of its partition: "vehicle<id>" for vehicle_<id>, the
/// partition's name for the other roles (planner, sim, recorder, fault_tool).
std::optional<std::string> CheckEventOrigin(const fleet::Event& event, const std::string& partition);

/// Which partitions a reader takes samples from and how it checks them against their payload.
template <class T>
struct From {
  Partitions partitions;
  OriginCheck<T> check;  ///< null: the partition alone says enough (a role that writes as itself)
};

/// From one role's partition, no payload check (the role is the writer).
template <class T>
From<T> FromRole(const char* identity) {
  return From<T>{{identity}, nullptr};
}

/// From every vehicle's partition; the sample's vehicle_id must be that of its partition.
template <class T>
From<T> FromVehicles() {
  return From<T>{{kAnyVehiclePartition},
                 [](const T& s, const std::string& p) { return CheckVehicleOrigin(s.vehicle_id(), "vehicle_id", p); }};
}

/// Events from the given partitions; the source must be the role of the partition.
inline From<fleet::Event> EventsFrom(Partitions partitions) {
  return From<fleet::Event>{std::move(partitions), CheckEventOrigin};
}

}  // namespace fleet::dds_edge
