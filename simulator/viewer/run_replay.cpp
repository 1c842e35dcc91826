#include "simulator/viewer/run_replay.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <regex>

namespace fleet::view {

namespace {

double Number(const std::string& field, const std::filesystem::path& file, std::size_t line, const char* column) {
  errno = 0;
  char* end = nullptr;
  const double x = std::strtod(field.c_str(), &end);
  if (field.empty() || end != field.c_str() + field.size() || errno == ERANGE) {
    throw ReplayError(file.string() + " line " + std::to_string(line) + ": column " + column + " is not a number: '" +
                      field + "'");
  }
  return x;
}

/// The row's fields by the columns asked for, each converted, with the file and line in errors.
struct RowReader {
  const CsvTable& table;
  const std::filesystem::path& file;
  std::size_t row = 0;
  const std::string& Field(const char* column) const {
    const std::vector<std::string>& fields = table.rows[row];
    const std::size_t i = table.Column(column);
    if (i >= fields.size()) {
      throw ReplayError(file.string() + " line " + std::to_string(row + 2) + ": no column " + column);
    }
    return fields[i];
  }
  double Get(const char* column) const { return Number(Field(column), file, row + 2, column); }
  std::uint16_t Id() const {
    const double id = Get("id");
    if (!(id >= 0 && id <= 65535 && id == std::floor(id))) {
      throw ReplayError(file.string() + " line " + std::to_string(row + 2) + ": bad id " + Field("id"));
    }
    return static_cast<std::uint16_t>(id);
  }
  Eigen::Vector3d Vec(const char* x, const char* y, const char* z) const { return {Get(x), Get(y), Get(z)}; }
};

std::map<std::uint16_t, std::vector<Eigen::Vector3d>> PlanPaths(const std::filesystem::path& file) {
  try {
    const mission::FleetPlan plan = mission::ReadPlan(file);
    std::map<std::uint16_t, std::vector<Eigen::Vector3d>> paths;
    for (const mission::VehiclePlan& v : plan.vehicles) paths[v.id] = SamplePath(v.trajectory());
    return paths;
  } catch (const std::exception& e) {
    throw ReplayError(std::string("cannot read the plan: ") + e.what());
  }
}

}  // namespace

std::size_t CsvTable::Column(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  return static_cast<std::size_t>(it - header.begin());
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  return fields;
}

CsvTable ReadCsv(const std::filesystem::path& file, const std::vector<std::string>& columns) {
  std::ifstream in(file);
  if (!in) throw ReplayError("cannot read " + file.string());
  CsvTable table;
  std::string line;
  if (!std::getline(in, line)) throw ReplayError(file.string() + " is empty (no header)");
  table.header = SplitCsvLine(line);
  for (const std::string& c : columns) {
    if (std::find(table.header.begin(), table.header.end(), c) == table.header.end()) {
      throw ReplayError(file.string() + " has no column " + c + " (header: " + line + ")");
    }
  }
  while (std::getline(in, line)) {
    if (!line.empty()) table.rows.push_back(SplitCsvLine(line));
  }
  return table;
}

RunRecord LoadRun(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) throw ReplayError(dir.string() + " is not a directory");
  for (const char* name : {"states.csv", "guidance.csv"}) {
    if (!std::filesystem::exists(dir / name)) {
      throw ReplayError(dir.string() + " is not a run directory: it has no " + name +
                        " (a run directory is what run_mission.sh --out writes)");
    }
  }
  RunRecord record;
  record.title = std::filesystem::absolute(dir).lexically_normal().filename().string();
  if (record.title.empty()) record.title = std::filesystem::absolute(dir).parent_path().filename().string();
  if (std::filesystem::exists(dir / "mission.yaml")) {
    try {
      const mission::Mission mission = mission::LoadMission(dir / "mission.yaml");
      record.dt_ctrl = mission.simulation.dt_ctrl;
      record.title = mission.name + " (" + record.title + ")";
    } catch (const std::exception& e) {
      // A given plan's path in the copy stays relative to the original's folder: it may not load here.
      record.notes.push_back(std::string("mission.yaml: ") + e.what() + "; replans are placed at their tick x " +
                             std::to_string(record.dt_ctrl) + " s");
    }
  }

