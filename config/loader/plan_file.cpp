#include "config/loader/plan_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

namespace fleet::mission {

namespace {

using Json = nlohmann::json;

constexpr const char* kFormat = "fleet-plan/1";
// Every vehicle's plan must end at the same planning time (docs/file_formats.md).
constexpr double kDurationTolerance = 1e-6;  // [s]

std::string Index(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }
std::string Key(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

std::string FormatNumber(double value) {
  // Shortest text that reads back as the same double, fixed or scientific, whichever is shorter.
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string FormatPoint(const Eigen::Vector3d& p) {
  return "(" + FormatNumber(p.x()) + ", " + FormatNumber(p.y()) + ", " + FormatNumber(p.z()) + ")";
}

std::string Describe(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::object: return "an object";
    case Json::value_t::array: return "an array";
    case Json::value_t::string: return "a string";
    case Json::value_t::boolean: return "a boolean";
    case Json::value_t::binary: return "binary data";
    case Json::value_t::discarded: return "nothing";
    default: return "a number";
  }
}

// A value as a message quotes it: a scalar as JSON (a long string cut short), an array or an
// object only named. Dumping those whole recursed once per nesting level: a "format" of 40000
// nested arrays overflowed the stack (found by fuzz_plan_file).
std::string Shown(const Json& value) {
  constexpr std::size_t kLongest = 80;
  if (value.is_array() || value.is_object()) return Describe(value);
  std::string text = value.dump(-1, ' ', false, Json::error_handler_t::replace);
  if (text.size() > kLongest) text = text.substr(0, kLongest) + "...";
  return text;
}

/// Typed access to a parsed plan; every failure throws a PlanError naming origin and JSON path.
class Reader {
 public:
  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& what) const {
    throw PlanError(origin_ + ": " + (path.empty() ? std::string("document") : path) + what);
  }

  void ExpectObject(const Json& value, const std::string& path) const {
    if (!value.is_object()) Fail(path, ": expected an object, got " + Describe(value));
  }
  const Json& Require(const Json& object, const std::string& path, const char* key) const {
    const auto it = object.find(key);
    if (it == object.end()) Fail(Key(path, key), ": missing (required)");
    return *it;
  }
  const Json* Optional(const Json& object, const char* key) const {
    const auto it = object.find(key);
    return it == object.end() ? nullptr : &*it;
  }

  double Number(const Json& value, const std::string& path) const {
    if (!value.is_number()) Fail(path, ": expected a number, got " + Describe(value));
    const double x = value.get<double>();
    if (!std::isfinite(x)) Fail(path, " = " + Shown(value) + " (must be finite)");
    return x;
  }
  double NonNegative(const Json& value, const std::string& path) const {
    const double x = Number(value, path);
    if (x < 0.0) Fail(path, " = " + Shown(value) + " (must be >= 0)");
    return x;
  }
  double Positive(const Json& value, const std::string& path) const {
    const double x = Number(value, path);
    if (!(x > 0.0)) Fail(path, " = " + Shown(value) + " (must be > 0)");
    return x;
  }
  std::uint16_t Id(const Json& value, const std::string& path) const {
    if (!value.is_number()) Fail(path, ": expected an integer, got " + Describe(value));
    const double x = value.get<double>();
    if (!(x >= 1.0 && x <= 65535.0) || x != std::floor(x)) {
      Fail(path, " = " + Shown(value) + " (must be an integer in [1, 65535])");
    }
    return static_cast<std::uint16_t>(x);
  }
  bool Bool(const Json& value, const std::string& path) const {
    if (!value.is_boolean()) Fail(path, ": expected true or false, got " + Describe(value));
    return value.get<bool>();
  }
  std::string String(const Json& value, const std::string& path) const {
    if (!value.is_string()) Fail(path, ": expected a string, got " + Describe(value));
    return value.get<std::string>();
  }
  const Json& Array(const Json& value, const std::string& path, const std::string& what) const {
    if (!value.is_array()) Fail(path, ": expected " + what + ", got " + Describe(value));
    return value;
  }
  /// Exactly n numbers.
  template <std::size_t N>
  std::array<double, N> Numbers(const Json& value, const std::string& path) const {
    const std::string what = std::to_string(N) + " numbers";
    Array(value, path, what);
    if (value.size() != N) Fail(path, ": expected " + what + ", got " + std::to_string(value.size()));
    std::array<double, N> out{};
    for (std::size_t k = 0; k < N; ++k) out[k] = Number(value[k], Index(path, k));
    return out;
  }

 private:
  std::string origin_;
};

planner::Segment ParseSegment(const Reader& r, const Json& value, const std::string& path) {
  r.ExpectObject(value, path);
  planner::Segment segment;
  segment.duration = r.Number(r.Require(value, path, "duration"), Key(path, "duration"));
  const std::string spatial_path = Key(path, "spatial");
  const Json& spatial = r.Require(value, path, "spatial");
  r.Array(spatial, spatial_path, "6 points");
  if (spatial.size() != 6) r.Fail(spatial_path, ": expected 6 points, got " + std::to_string(spatial.size()));
  for (std::size_t k = 0; k < 6; ++k) {
    const auto p = r.Numbers<3>(spatial[k], Index(spatial_path, k));
    segment.spatial[k] = Eigen::Vector3d(p[0], p[1], p[2]);
  }
  segment.timing = r.Numbers<3>(r.Require(value, path, "timing"), Key(path, "timing"));
  if (auto why = planner::CheckSegment(segment)) r.Fail(path, ": " + *why);
  return segment;
}

VehiclePlan ParseVehicle(const Reader& r, const Json& value, const std::string& path) {
  r.ExpectObject(value, path);
  VehiclePlan vehicle;
  vehicle.id = r.Id(r.Require(value, path, "id"), Key(path, "id"));
  const std::string limits_path = Key(path, "limits");
  const Json& limits = r.Require(value, path, "limits");
  r.ExpectObject(limits, limits_path);
  vehicle.limits.v_d_max = r.Positive(r.Require(limits, limits_path, "v_d_max"), Key(limits_path, "v_d_max"));
  vehicle.limits.a_d_max = r.Positive(r.Require(limits, limits_path, "a_d_max"), Key(limits_path, "a_d_max"));
  const std::string segments_path = Key(path, "segments");
  const Json& segments = r.Array(r.Require(value, path, "segments"), segments_path, "a list of segments");
  for (std::size_t s = 0; s < segments.size(); ++s) {
    vehicle.segments.push_back(ParseSegment(r, segments[s], Index(segments_path, s)));
  }
  if (value.contains("detours")) {
    const std::string detours_path = Key(path, "detours");
    const Json& detours = r.Array(value.at("detours"), detours_path, "a list of detours");
    for (std::size_t d = 0; d < detours.size(); ++d) {
      const std::string detour_path = Index(detours_path, d);
      r.ExpectObject(detours[d], detour_path);
      planner::Detour detour;
      detour.start = r.Number(r.Require(detours[d], detour_path, "start"), Key(detour_path, "start"));
      detour.duration = r.Number(r.Require(detours[d], detour_path, "duration"), Key(detour_path, "duration"));
      const std::string offset_path = Key(detour_path, "offset");
      const Json& offset = r.Array(r.Require(detours[d], detour_path, "offset"), offset_path, "a list of points");
      detour.offset.resize(3, static_cast<Eigen::Index>(offset.size()));
      for (std::size_t k = 0; k < offset.size(); ++k) {
        const auto q = r.Numbers<3>(offset[k], Index(offset_path, k));
        detour.offset.col(static_cast<Eigen::Index>(k)) = Eigen::Vector3d(q[0], q[1], q[2]);
      }
      if (const Json* leg = r.Optional(detours[d], "leg")) detour.leg = r.Bool(*leg, Key(detour_path, "leg"));
      vehicle.detours.push_back(std::move(detour));
    }
  }
  if (auto why = vehicle.trajectory().Check()) r.Fail(segments_path, ": " + *why);
  return vehicle;
}

PlanStatus ParseStatus(const Reader& r, const Json& value, const std::string& path) {
  const std::string text = r.String(value, path);
  for (PlanStatus s : {PlanStatus::kOptimal, PlanStatus::kFeasible, PlanStatus::kInfeasible, PlanStatus::kError}) {
    if (text == ToString(s)) return s;
  }
  r.Fail(path, " = " + Shown(value) + " (must be one of: optimal, feasible, infeasible, error)");
}

// One JSON number, shortest text that reads back to the same double.
std::string Dump(double x, const std::string& path) {
  if (!std::isfinite(x)) throw PlanError("plan to write: " + path + " = " + FormatNumber(x) + " (must be finite)");
  return Json(x).dump();
}

std::string DumpString(const std::string& s) {
  // A message quoting solver output may hold invalid UTF-8: replace it rather than fail the write.
  return Json(s).dump(-1, ' ', false, Json::error_handler_t::replace);
}

// Drops nlohmann's "[json.exception.parse_error.N] " prefix; the rest names line and column.
std::string WithoutExceptionId(std::string what) {
  const auto close = what.find("] ");
  if (what.rfind("[json.exception", 0) == 0 && close != std::string::npos) what = what.substr(close + 2);
  return what;
}

}  // namespace

std::string ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOptimal: return "optimal";
    case PlanStatus::kFeasible: return "feasible";
    case PlanStatus::kInfeasible: return "infeasible";
    case PlanStatus::kError: break;
  }
  return "error";
}

