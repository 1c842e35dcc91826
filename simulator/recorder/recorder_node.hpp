#pragma once
/// The recorder: writes the run directory (states.csv, guidance.csv, events.csv, obstacles.csv,
/// summary.json) from what it receives, row by row, flushed at least once a second.

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <map>
#include <set>
#include <memory>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "fleet/lockstep.h"
#include "fleet/lockstepPubSubTypes.h"
#include "fleet/status.h"
#include "fleet/statusPubSubTypes.h"
#include "fleet/trajectory.h"
#include "fleet/trajectoryPubSubTypes.h"
#include "idl/transport/participant.hpp"
#include "planner/trajectory/trajectory.hpp"
#include "config/loader/mission.hpp"
#include "config/loader/plan_file.hpp"
#include "simulator/analysis/record_filter.hpp"
#include "simulator/analysis/run_summary.hpp"
#include "simulator/recorder/run_mcap.hpp"

namespace fleet::sim {

class RecorderNode {
 public:
  /// Creates the run directory and its files. Throws std::runtime_error naming a file that cannot be written.
  RecorderNode(const mission::Mission& mission, const std::filesystem::path& run_dir, int domain_id);
  ~RecorderNode();

  /// Records until the simulator's run_end (plus a grace period for late rows) or `stop`;
  /// writes summary.json. Returns 0, or 1 when the summary cannot be written, or
  /// dds_edge::kExitRejoin when a DDS-Security handshake hung before the run started (main() makes
  /// the node again: Participant::StuckHandshakes).
  int Run(const std::atomic<bool>& stop);

 private:
  struct File {
    std::FILE* handle = nullptr;
    std::filesystem::path path;
  };
  File Open(const char* name, const char* header);
  void Drain();  // writes the queued rows
  void WriteGuidance(std::uint16_t id, const fleet::GuidanceRecord& guidance);
  /// One CSV row, formatted with fmt into row_ (the digits printf gives, about twice as fast:
  /// the per-tick rows were the recorder's largest cost).
  template <typename... Args>
  void WriteRow(std::FILE* file, fmt::format_string<Args...> format, Args&&... args) {
    row_.clear();
    fmt::format_to(std::back_inserter(row_), format, std::forward<Args>(args)...);
    std::fwrite(row_.data(), 1, row_.size(), file);
  }
  fmt::memory_buffer row_;
  void WriteEvent(double t, const std::string& source, const std::string& event, const std::string& detail);

  const mission::Mission& mission_;
  std::filesystem::path run_dir_;
  RunSummary summary_;
  RecordFilter filter_;  // the samples' vehicles and obstacles must be the mission's
  File states_, guidance_, events_, obstacles_;

  std::mutex mutex_;
  std::vector<fleet::SimTruth> truth_queue_;
  std::vector<fleet::Event> event_queue_;
  struct ReceivedPlan {
    std::uint16_t id = 0;
    std::uint32_t plan_id = 0;
    planner::Trajectory trajectory;
    mission::Limits limits;  ///< v_d_max, a_d_max of the message
    bool replan = false;     ///< a vehicle's own detour (fleet/replan), not the planner's plan
    fleet::Trajectory message;  ///< as it came (for run.mcap)
  };
  /// run.mcap (null when it could not be written: the CSVs go on).
  std::unique_ptr<RunMcap> mcap_;
  /// Calls `write` on run.mcap; on an error, says so once and stops writing it.
  template <class F>
  void ToMcap(F&& write) {
    if (!mcap_) return;
    try {
      write(*mcap_);
    } catch (const std::exception& e) {
      spdlog::error("run.mcap: {}; it is not written from here on", e.what());
      mcap_.reset();
    }
  }
  /// A replan: the fleet's flown plans with this vehicle's replaced, as plan_<n>.json.
  void WriteReplan(const ReceivedPlan& plan);
  static ReceivedPlan FromMessage(const fleet::Trajectory& m, bool replan);
  /// The readers' validators: the sample on its own (dds_edge::Validate), then against the
  /// mission (RecordFilter, mission::CheckReceivedPlan).
  std::optional<std::string> CheckTruth(const fleet::SimTruth& m) const;
  std::optional<std::string> CheckPlan(const fleet::Trajectory& m) const;
  std::vector<ReceivedPlan> plan_queue_;
  std::map<std::uint16_t, std::uint32_t> plan_ids_;  // newest plan given to the summary, per vehicle
  std::map<std::uint16_t, mission::VehiclePlan> flown_;  // the plan each vehicle flies now
  int replans_written_ = 0;
  std::map<std::uint32_t, std::set<std::uint16_t>> replanned_at_;  // apply tick → vehicles replanned
  std::optional<double> run_end_;
  // When the newest true state arrived (Drain's thread only): a silence longer than
  // simulation.clock_timeout after the run started means the simulator is gone.
  std::optional<std::chrono::steady_clock::time_point> last_truth_;
  bool run_completed_ = false;

  // "recorder_ready" (it holds every vehicle's plan) is repeated until the simulator's run_start:
  // the event topic is VOLATILE, so a copy written before the simulator's reader matched is lost.
  bool run_started_ = false;
  bool ready_logged_ = false;  // events.csv gets the first copy only

  dds_edge::Participant participant_;
  // The simulator starts the clock only after this recorder says it holds every plan: a run
  // of a fraction of a second could otherwise end before a late discovery brought them.
  dds_edge::Writer<fleet::Event, fleet::EventPubSubType> event_writer_;
  dds_edge::Reader<fleet::SimTruth, fleet::SimTruthPubSubType> truth_reader_;
  dds_edge::Reader<fleet::Event, fleet::EventPubSubType> event_reader_;
  dds_edge::Reader<fleet::Trajectory, fleet::TrajectoryPubSubType> trajectory_reader_;
  dds_edge::Reader<fleet::Trajectory, fleet::TrajectoryPubSubType> replan_reader_;
};

}  // namespace fleet::sim
