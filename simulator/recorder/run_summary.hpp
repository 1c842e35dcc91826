#pragma once
/// The mission's figures, computed from what the recorder saw (DESIGN.md, summary.json).
/// Plain C++: fed rows, asked for the JSON at the end.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "planner/mission/mission.hpp"

namespace fleet::sim {

struct TruthRow {
  std::uint64_t tick = 0;
  double t = 0.0;
  std::uint16_t id = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
  bool alive = true;
};

struct GuidanceRow {
  std::uint64_t tick = 0;
  double t = 0.0;
  std::uint16_t id = 0;
  double gamma = 0.0;
  double gamma_dot = 1.0;
  Eigen::Vector3d p_c_W = Eigen::Vector3d::Zero();
  bool following = false;  ///< the target is on the trajectory or past its end (not waiting)
};

class RunSummary {
 public:
  /// Time after mission start from which the path-following error counts as settled [s].
  static constexpr double kSettleTime = 4.0;

  explicit RunSummary(const mission::Mission& mission);

  void AddTruth(const TruthRow& row);
  void AddGuidance(const GuidanceRow& row);
  void SetPlanDuration(std::uint16_t id, double duration) { plan_durations_[id] = duration; }
  void AddLost(std::uint16_t id, double t) { lost_.emplace(id, t); }
  void SetRunEnd(double t, bool completed) { run_end_ = t; completed_ = completed; }

  /// The summary.json document.
  nlohmann::json ToJson() const;

  /// The configured network's PE-like connectivity (Eq. 23): window T, μ(T) and the article's
  /// guaranteed convergence rate ("Convergence properties"), for the start-up log and the summary.
  nlohmann::json NetworkReport() const;

 private:
  const mission::Mission& mission_;
  std::vector<TruthRow> truth_;
  std::vector<GuidanceRow> guidance_;
  std::map<std::uint16_t, double> plan_durations_;
  std::map<std::uint16_t, double> lost_;
  std::optional<double> run_end_;
  bool completed_ = false;
};

}  // namespace fleet::sim
