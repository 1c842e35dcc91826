#pragma once
/// A finished run replayed into a ViewModel from its run directory (docs/file_formats.md):
/// states.csv, guidance.csv, obstacles.csv, events.csv, plan.json and plan_<k>.json. No DDS.
/// plan_<k>.json (the fleet's plans with a vehicle's detour, k the tick it applies from) is shown
/// from tick k on, for the vehicles whose path it changes; plan.json's paths before that. The tick's
/// time is k × the run's control period (its mission.yaml's simulation.dt_ctrl).

#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/loader/plan_file.hpp"
#include "simulator/viewer/view_model.hpp"

namespace fleet::view {

/// A run directory that cannot be replayed; the message names the file (and line) and why.
class ReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A CSV file's rows as fields, header checked: throws ReplayError naming `file` when it cannot be
/// read or lacks one of `columns`. Quoted fields ("a, b" and "" inside) are read as the recorder writes them.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  /// The index of column `name` (one of those checked).
  std::size_t Column(const std::string& name) const;
};
CsvTable ReadCsv(const std::filesystem::path& file, const std::vector<std::string>& columns);
/// One CSV line split into fields (RFC 4180 quoting).
std::vector<std::string> SplitCsvLine(const std::string& line);

struct RunRecord {
  std::string title;  ///< the run directory's name
  std::vector<StateSample> states;        ///< in file order (time order)
  std::vector<GuidanceSample> guidance;
  std::vector<ObstacleSample> obstacles;
  std::vector<EventSample> events;
  /// Each vehicle's path from plan.json (plan id 0), and from each plan_<k>.json (k).
  std::map<std::uint32_t, std::map<std::uint16_t, std::vector<Eigen::Vector3d>>> paths;
  double dt_ctrl = mission::SimulationSpec{}.dt_ctrl;  ///< [s] the run's control period (a tick)
  /// What could not be read but is not needed (the replay goes on), e.g. a mission.yaml that does not load.
  std::vector<std::string> notes;
  double t_begin = 0.0, t_end = 0.0;  ///< [s] of simulation time
};

/// Reads the run directory. Throws ReplayError: not a directory, no states.csv or guidance.csv
/// (not a run directory), a malformed row (file and line named), an unreadable plan file.
RunRecord LoadRun(const std::filesystem::path& dir);

/// Feeds `model` with the record's rows up to a simulation time, in order.
class Replay {
 public:
  Replay(const RunRecord& record, ViewModel& model);
  /// Every row with t <= `t` not fed yet; the model is finished at the record's end.
  void AdvanceTo(double t);
  bool done() const;
  double t_begin() const { return record_.t_begin; }
  double t_end() const { return record_.t_end; }

 private:
  const RunRecord& record_;
  ViewModel& model_;
  std::size_t state_ = 0, guidance_ = 0, obstacle_ = 0, event_ = 0;
  std::map<std::uint32_t, std::map<std::uint16_t, std::vector<Eigen::Vector3d>>>::const_iterator replan_;
  std::map<std::uint16_t, const std::vector<Eigen::Vector3d>*> shown_;  // each vehicle's path shown now
};

}  // namespace fleet::view
