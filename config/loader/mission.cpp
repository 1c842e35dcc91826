#include "config/loader/mission.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace fleet::mission {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// dt_ctrl / dt_phys must be an integer to this relative precision: decimal periods such as
// 0.01 / 0.001 are not exact in binary.
constexpr double kMultipleRelativeTolerance = 1e-9;

using params::FormatNumber;

std::string Join(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

std::string Key(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null: return "nothing (null)";
    case YAML::NodeType::Scalar: return "\"" + node.Scalar() + "\"";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Undefined: break;
  }
  return "nothing";
}

using params::Bound;
using params::kAnyFinite;
using params::kNonNegative;
using params::kPositive;
using params::kPositiveTime;
using params::kTime;
using params::kUnitInterval;
constexpr Bound kFlightPath{-90.0, true, 90.0, true};
// Positions (and the road's points, its altitude) within kMaxMissionCoordinate of the origin, per
// coordinate: what a trajectory's receivers accept (planner/trajectory/trajectory_limits.hpp).
constexpr Bound kCoordinate{-kMaxMissionCoordinate, false, kMaxMissionCoordinate, false};
// Obstacle velocities, a sensor's range and a disturbance's force: what the vehicles' validators
// accept of the tracks and states the simulator makes from them (idl/transport/validate.cpp).
constexpr Bound kObstacleVelocity{-kMaxObstacleSpeed, false, kMaxObstacleSpeed, false};
constexpr Bound kForce{-kMaxDisturbanceForce, false, kMaxDisturbanceForce, false};

/// Reads typed values out of a YAML tree; every failure throws a MissionError that names the
/// origin and the key path.
class Reader {
 public:
  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& what) const {
    throw MissionError(origin_ + ": " + path + what);
  }
  [[noreturn]] void FailValue(const std::string& path, const YAML::Node& node,
                              const std::string& why) const {
    Fail(path, " = " + node.Scalar() + " (" + why + ")");
  }

  /// A plain (unquoted) scalar, else a type error naming what was expected.
  void ExpectPlainScalar(const YAML::Node& node, const std::string& path, const char* expected) const {
    if (!node.IsScalar()) Fail(path, std::string(": expected ") + expected + ", got " + Describe(node));
    if (node.Tag() == "!") {
      Fail(path, " = \"" + node.Scalar() + "\" (expected " + expected + ", got a quoted string)");
    }
  }

  double Number(const YAML::Node& node, const std::string& path, const Bound& bound = kAnyFinite) const {
    ExpectPlainScalar(node, path, "a number");
    double value = 0.0;
    if (!YAML::convert<double>::decode(node, value)) FailValue(path, node, "expected a number");
    if (!std::isfinite(value)) FailValue(path, node, "must be finite");
    if (!bound.Contains(value)) FailValue(path, node, bound.Text());
    return value;
  }

  /// An integer in [lo, hi]; a hi at the type's maximum is worded "an integer >= lo".
  std::uint64_t Integer(const YAML::Node& node, const std::string& path, std::uint64_t lo,
                        std::uint64_t hi) const {
    ExpectPlainScalar(node, path, "an integer");
    const std::string range = hi == std::numeric_limits<std::uint64_t>::max() ||
                                      hi == static_cast<std::uint64_t>(std::numeric_limits<int>::max())
                                  ? "must be an integer >= " + std::to_string(lo)
                                  : "must be an integer in [" + std::to_string(lo) + ", " +
                                        std::to_string(hi) + "]";
    double value = 0.0;
    if (!YAML::convert<double>::decode(node, value)) FailValue(path, node, "expected an integer");
    if (!std::isfinite(value) || value != std::floor(value)) FailValue(path, node, range);
    if (value < static_cast<double>(lo) || value > static_cast<double>(hi)) FailValue(path, node, range);
    // Digits only: parse exactly (a double holds integers exactly only up to 2^53).
    const std::string& text = node.Scalar();
    if (!text.empty() && text.find_first_not_of("0123456789") == std::string::npos) {
      errno = 0;
      const unsigned long long exact = std::strtoull(text.c_str(), nullptr, 10);
      if (errno == ERANGE || exact < lo || exact > hi) FailValue(path, node, range);
      return exact;
    }
    // Written otherwise (1e3, 1.5e19): 2^64 itself, the double nearest to hi = 2^64 - 1, does not
    // fit the integer type (converting it was undefined behaviour: tests/fuzz/regressions/fuzz_mission).
    if (value >= 0x1p64) FailValue(path, node, range);
    const auto integer = static_cast<std::uint64_t>(value);
    if (integer < lo || integer > hi) FailValue(path, node, range);
    return integer;
  }

  bool Bool(const YAML::Node& node, const std::string& path) const {
    ExpectPlainScalar(node, path, "true or false");
    bool value = false;
    if (!YAML::convert<bool>::decode(node, value)) FailValue(path, node, "expected true or false");
    return value;
  }

  std::string String(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) Fail(path, ": expected a string, got " + Describe(node));
    return node.Scalar();
  }

  /// One of `choices` (their file spellings), returned as its index.
  std::size_t Choice(const YAML::Node& node, const std::string& path,
                     const std::vector<std::string>& choices) const {
    if (!node.IsScalar()) {
      Fail(path, ": expected one of " + Join(choices) + ", got " + Describe(node));
    }
    for (std::size_t i = 0; i < choices.size(); ++i) {
      if (node.Scalar() == choices[i]) return i;
    }
    FailValue(path, node, "must be one of: " + Join(choices));
  }

  Eigen::Vector3d Vector3(const YAML::Node& node, const std::string& path,
                          const Bound& bound = kAnyFinite) const {
    if (!node.IsSequence()) Fail(path, ": expected 3 numbers, got " + Describe(node));
    if (node.size() != 3) Fail(path, ": expected 3 numbers, got " + std::to_string(node.size()));
    Eigen::Vector3d v;
    for (std::size_t k = 0; k < 3; ++k) v[static_cast<Eigen::Index>(k)] = Number(node[k], Index(path, k), bound);
    return v;
  }

  /// The elements of a list; an absent or null node (key with no value) is an empty list.
  std::vector<YAML::Node> List(const YAML::Node& node, const std::string& path) const {
    std::vector<YAML::Node> items;
    if (!node.IsDefined() || node.IsNull()) return items;
    if (!node.IsSequence()) Fail(path, ": expected a list, got " + Describe(node));
    for (std::size_t i = 0; i < node.size(); ++i) items.push_back(node[i]);
    return items;
  }

 private:
  std::string origin_;
};

