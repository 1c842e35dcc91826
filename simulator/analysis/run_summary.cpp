#include "simulator/analysis/run_summary.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <iterator>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Eigenvalues>

#include "planner/trajectory/min_distance.hpp"
#include "vehicle/core/connectivity.hpp"

namespace fleet::sim {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

nlohmann::json NumberOrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
nlohmann::json NumberOrNull(const std::optional<double>& x) { return x ? NumberOrNull(*x) : nlohmann::json(nullptr); }

struct VehicleFigures {
  double max_speed = 0.0;
  double max_acceleration = 0.0;
  double max_path_error = 0.0;
  double max_path_error_settled = 0.0;
  double final_path_error = kInfinity;
  std::optional<double> gamma_arrival_time;  // mission time at which γ reached the plan's end
  std::optional<double> arrival_time;        // mission time at which the vehicle reached p_f
  double closest_to_final_point = kInfinity; // min |p − p_f| over the rows from mission start [m]
  // The arrival search's last row (simulation time, true position): the chords run between rows.
  std::optional<std::pair<double, Eigen::Vector3d>> previous_row;
};

/// The earliest λ ∈ [0, 1] at which p(λ) = p_a + λ (p_b − p_a) is within `radius` of p_f and,
/// when `normal` is non-zero, on or past the plane through p_f normal to it; nullopt if none.
std::optional<double> EarliestArrivalOnChord(const Eigen::Vector3d& p_a, const Eigen::Vector3d& p_b,
                                             const Eigen::Vector3d& p_f, const Eigen::Vector3d& normal,
                                             double radius) {
  const Eigen::Vector3d e = p_a - p_f;
  const Eigen::Vector3d d = p_b - p_a;
  double lo = 0.0, hi = 1.0;
  // Plane: (e + λ d)·n ≥ 0, linear in λ.
  if (normal.squaredNorm() > 0.0) {
    const double s0 = e.dot(normal), ds = d.dot(normal);
    if (ds > 0.0) {
      lo = std::max(lo, -s0 / ds);
    } else if (ds < 0.0) {
      hi = std::min(hi, -s0 / ds);
    } else if (s0 < 0.0) {
      return std::nullopt;
    }
  }
  // Ball: |e + λ d|² ≤ r², i.e. a λ² + 2 b λ + c ≤ 0.
  const double a = d.squaredNorm(), b = e.dot(d), c = e.squaredNorm() - radius * radius;
  if (a > 0.0) {
    const double discriminant = b * b - a * c;
    if (discriminant < 0.0) return std::nullopt;
    const double root = std::sqrt(discriminant);
    lo = std::max(lo, (-b - root) / a);
    hi = std::min(hi, (-b + root) / a);
  } else if (c > 0.0) {
    return std::nullopt;
  }
  if (lo > hi) return std::nullopt;
  return lo;
}

/// τ(p): the planning time [s] ∈ [0, T] of the point of a trajectory nearest p, exactly: the
/// certified minimum distance over each segment's spatial curve gives ζ, and the segment's
/// timing law ζ(t_d) (Eq. 5, monotone since θ_k ≥ 0) is inverted by bisection.
class ProgressMap {
 public:
  explicit ProgressMap(const planner::Trajectory& trajectory) {
    double start = 0.0;
    for (const planner::Segment& s : trajectory.segments()) {
      Piece piece;
      piece.spatial.resize(3, 6);
      for (int k = 0; k < 6; ++k) piece.spatial.col(k) = s.spatial[static_cast<std::size_t>(k)];
      piece.start = start;
      piece.duration = s.duration;
      // ζ(τ) = Σ_j c_j b³_j(τ), c = (T/3)(0, θ₀, θ₀+θ₁, θ₀+θ₁+θ₂)   (Eq. 5)
      const auto& th = s.timing;
      piece.zeta = {0.0, s.duration * th[0] / 3.0, s.duration * (th[0] + th[1]) / 3.0,
                    s.duration * (th[0] + th[1] + th[2]) / 3.0};
      pieces_.push_back(piece);
      start += s.duration;
    }
  }

  double operator()(const Eigen::Vector3d& p_W) const {
    double best = kInfinity, t_d = 0.0;
    for (const Piece& piece : pieces_) {
      const planner::PointDistance d =
          planner::MinDistanceToPoint(piece.spatial, p_W, RunSummary::kProgressDistanceTolerance);
      if (d.distance_upper < best) {
        best = d.distance_upper;
        t_d = piece.start + piece.duration * InverseTiming(piece, d.s);
      }
    }
    return t_d;
  }

 private:
  struct Piece {
    Eigen::Matrix3Xd spatial;  // P_0..P_5 [m]
    double start = 0.0;        // planning time of the segment's start [s]
    double duration = 0.0;     // T [s]
    std::array<double, 4> zeta{};
  };

  static double Zeta(const Piece& piece, double tau) {
    const double r = 1.0 - tau;
    const auto& c = piece.zeta;
    return c[1] * 3.0 * tau * r * r + c[2] * 3.0 * tau * tau * r + c[3] * tau * tau * tau;
  }