  const CsvTable states = ReadCsv(dir / "states.csv", {"t", "id", "px", "py", "pz", "vx", "vy", "vz", "alive"});
  for (RowReader r{states, dir / "states.csv"}; r.row < states.rows.size(); ++r.row) {
    record.states.push_back({r.Get("t"), r.Id(), r.Vec("px", "py", "pz"), r.Vec("vx", "vy", "vz"), r.Get("alive") != 0});
  }
  const CsvTable guidance = ReadCsv(dir / "guidance.csv", {"t", "id", "gamma", "gamma_dot", "mode", "plan_id"});
  for (RowReader r{guidance, dir / "guidance.csv"}; r.row < guidance.rows.size(); ++r.row) {
    const double plan_id = r.Get("plan_id");
    record.guidance.push_back({r.Get("t"), r.Id(), r.Get("gamma"), r.Get("gamma_dot"),
                               static_cast<std::uint32_t>(std::clamp(plan_id, 0.0, 4294967295.0)), r.Field("mode")});
  }
  if (std::filesystem::exists(dir / "obstacles.csv")) {
    const CsvTable obstacles = ReadCsv(dir / "obstacles.csv", {"t", "id", "px", "py", "pz", "radius"});
    for (RowReader r{obstacles, dir / "obstacles.csv"}; r.row < obstacles.rows.size(); ++r.row) {
      record.obstacles.push_back({r.Get("t"), r.Id(), r.Vec("px", "py", "pz"), r.Get("radius")});
    }
  }
  if (std::filesystem::exists(dir / "events.csv")) {
    const CsvTable events = ReadCsv(dir / "events.csv", {"t", "source", "event", "detail"});
    for (RowReader r{events, dir / "events.csv"}; r.row < events.rows.size(); ++r.row) {
      record.events.push_back({r.Get("t"), r.Field("source"), r.Field("event"), r.Field("detail")});
    }
  }
  if (std::filesystem::exists(dir / "plan.json")) record.paths[0] = PlanPaths(dir / "plan.json");
  static const std::regex replan_file(R"(plan_([0-9]{1,9})\.json)");
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (std::regex_match(name, m, replan_file)) {
      const auto k = static_cast<std::uint32_t>(std::stoul(m[1].str()));
      if (k > 0) record.paths[k] = PlanPaths(entry.path());
    }
  }
  if (record.states.empty()) throw ReplayError((dir / "states.csv").string() + " has no rows: the run recorded nothing");
  record.t_begin = record.states.front().t;
  record.t_end = record.states.back().t;
  return record;
}

Replay::Replay(const RunRecord& record, ViewModel& model)
    : record_(record), model_(model), replan_(record_.paths.upper_bound(0)) {
  if (const auto plan = record_.paths.find(0); plan != record_.paths.end()) {
    for (const auto& [id, points] : plan->second) {
      model_.SetPath(id, 0, false, points, record_.t_begin);
      shown_[id] = &points;
    }
  }
}

void Replay::AdvanceTo(double t) {
  // Events outside the clock (t = −1) come in file order with the rows around them.
  for (; event_ < record_.events.size() && record_.events[event_].t <= t; ++event_) model_.AddEvent(record_.events[event_]);
  for (; state_ < record_.states.size() && record_.states[state_].t <= t; ++state_) model_.AddState(record_.states[state_]);
  for (; guidance_ < record_.guidance.size() && record_.guidance[guidance_].t <= t; ++guidance_) {
    model_.AddGuidance(record_.guidance[guidance_]);
  }
  // The replans due: each vehicle whose path plan_<k>.json changes flies it from tick k.
  for (; replan_ != record_.paths.end() && replan_->first * record_.dt_ctrl <= t + 1e-9; ++replan_) {
    for (const auto& [id, points] : replan_->second) {
      const auto shown = shown_.find(id);
      if (shown != shown_.end() && *shown->second == points) continue;
      model_.SetPath(id, replan_->first, true, points, replan_->first * record_.dt_ctrl);
      shown_[id] = &points;
    }
  }
  // The obstacles of the newest time reached (the file holds one row per obstacle per tick).
  std::size_t first = obstacle_;
  for (; obstacle_ < record_.obstacles.size() && record_.obstacles[obstacle_].t <= t; ++obstacle_) {
    if (record_.obstacles[obstacle_].t != record_.obstacles[first].t) first = obstacle_;
  }
  if (obstacle_ > first) {
    model_.SetObstacles(record_.obstacles[first].t,
                        std::vector<ObstacleSample>(record_.obstacles.begin() + static_cast<std::ptrdiff_t>(first),
                                                    record_.obstacles.begin() + static_cast<std::ptrdiff_t>(obstacle_)));
  }
  if (done()) {
    for (; event_ < record_.events.size(); ++event_) model_.AddEvent(record_.events[event_]);  // the recorder's last words
    model_.SetFinished(true);
  }
}

bool Replay::done() const { return state_ >= record_.states.size() && guidance_ >= record_.guidance.size(); }

}  // namespace fleet::view