/// A YAML map whose keys were checked against the allowed set (no unknown, no duplicate key).
/// An absent or null node (a section with nothing under it) reads as an empty map.
class MapView {
 public:
  MapView(const Reader& reader, const YAML::Node& node, std::string path,
          const std::vector<std::string>& allowed)
      : reader_(reader), path_(std::move(path)) {
    if (!node.IsDefined() || node.IsNull()) return;
    if (!node.IsMap()) {
      reader_.Fail(path_.empty() ? std::string("document") : path_,
                   ": expected a map, got " + Describe(node));
    }
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar()) reader_.Fail(path_.empty() ? "document" : path_, ": keys must be names");
      const std::string key = it->first.Scalar();
      bool known = false;
      for (const std::string& a : allowed) known = known || a == key;
      if (!known) reader_.Fail(Key(path_, key), ": unknown key (expected one of: " + Join(allowed) + ")");
      if (!entries_.emplace(key, it->second).second) reader_.Fail(Key(path_, key), ": duplicate key");
    }
  }

  /// The value at `key`, or an undefined node when the key is absent.
  YAML::Node Get(const std::string& key) const {
    const auto it = entries_.find(key);
    return it == entries_.end() ? YAML::Node(YAML::NodeType::Undefined) : it->second;
  }
  bool Has(const std::string& key) const { return entries_.count(key) != 0; }
  /// The value at a key that must be present.
  YAML::Node Require(const std::string& key) const {
    if (!Has(key)) reader_.Fail(Key(path_, key), ": missing (required)");
    return Get(key);
  }
  std::string Path(const std::string& key) const { return Key(path_, key); }

  // Optional typed fields: leave `out` at its default when the key is absent.
  void Number(const std::string& key, double& out, const Bound& bound = kAnyFinite) const {
    if (Has(key)) out = reader_.Number(Get(key), Path(key), bound);
  }
  void Vector3(const std::string& key, Eigen::Vector3d& out, const Bound& bound = kAnyFinite) const {
    if (Has(key)) out = reader_.Vector3(Get(key), Path(key), bound);
  }
  void Bool(const std::string& key, bool& out) const {
    if (Has(key)) out = reader_.Bool(Get(key), Path(key));
  }

 private:
  const Reader& reader_;
  std::string path_;
  std::map<std::string, YAML::Node> entries_;
};

BoundaryState ParseBoundary(const Reader& r, const YAML::Node& node, const std::string& path) {
  const MapView m(r, node, path, {"position", "speed", "course", "flight_path"});
  BoundaryState state;
  state.position = r.Vector3(m.Require("position"), m.Path("position"), kCoordinate);
  m.Number("speed", state.speed, kNonNegative);
  // An explicit null course means "free", like an absent one.
  if (m.Has("course") && !m.Get("course").IsNull()) state.course_deg = r.Number(m.Get("course"), m.Path("course"));
  m.Number("flight_path", state.flight_path_deg, kFlightPath);
  return state;
}

VehicleSpec ParseVehicle(const Reader& r, const YAML::Node& node, const std::string& path, bool has_road) {
  const MapView m(r, node, path,
                  {"id", "start", "goal", "limits", "initial_position", "route", "airframe", "start_delay"});
  VehicleSpec v;
  v.id = static_cast<std::uint16_t>(r.Integer(m.Require("id"), m.Path("id"), 1, 65535));
  v.start = ParseBoundary(r, m.Require("start"), m.Path("start"));
  // A road-search mission derives the goal from the vehicle's lane (checked against it in Parse).
  if (!has_road || m.Has("goal")) v.goal = ParseBoundary(r, m.Require("goal"), m.Path("goal"));

  const MapView limits(r, m.Get("limits"), m.Path("limits"), {"v_d_max", "a_d_max", "v_max", "a_max"});
  limits.Number("v_d_max", v.limits.v_d_max, kPositive);
  limits.Number("a_d_max", v.limits.a_d_max, kPositive);
  limits.Number("v_max", v.limits.v_max, kPositive);
  limits.Number("a_max", v.limits.a_max, kPositive);
  // Eq. (8): planning limits strictly below the physical ones.
  if (!(v.limits.v_d_max < v.limits.v_max)) {
    r.Fail(limits.Path("v_d_max"), " = " + FormatNumber(v.limits.v_d_max) +
                                       " (must be < v_max = " + FormatNumber(v.limits.v_max) + ")");
  }
  if (!(v.limits.a_d_max < v.limits.a_max)) {
    r.Fail(limits.Path("a_d_max"), " = " + FormatNumber(v.limits.a_d_max) +
                                       " (must be < a_max = " + FormatNumber(v.limits.a_max) + ")");
  }
  for (const char* which : {"start", "goal"}) {
    const BoundaryState& s = std::string(which) == "start" ? v.start : v.goal;
    if (s.speed > v.limits.v_d_max) {
      r.Fail(Key(m.Path(which), "speed"), " = " + FormatNumber(s.speed) + " (must be <= limits.v_d_max = " +
                                              FormatNumber(v.limits.v_d_max) + ")");
    }
  }

  v.initial_position = v.start.position;
  m.Vector3("initial_position", v.initial_position, kCoordinate);
  m.Number("start_delay", v.start_delay, kTime);
  const auto route = r.List(m.Get("route"), m.Path("route"));
  for (std::size_t i = 0; i < route.size(); ++i) {
    v.route.push_back(r.Vector3(route[i], Index(m.Path("route"), i), kCoordinate));
  }
  return v;
}