  // The smallest τ ∈ [0, 1] with ζ(τ) ≥ zeta, to kProgressTimeTolerance / T.
  static double InverseTiming(const Piece& piece, double zeta) {
    if (zeta <= 0.0) return 0.0;
    if (zeta >= piece.zeta[3]) return 1.0;
    double lo = 0.0, hi = 1.0;
    while ((hi - lo) * piece.duration > RunSummary::kProgressTimeTolerance) {
      const double mid = 0.5 * (lo + hi);
      (Zeta(piece, mid) < zeta ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }

  std::vector<Piece> pieces_;
};

/// sqrt(Σ_{i<j} (x_i − x_j)²) over the values given (Eq. 26 for N vehicles).
double DisagreementNorm(const std::vector<double>& x) {
  double sum = 0.0;
  for (std::size_t a = 0; a < x.size(); ++a) {
    for (std::size_t b = a + 1; b < x.size(); ++b) sum += (x[a] - x[b]) * (x[a] - x[b]);
  }
  return std::sqrt(sum);
}

/// The simulator's row period [s] (sim_node's RecordEvery): every control tick, or
/// record_period rounded to whole ticks.
double RowPeriod(const mission::SimulationSpec& simulation) {
  if (simulation.record_period <= 0.0) return simulation.dt_ctrl;
  return simulation.dt_ctrl * static_cast<double>(std::max<long long>(1, std::llround(simulation.record_period / simulation.dt_ctrl)));
}

/// A closed interval of planning time [s].
struct Window {
  double from = 0.0, to = 0.0;
  bool Contains(double t) const { return t >= from - kTimeSlack && t <= to + kTimeSlack; }
  // Times come from tick counts times dt_ctrl: a row at a window's end belongs to it.
  static constexpr double kTimeSlack = 1e-9;
};

/// The length of the union of `windows` inside `within` [s].
double CoveredLength(std::vector<Window> windows, const Window& within) {
  for (Window& w : windows) {
    w.from = std::max(w.from, within.from);
    w.to = std::min(w.to, within.to);
  }
  windows.erase(std::remove_if(windows.begin(), windows.end(), [](const Window& w) { return !(w.to > w.from); }),
                windows.end());
  std::sort(windows.begin(), windows.end(), [](const Window& a, const Window& b) { return a.from < b.from; });
  double length = 0.0, end = -kInfinity;
  for (const Window& w : windows) {
    if (w.to <= end) continue;
    length += w.to - std::max(w.from, end);
    end = w.to;
  }
  return length;
}

/// First and last simulation time of something seen at some rows.
struct Span {
  double from = kInfinity, to = -kInfinity;
  void Offer(double t) {
    from = std::min(from, t);
    to = std::max(to, t);
  }
  nlohmann::json ToJson() const {
    return std::isfinite(from) ? nlohmann::json{{"from", from}, {"to", to}} : nlohmann::json(nullptr);
  }
};

/// A closest approach to an obstacle's surface and where it happened.
struct Clearance {
  double value = kInfinity;  // min |p − p_o| − r [m]
  double t = 0.0;            // simulation time of it [s]
  std::uint16_t vehicle = 0, obstacle = 0;
  double centre_distance = kInfinity;  // |p − p_o| there [m]
  void Offer(double c, double d, double at, std::uint16_t v, std::uint16_t o) {
    if (!(c < value)) return;
    value = c;
    centre_distance = d;
    t = at;
    vehicle = v;
    obstacle = o;
  }
};

/// The road search's running figures (RunSummary::ToJson): footprint overlap of lane-adjacent
/// pairs and the along-road station spread, over the sweep, from the TRUE horizontal positions.
struct RoadFigures {
  struct Pair {
    Span swept;  // simulation time: both vehicles in the pair's sweep
    double min = kInfinity, min_t = 0.0, sum = 0.0;
    int ticks = 0, positive = 0;
  };
  std::vector<Pair> pairs;                       // (file order k, k + 1)
  std::vector<std::vector<Span>> excused_flown;  // per vehicle (file order), per planned detour
  double max_spread = -kInfinity, max_spread_t = 0.0;
  int spread_ticks = 0;
  Span spread_span;
};

/// The fleet's figures in the JSON (RunSummary::ToJson): one entry per vehicle; the spreads and
/// maxima over the vehicles not lost (the fleet that still flies its mission); the limit verdicts
/// over every vehicle.
struct FleetFigures {
  nlohmann::json vehicles = nlohmann::json::array();
  bool all_arrived = true;
  double max_path_error_settled = 0.0, max_speed = 0.0, max_acceleration = 0.0;
  double first_arrival = kInfinity, last_arrival = -kInfinity;
  double first_gamma_arrival = kInfinity, last_gamma_arrival = -kInfinity;
  bool speed_ok = true, acceleration_ok = true;
};

/// Rows in id order, a repeated (tick, id) dropped (the first copy kept).
template <class Row>
void SortById(std::vector<Row>* rows) {
  std::stable_sort(rows->begin(), rows->end(), [](const Row& a, const Row& b) { return a.id < b.id; });
  rows->erase(std::unique(rows->begin(), rows->end(), [](const Row& a, const Row& b) { return a.id == b.id; }),
              rows->end());
}

}  // namespace

/// Per vehicle (file order), in planning time: its sweep (the end of its transition, the first
/// segment, to the plan's end) and its excused windows (the planner's detours); the fleet's sweep
/// is their intersection.
struct RunSummary::RoadWindows {
  std::vector<std::optional<Window>> sweep;
  std::vector<std::vector<Window>> excused;
  Window fleet;
  bool fleet_has_sweep = false;
};

/// A plan and what the figures derive from it.
struct RunSummary::Plan {
  explicit Plan(planner::Trajectory t) : trajectory(std::move(t)), progress(trajectory) {
    const planner::TrajectoryPoint end = trajectory.Evaluate(trajectory.duration());
    final_point = end.p_W;
    if (end.v_W.norm() > kRestSpeed) arrival_normal = end.v_W.normalized();
    // A plan of one segment is a transition only: it has no sweep.
    if (trajectory.segments().size() >= 2) sweep = Window{trajectory.segments().front().duration, trajectory.duration()};
  }
  planner::Trajectory trajectory;
  ProgressMap progress;
  Eigen::Vector3d final_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d arrival_normal = Eigen::Vector3d::Zero();  // zero: a plan that ends at rest
  std::optional<Window> sweep;                               // planning time
};

/// The figures over the ticks taken so far: a few numbers per vehicle, pair and obstacle, and the
/// measured graph's last T seconds. Copyable: ToJson takes the buffered ticks on a copy.
struct RunSummary::Figures {
  std::map<std::uint16_t, std::size_t> index_of;  // the mission's vehicles, file order
  std::map<std::uint16_t, VehicleFigures> vehicles;
  double last_row_t = -kInfinity;
  // Separation.
  double min_distance = kInfinity, min_distance_t = 0.0;
  std::pair<int, int> min_pair{0, 0};
  // Progress.
  double max_progress_error = 0.0, final_progress_error = 0.0;
  int progress_ticks = 0;
  // Obstacle clearance.
  Clearance min_clearance;
  std::map<std::uint16_t, Clearance> clearance_of_vehicle;
  std::map<std::uint16_t, std::map<std::uint16_t, Clearance>> clearance_of_obstacle;  // obstacle → vehicle
  std::map<std::uint16_t, double> radius_of;
  int clearance_ticks = 0;
  // Coordination (Eq. 26) and its measured rate: the first largest error and the first time
  // after it that the error is down to 1/e of it (mission time).
  double max_coordination_error = 0.0, final_coordination_error = 0.0;
  int coordination_ticks = 0;
  std::optional<std::pair<double, double>> peak;  // (mission time, error)
  std::optional<double> below_peak;
  // The graph actually used (Eq. 23): waiting for every vehicle to follow its plan, then the
  // tick after it, then recording until the first loss.
  enum class Graph { kWaiting, kFirstTick, kRecording, kEnded };
  Graph graph = Graph::kWaiting;
  bool guidance_from_start = false;
  double graph_from = 0.0, graph_last_t = 0.0;
  Eigen::MatrixXd last_adjacency;
  std::size_t graph_pieces = 0;
  std::optional<vehicle::StreamingPeLevel> pe;
  std::optional<std::string> pe_error;
  RoadFigures road;
  std::uint64_t late_rows = 0;

