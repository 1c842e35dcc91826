#pragma once
/// One neighbour's coordination state as it reached this vehicle (from either radio).

#include <cstdint>

#include "vehicle/core/shared_pace.hpp"

namespace fleet::vehicle {

struct RadioMessage {
  std::uint16_t sender = 0;
  std::uint64_t tick = 0;  ///< simulation tick it is of
  double gamma = 0.0;      ///< [s]
  double gamma_dot = 1.0;  ///< [-]
  PaceRequest pace;        ///< the speed-adjustment request the sender holds (relayed)
};

}  // namespace fleet::vehicle