Topology ParseTopology(const Reader& r, const YAML::Node& node, const std::string& path,
                       const std::set<std::uint16_t>& vehicle_ids) {
  Topology topology;
  if (node.IsScalar()) {
    static const std::vector<std::string> kNames = {"all_to_all", "ring", "line"};
    for (std::size_t i = 0; i < kNames.size(); ++i) {
      if (node.Scalar() == kNames[i]) {
        topology.kind = i == 0 ? Topology::Kind::kAllToAll : i == 1 ? Topology::Kind::kRing : Topology::Kind::kLine;
        return topology;
      }
    }
    r.FailValue(path, node, "must be one of: all_to_all, ring, line, {edges: [[i, j], ...]}");
  }
  if (!node.IsMap()) {
    r.Fail(path, ": expected all_to_all, ring, line or {edges: [[i, j], ...]}, got " + Describe(node));
  }
  const MapView m(r, node, path, {"edges"});
  topology.kind = Topology::Kind::kEdges;
  const std::string edges_path = m.Path("edges");
  const auto edges = r.List(m.Require("edges"), edges_path);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const std::string edge_path = Index(edges_path, e);
    if (!edges[e].IsSequence() || edges[e].size() != 2) {
      r.Fail(edge_path, ": expected a pair of vehicle ids [i, j], got " +
                            (edges[e].IsSequence() ? std::to_string(edges[e].size()) + " values" : Describe(edges[e])));
    }
    std::uint16_t ends[2];
    for (std::size_t k = 0; k < 2; ++k) {
      ends[k] = static_cast<std::uint16_t>(r.Integer(edges[e][k], Index(edge_path, k), 1, 65535));
      if (vehicle_ids.count(ends[k]) == 0) r.FailValue(Index(edge_path, k), edges[e][k], "no vehicle has this id");
    }
    if (ends[0] == ends[1]) {
      r.Fail(edge_path, " = [" + std::to_string(ends[0]) + ", " + std::to_string(ends[1]) +
                            "] (a link must join two different vehicles)");
    }
    topology.edges.emplace_back(ends[0], ends[1]);
  }
  return topology;
}

NetworkSpec ParseNetwork(const Reader& r, const YAML::Node& node, const std::set<std::uint16_t>& ids) {
  const MapView m(r, node, "network",
                  {"topology", "schedule", "switch_period", "loss", "delay_ticks", "seed", "neighbor_timeout",
                   "send_period"});
  NetworkSpec n;
  if (m.Has("topology")) n.topology = ParseTopology(r, m.Get("topology"), m.Path("topology"), ids);
  const auto schedule = r.List(m.Get("schedule"), m.Path("schedule"));
  for (std::size_t i = 0; i < schedule.size(); ++i) {
    const MapView entry(r, schedule[i], Index(m.Path("schedule"), i), {"at", "topology"});
    ScheduleEntry s;
    s.at = r.Number(entry.Require("at"), entry.Path("at"), kTime);
    if (i > 0 && s.at < n.schedule.back().at) {
      r.FailValue(entry.Path("at"), entry.Get("at"),
                  "must be >= schedule[" + std::to_string(i - 1) + "].at = " + FormatNumber(n.schedule.back().at));
    }
    s.topology = ParseTopology(r, entry.Require("topology"), entry.Path("topology"), ids);
    n.schedule.push_back(std::move(s));
  }
  m.Number("switch_period", n.switch_period, kTime);
  // A cycled schedule restarts every switch_period: a later entry would never apply (and every
  // vehicle's fault model refused the mission at start-up, after the planner had flown it).
  for (std::size_t i = 0; i < n.schedule.size() && n.switch_period > 0.0; ++i) {
    if (!(n.schedule[i].at < n.switch_period)) {
      r.Fail(Key(Index(m.Path("schedule"), i), "at"), " = " + FormatNumber(n.schedule[i].at) +
                                                           " (must be < switch_period = " +
                                                           FormatNumber(n.switch_period) + ", else it never applies)");
    }
  }
  m.Number("loss", n.loss, kUnitInterval);
  if (m.Has("delay_ticks")) {
    // Each vehicle's neighbour table holds delay_ticks + 2 messages per neighbour: 2^31 of them
    // did not fit any memory.
    n.delay_ticks = static_cast<int>(r.Integer(m.Get("delay_ticks"), m.Path("delay_ticks"), 0, kMaxDelayTicks));
  }
  if (m.Has("seed")) {
    n.seed = r.Integer(m.Get("seed"), m.Path("seed"), 0, std::numeric_limits<std::uint64_t>::max());
  }
  m.Number("neighbor_timeout", n.neighbor_timeout, kPositiveTime);
  m.Number("send_period", n.send_period, kTime);  // against dt_ctrl and neighbor_timeout in ParseMission
  return n;
}

/// The file keys of settings structs (config/parameters/parameter.hpp): their map's allowed set.
class KeyCollector {
 public:
  void Number(const char* key, double&, const Bound&) { keys.emplace_back(key); }
  void Bool(const char* key, bool&) { keys.emplace_back(key); }
  template <class Settings>
  void Section(const char* key, Settings&) { keys.emplace_back(key); }
  std::vector<std::string> keys;
};

template <class... Settings>
std::vector<std::string> KeysOf(Settings&... settings) {
  KeyCollector collector;
  (Settings::Parameters(settings, collector), ...);
  return collector.keys;
}