  // Take's stages, one per figure group, over one tick's rows (truth and obstacles in id order).
  // Members of a nested class: they read the summary's plans and losses through `s`.
  void TakeSeparation(const std::vector<TruthRow>& truth);
  void TakeSpeeds(const RunSummary& s, const std::vector<TruthRow>& truth);
  void TakeProgress(const RunSummary& s, std::uint64_t tick, const std::vector<TruthRow>& truth);
  void TakeArrival(const RunSummary& s, std::uint64_t tick, const std::vector<TruthRow>& truth);
  void TakeClearance(const TickRows& rows);
  void TakePathFollowing(const RunSummary& s, std::uint64_t tick, const TickRows& rows);
  void TakeCoordination(const RunSummary& s, const std::vector<GuidanceRow>& guidance);
  void TakeGraph(const RunSummary& s, const std::vector<GuidanceRow>& guidance);

  // ToJson's stages, one per figure group, from the figures taken.
  nlohmann::json ObstaclesJson(const mission::Mission& mission) const;
  nlohmann::json NetworkJson(const RunSummary& s) const;
  nlohmann::json VehicleJson(const RunSummary& s, std::uint16_t id, const VehicleFigures& fv) const;
  FleetFigures Fleet(const RunSummary& s) const;
  void AddVerdicts(const RunSummary& s, const FleetFigures& fleet, const nlohmann::json& road_verdict,
                   nlohmann::json* summary) const;
};

double RoadStation(const mission::RoadSpec& road, const Eigen::Vector2d& p) {
  const auto& c = road.centreline;
  if (c.size() < 2) return 0.0;
  const std::size_t legs = c.size() - 1;
  double best = kInfinity, station = 0.0, along = 0.0;
  for (std::size_t k = 0; k < legs; ++k) {
    const Eigen::Vector2d d = c[k + 1] - c[k];
    const double length = d.norm();
    double u = (p - c[k]).dot(d) / length;
    if (k > 0) u = std::max(u, 0.0);            // the first leg extends backwards,
    if (k + 1 < legs) u = std::min(u, length);  // the last forwards
    const double distance = (c[k] + (u / length) * d - p).norm();
    if (distance < best) {
      best = distance;
      station = along + u;
    }
    along += length;
  }
  return station;
}

namespace {

nlohmann::json ComputeNetworkReport(const mission::Mission& mission) {
  std::vector<std::uint16_t> ids;
  for (const auto& v : mission.vehicles) ids.push_back(v.id);
  nlohmann::json report = {{"loss", mission.network.loss}, {"delay_ticks", mission.network.delay_ticks}};
  try {
    const auto schedule = vehicle::GraphScheduleFromNetwork(mission.network, ids);
    const auto window = vehicle::ChooseWindow(schedule, mission.coordination.a, mission.coordination.b);
    report["pe_window_T"] = window.T;
    report["pe_mu"] = window.mu;
    report["guaranteed_rate"] = window.rate;
  } catch (const std::exception& e) {
    report["error"] = e.what();
  }
  return report;
}

}  // namespace

RunSummary::RunSummary(const mission::Mission& mission, double flush_lag)
    : mission_(mission),
      flush_lag_(flush_lag),
      network_report_(ComputeNetworkReport(mission)),
      newest_t_(-kInfinity),
      figures_(std::make_unique<Figures>()) {
  if (!(flush_lag > 0.0)) throw std::invalid_argument("RunSummary: flush_lag must be > 0");
  for (const auto& v : mission_.vehicles) figures_->index_of.emplace(v.id, figures_->index_of.size());
  for (const auto& v : mission_.vehicles) figures_->vehicles[v.id];
  const std::size_t n = figures_->index_of.size();
  if (n >= 1 && network_report_.contains("pe_window_T")) {
    figures_->pe.emplace(static_cast<int>(n), network_report_["pe_window_T"].get<double>());
  }
  if (mission_.road && n >= 2) {
    figures_->road.pairs.resize(n - 1);
    figures_->road.excused_flown.resize(n);
  }
}

RunSummary::~RunSummary() = default;
RunSummary::RunSummary(RunSummary&&) noexcept = default;

std::uint64_t RunSummary::late_rows() const { return figures_->late_rows; }

bool RunSummary::Accept(std::uint64_t tick, double t) {
  if (taken_through_ && tick <= *taken_through_) {
    ++figures_->late_rows;
    return false;
  }
  newest_t_ = std::max(newest_t_, t);
  return true;
}

void RunSummary::AddTruth(const TruthRow& row) {
  if (!Accept(row.tick, row.t)) return;
  pending_[row.tick].truth.push_back(row);
  TakeDue();
}

void RunSummary::AddGuidance(const GuidanceRow& row) {
  if (!Accept(row.tick, row.t)) return;
  pending_[row.tick].guidance.push_back(row);
  TakeDue();
}

void RunSummary::AddObstacle(const ObstacleRow& row) {
  if (!Accept(row.tick, row.t)) return;
  pending_[row.tick].obstacles.push_back(row);
  TakeDue();
}

void RunSummary::TakeDue() {
  while (!pending_.empty()) {
    auto oldest = pending_.begin();
    const TickRows& rows = oldest->second;
    const double t = !rows.truth.empty()      ? rows.truth.front().t
                     : !rows.guidance.empty() ? rows.guidance.front().t
                                              : rows.obstacles.front().t;
    if (!(t < newest_t_ - flush_lag_)) return;
    Take(oldest->first, oldest->second, *figures_);
    taken_through_ = oldest->first;
    pending_.erase(oldest);
  }
}

void RunSummary::SetTrajectory(std::uint16_t id, planner::Trajectory trajectory, PlanOrigin origin,
                               std::uint64_t from_tick) {
  if (origin == PlanOrigin::kPlanner) planned_detours_[id] = trajectory.detours();
  if (origin == PlanOrigin::kReplan) {
    // A task's leg flown from now on (task_leg.hpp) is excused like a planned point of interest.
    std::vector<planner::Detour>& excused = planned_detours_[id];
    for (const planner::Detour& d : trajectory.detours()) {
      const bool known = std::any_of(excused.begin(), excused.end(), [&](const planner::Detour& e) {
        return e.start == d.start && e.duration == d.duration;
      });
      if (d.leg && !known) excused.push_back(d);
    }
  }
  if (trajectory.empty()) {
    plans_.erase(id);
    planned_detours_.erase(id);
    return;
  }
  auto plan = std::make_shared<const Plan>(std::move(trajectory));
  auto& plans = plans_[id];
  if (origin == PlanOrigin::kPlanner) {
    plans.clear();
    from_tick = 0;  // every tick not yet taken
  }
  plans[from_tick] = std::move(plan);
}

const RunSummary::Plan* RunSummary::PlanAt(std::uint16_t id, std::uint64_t tick) const {
  const auto it = plans_.find(id);
  if (it == plans_.end()) return nullptr;
  const auto in_force = it->second.upper_bound(tick);
  return in_force == it->second.begin() ? nullptr : std::prev(in_force)->second.get();
}

const RunSummary::Plan* RunSummary::NewestPlan(std::uint16_t id) const {
  const auto it = plans_.find(id);
  return it == plans_.end() || it->second.empty() ? nullptr : it->second.rbegin()->second.get();
}

double RunSummary::LostAt(std::uint16_t id) const {
  const auto it = lost_.find(id);
  return it == lost_.end() ? kInfinity : it->second;
}

void RunSummary::Take(std::uint64_t tick, TickRows& rows, Figures& f) const {
  // Truth and obstacles in id order, a repeated (tick, id) dropped (the first copy kept).
  SortById(&rows.truth);
  SortById(&rows.obstacles);
  f.TakeSeparation(rows.truth);
  f.TakeSpeeds(*this, rows.truth);
  f.TakeProgress(*this, tick, rows.truth);
  f.TakeArrival(*this, tick, rows.truth);
  f.TakeClearance(rows);
  f.TakePathFollowing(*this, tick, rows);
  f.TakeCoordination(*this, rows.guidance);
  f.TakeGraph(*this, rows.guidance);
  if (mission_.road && f.index_of.size() >= 2) TakeRoad(tick, rows, f);
}

// Inter-vehicle distances over every row, alive or not: the simulator flies a lost vehicle on.
void RunSummary::Figures::TakeSeparation(const std::vector<TruthRow>& truth) {
  for (std::size_t a = 0; a < truth.size(); ++a) {
    const TruthRow& r = truth[a];
    for (std::size_t b = a + 1; b < truth.size(); ++b) {
      const double d = (r.p_W - truth[b].p_W).norm();
      if (d < min_distance) {
        min_distance = d;
        min_distance_t = r.t;
        min_pair = {r.id, truth[b].id};
      }
    }
  }
}

// Max speed and acceleration over figures_window (mission start to run end), from the rows while
// alive; the newest row's time ends the window of a run without run_end.
void RunSummary::Figures::TakeSpeeds(const RunSummary& s, const std::vector<TruthRow>& truth) {
  const double start = s.mission_.simulation.start_time;
  for (const TruthRow& r : truth) {
    last_row_t = std::max(last_row_t, r.t);
    if (r.t < start) continue;
    if (r.alive && (!s.run_end_ || r.t <= *s.run_end_)) {
      VehicleFigures& v = vehicles[r.id];
      v.max_speed = std::max(v.max_speed, r.v_W.norm());
      v.max_acceleration = std::max(v.max_acceleration, r.a_W.norm());
    }
  }
}

// Progress error: the disagreement of the flying vehicles' planning times τ_i (ProgressMap) at
// ticks from mission start at which every plan is under way.
void RunSummary::Figures::TakeProgress(const RunSummary& s, std::uint64_t tick, const std::vector<TruthRow>& truth) {
  const double start = s.mission_.simulation.start_time;
  std::vector<double> progress;
  for (const TruthRow& r : truth) {
    if (r.t < start) continue;
    const Plan* plan = s.PlanAt(r.id, tick);
    if (plan == nullptr) continue;
    // A vehicle takes part in the coordination while alive, before its loss.
    if (r.alive && r.t < s.LostAt(r.id)) progress.push_back(plan->progress(r.p_W));
  }
  // Position → planning time is ill-conditioned where the plan barely moves (at rest, 1 cm is
  // 0.3 s of a start from rest): only ticks at which every plan is under way count.
  bool under_way = !truth.empty() && truth.front().t >= start;
  for (const auto& [id, plans] : s.plans_) {
    if (!under_way) break;
    const Plan* plan = s.PlanAt(id, tick);
    if (plan == nullptr) continue;
    const double t_d = truth.front().t - start;
    under_way = t_d <= plan->trajectory.duration() &&
                plan->trajectory.Evaluate(t_d).v_W.norm() >= kProgressMinPlannedSpeed;
  }
  if (progress.size() >= 2 && under_way) {
    final_progress_error = DisagreementNorm(progress);
    max_progress_error = std::max(max_progress_error, final_progress_error);
    ++progress_ticks;
  }
}

// Arrival on the chords between the rows from mission start, before the loss: a lost vehicle
// arrives only if it reached its final point before it was lost.
void RunSummary::Figures::TakeArrival(const RunSummary& s, std::uint64_t tick, const std::vector<TruthRow>& truth) {
  const double start = s.mission_.simulation.start_time;
  for (const TruthRow& r : truth) {
    if (r.t < start) continue;
    const Plan* plan = s.PlanAt(r.id, tick);
    if (plan == nullptr) continue;
    if (!(r.t < s.LostAt(r.id))) continue;
    VehicleFigures& v = vehicles[r.id];
    v.closest_to_final_point = std::min(v.closest_to_final_point, (r.p_W - plan->final_point).norm());
    if (!v.arrival_time) {
      const auto [t0, p0] = v.previous_row ? *v.previous_row : std::make_pair(r.t, r.p_W);  // the first: length 0
      if (const auto lambda = EarliestArrivalOnChord(p0, r.p_W, plan->final_point, plan->arrival_normal, kArrivalRadius)) {
        v.arrival_time = t0 + *lambda * (r.t - t0) - start;
      }
    }
    v.previous_row = std::make_pair(r.t, r.p_W);
  }
}

// Obstacle clearance: each truth row against every obstacle row of the tick, to the surface.
void RunSummary::Figures::TakeClearance(const TickRows& rows) {
  bool clearance_tick = false;
  for (const TruthRow& row : rows.truth) {
    for (const ObstacleRow& ob : rows.obstacles) {
      const double d = (row.p_W - ob.p_W).norm();
      const double c = d - ob.radius;
      min_clearance.Offer(c, d, row.t, row.id, ob.id);
      clearance_of_vehicle[row.id].Offer(c, d, row.t, row.id, ob.id);
      clearance_of_obstacle[ob.id][row.id].Offer(c, d, row.t, row.id, ob.id);
      radius_of.emplace(ob.id, ob.radius);
      clearance_tick = true;
    }
  }
  if (clearance_tick) ++clearance_ticks;
}

// Guidance joined with the truth of the tick: path-following error, γ arrival.
void RunSummary::Figures::TakePathFollowing(const RunSummary& s, std::uint64_t tick, const TickRows& rows) {
  const double start = s.mission_.simulation.start_time;
  const std::vector<TruthRow>& truth = rows.truth;
  const auto truth_of = [&](std::uint16_t id) -> const TruthRow* {
    const auto it = std::lower_bound(truth.begin(), truth.end(), id,
                                     [](const TruthRow& r, std::uint16_t value) { return r.id < value; });
    return it != truth.end() && it->id == id ? &*it : nullptr;
  };
  for (const GuidanceRow& g : rows.guidance) {
    VehicleFigures& v = vehicles[g.id];
    if (g.following) {
      if (const TruthRow* r = truth_of(g.id); r != nullptr && r->alive) {
        const double e = (g.p_c_W - r->p_W).norm();
        v.max_path_error = std::max(v.max_path_error, e);
        if (g.t - start >= kSettleTime) v.max_path_error_settled = std::max(v.max_path_error_settled, e);
        v.final_path_error = e;
      }
    }
    if (const Plan* plan = s.PlanAt(g.id, tick); plan != nullptr && !v.gamma_arrival_time && g.following &&
                                                 g.gamma >= plan->trajectory.duration() - 1e-9) {
      v.gamma_arrival_time = g.t - start;
    }
  }
}

// Eq. (26) for N vehicles: sqrt(Σ_{i<j} (γ_i − γ_j)²), at every tick with ≥ 2 reporters, a lost
// vehicle's γ up to its loss; its peak and the first time after it at 1/e of it (measured rate).
void RunSummary::Figures::TakeCoordination(const RunSummary& s, const std::vector<GuidanceRow>& guidance) {
  const double start = s.mission_.simulation.start_time;
  std::map<std::uint16_t, double> gamma_of;
  double t_tick = 0.0;
  for (const GuidanceRow& g : guidance) {
    if (g.t < start || !(g.t < s.LostAt(g.id))) continue;
    gamma_of[g.id] = g.gamma;
    t_tick = g.t;
  }
  if (gamma_of.size() >= 2) {
    std::vector<double> gammas;
    for (const auto& [id, gamma] : gamma_of) gammas.push_back(gamma);
    const double e = DisagreementNorm(gammas);
    max_coordination_error = std::max(max_coordination_error, e);
    final_coordination_error = e;
    ++coordination_ticks;
    const double m = t_tick - start;
    if (!peak || e > peak->second) {
      peak = std::make_pair(m, e);
      below_peak.reset();
    } else if (!below_peak && e <= peak->second / std::exp(1.0)) {
      below_peak = m;
    }
  }
}

// The graph the vehicles actually used (Eq. 23 on it): A_ij = (used_ij + used_ji)/2 over the
// mission's vehicles (a lost or silent vehicle: no links of its own), each tick's graph
// holding until the next recorded tick. It starts one tick after every vehicle follows its
// plan (a vehicle that has not set off sends nothing yet, and what a vehicle sends at a tick is
// usable from the next) and ends at the first loss (a lost vehicle is a node without links
// from then on, which would read as a network that never connects again).
void RunSummary::Figures::TakeGraph(const RunSummary& s, const std::vector<GuidanceRow>& guidance) {
  const double start = s.mission_.simulation.start_time;
  std::vector<const GuidanceRow*> from_start;
  for (const GuidanceRow& g : guidance) {
    if (g.t >= start) from_start.push_back(&g);
  }
  if (from_start.empty()) return;
  guidance_from_start = true;
  const int n = static_cast<int>(index_of.size());
  const double t = from_start.front()->t;
  double first_loss = kInfinity;
  for (const auto& [id, at] : s.lost_) first_loss = std::min(first_loss, at);
  switch (graph) {
    case Graph::kWaiting:
      if (std::count_if(from_start.begin(), from_start.end(), [](const GuidanceRow* g) { return g->following; }) >= n) {
        graph = Graph::kFirstTick;
      }
      break;
    case Graph::kFirstTick:
      graph_from = t;
      graph = Graph::kRecording;
      [[fallthrough]];
    case Graph::kRecording: {
      if (!(t < first_loss)) {
        graph = Graph::kEnded;
        break;
      }
      Eigen::MatrixXd used = Eigen::MatrixXd::Zero(n, n);
      for (const GuidanceRow* g : from_start) {
        const auto i = index_of.find(g->id);
        if (i == index_of.end()) continue;
        for (const std::uint16_t neighbour : g->neighbours_used) {
          const auto j = index_of.find(neighbour);
          if (j != index_of.end() && j->second != i->second) {
            used(static_cast<Eigen::Index>(i->second), static_cast<Eigen::Index>(j->second)) = 1.0;
          }
        }
      }
      const Eigen::MatrixXd adjacency = 0.5 * (used + used.transpose());
      graph_last_t = t;
      if (graph_pieces == 0 || last_adjacency != adjacency) {
        const double piece_start = graph_pieces == 0 ? 0.0 : t - graph_from;
        if (pe && !pe_error) {
          try {
            pe->Add(piece_start, adjacency);
          } catch (const std::exception& e) {
            pe_error = e.what();  // the summary is written all the same
          }
        }
        ++graph_pieces;
        last_adjacency = adjacency;
      }
      break;
    }
    case Graph::kEnded:
      break;
  }
}

template <class PlanOf>
RunSummary::RoadWindows RunSummary::RoadWindowsOf(const PlanOf& plan_of) const {
  const std::size_t n = mission_.vehicles.size();
  RoadWindows w;
  w.sweep.resize(n);
  w.excused.resize(n);
  w.fleet = Window{-kInfinity, kInfinity};
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint16_t id = mission_.vehicles[k].id;
    if (const Plan* plan = plan_of(id); plan != nullptr && plan->sweep) {
      w.sweep[k] = plan->sweep;
      w.fleet.from = std::max(w.fleet.from, plan->sweep->from);
      w.fleet.to = std::min(w.fleet.to, plan->sweep->to);
      w.fleet_has_sweep = true;
    }
    if (const auto it = planned_detours_.find(id); it != planned_detours_.end()) {
      for (const planner::Detour& d : it->second) w.excused[k].push_back({d.start, d.start + d.duration});
    }
  }
  return w;
}

void RunSummary::TakeRoad(std::uint64_t tick, const TickRows& rows, Figures& f) const {
  const mission::RoadSpec& road = *mission_.road;
  const double start = mission_.simulation.start_time;
  const std::size_t n = mission_.vehicles.size();
  RoadFigures& out = f.road;
  const RoadWindows windows = RoadWindowsOf([&](std::uint16_t id) { return PlanAt(id, tick); });
  const auto& [sweep, excused, fleet, fleet_has_sweep] = windows;
  for (std::size_t k = 0; k < n; ++k) {
    if (out.excused_flown[k].size() < excused[k].size()) out.excused_flown[k].resize(excused[k].size());
  }
  // A vehicle's place in its plan at a row: its own virtual time γ (a speed adjustment, Eq. 30,
  // moves the sweep and every detour in simulation time), else the mission time.
  const auto plan_time = [&](const TruthRow& r) {
    for (const GuidanceRow& g : rows.guidance) {
      if (g.id == r.id) return g.gamma;
    }
    return r.t - start;
  };
  struct AtTick {
    const TruthRow* row = nullptr;
    double plan_time = 0.0;
    bool counts = false;  // flying (alive, before its loss) and not excused
  };
  std::vector<AtTick> at_tick(n);
  for (const TruthRow& r : rows.truth) {
    const auto it = f.index_of.find(r.id);
    if (it == f.index_of.end()) continue;
    const std::size_t k = it->second;
    AtTick& a = at_tick[k];
    a.row = &r;
    a.plan_time = plan_time(r);
    const bool flying = r.alive && r.t < LostAt(r.id);
    bool in_detour = false;
    for (std::size_t d = 0; d < excused[k].size(); ++d) {
      if (!excused[k][d].Contains(a.plan_time)) continue;
      in_detour = true;
      if (flying) out.excused_flown[k][d].Offer(r.t);
    }
    a.counts = flying && !in_detour;
  }
  if (rows.truth.empty()) return;
  const double t = rows.truth.front().t;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    RoadFigures::Pair& pair = out.pairs[k];
    const AtTick& a = at_tick[k];
    const AtTick& b = at_tick[k + 1];
    if (!sweep[k] || !sweep[k + 1] || a.row == nullptr || b.row == nullptr) continue;
    const Window both{std::max(sweep[k]->from, sweep[k + 1]->from), std::min(sweep[k]->to, sweep[k + 1]->to)};
    if (!(both.to > both.from) || !both.Contains(a.plan_time) || !both.Contains(b.plan_time)) continue;
    pair.swept.Offer(t);
    if (!a.counts || !b.counts) continue;
    const double overlap = road.footprint_width - (a.row->p_W.head<2>() - b.row->p_W.head<2>()).norm();
    if (overlap < pair.min) {
      pair.min = overlap;
      pair.min_t = t;
    }
    pair.sum += overlap;
    ++pair.ticks;
    if (overlap > 0.0) ++pair.positive;
  }
  if (fleet_has_sweep && fleet.to > fleet.from) {
    double lo = kInfinity, hi = -kInfinity;
    int counted = 0;
    for (const AtTick& a : at_tick) {
      if (a.row == nullptr || !a.counts || !fleet.Contains(a.plan_time)) continue;
      const double station = RoadStation(road, a.row->p_W.head<2>());
      lo = std::min(lo, station);
      hi = std::max(hi, station);
      ++counted;
    }
    if (counted >= 2) {
      ++out.spread_ticks;
      out.spread_span.Offer(t);
      if (hi - lo > out.max_spread) {
        out.max_spread = hi - lo;
        out.max_spread_t = t;
      }
    }
  }
}

