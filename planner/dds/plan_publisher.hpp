#pragma once
/// The planner's DDS edge: publishes one trajectory per vehicle (RELIABLE + TRANSIENT_LOCAL) and
/// keeps the writer alive so late vehicles still receive their plan.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>

#include "fleet/status.h"
#include "fleet/statusPubSubTypes.h"
#include "fleet/trajectory.h"
#include "fleet/trajectoryPubSubTypes.h"
#include "idl/transport/participant.hpp"
#include "config/loader/plan_file.hpp"

namespace fleet::planner {

class PlanPublisher {
 public:
  /// `pki`: the mission's security.pki (DDS-Security; FLEET_SECURITY_DIR overrides it).
  PlanPublisher(int domain_id, const std::optional<std::filesystem::path>& pki);

  /// Publishes every vehicle's trajectory with this plan id. Throws on a message that cannot be built.
  void Publish(const mission::FleetPlan& plan, std::uint32_t plan_id);

  /// Serves the plan until `stop` (false), logging how many readers have matched, or until a
  /// DDS-Security handshake with one of `fleet` hangs (true: make a new publisher, publish again;
  /// Participant::StuckHandshakes).
  bool Serve(const std::atomic<bool>& stop, const std::set<std::string>& fleet);

 private:
  dds_edge::Participant participant_;
  dds_edge::Writer<fleet::Trajectory, fleet::TrajectoryPubSubType> trajectory_writer_;
  dds_edge::Writer<fleet::Event, fleet::EventPubSubType> event_writer_;
};

}  // namespace fleet::planner