template <class Settings>
void ReadSettings(const Reader& r, const MapView& m, Settings& settings);

/// Reads a core's settings out of their map: each key with the range its struct declares.
class SettingsReader {
 public:
  SettingsReader(const Reader& r, const MapView& m) : r_(r), m_(m) {}
  void Number(const char* key, double& out, const Bound& bound) { m_.Number(key, out, bound); }
  void Bool(const char* key, bool& out) { m_.Bool(key, out); }
  template <class Settings>
  void Section(const char* key, Settings& section) {
    const MapView inner(r_, m_.Get(key), m_.Path(key), KeysOf(section));
    ReadSettings(r_, inner, section);
  }

 private:
  const Reader& r_;
  const MapView& m_;
};

/// The keys of `settings` present in `m`, then the rules between them the struct states.
template <class Settings>
void ReadSettings(const Reader& r, const MapView& m, Settings& settings) {
  SettingsReader reader(r, m);
  Settings::Parameters(settings, reader);
  if (const std::optional<params::Violation> bad = settings.Relations()) r.Fail(m.Path(bad->key), bad->what);
}

/// A section that is one core's settings.
template <class Settings>
Settings ParseSettings(const Reader& r, const YAML::Node& node, const std::string& path) {
  Settings settings;
  const MapView m(r, node, path, KeysOf(settings));
  ReadSettings(r, m, settings);
  return settings;
}

/// `avoidance:` holds the vehicle's settings and the simulated sensor's keys.
void ParseAvoidance(const Reader& r, const YAML::Node& node, AvoidanceSpec* avoidance,
                    ObstacleSensingSpec* sensing) {
  const MapView m(r, node, "avoidance", KeysOf(*avoidance, *sensing));
  ReadSettings(r, m, *avoidance);
  ReadSettings(r, m, *sensing);
}

std::vector<ObstacleSpec> ParseObstacles(const Reader& r, const YAML::Node& node) {
  std::vector<ObstacleSpec> obstacles;
  std::map<std::uint16_t, std::size_t> seen;
  const auto items = r.List(node, "obstacles");
  for (std::size_t i = 0; i < items.size(); ++i) {
    const MapView m(r, items[i], Index("obstacles", i), {"id", "radius", "position", "velocity", "appear_at"});
    ObstacleSpec o;
    o.id = static_cast<std::uint16_t>(r.Integer(m.Require("id"), m.Path("id"), 1, 65535));
    const auto [it, inserted] = seen.emplace(o.id, i);
    if (!inserted) {
      r.FailValue(m.Path("id"), m.Get("id"), "must be unique: obstacles[" + std::to_string(it->second) + "] has it too");
    }
    o.radius = r.Number(m.Require("radius"), m.Path("radius"), Bound{0.0, true, kMaxMissionCoordinate, false});
    o.position = r.Vector3(m.Require("position"), m.Path("position"), kCoordinate);
    m.Vector3("velocity", o.velocity, kObstacleVelocity);
    m.Number("appear_at", o.appear_at, kTime);
    obstacles.push_back(o);
  }
  return obstacles;
}

std::vector<DisturbanceSpec> ParseDisturbances(const Reader& r, const YAML::Node& node,
                                               const std::set<std::uint16_t>& vehicle_ids) {
  std::vector<DisturbanceSpec> disturbances;
  const auto items = r.List(node, "disturbances");
  for (std::size_t i = 0; i < items.size(); ++i) {
    const MapView m(r, items[i], Index("disturbances", i), {"vehicle", "at", "duration", "force"});
    DisturbanceSpec d;
    d.vehicle = static_cast<std::uint16_t>(r.Integer(m.Require("vehicle"), m.Path("vehicle"), 1, 65535));
    if (vehicle_ids.count(d.vehicle) == 0) r.FailValue(m.Path("vehicle"), m.Get("vehicle"), "no vehicle has this id");
    d.at = r.Number(m.Require("at"), m.Path("at"), kTime);
    d.duration = r.Number(m.Require("duration"), m.Path("duration"), kPositiveTime);
    d.force_W = r.Vector3(m.Require("force"), m.Path("force"), kForce);
    disturbances.push_back(d);
  }
  return disturbances;
}

