#include "simulator/core/world.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "simulator/core/disturbance.hpp"

namespace fleet::sim {

namespace {

void RequirePositive(const char* name, double value) {
  if (!std::isfinite(value) || !(value > 0.0)) {
    throw std::invalid_argument(std::string("World: ") + name + " = " + std::to_string(value) +
                                " (must be finite and > 0)");
  }
}

}  // namespace

World::World(const WorldSpec& spec)
    : dt_ctrl_(spec.dt_ctrl),
      dt_phys_(spec.dt_phys),
      overrun_budget_(spec.overrun_budget),
      obstacle_field_(spec.obstacles),
      disturbances_(spec.disturbances) {
  RequirePositive("dt_ctrl", dt_ctrl_);
  RequirePositive("dt_phys", dt_phys_);
  if (!std::isfinite(overrun_budget_) || overrun_budget_ < 0.0) {
    throw std::invalid_argument("World: overrun_budget = " + std::to_string(overrun_budget_) +
                                " (must be finite and >= 0)");
  }
  vehicles_.reserve(spec.vehicles.size());
  for (const WorldVehicleSpec& v : spec.vehicles) {
    if (!index_of_.emplace(v.id, vehicles_.size()).second) {
      throw std::invalid_argument("World: vehicle id " + std::to_string(v.id) + " appears twice");
    }
    Quadrotor body(v.airframe, spec.autopilot, v.initial_position);
    const ThrustRateCommand hover{body.HoverThrust(), Eigen::Vector3d::Zero()};
    vehicles_.push_back(Vehicle{v.id, std::move(body),
                                SensorModel(spec.noise, spec.delay, spec.dt_ctrl, spec.seed, v.id),
                                PositionHold(v.airframe, spec.hold), v.command_bounds, std::nullopt,
                                VehicleStatus::kLive, hover, std::nullopt, std::nullopt, std::nullopt, 0.0, hover,
                                Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), {}, 0});
    if (!obstacle_field_.empty()) {
      vehicles_.back().obstacle_sensor.emplace(spec.obstacle_sensing, spec.seed, v.id, obstacle_field_.size());
      vehicles_.back().sensed_ids.reserve(spec.obstacle_sensing.max_tracks);
    }
  }
  live_count_ = vehicles_.size();
  // Every live vehicle's measurement has room for its tracks: Measure does not allocate.
  measurements_.resize(vehicles_.size());
  for (VehicleMeasurement& m : measurements_) m.tracks.reserve(spec.obstacle_sensing.max_tracks);
  obstacle_states_.reserve(obstacle_field_.size());
}

std::optional<std::size_t> World::IndexOf(std::uint16_t id) const {
  const auto it = index_of_.find(id);
  if (it == index_of_.end()) return std::nullopt;
  return it->second;
}

bool World::DeclareLost(std::size_t i) {
  Vehicle& v = vehicles_[i];
  if (v.status != VehicleStatus::kLive) return false;
  v.status = VehicleStatus::kLost;
  --live_count_;
  // A lost vehicle's autopilot falls back to hover thrust and zero rates (loss of offboard link).
  v.command = ThrustRateCommand{v.body.HoverThrust(), Eigen::Vector3d::Zero()};
  v.hold_point_W.reset();
  v.command_age.reset();
  return true;
}

void World::StartLate(std::size_t i) {
  Vehicle& v = vehicles_[i];
  if (v.status != VehicleStatus::kLive) return;
  v.status = VehicleStatus::kLate;
  HoldHere(v);
  --live_count_;
  ++late_count_;
}

void World::Join(std::size_t i) {
  Vehicle& v = vehicles_[i];
  if (v.status != VehicleStatus::kLate) return;
  v.status = VehicleStatus::kLive;
  v.hold_point_W.reset();
  ++live_count_;
  --late_count_;
}

const std::vector<VehicleMeasurement>& World::Measure(std::uint64_t k) {
  const double t = TickTime(k);
  // Only ever shrinks or grows by the vehicles lost or joined since the last tick (rare).
  measurements_.resize(live_count_);
  std::size_t n = 0;
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    Vehicle& v = vehicles_[i];
    if (v.status != VehicleStatus::kLive) continue;
    VehicleMeasurement& m = measurements_[n++];
    m.index = i;
    m.id = v.id;
    m.state = v.sensors.Measure(v.body.state());
    m.t_measured = t - static_cast<double>(m.state.age_ticks) * dt_ctrl_;
    m.tracks.clear();
    if (v.obstacle_sensor) {
      // Sensed from the TRUE position at the tick's time (no sensor delay on the tracks).
      const std::vector<ObstacleTrack>& tracks = v.obstacle_sensor->Sense(obstacle_field_, v.body.state().p_W, t);
      m.tracks.assign(tracks.begin(), tracks.end());
      NoteSensed(i, tracks, t);
    }
  }
  return measurements_;
}

