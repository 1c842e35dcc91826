#include "simulator/recorder/run_summary.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

#include <Eigen/Eigenvalues>

#include "planner/core/min_distance.hpp"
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

/// Vehicle arrival (see RunSummary::ToJson) on the time-ordered rows of one vehicle from
/// mission start on: simulation time, or nullopt. Updates `closest` [m].
std::optional<double> VehicleArrival(const std::vector<const TruthRow*>& rows, const planner::Trajectory& trajectory,
                                     double* closest) {
  const planner::TrajectoryPoint end = trajectory.Evaluate(trajectory.duration());
  const Eigen::Vector3d normal =
      end.v_W.norm() > RunSummary::kRestSpeed ? Eigen::Vector3d(end.v_W.normalized()) : Eigen::Vector3d::Zero();
  std::optional<double> arrival;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const TruthRow& row = *rows[k];
    *closest = std::min(*closest, (row.p_W - end.p_W).norm());
    if (arrival) continue;
    const TruthRow& previous = *rows[k > 0 ? k - 1 : 0];  // the first row: a chord of length 0
    if (const auto lambda = EarliestArrivalOnChord(previous.p_W, row.p_W, end.p_W, normal, RunSummary::kArrivalRadius)) {
      arrival = previous.t + *lambda * (row.t - previous.t);
    }
  }
  return arrival;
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

std::uint64_t TruthKey(std::uint64_t tick, std::uint16_t id) { return (tick << 16) | id; }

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

/// The road search's figures (RunSummary::ToJson): footprint overlap of lane-adjacent pairs and
/// the along-road station spread, over the sweep, from the TRUE horizontal positions.
struct RoadFigures {
  nlohmann::json footprint_overlap = nullptr;
  nlohmann::json station_spread = nullptr;
  nlohmann::json verdict = nullptr;  // footprint_overlap_ok
};

