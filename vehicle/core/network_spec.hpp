#pragma once
/// The coordination network the receiver-side fault model applies (docs/faults.md): topology, switching schedule, loss, delay. Plain data; the mission loader fills it
/// from the file's `network:` section.

#include <cstdint>
#include <utility>
#include <vector>

namespace fleet::vehicle {

struct Topology {
  enum class Kind { kAllToAll, kRing, kLine, kEdges };
  Kind kind = Kind::kAllToAll;
  std::vector<std::pair<std::uint16_t, std::uint16_t>> edges;  ///< only for kEdges; undirected
};

struct ScheduleEntry {
  double at = 0.0;  ///< mission time the topology takes effect [s], ≥ 0, increasing
  Topology topology;
};

struct NetworkSpec {
  Topology topology;
  std::vector<ScheduleEntry> schedule;  ///< optional switching topologies
  double switch_period = 0.0;           ///< cycle the schedule every this many s (0: no cycle)
  double loss = 0.0;                    ///< drop probability per message and link, [0, 1]
  int delay_ticks = 0;                  ///< extra delivery delay in control ticks, ≥ 0
  std::uint64_t seed = 1;
  double neighbor_timeout = 0.5;        ///< a neighbour silent this long is dropped [s], > 0
  /// A vehicle sends its coordination state at every simulation tick k with k % n = 0, n =
  /// send_period / dt_ctrl (a whole number ≥ 1; 0: every control tick). Between messages the
  /// receivers extrapolate γ_j by its age (AgeCompensation::kExtrapolate): a radio slower than
  /// the control loop, and 1/n of the coordination traffic.
  double send_period = 0.0;
};

}  // namespace fleet::vehicle
