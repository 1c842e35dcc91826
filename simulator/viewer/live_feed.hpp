#pragma once
/// The live view's DDS side: readers only, nothing the fleet listens to is written. The readers of
/// the recorded topics (fleet/sim_truth, fleet/replan) and of the events are BEST_EFFORT: their
/// writers are RELIABLE and KEEP_ALL with a blocking write (config/dds/fleet.xml, "record"), and a
/// reliable reader that fell behind would hold the simulator up; best effort, a sample the
/// viewer misses is only a gap in a picture. Plans come RELIABLE + TRANSIENT_LOCAL as for every
/// reader (their writers keep the last plan only, so a slow reader holds nobody up), so a viewer
/// started mid-flight still draws them. Samples are checked as the recorder checks them
/// (dds_edge::Validate, the partition of their writer, the mission's vehicles).

#include <atomic>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include "config/loader/mission.hpp"
#include "fleet/lockstep.h"
#include "fleet/lockstepPubSubTypes.h"
#include "fleet/status.h"
#include "fleet/statusPubSubTypes.h"
#include "fleet/trajectory.h"
#include "fleet/trajectoryPubSubTypes.h"
#include "idl/transport/participant.hpp"
#include "simulator/viewer/view_model.hpp"

namespace fleet::view {

/// The run to watch, made the process's (run_identity.hpp): `run` (--run ID) when given, else
/// $FLEET_RUN_ID, else the one run of the mission (the hash of `mission_file`) on the domain,
/// waited for until `stop`, since the viewer may be started before the flight; nullopt when stopped
/// first. Throws dds_edge::DdsError: a bad
/// --run, or several runs of the mission (named).
std::optional<std::string> WaitForRun(int domain_id, const std::string& mission_file,
                                      const std::optional<std::string>& run, const std::atomic<bool>& stop);

class LiveFeed {
 public:
  /// Joins `domain_id` and feeds `model`, which every handler updates under `mutex`. Throws
  /// dds_edge::DdsError.
  LiveFeed(const mission::Mission& mission, int domain_id, ViewModel& model, std::mutex& mutex);

  /// Samples refused (invalid, or not from their writer's partition), over every reader.
  std::uint64_t rejected() const;

 private:
  std::optional<std::string> CheckTruth(const fleet::SimTruth& m) const;
  std::optional<std::string> CheckPlan(const fleet::Trajectory& m) const;
  void OnTruth(const fleet::SimTruth& m);
  void OnPlan(const fleet::Trajectory& m, bool replan);
  void OnEvent(const fleet::Event& m);

  const mission::Mission& mission_;
  std::set<std::uint16_t> vehicles_, obstacles_;  // the mission's ids
  ViewModel& model_;
  std::mutex& mutex_;
  dds_edge::Participant participant_;
  dds_edge::Reader<fleet::SimTruth, fleet::SimTruthPubSubType> truth_reader_;
  dds_edge::Reader<fleet::Trajectory, fleet::TrajectoryPubSubType> trajectory_reader_;
  dds_edge::Reader<fleet::Trajectory, fleet::TrajectoryPubSubType> replan_reader_;
  dds_edge::Reader<fleet::Event, fleet::EventPubSubType> event_reader_;
};

}  // namespace fleet::view