nlohmann::json RunSummary::RoadJson(const Figures& f) const {
  nlohmann::json out = {{"footprint_overlap", nullptr}, {"sweep_station_spread", nullptr}, {"verdict", nullptr}};
  if (!mission_.road || mission_.vehicles.size() < 2) return out;
  const mission::RoadSpec& road = *mission_.road;
  const RoadFigures& figures = f.road;
  const std::size_t n = mission_.vehicles.size();
  // The sweeps and excused windows of the newest plans (a detour leaves the segments as they are).
  const RoadWindows windows = RoadWindowsOf([&](std::uint16_t id) { return NewestPlan(id); });
  const auto& [sweep, excused, fleet, fleet_has_sweep] = windows;
  nlohmann::json pair_list = nlohmann::json::array();
  double overall = kInfinity, overall_t = 0.0;
  std::pair<std::uint16_t, std::uint16_t> overall_pair{0, 0};
  int ticks = 0;
  Span swept;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const RoadFigures::Pair& pair = figures.pairs[k];
    std::optional<Window> pair_sweep;
    if (sweep[k] && sweep[k + 1]) {
      const Window both{std::max(sweep[k]->from, sweep[k + 1]->from), std::min(sweep[k]->to, sweep[k + 1]->to)};
      if (both.to > both.from) pair_sweep = both;
    }
    const std::uint16_t a = mission_.vehicles[k].id, b = mission_.vehicles[k + 1].id;
    nlohmann::json windows = nlohmann::json::array();
    std::vector<Window> both;
    for (const std::size_t v : {k, k + 1}) {
      for (std::size_t d = 0; d < excused[v].size(); ++d) {
        const Window& w = excused[v][d];
        const Span flown = d < figures.excused_flown[v].size() ? figures.excused_flown[v][d] : Span{};
        windows.push_back({{"vehicle", mission_.vehicles[v].id}, {"from", w.from}, {"to", w.to}, {"flown", flown.ToJson()}});
        both.push_back(w);
      }
    }
    const bool measured = pair.ticks > 0;
    pair_list.push_back(
        {{"pair", {a, b}},
         {"sweep", pair_sweep ? nlohmann::json{{"from", pair_sweep->from}, {"to", pair_sweep->to}} : nlohmann::json(nullptr)},
         {"swept", pair.swept.ToJson()},
         {"min", NumberOrNull(pair.min)},
         {"t", measured ? nlohmann::json(pair.min_t) : nlohmann::json(nullptr)},
         {"mean", measured ? nlohmann::json(pair.sum / pair.ticks) : nlohmann::json(nullptr)},
         {"fraction_positive", measured ? nlohmann::json(static_cast<double>(pair.positive) / pair.ticks)
                                        : nlohmann::json(nullptr)},
         {"ticks_used", pair.ticks},
         {"excused_s", pair_sweep ? CoveredLength(both, *pair_sweep) : 0.0},
         {"excused_windows", windows}});
    ticks += pair.ticks;
    if (std::isfinite(pair.swept.from)) {
      swept.Offer(pair.swept.from);
      swept.Offer(pair.swept.to);
    }
    if (pair.min < overall) {
      overall = pair.min;
      overall_t = pair.min_t;
      overall_pair = {a, b};
    }
  }
  const bool measured = ticks > 0;
  out["footprint_overlap"] = {
      {"footprint_width", road.footprint_width},
      {"lateral_spacing", road.lateral_spacing},
      {"sweep_plan_time", fleet_has_sweep && fleet.to > fleet.from ? nlohmann::json{{"from", fleet.from}, {"to", fleet.to}}
                                                                  : nlohmann::json(nullptr)},
      {"sweep_window", swept.ToJson()},
      {"min", NumberOrNull(overall)},
      {"min_at", measured ? nlohmann::json{{"t", overall_t}, {"pair", {overall_pair.first, overall_pair.second}}}
                          : nlohmann::json(nullptr)},
      {"ticks_used", ticks},
      {"pairs", pair_list}};
  out["sweep_station_spread"] = {{"max", NumberOrNull(figures.max_spread)},
                                 {"t", figures.spread_ticks > 0 ? nlohmann::json(figures.max_spread_t) : nlohmann::json(nullptr)},
                                 {"window", figures.spread_span.ToJson()},
                                 {"ticks_used", figures.spread_ticks}};
  // No counted tick: the sweep was not flown (or not recorded), so its coverage is not shown.
  out["verdict"] = measured && overall > 0.0;
  return out;
}