/// `plan_time_of`: each vehicle's virtual time γ at a tick (TruthKey), where it has a guidance row.
RoadFigures ComputeRoadFigures(const mission::Mission& mission, const std::vector<const TruthRow*>& rows,
                               const std::map<std::uint16_t, planner::Trajectory>& trajectories,
                               const std::map<std::uint16_t, std::vector<planner::Detour>>& planned_detours,
                               const std::map<std::uint16_t, double>& lost,
                               const std::unordered_map<std::uint64_t, double>& plan_time_of) {
  RoadFigures out;
  if (!mission.road || mission.vehicles.size() < 2) return out;
  const mission::RoadSpec& road = *mission.road;
  const double start = mission.simulation.start_time;
  const std::size_t n = mission.vehicles.size();

  // Per vehicle (file order), in planning time: its sweep (the end of its transition, the first
  // segment, to the plan's end) and its excused windows (the planner's detours).
  std::vector<std::optional<Window>> sweep(n);
  std::vector<std::vector<Window>> excused(n);
  std::vector<std::vector<Span>> excused_flown(n);
  std::vector<double> lost_at(n, kInfinity);
  std::unordered_map<std::uint16_t, std::size_t> index_of;
  Window fleet{-kInfinity, kInfinity};
  bool fleet_has_sweep = false;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint16_t id = mission.vehicles[k].id;
    index_of.emplace(id, k);
    if (const auto it = lost.find(id); it != lost.end()) lost_at[k] = it->second;
    // A plan of one segment is a transition only: it has no sweep.
    if (const auto it = trajectories.find(id); it != trajectories.end() && it->second.segments().size() >= 2) {
      sweep[k] = Window{it->second.segments().front().duration, it->second.duration()};
      fleet.from = std::max(fleet.from, sweep[k]->from);
      fleet.to = std::min(fleet.to, sweep[k]->to);
      fleet_has_sweep = true;
    }
    if (const auto it = planned_detours.find(id); it != planned_detours.end()) {
      for (const planner::Detour& d : it->second) excused[k].push_back({d.start, d.start + d.duration});
    }
    excused_flown[k].resize(excused[k].size());
  }

  struct Pair {
    std::optional<Window> sweep;  // planning time
    Span swept;                   // simulation time: both vehicles in it
    double min = kInfinity, min_t = 0.0, sum = 0.0;
    int ticks = 0, positive = 0;
  };
  std::vector<Pair> pairs(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    if (sweep[k] && sweep[k + 1]) {
      const Window both{std::max(sweep[k]->from, sweep[k + 1]->from), std::min(sweep[k]->to, sweep[k + 1]->to)};
      if (both.to > both.from) pairs[k].sweep = both;
    }
  }
  // A vehicle's place in its plan at a row: its own virtual time γ (a speed adjustment, Eq. 30,
  // moves the sweep and every detour in simulation time), else the mission time.
  const auto plan_time = [&](const TruthRow& r) {
    const auto it = plan_time_of.find(TruthKey(r.tick, r.id));
    return it != plan_time_of.end() ? it->second : r.t - start;
  };
  struct AtTick {
    const TruthRow* row = nullptr;
    double plan_time = 0.0;
    bool counts = false;  // flying (alive, before its loss) and not excused
  };
  double max_spread = -kInfinity, max_spread_t = 0.0;
  int spread_ticks = 0;
  Span spread_span;
  std::vector<AtTick> at_tick(n);
  for (std::size_t i = 0; i < rows.size();) {
    std::size_t j = i;
    std::fill(at_tick.begin(), at_tick.end(), AtTick{});
    for (; j < rows.size() && rows[j]->tick == rows[i]->tick; ++j) {
      const TruthRow* r = rows[j];
      const auto it = index_of.find(r->id);
      if (it == index_of.end()) continue;
      const std::size_t k = it->second;
      AtTick& a = at_tick[k];
      a.row = r;
      a.plan_time = plan_time(*r);
      const bool flying = r->alive && r->t < lost_at[k];
      bool in_detour = false;
      for (std::size_t d = 0; d < excused[k].size(); ++d) {
        if (!excused[k][d].Contains(a.plan_time)) continue;
        in_detour = true;
        if (flying) excused_flown[k][d].Offer(r->t);
      }
      a.counts = flying && !in_detour;
    }
    const double t = rows[i]->t;
    for (std::size_t k = 0; k + 1 < n; ++k) {
      Pair& pair = pairs[k];
      const AtTick& a = at_tick[k];
      const AtTick& b = at_tick[k + 1];
      if (!pair.sweep || a.row == nullptr || b.row == nullptr || !pair.sweep->Contains(a.plan_time) ||
          !pair.sweep->Contains(b.plan_time)) {
        continue;
      }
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
        ++spread_ticks;
        spread_span.Offer(t);
        if (hi - lo > max_spread) {
          max_spread = hi - lo;
          max_spread_t = t;
        }
      }
    }
    i = j;
  }

  nlohmann::json pair_list = nlohmann::json::array();
  double overall = kInfinity, overall_t = 0.0;
  std::pair<std::uint16_t, std::uint16_t> overall_pair{0, 0};
  int ticks = 0;
  Span swept;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const Pair& pair = pairs[k];
    const std::uint16_t a = mission.vehicles[k].id, b = mission.vehicles[k + 1].id;
    nlohmann::json windows = nlohmann::json::array();
    std::vector<Window> both;
    for (const std::size_t v : {k, k + 1}) {
      for (std::size_t d = 0; d < excused[v].size(); ++d) {
        const Window& w = excused[v][d];
        windows.push_back({{"vehicle", mission.vehicles[v].id},
                           {"from", w.from},
                           {"to", w.to},
                           {"flown", excused_flown[v][d].ToJson()}});
        both.push_back(w);
      }
    }
    const bool measured = pair.ticks > 0;
    pair_list.push_back(
        {{"pair", {a, b}},
         {"sweep", pair.sweep ? nlohmann::json{{"from", pair.sweep->from}, {"to", pair.sweep->to}} : nlohmann::json(nullptr)},
         {"swept", pair.swept.ToJson()},
         {"min", NumberOrNull(pair.min)},
         {"t", measured ? nlohmann::json(pair.min_t) : nlohmann::json(nullptr)},
         {"mean", measured ? nlohmann::json(pair.sum / pair.ticks) : nlohmann::json(nullptr)},
         {"fraction_positive", measured ? nlohmann::json(static_cast<double>(pair.positive) / pair.ticks)
                                        : nlohmann::json(nullptr)},
         {"ticks_used", pair.ticks},
         {"excused_s", pair.sweep ? CoveredLength(both, *pair.sweep) : 0.0},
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
  out.footprint_overlap = {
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
  out.station_spread = {{"max", NumberOrNull(max_spread)},
                        {"t", spread_ticks > 0 ? nlohmann::json(max_spread_t) : nlohmann::json(nullptr)},
                        {"window", spread_span.ToJson()},
                        {"ticks_used", spread_ticks}};
  // No counted tick: the sweep was not flown (or not recorded), so its coverage is not shown.
  out.verdict = measured && overall > 0.0;
  return out;
}

}  // namespace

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

RunSummary::RunSummary(const mission::Mission& mission) : mission_(mission) {}

void RunSummary::AddTruth(const TruthRow& row) { truth_.push_back(row); }
void RunSummary::AddGuidance(const GuidanceRow& row) { guidance_.push_back(row); }
void RunSummary::AddObstacle(const ObstacleRow& row) { obstacles_.push_back(row); }

void RunSummary::SetTrajectory(std::uint16_t id, planner::Trajectory trajectory, PlanOrigin origin) {
  if (origin == PlanOrigin::kPlanner) planned_detours_[id] = trajectory.detours();
  if (trajectory.empty()) {
    trajectories_.erase(id);
    planned_detours_.erase(id);
  } else {
    trajectories_[id] = std::move(trajectory);
  }
}

nlohmann::json RunSummary::NetworkReport() const {
  std::vector<std::uint16_t> ids;
  for (const auto& v : mission_.vehicles) ids.push_back(v.id);
  nlohmann::json report = {{"loss", mission_.network.loss}, {"delay_ticks", mission_.network.delay_ticks}};
  try {
    const auto schedule = vehicle::GraphScheduleFromNetwork(mission_.network, ids);
    const auto window = vehicle::ChooseWindow(schedule, mission_.coordination.a, mission_.coordination.b);
    report["pe_window_T"] = window.T;
    report["pe_mu"] = window.mu;
    report["guaranteed_rate"] = window.rate;
  } catch (const std::exception& e) {
    report["error"] = e.what();
  }
  return report;
}

nlohmann::json RunSummary::ToJson() const {
  const double start = mission_.simulation.start_time;
  std::map<std::uint16_t, VehicleFigures> figures;
  for (const auto& v : mission_.vehicles) figures[v.id];
  const auto lost_at = [&](std::uint16_t id) {
    const auto it = lost_.find(id);
    return it == lost_.end() ? kInfinity : it->second;
  };
  // A vehicle takes part in the coordination while alive, before its loss.
  const auto flying = [&](std::uint16_t id, double t, bool alive) { return alive && t < lost_at(id); };

  // Truth in (tick, id) order; duplicates of a (tick, id) are dropped.
  std::vector<const TruthRow*> rows;
  rows.reserve(truth_.size());
  for (const TruthRow& r : truth_) rows.push_back(&r);
  std::stable_sort(rows.begin(), rows.end(), [](const TruthRow* a, const TruthRow* b) {
    return a->tick != b->tick ? a->tick < b->tick : a->id < b->id;
  });
  rows.erase(std::unique(rows.begin(), rows.end(),
                         [](const TruthRow* a, const TruthRow* b) { return a->tick == b->tick && a->id == b->id; }),
             rows.end());
  std::unordered_map<std::uint64_t, const TruthRow*> truth_of;  // by TruthKey(tick, id)
  truth_of.reserve(rows.size());
  for (const TruthRow* r : rows) truth_of.emplace(TruthKey(r->tick, r->id), r);

  // The window of the speed and acceleration figures: mission start to run end (or last row).
  double last_row_t = -kInfinity;
  for (const TruthRow* r : rows) last_row_t = std::max(last_row_t, r->t);
  const double window_to = run_end_ ? *run_end_ : std::isfinite(last_row_t) ? last_row_t : kInfinity;

  // Per tick: speeds, accelerations, inter-vehicle distances (every row, alive or not: the
  // simulator flies a lost vehicle on), progress.
  std::map<std::uint16_t, ProgressMap> progress_maps;
  for (const auto& [id, trajectory] : trajectories_) progress_maps.emplace(id, ProgressMap(trajectory));
  std::map<std::uint16_t, std::vector<const TruthRow*>> rows_of;  // from mission start, by time
  double min_distance = kInfinity, min_distance_t = 0.0;
  std::pair<int, int> min_pair{0, 0};
  double max_progress_error = 0.0, final_progress_error = 0.0;
  int progress_ticks = 0;
  std::vector<double> progress;
  for (std::size_t i = 0; i < rows.size();) {
    std::size_t j = i;
    while (j < rows.size() && rows[j]->tick == rows[i]->tick) ++j;
    progress.clear();
    for (std::size_t a = i; a < j; ++a) {
      const TruthRow& r = *rows[a];
      for (std::size_t b = a + 1; b < j; ++b) {
        const double d = (r.p_W - rows[b]->p_W).norm();
        if (d < min_distance) {
          min_distance = d;
          min_distance_t = r.t;
          min_pair = {r.id, rows[b]->id};
        }
      }
      if (r.t < start) continue;
      rows_of[r.id].push_back(&r);
      if (r.alive && r.t <= window_to) {
        auto& f = figures[r.id];
        f.max_speed = std::max(f.max_speed, r.v_W.norm());
        f.max_acceleration = std::max(f.max_acceleration, r.a_W.norm());
      }
      if (const auto m = progress_maps.find(r.id); m != progress_maps.end() && flying(r.id, r.t, r.alive)) {
        progress.push_back(m->second(r.p_W));
      }
    }
    // Position → planning time is ill-conditioned where the plan barely moves (at rest, 1 cm is
    // 0.3 s of a start from rest): only ticks at which every plan is under way count.
    bool under_way = i < j && rows[i]->t >= start;
    for (const auto& [id, trajectory] : trajectories_) {
      if (!under_way) break;
      const double t_d = rows[i]->t - start;
      under_way = t_d <= trajectory.duration() && trajectory.Evaluate(t_d).v_W.norm() >= kProgressMinPlannedSpeed;
    }
    if (progress.size() >= 2 && under_way) {
      final_progress_error = DisagreementNorm(progress);
      max_progress_error = std::max(max_progress_error, final_progress_error);
      ++progress_ticks;
    }
    i = j;
  }
  // Obstacle clearance: each truth row against every obstacle row of the same tick, to the
  // obstacle's surface. Obstacle rows in (tick, id) order, duplicates dropped, merged with the
  // truth rows (already in tick order).
  std::vector<const ObstacleRow*> obstacle_rows;
  obstacle_rows.reserve(obstacles_.size());
  for (const ObstacleRow& o : obstacles_) obstacle_rows.push_back(&o);
  std::stable_sort(obstacle_rows.begin(), obstacle_rows.end(), [](const ObstacleRow* a, const ObstacleRow* b) {
    return a->tick != b->tick ? a->tick < b->tick : a->id < b->id;
  });
  obstacle_rows.erase(std::unique(obstacle_rows.begin(), obstacle_rows.end(),
                                  [](const ObstacleRow* a, const ObstacleRow* b) {
                                    return a->tick == b->tick && a->id == b->id;
                                  }),
                      obstacle_rows.end());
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
  Clearance min_clearance;
  std::map<std::uint16_t, Clearance> clearance_of_vehicle;
  std::map<std::uint16_t, std::map<std::uint16_t, Clearance>> clearance_of_obstacle;  // obstacle → vehicle
  std::map<std::uint16_t, double> radius_of;
  std::uint64_t last_clearance_tick = 0;
  int clearance_ticks = 0;
  for (std::size_t o = 0, r = 0; r < rows.size() && !obstacle_rows.empty(); ++r) {
    const TruthRow& row = *rows[r];
    while (o < obstacle_rows.size() && obstacle_rows[o]->tick < row.tick) ++o;
    for (std::size_t q = o; q < obstacle_rows.size() && obstacle_rows[q]->tick == row.tick; ++q) {
      const ObstacleRow& ob = *obstacle_rows[q];
      const double d = (row.p_W - ob.p_W).norm();
      const double c = d - ob.radius;  // to the surface
      min_clearance.Offer(c, d, row.t, row.id, ob.id);
      clearance_of_vehicle[row.id].Offer(c, d, row.t, row.id, ob.id);
      clearance_of_obstacle[ob.id][row.id].Offer(c, d, row.t, row.id, ob.id);
      radius_of.emplace(ob.id, ob.radius);
      if (clearance_ticks == 0 || row.tick != last_clearance_tick) {
        ++clearance_ticks;
        last_clearance_tick = row.tick;
      }
    }
  }
  const double d_safe = mission_.avoidance.d_safe;
  const bool clearance_measured = std::isfinite(min_clearance.value);
  const bool clearance_ok = !clearance_measured || min_clearance.value > d_safe;  // more than d_safe, strictly
  nlohmann::json obstacles = nlohmann::json::array();
  {
    std::vector<std::uint16_t> obstacle_ids;
    for (const auto& o : mission_.obstacles) obstacle_ids.push_back(o.id);
    for (const auto& [id, by_vehicle] : clearance_of_obstacle) {
      if (std::find(obstacle_ids.begin(), obstacle_ids.end(), id) == obstacle_ids.end()) obstacle_ids.push_back(id);
    }
    for (const std::uint16_t id : obstacle_ids) {
      nlohmann::json entry = {{"id", id}, {"min_clearance", nullptr}, {"vehicle", nullptr}, {"t", nullptr}};
      const auto spec = std::find_if(mission_.obstacles.begin(), mission_.obstacles.end(),
                                     [&](const mission::ObstacleSpec& o) { return o.id == id; });
      entry["radius"] = spec != mission_.obstacles.end() ? spec->radius : radius_of.at(id);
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
  }

  for (auto& [id, vehicle_rows] : rows_of) {
    std::stable_sort(vehicle_rows.begin(), vehicle_rows.end(),
                     [](const TruthRow* a, const TruthRow* b) { return a->t < b->t; });
    if (const auto plan = trajectories_.find(id); plan != trajectories_.end()) {
      auto& f = figures[id];
      // A lost vehicle's arrival counts only if it reached its final point before the loss.
      const double loss = lost_at(id);
      vehicle_rows.erase(std::remove_if(vehicle_rows.begin(), vehicle_rows.end(),
                                        [&](const TruthRow* r) { return !(r->t < loss); }),
                         vehicle_rows.end());
      if (const auto t = VehicleArrival(vehicle_rows, plan->second, &f.closest_to_final_point)) f.arrival_time = *t - start;
    }
  }

  // Guidance joined with the truth of the same tick: path-following error, γ arrival,
  // coordination, the graph actually used.
  std::map<std::uint64_t, std::map<std::uint16_t, double>> gamma_by_tick;
  std::map<std::uint64_t, double> t_of_tick;
  std::map<std::uint64_t, std::vector<const GuidanceRow*>> guidance_by_tick;  // from mission start
  for (const GuidanceRow& g : guidance_) {
    auto& f = figures[g.id];
    if (g.following) {
      if (const auto it = truth_of.find(TruthKey(g.tick, g.id)); it != truth_of.end() && it->second->alive) {
        const double e = (g.p_c_W - it->second->p_W).norm();
        f.max_path_error = std::max(f.max_path_error, e);
        if (g.t - start >= kSettleTime) f.max_path_error_settled = std::max(f.max_path_error_settled, e);
        f.final_path_error = e;
      }
    }
    if (const auto plan = trajectories_.find(g.id); plan != trajectories_.end() && !f.gamma_arrival_time &&
                                                    g.following && g.gamma >= plan->second.duration() - 1e-9) {
      f.gamma_arrival_time = g.t - start;
    }
    if (g.t >= start) {
      guidance_by_tick[g.tick].push_back(&g);
      if (g.t < lost_at(g.id)) {
        gamma_by_tick[g.tick][g.id] = g.gamma;
        t_of_tick[g.tick] = g.t;
      }
    }
  }
  // Eq. (26) for N vehicles: sqrt(Σ_{i<j} (γ_i − γ_j)²), over every tick with ≥ 2 reporters.
  double max_coordination_error = 0.0, final_coordination_error = 0.0;
  int coordination_ticks = 0;
  std::vector<std::pair<double, double>> coordination_series;  // (mission time, error)
  std::vector<double> gammas;
  for (const auto& [tick, by_id] : gamma_by_tick) {
    if (by_id.size() < 2) continue;
    gammas.clear();
    for (const auto& [id, gamma] : by_id) gammas.push_back(gamma);
    const double e = DisagreementNorm(gammas);
    max_coordination_error = std::max(max_coordination_error, e);
    final_coordination_error = e;
    ++coordination_ticks;
    coordination_series.emplace_back(t_of_tick[tick] - start, e);
  }
  // Measured convergence rate: 1 / (time from the peak of the error to 1/e of it).
  std::optional<double> measured_rate;
  if (!coordination_series.empty()) {
    const auto peak = std::max_element(coordination_series.begin(), coordination_series.end(),
                                       [](const auto& a, const auto& b) { return a.second < b.second; });
    if (peak->second > 1e-6) {
      const auto below = std::find_if(peak, coordination_series.end(),
                                      [&](const auto& p) { return p.second <= peak->second / std::exp(1.0); });
      if (below != coordination_series.end() && below->first > peak->first) {
        measured_rate = 1.0 / (below->first - peak->first);
      }
    }
  }

  // The graph the vehicles actually used (Eq. 23 on it): per tick A_ij = (used_ij + used_ji)/2
  // over the mission's vehicles (a lost or silent vehicle: no links of its own), each tick's
  // graph holding until the next recorded tick, the last one for one row period.
  nlohmann::json network = NetworkReport();
  std::optional<double> measured_mu, measured_interval;
  std::size_t measured_pieces = 0;
  if (!guidance_by_tick.empty()) {
    std::map<std::uint16_t, int> index_of;
    for (const auto& v : mission_.vehicles) index_of.emplace(v.id, static_cast<int>(index_of.size()));
    const int n = static_cast<int>(index_of.size());
    std::vector<vehicle::GraphPiece> pieces;
    Eigen::MatrixXd used(n, n);
    // The interval starts one tick after every vehicle follows its plan (a vehicle that has not
    // set off sends nothing yet, and what a vehicle sends at a tick is usable from the next).
    auto first = guidance_by_tick.begin();
    while (first != guidance_by_tick.end() &&
           std::count_if(first->second.begin(), first->second.end(), [](const GuidanceRow* g) { return g->following; }) <
               n) {
      ++first;
    }
    if (first != guidance_by_tick.end()) ++first;
    const double from = first != guidance_by_tick.end() ? first->second.front()->t : start;
    double last_t = from;
    // It ends at the first loss: a lost vehicle is a node without links from then on, which
    // would read as a network that never connects again.
    double first_loss = kInfinity;
    for (const auto& [id, t] : lost_) first_loss = std::min(first_loss, t);
    for (auto it = first; it != guidance_by_tick.end() && it->second.front()->t < first_loss; ++it) {
      const auto& tick_rows = it->second;
      used.setZero();
      for (const GuidanceRow* g : tick_rows) {
        const auto i = index_of.find(g->id);
        if (i == index_of.end()) continue;
        for (const std::uint16_t neighbour : g->neighbours_used) {
          const auto j = index_of.find(neighbour);
          if (j != index_of.end() && j->second != i->second) used(i->second, j->second) = 1.0;
        }
      }
      const Eigen::MatrixXd adjacency = 0.5 * (used + used.transpose());
      last_t = tick_rows.front()->t;
      if (pieces.empty() || pieces.back().adjacency != adjacency) {
        pieces.push_back({pieces.empty() ? 0.0 : last_t - from, adjacency});
      }
    }
    measured_pieces = pieces.size();
    if (!pieces.empty()) measured_interval = last_t - from + RowPeriod(mission_.simulation);
    network["measured_from"] = from;
    if (measured_interval && network.contains("pe_window_T")) {
      const double T = network["pe_window_T"].get<double>();
      if (*measured_interval >= T - 1e-9) {
        vehicle::GraphSchedule recorded;
        recorded.pieces = std::move(pieces);
        try {
          measured_mu = vehicle::PeLevelWithin(recorded, T, std::max(T, *measured_interval));
        } catch (const std::exception& e) {
          network["measured_mu_error"] = e.what();  // the summary is written all the same
        }
      }
    }
  }

  nlohmann::json vehicles = nlohmann::json::array();
  bool all_arrived = true;
  double max_path_error_settled = 0.0, max_speed = 0.0, max_acceleration = 0.0;
  double first_arrival = kInfinity, last_arrival = -kInfinity;
  double first_gamma_arrival = kInfinity, last_gamma_arrival = -kInfinity;
  bool speed_ok = true, acceleration_ok = true;
  for (const auto& [id, f] : figures) {
    const bool lost = lost_.count(id) > 0;
    const mission::VehicleSpec* spec = mission_.FindVehicle(id);
    const auto plan = trajectories_.find(id);
    const double planned = plan != trajectories_.end() ? plan->second.duration() : kInfinity;
    nlohmann::json v = {
        {"id", id},
        {"lost", lost},
        {"planned_duration", NumberOrNull(planned)},
        {"arrival_time", NumberOrNull(f.arrival_time)},
        {"arrival_delay", f.arrival_time ? NumberOrNull(*f.arrival_time - planned) : nlohmann::json(nullptr)},
        {"closest_to_final_point", NumberOrNull(f.closest_to_final_point)},
        {"gamma_arrival_time", NumberOrNull(f.gamma_arrival_time)},
        {"gamma_arrival_delay",
         f.gamma_arrival_time ? NumberOrNull(*f.gamma_arrival_time - planned) : nlohmann::json(nullptr)},
        {"max_path_error", f.max_path_error},
        {"max_path_error_after_settle", f.max_path_error_settled},
        {"final_path_error", NumberOrNull(f.final_path_error)},
        {"max_speed", f.max_speed},
        {"max_acceleration", f.max_acceleration}};
    if (plan != trajectories_.end()) {
      const Eigen::Vector3d p_f = plan->second.Evaluate(planned).p_W;
      v["final_point"] = {p_f.x(), p_f.y(), p_f.z()};
    } else {
      v["final_point"] = nullptr;
    }
    if (spec != nullptr) {
      const planner::Limits& l = spec->limits;
      v["limits"] = {{"v_d_max", l.v_d_max}, {"a_d_max", l.a_d_max}, {"v_max", l.v_max}, {"a_max", l.a_max}};
      v["speed_within_v_max"] = f.max_speed <= l.v_max;
      v["acceleration_within_a_max"] = f.max_acceleration <= l.a_max;
      // Every vehicle, lost or not: its rows while alive are its own flight.
      speed_ok = speed_ok && f.max_speed <= l.v_max;
      acceleration_ok = acceleration_ok && f.max_acceleration <= l.a_max;
    } else {
      v["limits"] = nullptr;
    }
    if (lost) v["lost_at"] = lost_.at(id);
    if (const auto c = clearance_of_vehicle.find(id); c != clearance_of_vehicle.end()) {
      v["min_obstacle_distance"] = c->second.value;
      v["min_obstacle_distance_at"] = {{"t", c->second.t}, {"obstacle", c->second.obstacle}};
    } else {
      v["min_obstacle_distance"] = nullptr;
      v["min_obstacle_distance_at"] = nullptr;
    }
    vehicles.push_back(v);
    if (lost) continue;  // the spreads and verdicts are the fleet's that still flies its mission
    if (f.arrival_time) {
      first_arrival = std::min(first_arrival, *f.arrival_time);
      last_arrival = std::max(last_arrival, *f.arrival_time);
    }
    if (f.gamma_arrival_time) {
      first_gamma_arrival = std::min(first_gamma_arrival, *f.gamma_arrival_time);
      last_gamma_arrival = std::max(last_gamma_arrival, *f.gamma_arrival_time);
    }
    all_arrived = all_arrived && f.arrival_time.has_value();
    max_path_error_settled = std::max(max_path_error_settled, f.max_path_error_settled);
    max_speed = std::max(max_speed, f.max_speed);
    max_acceleration = std::max(max_acceleration, f.max_acceleration);
  }
  const bool separation_ok = !(min_distance < mission_.E);
  std::unordered_map<std::uint64_t, double> gamma_of;  // by TruthKey(tick, id)
  if (mission_.road) {
    gamma_of.reserve(guidance_.size());
    for (const GuidanceRow& g : guidance_) gamma_of.emplace(TruthKey(g.tick, g.id), g.gamma);
  }
  const RoadFigures road = ComputeRoadFigures(mission_, rows, trajectories_, planned_detours_, lost_, gamma_of);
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
      {"min_inter_vehicle_distance", NumberOrNull(min_distance)},
      {"min_inter_vehicle_distance_at", {{"t", min_distance_t}, {"pair", {min_pair.first, min_pair.second}}}},
      {"required_separation", mission_.E},
      {"max_coordination_error", max_coordination_error},
      {"final_coordination_error", final_coordination_error},
      {"coordination_ticks_used", coordination_ticks},
      {"max_progress_error", max_progress_error},
      {"final_progress_error", final_progress_error},
      {"progress_ticks_used", progress_ticks},
      {"arrival_radius", kArrivalRadius},
      {"arrival_spread", spread(first_arrival, last_arrival)},
      {"gamma_arrival_spread", spread(first_gamma_arrival, last_gamma_arrival)},
      {"max_path_error_after_settle", max_path_error_settled},
      {"max_speed", max_speed},
      {"max_acceleration", max_acceleration},
      {"min_obstacle_distance", NumberOrNull(min_clearance.value)},
      {"min_obstacle_distance_at",
       clearance_measured ? nlohmann::json{{"t", min_clearance.t},
                                           {"vehicle", min_clearance.vehicle},
                                           {"obstacle", min_clearance.obstacle},
                                           {"centre_distance", min_clearance.centre_distance}}
                          : nlohmann::json(nullptr)},
      {"obstacle_distance_measure", "surface"},
      {"d_safe", d_safe},
      {"avoidance_enabled", mission_.avoidance.enabled},
      {"obstacle_ticks_used", clearance_ticks},
      {"obstacles", obstacles},
      {"footprint_overlap", road.footprint_overlap},
      {"sweep_station_spread", road.station_spread},
      {"vehicles_lost", lost},
      {"vehicles", vehicles},
  };
  network["measured_rate"] = NumberOrNull(measured_rate);
  network["measured_mu"] = NumberOrNull(measured_mu);
  network["measured_interval"] = NumberOrNull(measured_interval);
  network["measured_graph_pieces"] = measured_pieces;
  summary["network"] = network;
  // A control run (avoidance off) reports its clearance without failing on it. The footprint
  // overlap counts for a road mission (null without a road).
  const bool clearance_counts = !mission_.avoidance.enabled || clearance_ok;
  summary["bounds"] = {{"path_error_after_settle", kPathErrorBound},
                       {"final_coordination_error", kFinalCoordinationErrorBound},
                       {"arrival_spread", kArrivalSpreadBound}};
  nlohmann::json counts = {"separation_ok", "all_arrived", "no_vehicle_lost", "completed"};
  if (mission_.avoidance.enabled && clearance_measured) counts.push_back("obstacle_clearance_ok");
  if (!road.verdict.is_null()) counts.push_back("footprint_overlap_ok");
  summary["mission_ok_counts"] = counts;
  const bool arrived_somebody = std::isfinite(first_arrival);
  summary["verdicts"] = {{"separation_ok", separation_ok},
                         {"all_arrived", all_arrived},
                         {"no_vehicle_lost", lost_.empty()},
                         {"completed", completed_},
                         {"obstacle_clearance_ok", clearance_measured ? nlohmann::json(clearance_ok)
                                                                      : nlohmann::json(nullptr)},
                         {"footprint_overlap_ok", road.verdict},
                         {"speed_within_v_max", speed_ok},
                         {"acceleration_within_a_max", acceleration_ok},
                         {"path_following_ok", max_path_error_settled <= kPathErrorBound},
                         {"coordination_ok", final_coordination_error <= kFinalCoordinationErrorBound},
                         {"arrival_spread_ok", arrived_somebody ? nlohmann::json(last_arrival - first_arrival <= kArrivalSpreadBound)
                                                                : nlohmann::json(nullptr)},
                         {"mission_ok", separation_ok && all_arrived && lost_.empty() && completed_ &&
                                            clearance_counts && (road.verdict.is_null() || road.verdict.get<bool>())}};
  return summary;
}

}  // namespace fleet::sim