void World::NoteSensed(std::size_t i, const std::vector<ObstacleTrack>& tracks, double t) {
  Vehicle& v = vehicles_[i];
  bool changed = tracks.size() != v.sensed_ids.size();
  for (std::size_t j = 0; j < tracks.size() && !changed; ++j) changed = v.sensed_ids[j] != tracks[j].id;
  if (!changed) return;
  v.sensed_ids.clear();
  for (const ObstacleTrack& track : tracks) v.sensed_ids.push_back(track.id);
  WorldEvent& e = events_.emplace_back();
  e.kind = WorldEventKind::kObstaclesSensed;
  e.vehicle = i;
  e.t = t;
  e.obstacle_ids = v.sensed_ids;
}

void World::Fly(std::size_t i, std::uint64_t tick, const ThrustRateCommand& command) {
  Vehicle& v = vehicles_[i];
  v.command = command;
  v.command_tick = tick;
}

ThrustRateCommand World::Autopilot(std::size_t i, std::uint64_t k, double t) {
  Vehicle& v = vehicles_[i];
  v.command_age.reset();
  switch (v.status) {
    case VehicleStatus::kLost:
      return v.command;  // hover thrust, zero rates (DeclareLost)
    case VehicleStatus::kLate:
      return Hold(v);  // where it was spawned
    case VehicleStatus::kLive:
      break;
  }
  if (!v.command_tick) return v.command;  // before its first command it hovers as spawned
  const double age = static_cast<double>(k - std::min(k, *v.command_tick)) * dt_ctrl_;
  v.command_age = age;
  const bool stale = age > overrun_budget_ + 1e-9;
  if (stale && !v.hold_point_W) {
    HoldHere(v);  // where its commands went stale
    ++v.overruns;
    ++overruns_;
    WorldEvent& e = events_.emplace_back();
    e.kind = WorldEventKind::kOverrun;
    e.vehicle = i;
    e.t = t;
    e.command_age = age;
  } else if (!stale && v.hold_point_W) {
    v.hold_point_W.reset();
    WorldEvent& e = events_.emplace_back();
    e.kind = WorldEventKind::kOverrunEnded;
    e.vehicle = i;
    e.t = t;
  }
  if (!v.hold_point_W) return v.command;
  ++held_ticks_;
  return Hold(v);
}

void World::HoldHere(Vehicle& v) {
  v.hold_point_W = v.body.state().p_W;
  v.hold_yaw = PositionHold::Heading(v.body.state().q_WB);
}

ThrustRateCommand World::Hold(const Vehicle& v) {
  return v.hold.Compute(v.body.state(), *v.hold_point_W, v.hold_yaw).command;
}

void World::ApplyDisturbance(std::size_t i, double t) {
  Vehicle& v = vehicles_[i];
  const Eigen::Vector3d f_W = DisturbanceForce(disturbances_, v.id, t);
  if (f_W == v.disturbance_W) return;
  v.body.set_external_wrench(f_W, Eigen::Vector3d::Zero());
  v.disturbance_W = f_W;
  WorldEvent& e = events_.emplace_back();
  e.kind = f_W != Eigen::Vector3d::Zero() ? WorldEventKind::kDisturbanceApplied : WorldEventKind::kDisturbanceEnded;
  e.vehicle = i;
  e.t = t;
  e.force_W = f_W;
}

void World::AdvancePeriod(std::uint64_t k) {
  const double t = TickTime(k);
  for (std::size_t i = 0; i < vehicles_.size(); ++i) vehicles_[i].flown = Autopilot(i, k, t);
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    Vehicle& v = vehicles_[i];
    ApplyDisturbance(i, t);
    const Eigen::Vector3d v_before = v.body.state().v_W;
    v.body.Advance(v.flown, dt_ctrl_, dt_phys_);
    v.a_W = (v.body.state().v_W - v_before) / dt_ctrl_;
  }
}

VehicleTruth World::Truth(std::size_t i) const {
  const Vehicle& v = vehicles_[i];
  return VehicleTruth{v.id, v.body.state(), v.a_W, v.status == VehicleStatus::kLive};
}

const std::vector<ObstacleState>& World::ObstaclesAt(std::uint64_t k) {
  obstacle_field_.PresentAt(TickTime(k), &obstacle_states_);
  return obstacle_states_;
}

}  // namespace fleet::sim