nlohmann::json RunSummary::ToJson() const {
  // The ticks still buffered are taken on a copy of the figures: ToJson may be called at any
  // time, and again.
  Figures f = *figures_;
  for (const auto& [tick, buffered] : pending_) {
    TickRows rows = buffered;
    Take(tick, rows, f);
  }
  const double start = mission_.simulation.start_time;
  // The window of the speed and acceleration figures: mission start to run end (or last row).
  const double window_to = run_end_ ? *run_end_ : std::isfinite(f.last_row_t) ? f.last_row_t : kInfinity;

  const Clearance& min_clearance = f.min_clearance;
  const bool clearance_measured = std::isfinite(min_clearance.value);
  const FleetFigures fleet = f.Fleet(*this);
  const nlohmann::json road = RoadJson(f);
  nlohmann::json lost = nlohmann::json::array();
  for (const auto& [id, t] : lost_) lost.push_back({{"id", id}, {"t", t}});
  const auto spread = [](double first, double last) {
    return std::isfinite(first) ? nlohmann::json(last - first) : nlohmann::json(nullptr);
  };

  nlohmann::json summary = {
      {"mission", mission_.name},
      {"completed", completed_},
      {"run_end", NumberOrNull(run_end_)},
      {"mission_start", start},
      {"settle_time", kSettleTime},
      {"figures_window", {{"from", start}, {"to", NumberOrNull(window_to)}}},
      {"min_inter_vehicle_distance", NumberOrNull(f.min_distance)},
      {"min_inter_vehicle_distance_at", {{"t", f.min_distance_t}, {"pair", {f.min_pair.first, f.min_pair.second}}}},
      {"required_separation", mission_.E},
      {"max_coordination_error", f.max_coordination_error},
      {"final_coordination_error", f.final_coordination_error},
      {"coordination_ticks_used", f.coordination_ticks},
      {"max_progress_error", f.max_progress_error},
      {"final_progress_error", f.final_progress_error},
      {"progress_ticks_used", f.progress_ticks},
      {"arrival_radius", kArrivalRadius},
      {"arrival_spread", spread(fleet.first_arrival, fleet.last_arrival)},
      {"gamma_arrival_spread", spread(fleet.first_gamma_arrival, fleet.last_gamma_arrival)},
      {"max_path_error_after_settle", fleet.max_path_error_settled},
      {"max_speed", fleet.max_speed},
      {"max_acceleration", fleet.max_acceleration},
      {"min_obstacle_distance", NumberOrNull(min_clearance.value)},
      {"min_obstacle_distance_at",
       clearance_measured ? nlohmann::json{{"t", min_clearance.t},
                                           {"vehicle", min_clearance.vehicle},
                                           {"obstacle", min_clearance.obstacle},
                                           {"centre_distance", min_clearance.centre_distance}}
                          : nlohmann::json(nullptr)},
      {"obstacle_distance_measure", "surface"},
      {"d_safe", mission_.avoidance.d_safe},
      {"avoidance_enabled", mission_.avoidance.enabled},
      {"obstacle_ticks_used", f.clearance_ticks},
      {"obstacles", f.ObstaclesJson(mission_)},
      {"footprint_overlap", road["footprint_overlap"]},
      {"sweep_station_spread", road["sweep_station_spread"]},
      {"vehicles_lost", lost},
      {"vehicles", fleet.vehicles},
      {"late_rows", f.late_rows},
  };
  summary["network"] = f.NetworkJson(*this);
  f.AddVerdicts(*this, fleet, road["verdict"], &summary);
  return summary;
}

