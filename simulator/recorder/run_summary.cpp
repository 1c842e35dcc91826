#include "simulator/recorder/run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "vehicle/core/connectivity.hpp"

namespace fleet::sim {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

nlohmann::json NumberOrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

struct VehicleFigures {
  double max_speed = 0.0;
  double max_acceleration = 0.0;
  double max_path_error = 0.0;
  double max_path_error_settled = 0.0;
  double final_path_error = kInfinity;
  std::optional<double> arrival_time;  // mission time at which γ reached the plan's end
};

}  // namespace

RunSummary::RunSummary(const mission::Mission& mission) : mission_(mission) {}

void RunSummary::AddTruth(const TruthRow& row) { truth_.push_back(row); }
void RunSummary::AddGuidance(const GuidanceRow& row) { guidance_.push_back(row); }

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

  // Truth, grouped by tick: speeds, accelerations, inter-vehicle distances.
  std::unordered_map<std::uint64_t, std::unordered_map<std::uint16_t, const TruthRow*>> truth_by_tick;
  double min_distance = kInfinity, min_distance_t = 0.0;
  std::pair<int, int> min_pair{0, 0};
  {
    std::size_t i = 0;
    while (i < truth_.size()) {
      std::size_t j = i;
      while (j < truth_.size() && truth_[j].tick == truth_[i].tick) ++j;
      auto& by_id = truth_by_tick[truth_[i].tick];
      for (std::size_t a = i; a < j; ++a) {
        const TruthRow& r = truth_[a];
        by_id[r.id] = &r;
        if (!r.alive) continue;
        auto& f = figures[r.id];
        f.max_speed = std::max(f.max_speed, r.v_W.norm());
        if (r.t >= start) f.max_acceleration = std::max(f.max_acceleration, r.a_W.norm());
        for (std::size_t b = a + 1; b < j; ++b) {
          if (!truth_[b].alive) continue;
          const double d = (r.p_W - truth_[b].p_W).norm();
          if (d < min_distance) {
            min_distance = d;
            min_distance_t = r.t;
            min_pair = {r.id, truth_[b].id};
          }
        }
      }
      i = j;
    }
  }

  // Guidance joined with the truth of the same tick: path-following error, arrival, coordination.
  std::map<std::uint64_t, std::map<std::uint16_t, double>> gamma_by_tick;
  std::map<std::uint64_t, double> t_of_tick;
  for (const GuidanceRow& g : guidance_) {
    auto& f = figures[g.id];
    const auto tick_it = truth_by_tick.find(g.tick);
    if (g.following && tick_it != truth_by_tick.end()) {
      if (const auto it = tick_it->second.find(g.id); it != tick_it->second.end() && it->second->alive) {
        const double e = (g.p_c_W - it->second->p_W).norm();
        f.max_path_error = std::max(f.max_path_error, e);
        if (g.t - start >= kSettleTime) f.max_path_error_settled = std::max(f.max_path_error_settled, e);
        f.final_path_error = e;
      }
    }
    if (const auto d = plan_durations_.find(g.id); d != plan_durations_.end() && !f.arrival_time &&
                                                  g.following && g.gamma >= d->second - 1e-9) {
      f.arrival_time = g.t - start;
    }
    if (g.t >= start && !lost_.count(g.id)) {
      gamma_by_tick[g.tick][g.id] = g.gamma;
      t_of_tick[g.tick] = g.t;
    }
  }
  // Eq. (26) for N vehicles: sqrt(Σ_{i<j} (γ_i − γ_j)²), over the ticks where every vehicle alive
  // at the end reported.
  const std::size_t expected = mission_.vehicles.size() - lost_.size();
  double max_coordination_error = 0.0, final_coordination_error = 0.0;
  std::vector<std::pair<double, double>> coordination_series;  // (mission time, error)
  for (const auto& [tick, gammas] : gamma_by_tick) {
    if (gammas.size() < expected || expected < 2) continue;
    double sum = 0.0;
    for (auto a = gammas.begin(); a != gammas.end(); ++a) {
      for (auto b = std::next(a); b != gammas.end(); ++b) sum += (a->second - b->second) * (a->second - b->second);
    }
    const double e = std::sqrt(sum);
    max_coordination_error = std::max(max_coordination_error, e);
    final_coordination_error = e;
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

  nlohmann::json vehicles = nlohmann::json::array();
  bool all_arrived = true;
  double max_path_error_settled = 0.0, max_speed = 0.0, max_acceleration = 0.0;
  double first_arrival = kInfinity, last_arrival = -kInfinity;
  for (const auto& [id, f] : figures) {
    const bool lost = lost_.count(id) > 0;
    const double planned = plan_durations_.count(id) ? plan_durations_.at(id) : kInfinity;
    nlohmann::json v = {{"id", id},
                        {"lost", lost},
                        {"planned_duration", NumberOrNull(planned)},
                        {"arrival_time", f.arrival_time ? nlohmann::json(*f.arrival_time) : nlohmann::json(nullptr)},
                        {"arrival_delay", f.arrival_time ? NumberOrNull(*f.arrival_time - planned) : nlohmann::json(nullptr)},
                        {"max_path_error", f.max_path_error},
                        {"max_path_error_after_settle", f.max_path_error_settled},
                        {"final_path_error", NumberOrNull(f.final_path_error)},
                        {"max_speed", f.max_speed},
                        {"max_acceleration", f.max_acceleration}};
    if (lost) v["lost_at"] = lost_.at(id);
    vehicles.push_back(v);
    if (lost) continue;
    all_arrived = all_arrived && f.arrival_time.has_value();
    max_path_error_settled = std::max(max_path_error_settled, f.max_path_error_settled);
    max_speed = std::max(max_speed, f.max_speed);
    max_acceleration = std::max(max_acceleration, f.max_acceleration);
    if (f.arrival_time) {
      first_arrival = std::min(first_arrival, *f.arrival_time);
      last_arrival = std::max(last_arrival, *f.arrival_time);
    }
  }
  const bool separation_ok = !(min_distance < mission_.E);
  nlohmann::json lost = nlohmann::json::array();
  for (const auto& [id, t] : lost_) lost.push_back({{"id", id}, {"t", t}});

  nlohmann::json summary = {
      {"mission", mission_.name},
      {"completed", completed_},
      {"run_end", run_end_ ? nlohmann::json(*run_end_) : nlohmann::json(nullptr)},
      {"mission_start", start},
      {"settle_time", kSettleTime},
      {"min_inter_vehicle_distance", NumberOrNull(min_distance)},
      {"min_inter_vehicle_distance_at", {{"t", min_distance_t}, {"pair", {min_pair.first, min_pair.second}}}},
      {"required_separation", mission_.E},
      {"max_coordination_error", max_coordination_error},
      {"final_coordination_error", final_coordination_error},
      {"arrival_spread", std::isfinite(first_arrival) ? nlohmann::json(last_arrival - first_arrival) : nlohmann::json(nullptr)},
      {"max_path_error_after_settle", max_path_error_settled},
      {"max_speed", max_speed},
      {"max_acceleration", max_acceleration},
      {"min_obstacle_distance", nullptr},
      {"vehicles_lost", lost},
      {"vehicles", vehicles},
  };
  summary["network"] = NetworkReport();
  summary["network"]["measured_rate"] = measured_rate ? nlohmann::json(*measured_rate) : nlohmann::json(nullptr);
  summary["verdicts"] = {{"separation_ok", separation_ok},
                         {"all_arrived", all_arrived},
                         {"no_vehicle_lost", lost_.empty()},
                         {"completed", completed_},
                         {"mission_ok", separation_ok && all_arrived && lost_.empty() && completed_}};
  return summary;
}

}  // namespace fleet::sim
