#include "simulator/viewer/view_model.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

namespace fleet::view {

namespace {

// Positions to the centimetre, times to the millisecond: a picture, and a smaller frame.
double Round(double x, double unit) { return std::isfinite(x) ? std::round(x / unit) * unit : 0.0; }
nlohmann::json Point(const Eigen::Vector3d& p) { return {Round(p.x(), 0.01), Round(p.y(), 0.01), Round(p.z(), 0.01)}; }

template <class Path>
nlohmann::json PathJson(std::uint16_t id, const Path& path) {
  nlohmann::json points = nlohmann::json::array();
  for (const Eigen::Vector3d& q : path.points) points.push_back(Point(q));
  return {{"id", id}, {"plan_id", path.plan_id}, {"replan", path.replan}, {"since", Round(path.since, 0.001)},
          {"points", std::move(points)}};
}

}  // namespace

std::vector<Eigen::Vector3d> SamplePath(const planner::Trajectory& trajectory, double step) {
  std::vector<Eigen::Vector3d> path;
  if (trajectory.empty() || !(step > 0.0)) return path;
  for (double s = 0.0; s < trajectory.duration(); s += step) path.push_back(trajectory.Evaluate(s).p_W);
  path.push_back(trajectory.Evaluate(trajectory.duration()).p_W);
  return path;
}

ViewModel::ViewModel(std::string mode, std::string title) : mode_(std::move(mode)), title_(std::move(title)) {}

void ViewModel::AddState(const StateSample& s) {
  Vehicle& v = vehicles_[s.id];
  if (s.t < v.state.t && v.state.id != 0) return;  // an older sample (best effort: may come late)
  v.state = s;
  t_ = std::max(t_, s.t);
}

void ViewModel::AddGuidance(const GuidanceSample& g) {
  Vehicle& v = vehicles_[g.id];
  v.guidance = g;
  const auto last = last_row_t_.find(g.id);
  if (last != last_row_t_.end() && g.t < last->second + kPlotPeriod - 1e-9) return;
  last_row_t_[g.id] = g.t;
  rows_.push_back({g.t, g.id, g.gamma, g.gamma_dot});
}

void ViewModel::SetObstacles(double t, std::vector<ObstacleSample> obstacles) {
  if (!obstacles_.empty() && t < obstacles_.begin()->second.t) return;
  obstacles_.clear();
  for (ObstacleSample& o : obstacles) obstacles_[o.id] = std::move(o);
}

void ViewModel::SetPath(std::uint16_t id, std::uint32_t plan_id, bool replan, std::vector<Eigen::Vector3d> points,
                        double t) {
  const auto it = paths_.find(id);
  if (it != paths_.end()) {
    if (it->second.plan_id == plan_id && it->second.replan == replan) return;  // TRANSIENT_LOCAL again
    if (!replan && it->second.replan) return;  // the planner's plan does not undo a vehicle's detour
    previous_paths_[id] = std::move(it->second);
  }
  paths_[id] = Path{plan_id, replan, t, std::move(points)};
  ++paths_revision_;
}

void ViewModel::AddEvent(EventSample e) {
  events_.push_back(std::move(e));
  if (events_.size() > kMaxEvents) {
    events_.erase(events_.begin());
    ++events_dropped_;
  }
}

std::string ViewModel::Frame(ClientCursor& cursor) const {
  nlohmann::json frame = {{"type", "frame"}, {"mode", mode_}, {"title", title_}, {"t", Round(t_, 0.001)},
                          {"speed", speed_}, {"finished", finished_}, {"seq", cursor.frames}};
  nlohmann::json vehicles = nlohmann::json::array();
  for (const auto& [id, v] : vehicles_) {
    nlohmann::json j = {{"id", id}, {"t", Round(v.state.t, 0.001)}, {"p", Point(v.state.p_W)},
                        {"v", Point(v.state.v_W)}, {"alive", v.state.alive}};
    if (v.guidance) {
      j["gamma"] = v.guidance->gamma;
      j["gamma_dot"] = v.guidance->gamma_dot;
      j["plan_id"] = v.guidance->plan_id;
      j["guidance_mode"] = v.guidance->mode;
    }
    vehicles.push_back(std::move(j));
  }
  frame["vehicles"] = std::move(vehicles);
  nlohmann::json obstacles = nlohmann::json::array();
  for (const auto& [id, o] : obstacles_) {
    obstacles.push_back({{"id", id}, {"p", Point(o.p_W)}, {"r", o.radius}});
  }
  frame["obstacles"] = std::move(obstacles);
  // Paths only when they changed since this client's last frame: all of them (a few hundred points each).
  if (cursor.paths_revision != paths_revision_) {
    nlohmann::json paths = nlohmann::json::array();
    nlohmann::json previous = nlohmann::json::array();
    for (const auto& [id, p] : paths_) paths.push_back(PathJson(id, p));
    for (const auto& [id, p] : previous_paths_) previous.push_back(PathJson(id, p));
    frame["paths"] = std::move(paths);
    frame["previous_paths"] = std::move(previous);
    cursor.paths_revision = paths_revision_;
  }
  // The plot rows this client lacks, as columns: t, id, gamma, gamma_dot.
  const std::size_t from = std::min(cursor.plot_rows, rows_.size());
  const std::size_t to = std::min(rows_.size(), from + kMaxRowsPerFrame);
  nlohmann::json t = nlohmann::json::array(), id = nlohmann::json::array(), gamma = nlohmann::json::array(),
                 gamma_dot = nlohmann::json::array();
  for (std::size_t i = from; i < to; ++i) {
    t.push_back(Round(rows_[i].t, 0.001));
    id.push_back(rows_[i].id);
    gamma.push_back(Round(rows_[i].gamma, 1e-4));
    gamma_dot.push_back(Round(rows_[i].gamma_dot, 1e-5));
  }
  frame["plot"] = {{"from", from}, {"t", std::move(t)}, {"id", std::move(id)}, {"gamma", std::move(gamma)},
                   {"gamma_dot", std::move(gamma_dot)}};
  cursor.plot_rows = to;
  // The events this client lacks (the oldest may have been dropped: then from the oldest kept).
  nlohmann::json events = nlohmann::json::array();
  const std::size_t first = std::max(cursor.events, events_dropped_);
  for (std::size_t i = first; i < events_dropped_ + events_.size(); ++i) {
    const EventSample& e = events_[i - events_dropped_];
    events.push_back({{"t", Round(e.t, 0.001)}, {"source", e.source}, {"event", e.event}, {"detail", e.detail}});
  }
  frame["events"] = std::move(events);
  cursor.events = events_dropped_ + events_.size();
  ++cursor.frames;
  // Invalid UTF-8 in an event's detail is replaced, not thrown on.
  return frame.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace fleet::view
