#pragma once
/// How a vehicle plans the tasks the ground station gives it in flight (task_leg.hpp): the
/// `tasks:` keys of the mission file, defined here only; the loader fills them
/// (config/loader/mission.cpp).

#include <optional>

#include "config/parameters/parameter.hpp"

namespace fleet::vehicle {

/// The `tasks:` keys of the mission file: how a vehicle plans the tasks it is given in flight.
struct TaskSettings {
  double lead = 0.2;  ///< a leg is applied this long after the tick it is planned at [s], > 0
  /// A secondary road's centreline must be covered by the footprint for at least this fraction of
  /// its length (certified with track_margin).
  double coverage = 0.95;
  /// The path-following error allowed for [m]: the footprint a road leg is certified with is this
  /// much narrower on each side.
  double track_margin = 0.5;
  /// A leg's certified speed and acceleration stay below this fraction of v_d_max and a_d_max
  /// (the coordination's γ̇ and the path following use the rest).
  double speed_fraction = 0.9;

  template <class Self, class Visitor>
  static void Parameters(Self& self, Visitor& visit) {
    visit.Number("lead", self.lead, params::kPositiveTime);
    visit.Number("coverage", self.coverage, params::kPositiveFraction);
    visit.Number("track_margin", self.track_margin, params::kNonNegative);
    visit.Number("speed_fraction", self.speed_fraction, params::kPositiveFraction);
  }
  std::optional<params::Violation> Relations() const { return std::nullopt; }
};

}  // namespace fleet::vehicle
