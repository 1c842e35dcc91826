#pragma once
/// What the browser view shows, and the JSON frames that carry it (no DDS, no sockets): the
/// vehicles' true positions, the path each flies (and the one it flew before a replan), the
/// obstacles, the events, and the γ and γ̇ plots per vehicle. Live, fleet_view fills it from DDS;
/// replaying, from the run directory (run_replay.hpp). Not thread-safe: the caller locks.
///
/// A frame is built when a client can take one (never queued): it holds the newest positions,
/// and what that client has not seen yet of the paths, the plot rows and the events (its
/// ClientCursor). A slow browser therefore gets fewer frames, each complete, and the server holds
/// nothing per client but the cursor.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/trajectory.hpp"

namespace fleet::view {

struct StateSample {
  double t = 0.0;  ///< simulation time [s]
  std::uint16_t id = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< true position [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  ///< [m/s]
  bool alive = true;
};

struct GuidanceSample {
  double t = 0.0;
  std::uint16_t id = 0;
  double gamma = 0.0;      ///< virtual time [s]
  double gamma_dot = 0.0;  ///< [-]
  std::uint32_t plan_id = 0;
  std::string mode;        ///< waiting | following | braking | holding | failsafe
};

struct ObstacleSample {
  double t = 0.0;
  std::uint16_t id = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  double radius = 0.0;  ///< [m]
};

struct EventSample {
  double t = 0.0;  ///< [s]; −1 before the clock runs
  std::string source, event, detail;
};

inline constexpr double kPathStep = 0.25;  // [s]
/// The points of a trajectory's path every `step` seconds of trajectory time, and its end (a
/// picture, sampled: the certified figures are elsewhere). Empty for an empty trajectory.
std::vector<Eigen::Vector3d> SamplePath(const planner::Trajectory& trajectory, double step = kPathStep);

/// How far a client has read the model.
struct ClientCursor {
  std::uint64_t paths_revision = 0;  ///< 0: none sent yet
  std::size_t plot_rows = 0;
  std::size_t events = 0;
  std::uint64_t frames = 0;
};

class ViewModel {
 public:
  /// `mode`: "live" or "replay"; `title` names the mission or run.
  ViewModel(std::string mode, std::string title);

  void AddState(const StateSample& s);
  /// Feeds the plots: one row per vehicle per kPlotPeriod of simulation time at most.
  void AddGuidance(const GuidanceSample& g);
  /// The obstacles present at time t (replaces those of an older time).
  void SetObstacles(double t, std::vector<ObstacleSample> obstacles);
  /// The path vehicle `id` flies from now. A replan (or a new plan id) keeps the path it replaces
  /// as the vehicle's previous path, so the page can show the detour; the same plan again changes nothing.
  void SetPath(std::uint16_t id, std::uint32_t plan_id, bool replan, std::vector<Eigen::Vector3d> points, double t);
  void AddEvent(EventSample e);
  /// The run is over (the simulator's run_end, or the replay's last row).
  void SetFinished(bool finished) { finished_ = finished; }
  void SetTitle(std::string title) { title_ = std::move(title); }
  /// Replay speed shown by the page (1 live).
  void SetSpeed(double speed) { speed_ = speed; }

  /// The next frame for a client at `cursor` (advanced): JSON text, at most kMaxRowsPerFrame plot rows.
  std::string Frame(ClientCursor& cursor) const;

  double t() const { return t_; }
  std::size_t plot_rows() const { return rows_.size(); }
  std::size_t paths() const { return paths_.size(); }
  bool finished() const { return finished_; }

  static constexpr double kPlotPeriod = 0.1;  // [s] of simulation time between a vehicle's plot rows
  static constexpr std::size_t kMaxRowsPerFrame = 4000;
  static constexpr std::size_t kMaxEvents = 500;  // kept for late clients (the newest)

 private:
  struct Vehicle {
    StateSample state;
    std::optional<GuidanceSample> guidance;
  };
  struct Path {
    std::uint32_t plan_id = 0;
    bool replan = false;
    double since = 0.0;  // simulation time it was set [s]
    std::vector<Eigen::Vector3d> points;
  };
  struct PlotRow {
    double t;
    std::uint16_t id;
    double gamma, gamma_dot;
  };

  std::string mode_, title_;
  double t_ = 0.0;
  double speed_ = 1.0;
  bool finished_ = false;
  std::map<std::uint16_t, Vehicle> vehicles_;
  std::map<std::uint16_t, ObstacleSample> obstacles_;
  std::map<std::uint16_t, Path> paths_, previous_paths_;
  std::uint64_t paths_revision_ = 0;
  std::vector<PlotRow> rows_;
  std::map<std::uint16_t, double> last_row_t_;
  std::vector<EventSample> events_;
  std::size_t events_dropped_ = 0;  // the oldest, beyond kMaxEvents
};

}  // namespace fleet::view