SimulationSpec ParseSimulation(const Reader& r, const YAML::Node& node) {
  const MapView m(r, node, "simulation",
                  {"mode", "dt_ctrl", "dt_phys", "duration", "end_margin", "start_time", "seed", "noise",
                   "delay", "vehicle_timeout", "startup_timeout", "clock_timeout", "record_period", "overrun_budget",
                   "max_real_time_factor", "late_vehicles"});
  SimulationSpec s;
  if (m.Has("mode")) {
    s.mode = r.Choice(m.Get("mode"), m.Path("mode"), {"lockstep", "realtime"}) == 0 ? ClockMode::kLockstep
                                                                                      : ClockMode::kRealtime;
  }
  m.Number("dt_ctrl", s.dt_ctrl, Bound{kMinControlPeriod, false, kMaxControlPeriod, false});
  m.Number("dt_phys", s.dt_phys, kPositive);
  const double ratio = s.dt_ctrl / s.dt_phys;
  const double steps = std::round(ratio);
  if (steps < 1.0 || std::abs(steps * s.dt_phys - s.dt_ctrl) > kMultipleRelativeTolerance * s.dt_ctrl) {
    r.Fail(m.Path("dt_ctrl"), " = " + FormatNumber(s.dt_ctrl) + " (must be an integer multiple of dt_phys = " +
                                  FormatNumber(s.dt_phys) + ")");
  }
  if (steps > kMaxPhysicsSteps) {
    r.Fail(m.Path("dt_phys"), " = " + FormatNumber(s.dt_phys) + " (at most " + FormatNumber(kMaxPhysicsSteps) +
                                  " physics steps per control period dt_ctrl = " + FormatNumber(s.dt_ctrl) + ")");
  }
  if (m.Has("duration")) s.duration = r.Number(m.Get("duration"), m.Path("duration"), kPositiveTime);
  m.Number("end_margin", s.end_margin, kTime);
  m.Number("start_time", s.start_time, kTime);
  if (m.Has("seed")) s.seed = r.Integer(m.Get("seed"), m.Path("seed"), 0, std::numeric_limits<std::uint64_t>::max());
  const MapView noise(r, m.Get("noise"), m.Path("noise"), {"position", "velocity", "attitude_deg", "rate"});
  noise.Number("position", s.noise.position, kNonNegative);
  noise.Number("velocity", s.noise.velocity, kNonNegative);
  noise.Number("attitude_deg", s.noise.attitude_deg, kNonNegative);
  noise.Number("rate", s.noise.rate, kNonNegative);
  m.Number("delay", s.delay, kTime);
  // The sensors keep delay / dt_ctrl + 1 states per vehicle: 1e9 s of delay did not fit any memory.
  if (s.delay / s.dt_ctrl > static_cast<double>(kMaxDelayTicks)) {
    r.Fail(m.Path("delay"), " = " + FormatNumber(s.delay) + " (at most " + std::to_string(kMaxDelayTicks) +
                                " control periods dt_ctrl = " + FormatNumber(s.dt_ctrl) + ")");
  }
  m.Number("vehicle_timeout", s.vehicle_timeout, kPositiveTime);
  m.Number("startup_timeout", s.startup_timeout, kPositiveTime);
  if (m.Has("late_vehicles")) {
    s.late_vehicles = r.Choice(m.Get("late_vehicles"), m.Path("late_vehicles"), {"wait", "proceed"}) == 0
                          ? LateVehicles::kWait
                          : LateVehicles::kProceed;
  }
  if (m.Has("clock_timeout")) s.clock_timeout = r.Number(m.Get("clock_timeout"), m.Path("clock_timeout"), kPositiveTime);
  if (!(s.ClockTimeout() > s.vehicle_timeout)) {
    r.Fail(m.Path("clock_timeout"), " = " + FormatNumber(s.ClockTimeout()) + " (must be > vehicle_timeout = " +
                                        FormatNumber(s.vehicle_timeout) + ": a lockstep tick may wait that long)");
  }
  m.Number("record_period", s.record_period, kTime);
  if (!(s.record_period < s.ClockTimeout())) {
    r.Fail(m.Path("record_period"), " = " + FormatNumber(s.record_period) + " (must be < clock_timeout = " +
                                        FormatNumber(s.ClockTimeout()) + ": the recorder would take the silence for a lost clock)");
  }
  m.Number("max_real_time_factor", s.max_real_time_factor, kNonNegative);
  if (m.Has("overrun_budget")) {
    s.overrun_budget = r.Number(m.Get("overrun_budget"), m.Path("overrun_budget"), kPositiveTime);
  }
  return s;
}

/// The `airframe:` map at `path`, each absent key taking its value from `base`.
AirframeSpec ParseAirframe(const Reader& r, const YAML::Node& node, const std::string& path = "airframe",
                           const AirframeSpec& base = AirframeSpec{}) {
  const MapView m(r, node, path,
                  {"mass", "inertia", "arm_length", "thrust_coefficient", "drag_torque_coefficient",
                   "motor_time_constant", "rotor_speed_min", "rotor_speed_max", "linear_drag"});
  AirframeSpec a = base;
  m.Number("mass", a.mass, kPositive);
  m.Vector3("inertia", a.inertia, kPositive);
  m.Number("arm_length", a.arm_length, kPositive);
  m.Number("thrust_coefficient", a.thrust_coefficient, kPositive);
  m.Number("drag_torque_coefficient", a.drag_torque_coefficient, kPositive);
  m.Number("motor_time_constant", a.motor_time_constant, kPositive);
  // A stopped rotor and a drag-free body are physical, so these two may be zero.
  m.Number("rotor_speed_min", a.rotor_speed_min, kNonNegative);
  m.Number("rotor_speed_max", a.rotor_speed_max, kPositive);
  m.Vector3("linear_drag", a.linear_drag, kNonNegative);
  if (!(a.rotor_speed_min < a.rotor_speed_max)) {
    r.Fail(m.Path("rotor_speed_min"), " = " + FormatNumber(a.rotor_speed_min) +
                                          " (must be < rotor_speed_max = " + FormatNumber(a.rotor_speed_max) + ")");
  }
  return a;
}

AutopilotSpec ParseAutopilot(const Reader& r, const YAML::Node& node) {
  const MapView m(r, node, "autopilot", {"rate_kp", "rate_ki", "rate_kd", "integral_limit"});
  AutopilotSpec a;
  m.Vector3("rate_kp", a.rate_kp, kNonNegative);
  m.Vector3("rate_ki", a.rate_ki, kNonNegative);
  m.Vector3("rate_kd", a.rate_kd, kNonNegative);
  m.Vector3("integral_limit", a.integral_limit, kNonNegative);
  return a;
}

VehicleModelSpec ParseVehicleModel(const Reader& r, const YAML::Node& node, const AirframeSpec& airframe) {
  const MapView m(r, node, "vehicle_model", {"mass", "thrust_coefficient", "rotor_speed_max", "linear_drag"});
  VehicleModelSpec v;
  v.mass = airframe.mass;
  v.thrust_coefficient = airframe.thrust_coefficient;
  v.rotor_speed_max = airframe.rotor_speed_max;
  v.linear_drag = airframe.linear_drag;
  m.Number("mass", v.mass, kPositive);
  m.Number("thrust_coefficient", v.thrust_coefficient, kPositive);
  m.Number("rotor_speed_max", v.rotor_speed_max, kPositive);
  m.Vector3("linear_drag", v.linear_drag, kNonNegative);
  // The believed thrust limit must lift the believed mass, else the controller has no margin.
  const double thrust_max = v.MaxThrust();
  if (!(thrust_max > v.mass * 9.81)) {
    r.Fail("vehicle_model", ": 4 thrust_coefficient rotor_speed_max^2 = " + FormatNumber(thrust_max) +
                                " N (must exceed mass g = " + FormatNumber(v.mass * 9.81) + " N)");
  }
  return v;
}

