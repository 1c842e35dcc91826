#include "idl/transport/validate.hpp"

#include <bitset>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>

#include "idl/transport/conversions.hpp"
#include "planner/trajectory/trajectory_limits.hpp"

namespace fleet::dds_edge {

namespace {

constexpr double kQuaternionNormTolerance = 1e-3;  // sensors renormalise; larger means corrupt

bool Finite(const fleet::Vector3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

std::optional<std::string> CheckVector(const fleet::Vector3& v, const char* field) {
  if (!Finite(v)) return std::string(field) + " is not finite";
  return std::nullopt;
}

std::optional<std::string> CheckQuaternion(const fleet::Quaternion& q, const char* field) {
  const double n2 = q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z();
  if (!std::isfinite(n2)) return std::string(field) + " is not finite";
  if (std::abs(std::sqrt(n2) - 1.0) > kQuaternionNormTolerance) {
    std::ostringstream why;
    why << field << " has norm " << std::sqrt(n2) << " (must be 1)";
    return why.str();
  }
  return std::nullopt;
}

std::optional<std::string> CheckId(unsigned id, const char* field) {
  if (id == 0) return std::string(field) + " = 0 (ids start at 1)";
  return std::nullopt;
}

template <class State>
std::optional<std::string> CheckStateCommon(const State& s) {
  if (auto why = CheckId(s.vehicle_id(), "vehicle_id")) return why;
  if (auto why = CheckVector(s.p_W(), "p_W")) return why;
  if (auto why = CheckVector(s.v_W(), "v_W")) return why;
  if (auto why = CheckQuaternion(s.q_WB(), "q_WB")) return why;
  if (auto why = CheckVector(s.w_B(), "w_B")) return why;
  return std::nullopt;
}

// The value an enum member holds as it came off the wire: the generated deserializer casts any
// 32-bit value to the enum type, and reading such a value as the enum is undefined; its bytes are
// not. `value` must be the member itself (the generated const accessors return a copy, which reads
// it as the enum: hence the non-const accessors below, which return a reference and change nothing).
template <class Enum>
std::int64_t RawEnum(const Enum& value) {
  static_assert(sizeof(Enum) == sizeof(std::int32_t), "IDL enums are 32-bit");
  std::int32_t raw = 0;
  std::memcpy(&raw, &value, sizeof raw);
  return raw;
}

// Allocation-free (a tick is validated on the vehicle's tick path): one bit per 16-bit id.
template <class Sequence, class IdOf>
std::optional<std::string> CheckUniqueIds(const Sequence& items, IdOf id_of, const char* what) {
  std::bitset<std::numeric_limits<std::uint16_t>::max() + 1> seen;
  for (const auto& item : items) {
    const std::uint16_t id = id_of(item);
    if (seen.test(id)) return std::string(what) + " " + std::to_string(id) + " appears twice";
    seen.set(id);
  }
  return std::nullopt;
}

// A measured state or an obstacle track beyond these is corrupt (no multirotor, no obstacle the
// loader accepts gets there), and would overflow the control laws' arithmetic (an obstacle moving
// at 7.7e307 m/s, finite, made the tracker's prediction infinite: fuzz_sample_tick): position [m],
// velocity [m/s], body rate [rad/s], obstacle radius [m].
constexpr double kMaxMeasuredPosition = 1e8;
constexpr double kMaxMeasuredVelocity = 1e4;
constexpr double kMaxMeasuredRate = 1e4;
constexpr double kMaxObstacleRadius = 1e7;

bool Within(const fleet::Vector3& v, double bound) {
  return std::abs(v.x()) <= bound && std::abs(v.y()) <= bound && std::abs(v.z()) <= bound;
}

// Fault commands: the neighbour tables hold at most a few hundred ticks of delay; a time beyond
// this is no simulation's [s].
constexpr long kMaxFaultDelayTicks = 100000;
constexpr double kMaxFaultTime = 1e7;
// Task geometry: no mission spans more [m] (the world is a few km).
constexpr double kMaxCoordinate = 1e6;

constexpr std::size_t kMaxNeighboursUsed = 256;  // the fleet's size bound (sequence<..., 256> elsewhere)

std::optional<std::string> CheckGuidance(const fleet::GuidanceRecord& g) {
  if (!std::isfinite(g.t())) return std::string("t is not finite");
  if (!std::isfinite(g.gamma()) || !std::isfinite(g.gamma_dot()) || !std::isfinite(g.gamma_dot_d()) ||
      !std::isfinite(g.path_error()) || !std::isfinite(g.gamma_ddot()) || !std::isfinite(g.gamma_d()) ||
      !std::isfinite(g.gamma_ddot_d())) {
    return std::string("gamma, gamma_dot, gamma_ddot, gamma_d, gamma_dot_d, gamma_ddot_d or path_error is not finite");
  }
  const std::int64_t mode = RawEnum(const_cast<fleet::GuidanceRecord&>(g).mode());
  if (mode < fleet::MODE_WAITING || mode > fleet::MODE_FAILSAFE) return std::string("mode out of range");
  // Unbounded on the wire (a 256-element bound made every truth batch's preallocated buffers
  // 128 kB larger and cost 15-40 % of the lockstep real-time factor); bounded here.
  if (g.neighbours_used().size() > kMaxNeighboursUsed) return std::string("neighbours_used has more than 256 ids");
  if (auto why = CheckVector(g.p_c(), "p_c")) return why;
  return CheckVector(g.v_c(), "v_c");
}

std::optional<std::string> Prefixed(const std::string& prefix, std::optional<std::string> why) {
  if (why) return prefix + ": " + *why;
  return std::nullopt;
}

// A speed-adjustment request (PaceShare, or its flat copy in CoordinationState); origin 0: none.
std::optional<std::string> CheckPace(unsigned origin, double t0, double accel, double ramp, double hold) {
  if (origin == 0) return std::nullopt;
  if (!std::isfinite(t0) || !std::isfinite(accel) || !std::isfinite(ramp) || !std::isfinite(hold) || ramp < 0.0 ||
      hold < 0.0) {
    return std::string("pace request not finite, or a negative ramp or hold");
  }
  return std::nullopt;
}

std::optional<std::string> CheckPace(const fleet::PaceShare& p) {
  return CheckPace(p.origin(), p.t0(), p.accel(), p.ramp(), p.hold());
}

}  // namespace

std::optional<std::string> Validate(const fleet::Trajectory& sample) {
  if (auto why = CheckId(sample.vehicle_id(), "vehicle_id")) return why;
  if (!(sample.v_d_max() > 0.0) || !std::isfinite(sample.v_d_max()) || !(sample.a_d_max() > 0.0) ||
      !std::isfinite(sample.a_d_max())) {
    return std::string("limits v_d_max/a_d_max must be finite and > 0");
  }
  const planner::Trajectory trajectory = ToCore(sample);
  // Well-formed, of sane size, and nowhere faster or harder than the limits it states.
  return Prefixed("vehicle " + std::to_string(sample.vehicle_id()),
                  planner::CheckReceivedTrajectory(trajectory, sample.v_d_max(), sample.a_d_max()));
}

std::optional<std::string> Validate(const fleet::SimTick& sample) {
  if (!std::isfinite(sample.t()) || !std::isfinite(sample.mission_start())) return std::string("t is not finite");
  for (std::size_t i = 0; i < sample.states().size(); ++i) {
    if (auto why = CheckStateCommon(sample.states()[i])) {
      return "states[" + std::to_string(i) + "]: " + *why;
    }
    const fleet::MeasuredState& m = sample.states()[i];
    if (!Within(m.p_W(), kMaxMeasuredPosition) || !Within(m.v_W(), kMaxMeasuredVelocity) ||
        !Within(m.w_B(), kMaxMeasuredRate)) {
      return "states[" + std::to_string(i) + "]: position, velocity or rate beyond any multirotor's";
    }
    const fleet::RadioState& radio = sample.states()[i].radio();
    if (radio.valid() && (!std::isfinite(radio.gamma()) || !std::isfinite(radio.gamma_dot()) || radio.tick() >= sample.tick())) {
      return "states[" + std::to_string(i) + "]: radio state not finite or not of an earlier tick";
    }
    if (auto why = CheckPace(radio.pace())) return "states[" + std::to_string(i) + "]: radio: " + *why;
    for (std::size_t o = 0; o < sample.states()[i].obstacles().size(); ++o) {
      if (auto why = Validate(sample.states()[i].obstacles()[o])) {
        return "states[" + std::to_string(i) + "].obstacles[" + std::to_string(o) + "]: " + *why;
      }
    }
    // A measurement from the future, or of no time at all, cannot be aged.
    if (!std::isfinite(sample.states()[i].t_measured()) || sample.states()[i].t_measured() > sample.t()) {
      return "states[" + std::to_string(i) + "]: t_measured is not finite or after t";
    }
  }
  if (auto why = CheckUniqueIds(sample.live(), [](std::uint16_t id) { return id; }, "live vehicle")) return why;
  return CheckUniqueIds(sample.states(), [](const fleet::MeasuredState& m) { return m.vehicle_id(); }, "vehicle");
}

std::optional<std::string> Validate(const fleet::SimTruth& sample) {
  for (std::size_t i = 0; i < sample.states().size(); ++i) {
    const auto& s = sample.states()[i];
    auto why = CheckStateCommon(s);
    if (!why && !std::isfinite(s.t())) why = std::string("t is not finite");
    if (!why) why = CheckVector(s.a_W(), "a_W");
    if (!why && s.has_guidance()) why = Prefixed("guidance", CheckGuidance(s.guidance()));
    if (why) return "states[" + std::to_string(i) + "]: " + *why;
  }
  for (std::size_t i = 0; i < sample.obstacles().size(); ++i) {
    const auto& o = sample.obstacles()[i];
    auto why = CheckId(o.obstacle_id(), "obstacle_id");
    if (!why && !std::isfinite(o.t())) why = std::string("t is not finite");
    if (!why) why = CheckVector(o.p_W(), "p_W");
    if (!why) why = CheckVector(o.v_W(), "v_W");
    if (!why && !(std::isfinite(o.radius()) && o.radius() > 0.0)) why = std::string("radius must be finite and > 0");
    if (why) return "obstacles[" + std::to_string(i) + "]: " + *why;
  }
  return std::nullopt;
}

std::optional<std::string> Validate(const fleet::VehicleCommand& sample) {
  if (auto why = CheckId(sample.vehicle_id(), "vehicle_id")) return why;
  if (!std::isfinite(sample.thrust()) || sample.thrust() < 0.0) {
    return "thrust = " + std::to_string(sample.thrust()) + " (must be finite and >= 0)";
  }
  if (auto why = CheckVector(sample.w_B(), "w_B")) return why;
  const fleet::RadioState& radio = sample.radio();
  if (radio.valid() && (!std::isfinite(radio.gamma()) || !std::isfinite(radio.gamma_dot()) || radio.tick() != sample.tick())) {
    return std::string("radio state not finite or not of the command's tick");
  }
  if (auto why = CheckPace(radio.pace())) return "radio: " + *why;
  return Prefixed("guidance", CheckGuidance(sample.guidance()));
}

std::optional<std::string> Validate(const fleet::CoordinationState& sample) {
  if (auto why = CheckId(sample.sender(), "sender")) return why;
  if (!std::isfinite(sample.gamma()) || !std::isfinite(sample.gamma_dot()) ||
      !std::isfinite(sample.gamma_d()) || !std::isfinite(sample.gamma_dot_d())) {
    return std::string("gamma, gamma_dot, gamma_d or gamma_dot_d is not finite");
  }
  return CheckPace(sample.pace_origin(), sample.pace_t0(), sample.pace_accel(), sample.pace_ramp(), sample.pace_hold());
}

std::optional<std::string> Validate(const fleet::ObstacleTrack& sample) {
  if (auto why = CheckId(sample.obstacle_id(), "obstacle_id")) return why;
  if (!std::isfinite(sample.t())) return std::string("t is not finite");
  if (auto why = CheckVector(sample.p_W(), "p_W")) return why;
  if (auto why = CheckVector(sample.v_W(), "v_W")) return why;
  if (!std::isfinite(sample.radius()) || sample.radius() <= 0.0) return std::string("radius must be finite and > 0");
  if (!Within(sample.p_W(), kMaxMeasuredPosition) || !Within(sample.v_W(), kMaxMeasuredVelocity) ||
      !(sample.radius() <= kMaxObstacleRadius)) {
    return std::string("position, velocity or radius beyond any obstacle's");
  }
  return std::nullopt;
}

std::optional<std::string> Validate(const fleet::FaultCommand& sample) {
  if (!std::isfinite(sample.apply_at()) || sample.apply_at() > kMaxFaultTime) {
    return "apply_at = " + std::to_string(sample.apply_at()) + " (must be finite and <= 1e7 s)";
  }
  const std::int64_t kind = RawEnum(const_cast<fleet::FaultCommand&>(sample).kind());
  if (kind < fleet::FAULT_LOSS || kind > fleet::FAULT_DELAY) {
    return "kind = " + std::to_string(kind) + " (not a fault kind)";
  }
  if (sample.kind() == fleet::FAULT_TOPOLOGY) {
    const std::string topology = sample.topology().to_string();
    if (topology != "all_to_all" && topology != "ring" && topology != "line" && topology != "edges") {
      return "topology = \"" + topology + "\" (must be all_to_all, ring, line or edges)";
    }
  }
  if (!std::isfinite(sample.loss()) || sample.loss() < 0.0 || sample.loss() > 1.0) {
    return "loss = " + std::to_string(sample.loss()) + " (must be in [0, 1])";
  }
  if (sample.delay_ticks() < 0 || sample.delay_ticks() > kMaxFaultDelayTicks) {
    return "delay_ticks = " + std::to_string(sample.delay_ticks()) + " (must be in [0, " +
           std::to_string(kMaxFaultDelayTicks) + "])";
  }
  for (const auto& link : sample.links()) {
    if (link.from() == 0 || link.to() == 0 || link.from() == link.to()) {
      return "link " + std::to_string(link.from()) + "->" + std::to_string(link.to()) + " is not a link between two vehicles";
    }
  }
  return std::nullopt;
}

std::optional<std::string> Validate(const fleet::TaskCommand& sample) {
  if (sample.task_id() == 0) return std::string("task_id = 0 (must be > 0)");
  if (auto why = CheckId(sample.vehicle_id(), "vehicle_id")) return why;
  if (!std::isfinite(sample.apply_at()) || sample.apply_at() > kMaxFaultTime) {
    return "apply_at = " + std::to_string(sample.apply_at()) + " (must be finite and <= 1e7 s)";
  }
  const std::int64_t kind = RawEnum(const_cast<fleet::TaskCommand&>(sample).kind());
  if (kind == fleet::TASK_INSPECT) {
    for (const double c : {sample.point_x(), sample.point_y(), sample.point_z()}) {
      if (!std::isfinite(c) || std::abs(c) > kMaxCoordinate) return std::string("point is not finite (or beyond 1e6 m)");
    }
    if (!std::isfinite(sample.radius()) || !(sample.radius() > 0.0)) {
      return "radius = " + std::to_string(sample.radius()) + " (must be > 0)";
    }
    return std::nullopt;
  }
  if (kind != fleet::TASK_ROAD) return "kind = " + std::to_string(kind) + " (not a task kind)";
  const auto& road = sample.polyline();
  if (road.size() < 2) return "polyline has " + std::to_string(road.size()) + " points (a road needs 2 or more)";
  for (std::size_t i = 0; i < road.size(); ++i) {
    if (!std::isfinite(road[i].x()) || !std::isfinite(road[i].y()) || std::abs(road[i].x()) > kMaxCoordinate ||
        std::abs(road[i].y()) > kMaxCoordinate) {
      return "polyline point " + std::to_string(i) + " is not finite (or beyond 1e6 m)";
    }
    if (i > 0 && std::hypot(road[i].x() - road[i - 1].x(), road[i].y() - road[i - 1].y()) < 0.1) {
      return "polyline points " + std::to_string(i - 1) + " and " + std::to_string(i) + " are within 0.1 m";
    }
  }
  return std::nullopt;
}

std::optional<std::string> Validate(const fleet::VehicleStatus& sample) {
  if (auto why = CheckId(sample.vehicle_id(), "vehicle_id")) return why;
  return Prefixed("guidance", CheckGuidance(sample.guidance()));
}

std::optional<std::string> Validate(const fleet::Event& sample) {
  if (!std::isfinite(sample.t())) return std::string("t is not finite");
  if (sample.event().size() == 0) return std::string("event name is empty");
  return std::nullopt;
}

}  // namespace fleet::dds_edge
