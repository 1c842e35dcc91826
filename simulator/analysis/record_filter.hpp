#pragma once
/// What the recorder checks of every sample against its mission, beyond the sample validators
/// (idl/transport/validate.hpp), before a row reaches the files and the figures of summary.json: the
/// vehicles and obstacles it names are the mission's. A true state of a vehicle the mission does
/// not have would enter the minimum separation and every other figure; the sample is refused
/// whole (it is not what the simulator sends). Plain C++.

#include <cstdint>
#include <optional>
#include <set>
#include <string>

#include "config/loader/mission.hpp"

namespace fleet::sim {

class RecordFilter {
 public:
  explicit RecordFilter(const mission::Mission& mission);

  /// Why a row of vehicle `id` (or obstacle `id`) does not belong to the mission, or nullopt.
  std::optional<std::string> CheckVehicle(std::uint16_t id) const;
  std::optional<std::string> CheckObstacle(std::uint16_t id) const;

 private:
  std::set<std::uint16_t> vehicles_;
  std::set<std::uint16_t> obstacles_;
};

}  // namespace fleet::sim
