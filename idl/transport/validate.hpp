#pragma once
/// Validation of every received sample before it reaches control code: finite numbers, sizes,
/// ids, ranges. Each returns why the sample is unusable, or nullopt.

#include <optional>
#include <string>

#include "fleet/coordination.h"
#include "fleet/lockstep.h"
#include "fleet/status.h"
#include "fleet/task.h"
#include "fleet/trajectory.h"
#include "fleet/world.h"

namespace fleet::dds_edge {

std::optional<std::string> Validate(const fleet::Trajectory& sample);
std::optional<std::string> Validate(const fleet::SimTick& sample);
std::optional<std::string> Validate(const fleet::SimTruth& sample);
std::optional<std::string> Validate(const fleet::VehicleCommand& sample);
std::optional<std::string> Validate(const fleet::CoordinationState& sample);
std::optional<std::string> Validate(const fleet::ObstacleTrack& sample);
std::optional<std::string> Validate(const fleet::FaultCommand& sample);
/// Finite numbers, a known kind, a vehicle id; inspect: radius > 0; road: 2 to 64 points, no two
/// consecutive ones within 0.1 m.
std::optional<std::string> Validate(const fleet::TaskCommand& sample);
std::optional<std::string> Validate(const fleet::VehicleStatus& sample);
std::optional<std::string> Validate(const fleet::Event& sample);

/// The validator as a callable for Reader<T>.
template <class T>
std::optional<std::string> ValidateSample(const T& sample) {
  return Validate(sample);
}

}  // namespace fleet::dds_edge