// "obstacles": per obstacle (the mission's, then any other seen) its radius, closest vehicle and
// the minimum clearance of each vehicle.
nlohmann::json RunSummary::Figures::ObstaclesJson(const mission::Mission& mission) const {
  nlohmann::json obstacles = nlohmann::json::array();
  std::vector<std::uint16_t> obstacle_ids;
  for (const auto& o : mission.obstacles) obstacle_ids.push_back(o.id);
  for (const auto& [id, by_vehicle] : clearance_of_obstacle) {
    if (std::find(obstacle_ids.begin(), obstacle_ids.end(), id) == obstacle_ids.end()) obstacle_ids.push_back(id);
  }
  for (const std::uint16_t id : obstacle_ids) {
    nlohmann::json entry = {{"id", id}, {"min_clearance", nullptr}, {"vehicle", nullptr}, {"t", nullptr}};
    const auto spec = std::find_if(mission.obstacles.begin(), mission.obstacles.end(),
                                   [&](const mission::ObstacleSpec& o) { return o.id == id; });
    entry["radius"] = spec != mission.obstacles.end() ? spec->radius : radius_of.at(id);
    nlohmann::json by_vehicle = nlohmann::json::array();
    if (const auto it = clearance_of_obstacle.find(id); it != clearance_of_obstacle.end()) {
      Clearance least;
      for (const auto& [vehicle, c] : it->second) {
        by_vehicle.push_back({{"vehicle", vehicle}, {"min_clearance", c.value}, {"t", c.t}});
        least.Offer(c.value, c.centre_distance, c.t, c.vehicle, c.obstacle);
      }
      entry["min_clearance"] = least.value;
      entry["vehicle"] = least.vehicle;
      entry["t"] = least.t;
    }
    entry["by_vehicle"] = by_vehicle;
    obstacles.push_back(entry);
  }
  return obstacles;
}

