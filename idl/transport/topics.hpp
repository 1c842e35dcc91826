#pragma once
/// Topic names and the kind of QoS each takes, in one place. The QoS of each kind is the
/// data_writer / data_reader profile of that name in config/dds/fleet.xml (profiles.hpp).

#include <cstddef>
#include <string>

namespace fleet::dds_edge {

/// How a topic's samples travel.
enum class QosKind {
  kPlan,          ///< RELIABLE + TRANSIENT_LOCAL, last sample per key: late joiners get their plan
  kLockstep,      ///< RELIABLE + TRANSIENT_LOCAL (a lost tick stalls lockstep); data-sharing off but in the set "shm"
  kCoordination,  ///< BEST_EFFORT: the lossy vehicle-to-vehicle network
  kRecord,        ///< RELIABLE, KEEP_ALL, blocking writer: the recorder loses nothing
  kCommand,       ///< RELIABLE + TRANSIENT_LOCAL, KEEP_ALL: fault commands, tasks and events (a late reader gets them all)
};

struct TopicInfo {
  const char* name;
  QosKind qos;
};

inline constexpr TopicInfo kTrajectoryTopic{"fleet/trajectory", QosKind::kPlan};
inline constexpr TopicInfo kSimTickTopic{"fleet/sim_tick", QosKind::kLockstep};
inline constexpr TopicInfo kVehicleCommandTopic{"fleet/vehicle_command", QosKind::kLockstep};
inline constexpr TopicInfo kSimTruthTopic{"fleet/sim_truth", QosKind::kRecord};
inline constexpr TopicInfo kVehicleStatusTopic{"fleet/vehicle_status", QosKind::kRecord};
// Events are few and each matters: one written before a reader matched its writer (a slow
// DDS-Security handshake, a recorder that joined again) still reaches it.
inline constexpr TopicInfo kEventTopic{"fleet/event", QosKind::kCommand};
inline constexpr TopicInfo kCoordinationTopic{"fleet/coordination", QosKind::kCoordination};
inline constexpr TopicInfo kReplanTopic{"fleet/replan", QosKind::kRecord};
inline constexpr TopicInfo kFaultTopic{"fleet/fault", QosKind::kCommand};
// Tasks from the ground station (task.idl): a late-joining vehicle still gets them.
inline constexpr TopicInfo kTaskTopic{"fleet/task", QosKind::kCommand};

/// The bound of MeasuredState.obstacles (lockstep.idl: sequence<ObstacleTrack, 16>): the tracks a
/// tick carries per vehicle at most.
inline constexpr std::size_t kMaxObstacleTracks = 16;

}  // namespace fleet::dds_edge
