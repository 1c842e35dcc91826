#pragma once
/// The guidance cores' parameters from the mission file: the one place that knows both the
/// file's sections and the cores' parameter structs (the cores never include the loader).

#include <cstdint>

#include "config/loader/mission.hpp"
#include "vehicle/core/avoidance_supervisor.hpp"
#include "vehicle/core/guidance_core.hpp"
#include "vehicle/core/input_guard.hpp"
#include "vehicle/core/onboard_stack.hpp"

namespace fleet::vehicle {

/// Gains and limits from `path_following:`, the vehicle's belief of its airframe from
/// `vehicle_model:` (mass, drag, thrust limit 4 k_f ω_max²), the velocity limit from limits.v_max.
PathFollowingParams PathFollowingParamsFrom(const mission::PathFollowingSpec& spec,
                                            const mission::VehicleModelSpec& model,
                                            const mission::Limits& limits);

/// Gains from `coordination:`, the saturation of Eqs. (17), (19) from the vehicle's limits.
CoordinationParams CoordinationParamsFrom(const mission::CoordinationSpec& spec, const mission::Limits& limits);

/// Everything vehicle `id` flies with. Throws mission::MissionError naming the file when the
/// mission has no such vehicle.
GuidanceParams GuidanceParamsFor(const mission::Mission& mission, std::uint16_t id);

/// Collision avoidance of vehicle `id` from `avoidance:` and `separation:`. A speed adjustment
/// changes every vehicle's pace, so its γ̇ and γ̈ limits are the fleet's tightest (Eqs. 17, 19
/// for each vehicle); a detour keeps to this vehicle's planning limits v_d_max, a_d_max.
AvoidanceParams AvoidanceParamsFor(const mission::Mission& mission, std::uint16_t id);

/// The onboard stack of vehicle `id` (onboard_stack.hpp): its guidance and avoidance, the spawn
/// point it hovers at until the start, whether it avoids obstacles and keeps the others' plans
/// (temporal deconfliction). Throws mission::MissionError for an unknown id.
OnboardParams OnboardParamsFor(const mission::Mission& mission, std::uint16_t id);

/// What vehicle `id` checks its input samples against (input_guard.hpp): the mission's vehicles
/// and each one's γ̇ limits, the fleet's tightest (as AvoidanceParamsFor), dt_ctrl, start_time and
/// the longest hold a pace request may ask (the StopGuard's hold).
InputGuardParams InputGuardParamsFor(const mission::Mission& mission, std::uint16_t id);

}  // namespace fleet::vehicle
