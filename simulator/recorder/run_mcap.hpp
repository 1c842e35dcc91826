#pragma once
/// The run's MCAP file (run.mcap beside the CSVs), for Foxglove, Lichtblick and the mcap tools:
/// every topic the recorder hears as the raw CDR it travelled in (XCDR1, with its encapsulation
/// header), each with the project's IDL as its `omgidl` schema; the events; and a 3D scene
/// (foxglove.SceneUpdate as JSON: the vehicles, their planned and replanned paths, their camera
/// footprints on the ground, the obstacles), at most 10 times a second of simulation time; the
/// paths only when they change (a scene entity lasts until it is replaced).
/// Log times are simulation time [ns].

#include <cstdint>
#include <filesystem>
#include <map>
#include <vector>

#include <Eigen/Core>

#include "config/loader/mission.hpp"
#include "fleet/lockstep.h"
#include "fleet/lockstepPubSubTypes.h"
#include "fleet/status.h"
#include "fleet/statusPubSubTypes.h"
#include "fleet/trajectory.h"
#include "fleet/trajectoryPubSubTypes.h"
#include "planner/trajectory/trajectory.hpp"
#include "simulator/mcap/mcap_writer.hpp"

namespace fleet::sim {

class RunMcap {
 public:
  /// Throws std::runtime_error when the file cannot be made.
  RunMcap(const std::filesystem::path& file, const mission::Mission& mission);
  void Truth(const fleet::SimTruth& m);
  void Event(const fleet::Event& e);
  /// A plan (fleet/trajectory) or a vehicle's replan (fleet/replan), and its trajectory.
  void Plan(const fleet::Trajectory& m, bool replan, const planner::Trajectory& trajectory);
  void Close() { writer_.Close(); }

 private:
  void Scene(double t, const fleet::SimTruth& m);

  recording::McapWriter writer_;
  double footprint_width_ = 0.0;  // the road's camera footprint [m], 0: none
  double ground_ = 0.0;           // where footprints are drawn [m]
  std::uint16_t truth_ = 0, event_ = 0, trajectory_ = 0, replan_ = 0, scene_ = 0, event_json_ = 0;
  double last_t_ = 0.0;      // newest simulation time seen [s]
  double last_scene_ = -1e9;  // [s]
  std::map<std::uint16_t, std::vector<Eigen::Vector3d>> paths_;  // per vehicle, the path it flies now
  bool paths_changed_ = false;  // not yet in a scene update
  std::vector<unsigned char> buffer_;  // a sample's CDR, reused
  // The types' serializers, made once (not per sample).
  fleet::SimTruthPubSubType truth_type_;
  fleet::EventPubSubType event_type_;
  fleet::TrajectoryPubSubType trajectory_type_;
};

}  // namespace fleet::sim
