#include "simulator/analysis/record_filter.hpp"

namespace fleet::sim {

RecordFilter::RecordFilter(const mission::Mission& mission) {
  for (const mission::VehicleSpec& v : mission.vehicles) vehicles_.insert(v.id);
  for (const mission::ObstacleSpec& o : mission.obstacles) obstacles_.insert(o.id);
}

std::optional<std::string> RecordFilter::CheckVehicle(std::uint16_t id) const {
  if (vehicles_.count(id) == 0) return "vehicle " + std::to_string(id) + " is not in the mission";
  return std::nullopt;
}

std::optional<std::string> RecordFilter::CheckObstacle(std::uint16_t id) const {
  if (obstacles_.count(id) == 0) return "obstacle " + std::to_string(id) + " is not in the mission";
  return std::nullopt;
}

}  // namespace fleet::sim
