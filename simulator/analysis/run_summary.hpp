#pragma once
/// The mission's figures, computed from what the recorder saw (docs/file_formats.md, summary.json).
/// Plain C++: fed rows, asked for the JSON at the end.
///
/// Times in the JSON are mission time (t − mission start) unless a field says otherwise
/// ("run_end", "lost_at", "min_inter_vehicle_distance_at.t" and every "t" of the obstacle
/// clearance figures are simulation time).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "planner/trajectory/trajectory.hpp"
#include "config/loader/mission.hpp"

namespace fleet::sim {

/// One true simulator state. The simulator keeps sending rows for a lost vehicle (alive =
/// false, hovering on its failsafe), so a row exists for every vehicle it flies.
struct TruthRow {
  std::uint64_t tick = 0;
  double t = 0.0;                                   ///< simulation time [s]
  std::uint16_t id = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();    ///< [m], world
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();    ///< [m/s], world
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();    ///< [m/s²], world
  bool alive = true;
};

/// One obstacle's true state at a recorded tick (a row of obstacles.csv); only while it exists.
struct ObstacleRow {
  std::uint64_t tick = 0;
  double t = 0.0;                                   ///< simulation time [s]
  std::uint16_t id = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();    ///< centre [m], world
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();    ///< [m/s], world
  double radius = 0.0;                              ///< [m]
};

/// One vehicle's guidance state at a tick.
struct GuidanceRow {
  std::uint64_t tick = 0;
  double t = 0.0;                                   ///< simulation time [s]
  std::uint16_t id = 0;
  double gamma = 0.0;                               ///< virtual time [s]
  double gamma_dot = 1.0;                           ///< [-]
  double gamma_ddot = 0.0;                          ///< [1/s], applied over this tick (Eq. 24)
  Eigen::Vector3d p_c_W = Eigen::Vector3d::Zero();  ///< virtual target [m], world
  bool following = false;  ///< the target is on the trajectory or past its end (not waiting)
  std::vector<std::uint16_t> neighbours_used;  ///< ids whose γ_j entered this tick's law (Eq. 24)
};

/// The along-road station of a ground point [m]: arc length along the centreline to the
/// point's projection onto the nearest leg (the first leg extended backwards, the last
/// forwards, so a vehicle short of the road's start has a negative station).
double RoadStation(const mission::RoadSpec& road, const Eigen::Vector2d& p);

/// Streaming: rows are buffered by tick and each tick's figures are taken once a row kFlushLag
/// newer in simulation time has arrived, so memory holds the last kFlushLag seconds of rows and
/// a few figures per vehicle, pair and obstacle, whatever the length of the run (a 30-minute
/// soak stays flat). What a taken tick needs must be known by then: its rows (they come with
/// the tick), the plans in force and the losses. A row of a tick already taken is counted
/// (late_rows in the JSON) and dropped.
class RunSummary {
 public:
  /// How far behind the newest row a tick's figures are taken [s] (simulation time). Rows of a
  /// tick arrive together (SimTruth), losses within a control period of theirs, so this is a
  /// wide margin; it bounds what is buffered, not what is computed.
  static constexpr double kFlushLag = 5.0;
  /// Time after mission start from which the path-following error counts as settled [s].
  static constexpr double kSettleTime = 4.0;
  /// A vehicle has arrived once its true position is this close to its final point [m]
  /// (and, for a plan that ends moving, has crossed the plane through it normal to v_f).
  static constexpr double kArrivalRadius = 0.5;
  /// Below this final speed [m/s] the plan ends at rest: arrival needs the radius only.
  static constexpr double kRestSpeed = 0.1;
  /// Absolute tolerance of the certified point–curve distance used to find the nearest point
  /// of the trajectory to the true position [m] (planner/trajectory/min_distance.hpp). Far below
  /// the positions' own accuracy, far above its ~1e-12 × coordinate convergence floor.
  static constexpr double kProgressDistanceTolerance = 1e-6;
  /// The timing law ζ(t_d) is inverted to this accuracy in planning time [s].
  static constexpr double kProgressTimeTolerance = 1e-9;
  /// The progress error counts only at ticks where every plan's speed at that mission time is
  /// at least this [m/s] (and the plan has not ended): near rest a position says little about time.
  static constexpr double kProgressMinPlannedSpeed = 1.0;
  /// Bounds of the informative verdicts (reported, not counted in mission_ok): the acceptance
  /// bounds of this stack's own multi-process tests (docs/testing.md); the article gives none.
  static constexpr double kPathErrorBound = 0.3;                ///< max |e_p| after kSettleTime [m] (mp_fly_*)
  static constexpr double kFinalCoordinationErrorBound = 0.05;  ///< final Eq. 26 error [s] (mp_fig9, mp_fig10)
  static constexpr double kArrivalSpreadBound = 0.2;            ///< last − first vehicle arrival [s] (mp_fig10)

