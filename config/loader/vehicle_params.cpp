#include "config/loader/vehicle_params.hpp"

#include <limits>

#include <algorithm>
#include <string>

namespace fleet::vehicle {

PathFollowingParams PathFollowingParamsFrom(const mission::PathFollowingSpec& spec,
                                            const mission::VehicleModelSpec& model,
                                            const mission::Limits& limits) {
  PathFollowingParams params;
  static_cast<PathFollowingGains&>(params) = spec;
  params.mass = model.mass;
  params.v_max = limits.v_max;
  params.linear_drag = model.linear_drag;
  params.thrust_max = model.MaxThrust();
  return params;
}

CoordinationParams CoordinationParamsFrom(const mission::CoordinationSpec& spec, const mission::Limits& limits) {
  CoordinationParams params;
  static_cast<CoordinationGains&>(params) = spec;
  params.limits = VirtualTimeLimits::FromLimits(limits);
  return params;
}

GuidanceParams GuidanceParamsFor(const mission::Mission& mission, std::uint16_t id) {
  const mission::VehicleSpec* spec = mission.FindVehicle(id);
  if (spec == nullptr) {
    throw mission::MissionError(mission.file.string() + ": no vehicle with id " + std::to_string(id));
  }
  GuidanceParams params;
  params.target = VirtualTargetParams::FromLimits(spec->limits);
  params.path_following = PathFollowingParamsFrom(mission.path_following, mission.vehicle_model, spec->limits);
  params.coordination = CoordinationParamsFrom(mission.coordination, spec->limits);
  params.dt_ctrl = mission.simulation.dt_ctrl;
  params.start_delay = spec->start_delay;
  return params;
}

AvoidanceParams AvoidanceParamsFor(const mission::Mission& mission, std::uint16_t id) {
  const mission::VehicleSpec* spec = mission.FindVehicle(id);
  if (spec == nullptr) {
    throw mission::MissionError(mission.file.string() + ": no vehicle with id " + std::to_string(id));
  }
  const mission::AvoidanceSpec& a = mission.avoidance;
  AvoidanceParams params;
  params.enabled = a.enabled;
  params.dt_ctrl = mission.simulation.dt_ctrl;
  params.replan_lead = a.replan_lead;
  params.collision.detection_range = mission.obstacle_sensing.detection_range;  // the sensor's
  params.collision.d_safe = a.d_safe;
  params.collision.t_sep = a.t_sep;
  params.collision.horizon = a.horizon;
  VirtualTimeLimits fleet = VirtualTimeLimits::FromLimits(spec->limits);
  // The stop: the γ̈ Eq. (19) leaves at γ̇ ≤ 1, (a_max − a_d_max)/v_d_max, the fleet's least (every
  // vehicle follows it), and never below the pace-shaping bound.
  double stop_gamma_ddot = std::numeric_limits<double>::infinity();
  for (const mission::VehicleSpec& v : mission.vehicles) {
    const VirtualTimeLimits own = VirtualTimeLimits::FromLimits(v.limits);
    fleet.gamma_dot_min = std::max(fleet.gamma_dot_min, own.gamma_dot_min);
    fleet.gamma_dot_max = std::min(fleet.gamma_dot_max, own.gamma_dot_max);
    fleet.gamma_ddot_max = std::min(fleet.gamma_ddot_max, own.gamma_ddot_max);
    stop_gamma_ddot = std::min(stop_gamma_ddot, (v.limits.a_max - v.limits.a_d_max) / v.limits.v_d_max);
  }
  params.speed.limits = fleet;
  params.own_gamma_dot_max = VirtualTimeLimits::FromLimits(spec->limits).gamma_dot_max;
  params.speed.accel_fraction = a.pace_accel_fraction;
  params.speed.range_fraction = a.pace_range_fraction;
  params.speed.t_sep = a.t_sep;
  params.speed.margin = a.speed_margin;
  params.detour.max_position = a.max_deviation.position;
  params.detour.max_position_with_plans = a.max_deviation.position_with_plans;
  params.detour.max_velocity = a.max_deviation.velocity;
  params.detour.max_acceleration = a.max_deviation.acceleration;
  params.detour.d_safe = a.d_safe;
  params.detour.margin = a.detour_margin;
  params.detour.v_limit = spec->limits.v_d_max;
  params.detour.a_limit = spec->limits.a_d_max;
  params.detour.E_d = mission.E_d;
  params.detour.E = mission.E;
  params.stop.stop_gamma_ddot = std::max(stop_gamma_ddot, fleet.gamma_ddot_max);
  params.stop.d_safe = a.d_safe;
  params.stop.dt_ctrl = mission.simulation.dt_ctrl;
  params.stop.horizon = a.horizon;
  params.stop.tolerance = std::min(0.02, 0.5 * params.collision.tolerance + 0.015);
  params.detour.floor_margin = std::min(params.detour.margin, params.stop.margin + params.stop.release_margin +
                                                                  params.stop.tolerance);
  return params;
}

OnboardParams OnboardParamsFor(const mission::Mission& mission, std::uint16_t id) {
  OnboardParams params;
  params.guidance = GuidanceParamsFor(mission, id);  // throws for an unknown id
  params.avoidance = AvoidanceParamsFor(mission, id);
  params.id = id;
  params.hold_point = mission.FindVehicle(id)->initial_position;
  params.avoid_obstacles = !mission.obstacles.empty();
  params.keep_fleet_plans = !mission.obstacles.empty() && mission.deconfliction == mission::Deconfliction::kTemporal;
  params.fleet_size = mission.vehicles.size();
  TaskLegParams& tasks = params.tasks;
  tasks.settings = mission.tasks;
  const DetourParams& detour = params.avoidance.detour;
  tasks.v_limit = detour.v_limit;
  tasks.a_limit = detour.a_limit;
  tasks.E = detour.E;
  tasks.fleet_margin = detour.fleet_margin;
  tasks.d_safe = detour.d_safe;
  tasks.obstacle_margin = detour.margin;
  tasks.tolerance = detour.tolerance;
  if (mission.road) tasks.footprint_width = mission.road->footprint_width;
  return params;
}

InputGuardParams InputGuardParamsFor(const mission::Mission& mission, std::uint16_t id) {
  const AvoidanceParams avoidance = AvoidanceParamsFor(mission, id);  // throws for an unknown id
  InputGuardParams params;
  params.own_id = id;
  for (const mission::VehicleSpec& v : mission.vehicles) {
    params.vehicle_ids.push_back(v.id);
    params.vehicle_limits.push_back(VirtualTimeLimits::FromLimits(v.limits));
  }
  params.fleet_limits = avoidance.speed.limits;
  params.dt_ctrl = mission.simulation.dt_ctrl;
  params.start_time = mission.simulation.start_time;
  params.max_hold = avoidance.stop.hold;
  params.stop_gamma_ddot = avoidance.stop.stop_gamma_ddot;
  return params;
}

}  // namespace fleet::vehicle
