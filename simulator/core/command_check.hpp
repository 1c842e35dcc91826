#pragma once
/// What the simulator checks of a vehicle's command, beyond the sample validator (finite, thrust
/// ≥ 0: idl/transport/validate.hpp), before it reaches the autopilot: not for a tick the clock has not
/// published yet (a command "from the future" would make the true answer to that tick look
/// stale, and the vehicle be declared lost), and within what any of its commands can be — thrust
/// at most kCommandMargin × the larger of the airframe's maximum 4 k_f ω_max² and the vehicle's
/// belief of it (vehicle_model: it saturates there), |w_B| at most kCommandMargin × the path
/// follower's max_rate (it saturates there too). Beyond that a command is corrupt, and would wind the rate autopilot's
/// integrators up for nothing. Plain C++, no allocation unless a command is refused.

#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "simulator/core/sim_specs.hpp"
#include "simulator/core/thrust_rate_command.hpp"

namespace fleet::sim {

inline constexpr double kCommandMargin = 2.0;

struct CommandBounds {
  double thrust_max = 0.0;  ///< [N]
  double rate_max = 0.0;    ///< |w_B| [rad/s]
};

/// kCommandMargin × the larger of the airframe's maximum thrust and `believed_thrust_max` [N] (the
/// vehicle's), and × `max_rate` [rad/s].
CommandBounds CommandBoundsFor(const AirframeSpec& airframe, double believed_thrust_max, double max_rate);

/// Why a command for tick `command_tick`, arriving while the clock is at tick `clock_tick`, is
/// unusable, or nullopt.
std::optional<std::string> CheckCommand(std::uint64_t command_tick, std::uint64_t clock_tick,
                                        const ThrustRateCommand& command, const CommandBounds& bounds);

}  // namespace fleet::sim