// "network": the configured connectivity (NetworkReport) beside what was measured: the
// convergence rate from the coordination error's peak, and μ of the graph actually used.
nlohmann::json RunSummary::Figures::NetworkJson(const RunSummary& s) const {
  const double start = s.mission_.simulation.start_time;
  // Measured convergence rate: 1 / (time from the peak of the error to 1/e of it).
  std::optional<double> measured_rate;
  if (peak && peak->second > 1e-6 && below_peak && *below_peak > peak->first) {
    measured_rate = 1.0 / (*below_peak - peak->first);
  }
  nlohmann::json network = s.network_report_;
  std::optional<double> measured_mu, measured_interval;
  if (guidance_from_start) {
    const bool recorded = graph == Graph::kRecording || graph == Graph::kEnded;
    const double from = recorded ? graph_from : start;
    if (graph_pieces > 0) measured_interval = graph_last_t - from + RowPeriod(s.mission_.simulation);
    network["measured_from"] = from;
    if (pe_error) network["measured_mu_error"] = *pe_error;
    if (measured_interval && pe && !pe_error) {
      const double T = network["pe_window_T"].get<double>();
      if (*measured_interval >= T - 1e-9) {
        try {
          measured_mu = pe->Finish(std::max(T, *measured_interval));
        } catch (const std::exception& e) {
          network["measured_mu_error"] = e.what();  // the summary is written all the same
        }
      }
    }
  }
  network["measured_rate"] = NumberOrNull(measured_rate);
  network["measured_mu"] = NumberOrNull(measured_mu);
  network["measured_interval"] = NumberOrNull(measured_interval);
  network["measured_graph_pieces"] = graph_pieces;
  return network;
}

