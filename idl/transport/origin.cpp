#include "idl/transport/origin.hpp"

#include <string_view>

namespace fleet::dds_edge {

namespace {

constexpr const char* kVehiclePrefix = "vehicle_";
constexpr std::size_t kVehiclePrefixLength = 8;

}  // namespace

std::string VehicleIdentity(std::uint16_t id) { return kVehiclePrefix + std::to_string(id); }

std::optional<std::uint16_t> VehicleOfPartition(const std::string& partition) {
  if (partition.size() <= kVehiclePrefixLength || partition.size() > kVehiclePrefixLength + 5 ||
      partition.compare(0, kVehiclePrefixLength, kVehiclePrefix) != 0 || partition[kVehiclePrefixLength] == '0') {
    return std::nullopt;
  }
  std::uint32_t id = 0;
  for (std::size_t i = kVehiclePrefixLength; i < partition.size(); ++i) {
    const char c = partition[i];
    if (c < '0' || c > '9') return std::nullopt;
    id = id * 10 + static_cast<std::uint32_t>(c - '0');
  }
  if (id == 0 || id > 65535) return std::nullopt;
  return static_cast<std::uint16_t>(id);
}

std::optional<std::string> CheckVehicleOrigin(std::uint16_t payload_id, const char* field, const std::string& partition) {
  const std::optional<std::uint16_t> vehicle = VehicleOfPartition(partition);
  if (vehicle && *vehicle == payload_id) return std::nullopt;
  return std::string(field) + " " + std::to_string(payload_id) + " came on partition '" + partition + "'" +
         (vehicle ? " (vehicle " + std::to_string(*vehicle) + "'s)" : " (not a vehicle's)");
}

std::optional<std::string> CheckEventOrigin(const fleet::Event& event, const std::string& partition) {
  const std::string_view source(event.source().c_str(), event.source().size());
  const std::string_view part(partition);
  if (VehicleOfPartition(partition)) {
    // "vehicle<id>" for "vehicle_<id>": the prefix without its '_', then the same digits.
    const std::string_view name = part.substr(0, kVehiclePrefixLength - 1);
    const std::string_view digits = part.substr(kVehiclePrefixLength);
    if (source.size() == name.size() + digits.size() && source.substr(0, name.size()) == name &&
        source.substr(name.size()) == digits) {
      return std::nullopt;
    }
  } else if (part.substr(0, kVehiclePrefixLength) != kVehiclePrefix && source == part) {
    return std::nullopt;
  }
  return "event source '" + std::string(source) + "' came on partition '" + partition + "'";
}

}  // namespace fleet::dds_edge