const VehiclePlan* FleetPlan::Find(std::uint16_t id) const {
  for (const VehiclePlan& v : vehicles) {
    if (v.id == id) return &v;
  }
  return nullptr;
}

FleetPlan ParsePlan(const std::string& json_text, const std::string& origin) {
  const Reader r(origin);
  Json root;
  try {
    root = Json::parse(json_text);
  } catch (const Json::parse_error& e) {
    throw PlanError(origin + ": JSON syntax error: " + WithoutExceptionId(e.what()));
  } catch (const Json::exception& e) {  // e.g. a number too large for a double
    throw PlanError(origin + ": cannot read JSON: " + WithoutExceptionId(e.what()));
  }
  r.ExpectObject(root, "");

  const Json& format = r.Require(root, "", "format");
  if (!format.is_string() || format.get<std::string>() != kFormat) {
    r.Fail("format", " = " + Shown(format) + " (expected \"" + kFormat + "\")");
  }
  FleetPlan plan;
  plan.status = ParseStatus(r, r.Require(root, "", "status"), "status");
  if (const Json* v = r.Optional(root, "message")) plan.message = r.String(*v, "message");
  if (const Json* v = r.Optional(root, "solve_time_s")) plan.solve_time_s = r.NonNegative(*v, "solve_time_s");
  if (const Json* v = r.Optional(root, "deconfliction")) {
    const std::string text = r.String(*v, "deconfliction");
    if (text == "temporal") {
      plan.deconfliction = Deconfliction::kTemporal;
    } else if (text == "spatial") {
      plan.deconfliction = Deconfliction::kSpatial;
    } else {
      r.Fail("deconfliction", " = " + Shown(*v) + " (must be one of: temporal, spatial)");
    }
  }
  if (const Json* v = r.Optional(root, "min_separation")) plan.min_separation = r.NonNegative(*v, "min_separation");

  const Json& vehicles = r.Array(r.Require(root, "", "vehicles"), "vehicles", "a list of vehicles");
  std::map<std::uint16_t, std::size_t> seen;
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const std::string path = Index("vehicles", i);
    VehiclePlan vehicle = ParseVehicle(r, vehicles[i], path);
    const auto [it, inserted] = seen.emplace(vehicle.id, i);
    if (!inserted) {
      r.Fail(Key(path, "id"), " = " + std::to_string(vehicle.id) + " (must be unique: vehicles[" +
                                  std::to_string(it->second) + "] has it too)");
    }
    plan.vehicles.push_back(std::move(vehicle));
  }
  return plan;
}