  /// Where a trajectory comes from: the planner's plan, whose detours are its points-of-interest
  /// detours (the excused windows of the footprint overlap), or a vehicle's replan (an avoidance
  /// detour, Eq. 31), which changes the figures' trajectory but not the excused windows.
  enum class PlanOrigin { kPlanner, kReplan };

  /// `flush_lag` [s] > 0 (infinity: every figure at ToJson).
  explicit RunSummary(const mission::Mission& mission, double flush_lag = kFlushLag);
  ~RunSummary();
  RunSummary(RunSummary&&) noexcept;
  RunSummary(const RunSummary&) = delete;
  RunSummary& operator=(const RunSummary&) = delete;

  void AddTruth(const TruthRow& row);
  void AddGuidance(const GuidanceRow& row);
  void AddObstacle(const ObstacleRow& row);
  /// The plan vehicle `id` flies from tick `from_tick` on: a kPlanner plan replaces every earlier
  /// one of the vehicle from the first tick not yet taken; a kReplan one (a detour that applies
  /// from `from_tick`) holds for the ticks from then, in place of the one before.
  /// Its final point p_f = trajectory.Evaluate(duration).p_W defines the vehicle's arrival;
  /// its curves define the vehicle's progress τ_i; its first segment is the transition (the road
  /// sweep starts at its end). An empty trajectory clears the plan. A kPlanner trajectory's
  /// detours replace the vehicle's excused windows; a kReplan one keeps them. The JSON's
  /// planned duration and final point are the newest plan's.
  void SetTrajectory(std::uint16_t id, planner::Trajectory trajectory, PlanOrigin origin = PlanOrigin::kPlanner,
                     std::uint64_t from_tick = 0);
  /// Vehicle `id` was declared lost at simulation time t [s] (the first call counts).
  void AddLost(std::uint16_t id, double t) { lost_.emplace(id, t); }
  /// The simulator's run_end at simulation time t [s].
  void SetRunEnd(double t, bool completed) { run_end_ = t; completed_ = completed; }

  /// The summary.json document:
  ///  • arrival: the first time the TRUE position is within kArrivalRadius of p_f and has
  ///    crossed the plane through p_f normal to v_f (|v_f| > kRestSpeed; else the radius
  ///    only), on the straight lines between consecutive truth rows; beside it the virtual
  ///    time's arrival (first following guidance row with γ ≥ duration);
  ///  • separation over every truth row, alive or not;
  ///  • coordination error (Eq. 26) sqrt(Σ_{i<j} (γ_i − γ_j)²) over every tick from mission
  ///    start with ≥ 2 reporting vehicles, a lost vehicle's γ up to its loss;
  ///  • progress error sqrt(Σ_{i<j} (τ_i − τ_j)²), τ_i ∈ [0, T_i] the planning time of the
  ///    point of vehicle i's trajectory nearest its true position, over the ticks from
  ///    mission start with ≥ 2 vehicles flying (alive, before their loss) at which every plan
  ///    is under way (kProgressMinPlannedSpeed);
  ///  • max speed and acceleration over figures_window = [mission start, run end];
  ///  • obstacle clearance: at every tick with truth rows and obstacle rows, the distance from
  ///    each vehicle's TRUE position to each obstacle's SURFACE, |p − p_o| − r (negative: inside
  ///    it), over every truth row alive or not (a lost vehicle still flies): the minimum per
  ///    vehicle ("vehicles"[].min_obstacle_distance), per obstacle and vehicle ("obstacles"[]),
  ///    and overall (min_obstacle_distance, _at: simulation time, vehicle, obstacle). Sampled
  ///    at the recorded ticks only (a closer approach between two rows is not seen). Verdict
  ///    obstacle_clearance_ok: min ≥ avoidance.d_safe; null without obstacle rows. It counts
  ///    in mission_ok only with avoidance.enabled: a control run (avoidance off) exists to show
  ///    the collision, and reports it without failing;
  ///  • measured μ (Eq. 23) of the graph the vehicles actually used: per tick from the tick
  ///    after every vehicle follows its plan (measured_from) to the first loss, A_ij = (used_ij + used_ji)/2 over the mission's vehicles (used_ij: j in i's
  ///    neighbours_used), over the windows of NetworkReport's T that lie inside the recorded
  ///    interval; null without guidance rows from mission start or if that interval < T;
  ///  • with a road (mission.road, ≥ 2 vehicles) the road search's footprint overlap, from the
  ///    TRUE horizontal positions: a nadir camera sees a disc of diameter w = footprint_width
  ///    under each vehicle, so lane-adjacent vehicles (file order k, k + 1) have
  ///    overlap(t) = w − |p_k − p_{k+1}|_xy. Where each vehicle is in its plan is its planning time
  ///    at the row: its virtual time γ from its guidance row of that tick (a speed adjustment,
  ///    Eq. 30, moves the sweep and the detours in simulation time; without a guidance row the
  ///    mission time t − start). A pair counts at a row where both are in the pair's sweep,
  ///    planning time [T₁, T] (T₁ the later of their transitions, the first segments; T the plan's
  ///    end), both fly (alive, before their loss) and neither is in an excused window
  ///    [d.start, d.start + d.duration], d a detour of its planner's plan (a point of interest).
  ///    Per pair: min (simulation time), mean, the fraction of counted rows with overlap > 0, the
  ///    excused planning time within the sweep (excused_s, the union of both vehicles' windows),
  ///    each window with the simulation times it was flown. Verdict footprint_overlap_ok: some row
  ///    counted and the minimum over every pair > 0; it counts in mission_ok; null without a road.
  ///    Beside it sweep_station_spread: per tick, max − min of the along-road stations
  ///    (RoadStation) of the vehicles counted as above and inside the fleet's sweep (the latest
  ///    transition end to the earliest plan end);
  ///  • informative verdicts, not in mission_ok: every vehicle's max speed and acceleration
  ///    within its own v_max and a_max (speed_within_v_max, acceleration_within_a_max; per
  ///    vehicle too, beside its limits), max path error after settle ≤ kPathErrorBound
  ///    (path_following_ok), final coordination error ≤ kFinalCoordinationErrorBound
  ///    (coordination_ok), arrival spread ≤ kArrivalSpreadBound (arrival_spread_ok; null without
  ///    an arrival); "bounds" holds the bounds, "mission_ok_counts" names the verdicts mission_ok is.
  ///  The ticks still buffered are taken on a copy of the figures: ToJson may be called at any
  ///  time, and again.
  nlohmann::json ToJson() const;