RoadSpec ParseRoad(const Reader& r, const YAML::Node& node) {
  const MapView m(r, node, "road",
                  {"centreline", "altitude", "speed", "lateral_spacing", "footprint_width", "width", "max_turn_deg"});
  RoadSpec road;
  const auto points = r.List(m.Require("centreline"), m.Path("centreline"));
  if (points.size() < 2) r.Fail(m.Path("centreline"), ": expected at least 2 points [x, y], got " + std::to_string(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string path = Index(m.Path("centreline"), i);
    if (!points[i].IsSequence() || points[i].size() != 2) {
      r.Fail(path, ": expected a ground point [x, y] (the sweep height is road.altitude), got " +
                       (points[i].IsSequence() ? std::to_string(points[i].size()) + " numbers" : Describe(points[i])));
    }
    const Eigen::Vector2d p(r.Number(points[i][0], Index(path, 0), kCoordinate),
                            r.Number(points[i][1], Index(path, 1), kCoordinate));
    if (i > 0 && (p - road.centreline.back()).norm() < 1e-3) {
      r.Fail(path, " = [" + FormatNumber(p.x()) + ", " + FormatNumber(p.y()) + "] (repeats the previous point)");
    }
    road.centreline.push_back(p);
  }
  m.Number("altitude", road.altitude, kCoordinate);
  m.Number("speed", road.speed, kPositive);
  m.Number("lateral_spacing", road.lateral_spacing, kPositive);
  m.Number("footprint_width", road.footprint_width, kPositive);
  m.Number("width", road.width, kNonNegative);
  m.Number("max_turn_deg", road.max_turn_deg, Bound{0.0, true, 170.0, false});
  for (std::size_t k = 1; k + 1 < road.centreline.size(); ++k) {
    const double turn = std::abs(std::atan2(RoadDirection(road, k - 1).x() * RoadDirection(road, k).y() -
                                                RoadDirection(road, k - 1).y() * RoadDirection(road, k).x(),
                                            RoadDirection(road, k - 1).dot(RoadDirection(road, k)))) *
                        180.0 / 3.14159265358979323846;
    if (turn > road.max_turn_deg) {
      r.Fail(Index(m.Path("centreline"), k), ": the road turns " + FormatNumber(std::round(turn * 10.0) / 10.0) +
                                                 " deg here (must be <= road.max_turn_deg = " +
                                                 FormatNumber(road.max_turn_deg) + ")");
    }
  }
  return road;
}

std::vector<PointOfInterestSpec> ParsePointsOfInterest(const Reader& r, const YAML::Node& node,
                                                       const std::set<std::uint16_t>& vehicle_ids) {
  std::vector<PointOfInterestSpec> out;
  std::map<std::uint16_t, std::size_t> seen;
  const auto items = r.List(node, "points_of_interest");
  for (std::size_t i = 0; i < items.size(); ++i) {
    const MapView m(r, items[i], Index("points_of_interest", i), {"id", "vehicle", "position", "radius"});
    PointOfInterestSpec p;
    p.id = static_cast<std::uint16_t>(r.Integer(m.Require("id"), m.Path("id"), 1, 65535));
    const auto [it, inserted] = seen.emplace(p.id, i);
    if (!inserted) {
      r.FailValue(m.Path("id"), m.Get("id"),
                  "must be unique: points_of_interest[" + std::to_string(it->second) + "] has it too");
    }
    p.vehicle = static_cast<std::uint16_t>(r.Integer(m.Require("vehicle"), m.Path("vehicle"), 1, 65535));
    if (vehicle_ids.count(p.vehicle) == 0) r.FailValue(m.Path("vehicle"), m.Get("vehicle"), "no vehicle has this id");
    p.position = r.Vector3(m.Require("position"), m.Path("position"), kCoordinate);
    m.Number("radius", p.radius, kPositive);
    out.push_back(p);
  }
  return out;
}

// Derives each vehicle's goal from its lane; a goal the file gives must agree with it.
void ApplyRoad(const Reader& r, Mission& mission, const std::vector<YAML::Node>& vehicles) {
  const RoadSpec& road = *mission.road;
  if (road.lateral_spacing < mission.E_d) {
    r.Fail("road.lateral_spacing", " = " + FormatNumber(road.lateral_spacing) +
                                       " (must be >= mission.separation.planning = " + FormatNumber(mission.E_d) +
                                       ": side-by-side lanes are planned E_d apart)");
  }
  const std::size_t n = mission.vehicles.size();
  if (road.width > 0.0 && (n - 1) * road.lateral_spacing + road.footprint_width < road.width) {
    r.Fail("road.width", " = " + FormatNumber(road.width) + " (the " + std::to_string(n) +
                             " lanes' footprints span only (N-1) lateral_spacing + footprint_width = " +
                             FormatNumber((n - 1) * road.lateral_spacing + road.footprint_width) + " m)");
  }
  const Eigen::Vector2d direction = RoadDirection(road, 0);
  const double course = std::atan2(direction.y(), direction.x()) * 180.0 / 3.14159265358979323846;
  for (std::size_t i = 0; i < n; ++i) {
    VehicleSpec& v = mission.vehicles[i];
    const std::string path = Index("vehicles", i);
    if (!v.route.empty()) r.Fail(Key(path, "route"), ": a road-search mission derives every path from road: (no route)");
    BoundaryState lane;
    lane.position = LaneStart(road, LaneOffset(road, i, n));
    lane.speed = road.speed;
    lane.course_deg = course;
    lane.flight_path_deg = 0.0;
    lane.zero_acceleration = true;
    const YAML::Node node = vehicles[i].IsMap() ? vehicles[i]["goal"] : YAML::Node();
    if (node.IsDefined() && !node.IsNull()) {
      const auto vector = [](const Eigen::Vector3d& p) {
        return "[" + FormatNumber(p.x()) + ", " + FormatNumber(p.y()) + ", " + FormatNumber(p.z()) + "]";
      };
      if ((v.goal.position - lane.position).norm() > 1e-3) {
        r.Fail(Key(path, "goal.position"), " = " + vector(v.goal.position) + " (must be the start of its lane, " +
                                               vector(lane.position) + ", or absent: road.centreline[0] + " +
                                               FormatNumber(LaneOffset(road, i, n)) + " m to the left, at road.altitude)");
      }
      if (std::abs(v.goal.speed - lane.speed) > 1e-9) {
        r.Fail(Key(path, "goal.speed"), " = " + FormatNumber(v.goal.speed) + " (must be road.speed = " +
                                            FormatNumber(road.speed) + ", or absent)");
      }
      if (v.goal.course_deg && std::abs(std::remainder(*v.goal.course_deg - course, 360.0)) > 1e-6) {
        r.Fail(Key(path, "goal.course"), " = " + FormatNumber(*v.goal.course_deg) + " (must be the road's heading " +
                                             FormatNumber(course) + " deg, or absent)");
      }
    }
    if (lane.speed > v.limits.v_d_max) {
      r.Fail("road.speed", " = " + FormatNumber(road.speed) + " (must be <= vehicles[" + std::to_string(i) +
                               "].limits.v_d_max = " + FormatNumber(v.limits.v_d_max) + ")");
    }
    v.goal = lane;
  }
}

Mission Parse(const Reader& r, const YAML::Node& root, const std::filesystem::path& origin) {
  const MapView top(r, root, "",
                    {"mission", "vehicles", "network", "road", "points_of_interest", "obstacles", "disturbances",
                     "avoidance", "tasks", "simulation", "airframe", "vehicle_model", "autopilot",
                     "path_following", "coordination", "security", "dds"});
  Mission mission;
  mission.file = std::filesystem::absolute(origin).lexically_normal();

  const MapView m(r, top.Get("mission"), "mission", {"name", "deconfliction", "separation", "cost", "plan"});
  if (m.Has("name")) mission.name = r.String(m.Get("name"), m.Path("name"));
  if (m.Has("deconfliction")) {
    mission.deconfliction = r.Choice(m.Get("deconfliction"), m.Path("deconfliction"), {"temporal", "spatial"}) == 0
                                ? Deconfliction::kTemporal
                                : Deconfliction::kSpatial;
  }
  const MapView separation(r, m.Get("separation"), m.Path("separation"), {"planning", "required"});
  separation.Number("planning", mission.E_d, kPositive);
  separation.Number("required", mission.E, kPositive);
  if (!(mission.E_d >= mission.E)) {
    r.Fail(separation.Path("planning"), " = " + FormatNumber(mission.E_d) + " (must be >= required = " +
                                            FormatNumber(mission.E) + ")");
  }
  if (m.Has("cost")) {
    mission.cost = r.Choice(m.Get("cost"), m.Path("cost"), {"length", "time"}) == 0 ? Cost::kLength : Cost::kTime;
  }
  if (m.Has("plan")) {
    const std::string plan = r.String(m.Get("plan"), m.Path("plan"));
    if (plan.empty()) r.Fail(m.Path("plan"), ": expected a file name, got an empty string");
    mission.plan = (mission.file.parent_path() / plan).lexically_normal();
  }

  const auto vehicles = r.List(top.Require("vehicles"), "vehicles");
  if (vehicles.empty()) r.Fail("vehicles", ": must list at least one vehicle");
  std::map<std::uint16_t, std::size_t> seen;
  std::set<std::uint16_t> ids;
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const std::string path = Index("vehicles", i);
    VehicleSpec v = ParseVehicle(r, vehicles[i], path, top.Has("road"));
    const auto [it, inserted] = seen.emplace(v.id, i);
    if (!inserted) {
      r.Fail(Key(path, "id"), " = " + std::to_string(v.id) + " (must be unique: vehicles[" +
                                  std::to_string(it->second) + "] has it too)");
    }
    ids.insert(v.id);
    mission.vehicles.push_back(std::move(v));
  }

  mission.network = ParseNetwork(r, top.Get("network"), ids);
  if (top.Has("road")) {
    mission.road = ParseRoad(r, top.Get("road"));
    ApplyRoad(r, mission, vehicles);
  }
  mission.points_of_interest = ParsePointsOfInterest(r, top.Get("points_of_interest"), ids);
  if (!mission.points_of_interest.empty() && !mission.road) {
    r.Fail("points_of_interest", ": needs a road: (a vehicle leaves its sweep lane to inspect one)");
  }
  mission.obstacles = ParseObstacles(r, top.Get("obstacles"));
  mission.disturbances = ParseDisturbances(r, top.Get("disturbances"), ids);

  ParseAvoidance(r, top.Get("avoidance"), &mission.avoidance, &mission.obstacle_sensing);
  // A detour may move a vehicle Δp off its plan without telling the others: the plan's margin
  // must cover it (the article's E_d ≥ E + Δp).
  if (!mission.obstacles.empty() && mission.avoidance.enabled &&
      !(mission.E_d >= mission.E + mission.avoidance.max_deviation.position - 1e-12)) {
    r.Fail("avoidance.max_deviation.position", " = " + FormatNumber(mission.avoidance.max_deviation.position) +
                                                   " (must be <= mission.separation.planning - required = " +
                                                   FormatNumber(mission.E_d - mission.E) +
                                                   ": a detour must keep E from the others)");
  }

  mission.simulation = ParseSimulation(r, top.Get("simulation"));
  if (const double period = mission.network.send_period; period > 0.0) {
    const double dt = mission.simulation.dt_ctrl;
    const double ticks = period / dt;
    if (ticks < 1.0 - 1e-9 || std::abs(ticks - std::round(ticks)) > 1e-6 * ticks) {
      r.Fail("network.send_period", " = " + FormatNumber(period) + " (must be a whole number of control periods, " +
                                        "simulation.dt_ctrl = " + FormatNumber(dt) + ")");
    }
    // The oldest message a receiver may hold: one send period, the network's delay and the tick
    // it travels. A neighbour must not time out between two of its messages.
    const double oldest = period + (mission.network.delay_ticks + 1) * dt;
    if (!(oldest < mission.network.neighbor_timeout)) {
      r.Fail("network.send_period", " = " + FormatNumber(period) + " (with delay_ticks = " +
                                        std::to_string(mission.network.delay_ticks) + " a message can be " +
                                        FormatNumber(oldest) + " s old: must be < network.neighbor_timeout = " +
                                        FormatNumber(mission.network.neighbor_timeout) + ")");
    }
  }
  mission.airframe = ParseAirframe(r, top.Get("airframe"));
  mission.vehicle_model = ParseVehicleModel(r, top.Get("vehicle_model"), mission.airframe);
  // A vehicle's own airframe (a heterogeneous fleet) starts from the fleet's.
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const YAML::Node own = vehicles[i].IsMap() ? vehicles[i]["airframe"] : YAML::Node();
    mission.vehicles[i].airframe = ParseAirframe(r, own, Index("vehicles", i) + ".airframe", mission.airframe);
  }
  mission.autopilot = ParseAutopilot(r, top.Get("autopilot"));
  mission.path_following = ParseSettings<PathFollowingSpec>(r, top.Get("path_following"), "path_following");
  mission.coordination = ParseSettings<CoordinationSpec>(r, top.Get("coordination"), "coordination");
  mission.tasks = ParseSettings<vehicle::TaskSettings>(r, top.Get("tasks"), "tasks");
  if (top.Has("security")) {
    const MapView security(r, top.Get("security"), "security", {"pki"});
    const std::string pki = r.String(security.Require("pki"), security.Path("pki"));
    if (pki.empty()) {
      r.Fail(security.Path("pki"), ": expected a directory (scripts/make_fleet_pki.sh makes one), got an empty string");
    }
    mission.security_pki = (mission.file.parent_path() / pki).lexically_normal();
  }
  if (top.Has("dds")) {
    const MapView dds(r, top.Get("dds"), "dds", {"profile"});
    const std::string profile = r.String(dds.Require("profile"), dds.Path("profile"));
    if (profile.empty()) {
      r.Fail(dds.Path("profile"), ": expected a profile set of config/dds/fleet.xml (e.g. ros2, shm), got an empty string");
    }
    mission.dds_profile = profile;
  }
  return mission;
}

}  // namespace