FleetPlan ReadPlan(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw PlanError(file.string() + ": cannot open (is a directory)");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw PlanError(file.string() + ": cannot open (" + std::strerror(errno) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw PlanError(file.string() + ": cannot read");
  return ParsePlan(text.str(), file.string());
}

std::string PlanToJson(const FleetPlan& plan) {
  // Laid out by hand so that a segment is one line; numbers and strings still go through the
  // JSON library, whose shortest round-trip number format makes a read-back exact.
  std::string out = "{\n";
  out += "  \"format\": " + DumpString(kFormat) + ",\n";
  out += "  \"status\": " + DumpString(ToString(plan.status)) + ",\n";
  out += "  \"message\": " + DumpString(plan.message) + ",\n";
  out += "  \"solve_time_s\": " + Dump(plan.solve_time_s, "solve_time_s") + ",\n";
  out += "  \"deconfliction\": " + DumpString(ToString(plan.deconfliction)) + ",\n";
  out += "  \"min_separation\": " + Dump(plan.min_separation, "min_separation") + ",\n";
  out += "  \"vehicles\": [";
  for (std::size_t i = 0; i < plan.vehicles.size(); ++i) {
    const VehiclePlan& v = plan.vehicles[i];
    const std::string path = Index("vehicles", i);
    out += i == 0 ? "\n" : ",\n";
    out += "    {\"id\": " + std::to_string(v.id) + ", \"limits\": {\"v_d_max\": " +
           Dump(v.limits.v_d_max, path + ".limits.v_d_max") + ", \"a_d_max\": " +
           Dump(v.limits.a_d_max, path + ".limits.a_d_max") + "},\n     \"segments\": [";
    for (std::size_t s = 0; s < v.segments.size(); ++s) {
      const planner::Segment& seg = v.segments[s];
      const std::string seg_path = Index(path + ".segments", s);
      out += s == 0 ? "\n" : ",\n";
      out += "      {\"duration\": " + Dump(seg.duration, seg_path + ".duration") + ", \"spatial\": [";
      for (std::size_t k = 0; k < 6; ++k) {
        const std::string p = Index(seg_path + ".spatial", k);
        out += (k == 0 ? "[" : ", [") + Dump(seg.spatial[k].x(), p) + ", " + Dump(seg.spatial[k].y(), p) + ", " +
               Dump(seg.spatial[k].z(), p) + "]";
      }
      out += "], \"timing\": [";
      for (std::size_t k = 0; k < 3; ++k) {
        out += (k == 0 ? "" : ", ") + Dump(seg.timing[k], Index(seg_path + ".timing", k));
      }
      out += "]}";
    }
    out += v.segments.empty() ? "]" : "\n     ]";
    if (!v.detours.empty()) {
      out += ",\n     \"detours\": [";
      for (std::size_t d = 0; d < v.detours.size(); ++d) {
        const planner::Detour& detour = v.detours[d];
        const std::string detour_path = Index(path + ".detours", d);
        out += d == 0 ? "\n" : ",\n";
        out += "      {\"start\": " + Dump(detour.start, detour_path + ".start") + ", \"duration\": " +
               Dump(detour.duration, detour_path + ".duration") + ", \"offset\": [";
        for (Eigen::Index k = 0; k < detour.offset.cols(); ++k) {
          const std::string q = Index(detour_path + ".offset", static_cast<std::size_t>(k));
          out += (k == 0 ? "[" : ", [") + Dump(detour.offset(0, k), q) + ", " + Dump(detour.offset(1, k), q) + ", " +
                 Dump(detour.offset(2, k), q) + "]";
        }
        out += detour.leg ? "], \"leg\": true}" : "]}";
      }
      out += "\n     ]";
    }
    out += "}";
  }
  out += plan.vehicles.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

void WritePlan(const FleetPlan& plan, const std::filesystem::path& file) {
  const std::string text = PlanToJson(plan);
  // Written beside the target (same file system) and renamed over it, so a reader never sees
  // a half-written plan. Pid and counter keep concurrent writers apart.
  static std::atomic<unsigned> counter{0};
  std::filesystem::path temp = file;
  temp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw PlanError(file.string() + ": cannot write (" + std::strerror(errno) + ")");
    out << text;
    out.flush();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(temp, ignored);
      throw PlanError(file.string() + ": cannot write (write failed)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(temp, file, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    throw PlanError(file.string() + ": cannot write (" + ec.message() + ")");
  }
}

namespace {

// The checks of one vehicle's plan entry against its mission entry (CheckPlanAgainstMission,
// CheckReceivedPlan): Trajectory::Check, then its points; false when the trajectory is unusable.
bool CheckVehicleEntry(const VehiclePlan& entry, const VehicleSpec& spec, const Mission& mission,
                       std::vector<std::string>& problems) {
  const std::string name = "vehicle " + std::to_string(spec.id);
  if (auto why = entry.trajectory().Check()) {
    problems.push_back(name + ": " + *why);
    return false;
  }
  const auto check_point = [&](const Eigen::Vector3d& planned, const Eigen::Vector3d& wanted,
                               const std::string& what, const std::string& against) {
    const double miss = (planned - wanted).norm();
    if (!(miss <= kBoundaryTolerance)) {
      problems.push_back(name + ": " + what + " " + FormatPoint(planned) + " is " + FormatNumber(miss) +
                         " m from " + against + " " + FormatPoint(wanted));
    }
  };
  check_point(entry.segments.front().spatial[0], spec.start.position, "first point", "start.position");
  check_point(entry.segments.front().spatial[5], spec.goal.position, "end of segment 0", "goal.position");
  if (!spec.route.empty()) {
    check_point(entry.segments.back().spatial[5], spec.route.back(), "last point", "the last route point");
  }
  if (mission.road) {
    const std::size_t index = static_cast<std::size_t>(&spec - mission.vehicles.data());
    check_point(entry.segments.back().spatial[5],
                LaneEnd(*mission.road, LaneOffset(*mission.road, index, mission.vehicles.size())), "last point",
                "the end of its road lane");
  }
  return true;
}

}  // namespace

std::vector<std::string> CheckPlanAgainstMission(const FleetPlan& plan, const Mission& mission) {
  std::vector<std::string> problems;
  for (const VehiclePlan& v : plan.vehicles) {
    if (mission.FindVehicle(v.id) == nullptr) {
      problems.push_back("plan vehicle " + std::to_string(v.id) + ": not in the mission");
    }
  }
  const VehiclePlan* reference = nullptr;  // first good plan: the duration every other must match
  for (const VehicleSpec& spec : mission.vehicles) {
    const std::string name = "vehicle " + std::to_string(spec.id);
    std::size_t entries = 0;
    const VehiclePlan* entry = nullptr;
    for (const VehiclePlan& v : plan.vehicles) {
      if (v.id == spec.id) {
        ++entries;
        if (entry == nullptr) entry = &v;
      }
    }
    if (entries == 0) {
      problems.push_back(name + ": no plan entry");
      continue;
    }
    if (entries > 1) problems.push_back(name + ": " + std::to_string(entries) + " plan entries (expected one)");

    const std::size_t before = problems.size();
    if (!CheckVehicleEntry(*entry, spec, mission, problems)) continue;
    if (reference == nullptr) {
      reference = entry;
    } else {
      const double expected = planner::Trajectory(reference->segments).duration();
      const double duration = entry->trajectory().duration();
      if (std::abs(duration - expected) > kDurationTolerance) {
        // Reported before the entry's point problems, as it always was.
        problems.insert(problems.begin() + static_cast<std::ptrdiff_t>(before),
                        name + ": total duration " + FormatNumber(duration) + " s differs from vehicle " +
                            std::to_string(reference->id) + "'s " + FormatNumber(expected) + " s");
      }
    }
  }
  return problems;
}

std::optional<std::string> CheckReceivedPlan(const VehiclePlan& plan, const Mission& mission) {
  const VehicleSpec* spec = mission.FindVehicle(plan.id);
  if (spec == nullptr) return "vehicle " + std::to_string(plan.id) + ": not in the mission";
  const std::string name = "vehicle " + std::to_string(plan.id);
  const double slack = 1.0 + kLimitsRelativeTolerance;
  if (!(plan.limits.v_d_max <= spec->limits.v_d_max * slack && plan.limits.a_d_max <= spec->limits.a_d_max * slack)) {
    return name + ": limits v_d_max " + FormatNumber(plan.limits.v_d_max) + " m/s, a_d_max " +
           FormatNumber(plan.limits.a_d_max) + " m/s^2 exceed the mission's " + FormatNumber(spec->limits.v_d_max) +
           " m/s, " + FormatNumber(spec->limits.a_d_max) + " m/s^2";
  }
  std::vector<std::string> problems;
  CheckVehicleEntry(plan, *spec, mission, problems);
  if (!problems.empty()) return problems.front();
  return std::nullopt;
}

}  // namespace fleet::mission