// One entry of "vehicles": its arrival, path error, speed and acceleration beside its plan and
// limits, its loss and its closest obstacle.
nlohmann::json RunSummary::Figures::VehicleJson(const RunSummary& s, std::uint16_t id, const VehicleFigures& fv) const {
  const bool lost = s.lost_.count(id) > 0;
  const mission::VehicleSpec* spec = s.mission_.FindVehicle(id);
  const Plan* plan = s.NewestPlan(id);
  const double planned = plan != nullptr ? plan->trajectory.duration() : kInfinity;
  nlohmann::json v = {
      {"id", id},
      {"lost", lost},
      {"planned_duration", NumberOrNull(planned)},
      {"arrival_time", NumberOrNull(fv.arrival_time)},
      {"arrival_delay", fv.arrival_time ? NumberOrNull(*fv.arrival_time - planned) : nlohmann::json(nullptr)},
      {"closest_to_final_point", NumberOrNull(fv.closest_to_final_point)},
      {"gamma_arrival_time", NumberOrNull(fv.gamma_arrival_time)},
      {"gamma_arrival_delay",
       fv.gamma_arrival_time ? NumberOrNull(*fv.gamma_arrival_time - planned) : nlohmann::json(nullptr)},
      {"max_path_error", fv.max_path_error},
      {"max_path_error_after_settle", fv.max_path_error_settled},
      {"final_path_error", NumberOrNull(fv.final_path_error)},
      {"max_speed", fv.max_speed},
      {"max_acceleration", fv.max_acceleration}};
  if (plan != nullptr) {
    const Eigen::Vector3d& p_f = plan->final_point;
    v["final_point"] = {p_f.x(), p_f.y(), p_f.z()};
  } else {
    v["final_point"] = nullptr;
  }
  if (spec != nullptr) {
    const planner::Limits& l = spec->limits;
    v["limits"] = {{"v_d_max", l.v_d_max}, {"a_d_max", l.a_d_max}, {"v_max", l.v_max}, {"a_max", l.a_max}};
    v["speed_within_v_max"] = fv.max_speed <= l.v_max;
    v["acceleration_within_a_max"] = fv.max_acceleration <= l.a_max;
  } else {
    v["limits"] = nullptr;
  }
  if (lost) v["lost_at"] = s.lost_.at(id);
  if (const auto c = clearance_of_vehicle.find(id); c != clearance_of_vehicle.end()) {
    v["min_obstacle_distance"] = c->second.value;
    v["min_obstacle_distance_at"] = {{"t", c->second.t}, {"obstacle", c->second.obstacle}};
  } else {
    v["min_obstacle_distance"] = nullptr;
    v["min_obstacle_distance_at"] = nullptr;
  }
  return v;
}

// The fleet's figures (FleetFigures): every vehicle's entry, and the spreads, maxima and limit
// verdicts over the fleet.
FleetFigures RunSummary::Figures::Fleet(const RunSummary& s) const {
  FleetFigures fleet;
  for (const auto& [id, fv] : vehicles) {
    fleet.vehicles.push_back(VehicleJson(s, id, fv));
    if (const mission::VehicleSpec* spec = s.mission_.FindVehicle(id); spec != nullptr) {
      // Every vehicle, lost or not: its rows while alive are its own flight.
      const planner::Limits& l = spec->limits;
      fleet.speed_ok = fleet.speed_ok && fv.max_speed <= l.v_max;
      fleet.acceleration_ok = fleet.acceleration_ok && fv.max_acceleration <= l.a_max;
    }
    if (s.lost_.count(id) > 0) continue;  // the spreads and verdicts are the fleet's that still flies its mission
    if (fv.arrival_time) {
      fleet.first_arrival = std::min(fleet.first_arrival, *fv.arrival_time);
      fleet.last_arrival = std::max(fleet.last_arrival, *fv.arrival_time);
    }
    if (fv.gamma_arrival_time) {
      fleet.first_gamma_arrival = std::min(fleet.first_gamma_arrival, *fv.gamma_arrival_time);
      fleet.last_gamma_arrival = std::max(fleet.last_gamma_arrival, *fv.gamma_arrival_time);
    }
    fleet.all_arrived = fleet.all_arrived && fv.arrival_time.has_value();
    fleet.max_path_error_settled = std::max(fleet.max_path_error_settled, fv.max_path_error_settled);
    fleet.max_speed = std::max(fleet.max_speed, fv.max_speed);
    fleet.max_acceleration = std::max(fleet.max_acceleration, fv.max_acceleration);
  }
  return fleet;
}

// "bounds", "verdicts" and "mission_ok_counts": mission_ok is the separation, every arrival, no
// loss, the run's completion, the obstacle clearance (with avoidance on) and the footprint
// overlap (a road); the others are informative, against the bounds shown beside them.
void RunSummary::Figures::AddVerdicts(const RunSummary& s, const FleetFigures& fleet, const nlohmann::json& road_verdict,
                                      nlohmann::json* summary) const {
  const mission::Mission& mission = s.mission_;
  const bool clearance_measured = std::isfinite(min_clearance.value);
  // More than d_safe, strictly.
  const bool clearance_ok = !clearance_measured || min_clearance.value > mission.avoidance.d_safe;
  const bool separation_ok = !(min_distance < mission.E);
  // A control run (avoidance off) reports its clearance without failing on it. The footprint
  // overlap counts for a road mission (null without a road).
  const bool clearance_counts = !mission.avoidance.enabled || clearance_ok;
  (*summary)["bounds"] = {{"path_error_after_settle", kPathErrorBound},
                          {"final_coordination_error", kFinalCoordinationErrorBound},
                          {"arrival_spread", kArrivalSpreadBound}};
  nlohmann::json counts = {"separation_ok", "all_arrived", "no_vehicle_lost", "completed"};
  if (mission.avoidance.enabled && clearance_measured) counts.push_back("obstacle_clearance_ok");
  if (!road_verdict.is_null()) counts.push_back("footprint_overlap_ok");
  (*summary)["mission_ok_counts"] = counts;
  const bool arrived_somebody = std::isfinite(fleet.first_arrival);
  (*summary)["verdicts"] = {
      {"separation_ok", separation_ok},
      {"all_arrived", fleet.all_arrived},
      {"no_vehicle_lost", s.lost_.empty()},
      {"completed", s.completed_},
      {"obstacle_clearance_ok", clearance_measured ? nlohmann::json(clearance_ok) : nlohmann::json(nullptr)},
      {"footprint_overlap_ok", road_verdict},
      {"speed_within_v_max", fleet.speed_ok},
      {"acceleration_within_a_max", fleet.acceleration_ok},
      {"path_following_ok", fleet.max_path_error_settled <= kPathErrorBound},
      {"coordination_ok", final_coordination_error <= kFinalCoordinationErrorBound},
      {"arrival_spread_ok", arrived_somebody
                                ? nlohmann::json(fleet.last_arrival - fleet.first_arrival <= kArrivalSpreadBound)
                                : nlohmann::json(nullptr)},
      {"mission_ok", separation_ok && fleet.all_arrived && s.lost_.empty() && s.completed_ && clearance_counts &&
                         (road_verdict.is_null() || road_verdict.get<bool>())}};
}

}  // namespace fleet::sim