double LaneOffset(const RoadSpec& road, std::size_t index, std::size_t count) {
  return (static_cast<double>(index) - 0.5 * static_cast<double>(count - 1)) * road.lateral_spacing;
}

Eigen::Vector2d RoadDirection(const RoadSpec& road, std::size_t leg) {
  return (road.centreline[leg + 1] - road.centreline[leg]).normalized();
}

Eigen::Vector2d LeftNormal(const Eigen::Vector2d& direction) { return {-direction.y(), direction.x()}; }

Eigen::Vector3d LaneStart(const RoadSpec& road, double offset) {
  const Eigen::Vector2d p = road.centreline.front() + offset * LeftNormal(RoadDirection(road, 0));
  return {p.x(), p.y(), road.altitude};
}

Eigen::Vector3d LaneEnd(const RoadSpec& road, double offset) {
  const Eigen::Vector2d p = road.centreline.back() + offset * LeftNormal(RoadDirection(road, road.centreline.size() - 2));
  return {p.x(), p.y(), road.altitude};
}

const VehicleSpec* Mission::FindVehicle(std::uint16_t id) const {
  for (const VehicleSpec& v : vehicles) {
    if (v.id == id) return &v;
  }
  return nullptr;
}

std::string ToString(Deconfliction deconfliction) {
  return deconfliction == Deconfliction::kTemporal ? "temporal" : "spatial";
}

std::string ToString(Cost cost) { return cost == Cost::kLength ? "length" : "time"; }

std::string ToString(ClockMode mode) { return mode == ClockMode::kLockstep ? "lockstep" : "realtime"; }

Mission ParseMission(const std::string& yaml_text, const std::filesystem::path& origin) {
  const Reader reader(origin.string());
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    // yaml-cpp marks count from 0.
    throw MissionError(origin.string() + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) +
                       ", column " + std::to_string(e.mark.column + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw MissionError(origin.string() + ": cannot read YAML: " + e.msg);
  }
  if (root.IsNull()) throw MissionError(origin.string() + ": the file is empty (vehicles are required)");
  try {
    return Parse(reader, root, origin);
  } catch (const YAML::Exception& e) {
    // Not expected (every access is checked), but never let a yaml-cpp message escape unlabelled.
    throw MissionError(origin.string() + ": " + e.msg);
  }
}

Mission LoadMission(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    throw MissionError(file.string() + ": cannot open (is a directory)");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw MissionError(file.string() + ": cannot open (" + std::strerror(errno) + ")");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw MissionError(file.string() + ": cannot read");
  return ParseMission(text.str(), file);
}

}  // namespace fleet::mission