  /// The configured network's PE-like connectivity (Eq. 23): window T, μ(T) and the article's
  /// guaranteed convergence rate ("Convergence properties"), for the start-up log and the summary.
  const nlohmann::json& NetworkReport() const { return network_report_; }

  std::size_t buffered_ticks() const { return pending_.size(); }  ///< not yet taken
  std::uint64_t late_rows() const;  ///< rows dropped: their tick was already taken

 private:
  struct Plan;     // a trajectory and what the figures derive from it
  struct Figures;  // the figures over the ticks taken so far
  struct RoadWindows;
  /// The road's windows from each vehicle's plan `plan_of(id)` (a const Plan*, or nullptr).
  template <class PlanOf>
  RoadWindows RoadWindowsOf(const PlanOf& plan_of) const;
  struct TickRows {
    std::vector<TruthRow> truth;
    std::vector<GuidanceRow> guidance;
    std::vector<ObstacleRow> obstacles;
  };
  /// The plan of `id` in force at `tick`, or nullptr.
  const Plan* PlanAt(std::uint16_t id, std::uint64_t tick) const;
  const Plan* NewestPlan(std::uint16_t id) const;
  double LostAt(std::uint16_t id) const;
  /// Whether a row of `tick` still counts (its tick not taken); counts the late row otherwise.
  bool Accept(std::uint64_t tick, double t);
  /// Takes every buffered tick older than the newest row by more than the flush lag.
  void TakeDue();
  /// Takes one tick's rows into `figures` (sorts them by id, drops repeats).
  void Take(std::uint64_t tick, TickRows& rows, Figures& figures) const;
  void TakeRoad(std::uint64_t tick, const TickRows& rows, Figures& figures) const;
  /// {footprint_overlap, sweep_station_spread, verdict} of the road search (nulls without a road).
  nlohmann::json RoadJson(const Figures& figures) const;

  const mission::Mission& mission_;
  const double flush_lag_;
  const nlohmann::json network_report_;
  std::map<std::uint64_t, TickRows> pending_;
  std::optional<std::uint64_t> taken_through_;  // the newest tick taken
  double newest_t_;
  std::map<std::uint16_t, std::map<std::uint64_t, std::shared_ptr<const Plan>>> plans_;  // by first tick
  std::map<std::uint16_t, std::vector<planner::Detour>> planned_detours_;  // the planner's (points of interest)
  std::map<std::uint16_t, double> lost_;
  std::optional<double> run_end_;
  bool completed_ = false;
  std::unique_ptr<Figures> figures_;
};

}  // namespace fleet::sim
