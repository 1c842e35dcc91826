#include "vehicle/guidance_config.hpp"

#include <string>

namespace fleet::vehicle {

PathFollowingParams PathFollowingParamsFrom(const mission::PathFollowingSpec& spec,
                                            const mission::VehicleModelSpec& model,
                                            const mission::Limits& limits) {
  PathFollowingParams params;
  params.mass = model.mass;
  params.kp = spec.kp;
  params.kv = spec.kv;
  params.ki = spec.ki;
  params.k_R = spec.k_R;
  params.yaw_deg = spec.yaw_deg;
  params.max_tilt_deg = spec.max_tilt_deg;
  params.max_rate = spec.max_rate;
  params.v_max = limits.v_max;
  params.integral_limit = spec.integral_limit;
  params.integral_zone = spec.integral_zone;
  params.linear_drag = model.linear_drag;
  params.thrust_max = 4.0 * model.thrust_coefficient * model.rotor_speed_max * model.rotor_speed_max;
  return params;
}

CoordinationParams CoordinationParamsFrom(const mission::CoordinationSpec& spec, const mission::Limits& limits) {
  CoordinationParams params;
  params.a = spec.a;
  params.b = spec.b;
  params.epsilon = spec.epsilon;
  params.alpha_gain = spec.alpha_gain;
  params.enabled = spec.enabled;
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

}  // namespace fleet::vehicle
