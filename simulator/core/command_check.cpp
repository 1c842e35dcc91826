#include "simulator/core/command_check.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace fleet::sim {

CommandBounds CommandBoundsFor(const AirframeSpec& airframe, double believed_thrust_max, double max_rate) {
  CommandBounds bounds;
  const double thrust_max = airframe.MaxThrust();
  bounds.thrust_max = kCommandMargin * std::max(thrust_max, believed_thrust_max);
  bounds.rate_max = kCommandMargin * max_rate;
  return bounds;
}

std::optional<std::string> CheckCommand(std::uint64_t command_tick, std::uint64_t clock_tick,
                                        const ThrustRateCommand& command, const CommandBounds& bounds) {
  std::ostringstream why;
  if (command_tick > clock_tick) {
    why << "from the future: for tick " << command_tick << ", the clock is at tick " << clock_tick;
    return why.str();
  }
  if (!(std::isfinite(command.thrust) && command.thrust >= 0.0 && command.thrust <= bounds.thrust_max)) {
    why << "thrust " << command.thrust << " N (must be in [0, " << bounds.thrust_max << "] N)";
    return why.str();
  }
  const double rate = command.w_B.norm();
  if (!(std::isfinite(rate) && rate <= bounds.rate_max)) {
    why << "|w_B| = " << rate << " rad/s (at most " << bounds.rate_max << " rad/s)";
    return why.str();
  }
  return std::nullopt;
}

}  // namespace fleet::sim
