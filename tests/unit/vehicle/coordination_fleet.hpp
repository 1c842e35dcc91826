#pragma once
/// Test helper: N vehicles' guidance cores coordinating through their coordination receivers in
/// lockstep, in the order of a tick of fleet_vehicle (docs/architecture.md, "Time"): at tick k every vehicle
/// offers its (γ_i, γ̇_i) of tick k to every other receiver (the fault model decides delivery,
/// usable from UsableTick(k)); then each core steps with the neighbours usable at tick k.
/// Each vehicle flies a straight line along +x at kLineSpeed (lane i at y = 5 i); its measured
/// state is `measured[i]` when a test sets it, else exactly its target minus e_p_W[i].

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/trajectory.hpp"
#include "vehicle/core/coordination_receiver.hpp"
#include "vehicle/core/guidance_core.hpp"

namespace fleet::vehicle::test {

inline constexpr double kLineSpeed = 5.0;      // [m/s]
inline constexpr double kLineDuration = 120.0;  // [s], longer than any fleet test

/// The gains the fleet tests' closed forms and thresholds were derived with (a = 1, b = 2),
/// independent of the mission-file defaults.
inline CoordinationParams TestGains() {
  CoordinationParams params;
  params.a = 1.0;
  params.b = 2.0;
  return params;
}

/// A straight quintic at constant speed: evenly spaced control points, constant θ = 1/T.
inline planner::Trajectory StraightLine(const Eigen::Vector3d& start, double speed = kLineSpeed,
                                        double T = kLineDuration) {
  planner::Segment segment;
  segment.duration = T;
  for (int k = 0; k <= 5; ++k) segment.spatial[k] = start + Eigen::Vector3d(speed * T * k / 5.0, 0.0, 0.0);
  segment.timing = {1.0 / T, 1.0 / T, 1.0 / T};
  return planner::Trajectory(std::vector<planner::Segment>{segment});
}

struct FleetConfig {
  std::vector<std::uint16_t> ids{1, 2, 3};
  NetworkSpec network;
  CoordinationParams params = TestGains();
  double dt = 0.01;  // [s]
  AgeCompensation compensation = AgeCompensation::kExtrapolate;
};

class CoordinationFleet {
 public:
  explicit CoordinationFleet(const FleetConfig& config)
      : config_(config),
        times(config.ids.size(), CoordinationLaw::InitialTime()),
        e_p_W(config.ids.size(), Eigen::Vector3d::Zero()),
        measured(config.ids.size()),
        outputs(config.ids.size()) {
    GuidanceParams params;
    params.coordination = config.params;
    params.dt_ctrl = config.dt;
    for (std::size_t i = 0; i < config.ids.size(); ++i) {
      cores_.emplace_back(params);
      const Eigen::Vector3d start(0.0, 5.0 * static_cast<double>(i), 2.0);
      cores_.back().SetHoldPoint(start);
      cores_.back().SetTrajectory(StraightLine(start));
      receivers_.emplace_back(config.network, config.ids, config.ids[i], config.dt, config.compensation);
    }
  }

  void Step() {
    const std::vector<std::uint16_t>& ids = config_.ids;
    for (std::size_t i = 0; i < ids.size(); ++i) cores_[i].SetVirtualTime(times[i]);  // tests may set times
    for (std::size_t i = 0; i < ids.size(); ++i) {
      for (std::size_t j = 0; j < ids.size(); ++j) {
        if (j != i) receivers_[j].Offer(ids[i], times[i].gamma, times[i].gamma_dot, tick);
      }
    }
    for (std::size_t j = 0; j < ids.size(); ++j) {
      VehicleState state;
      if (measured[j]) {
        state = *measured[j];
      } else {
        const planner::TrajectoryPoint d = cores_[j].target().trajectory().Evaluate(std::max(0.0, times[j].gamma));
        state.p_W = d.p_W - e_p_W[j];
        state.v_W = d.v_W * times[j].gamma_dot;
      }
      GuidanceInput input;
      input.t = time();
      input.mission_start = 0.0;
      input.state = &state;
      input.neighbours = receivers_[j].Usable(tick, ids);
      input.gamma_dot_d = gamma_dot_d;
      outputs[j] = cores_[j].Step(input);
    }
    for (std::size_t j = 0; j < ids.size(); ++j) times[j] = cores_[j].virtual_time();
    ++tick;
  }

  /// sqrt(Σ_{i<j} (γ_i − γ_j)²), Eq. (26) for N vehicles.
  double CoordinationError() const {
    double sum = 0.0;
    for (std::size_t i = 0; i < times.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        const double d = times[i].gamma - times[j].gamma;
        sum += d * d;
      }
    }
    return std::sqrt(sum);
  }

  /// max_i |γ̇_i − γ̇_d|.
  double PaceError() const {
    double worst = 0.0;
    for (const VirtualTime& t : times) worst = std::max(worst, std::abs(t.gamma_dot - gamma_dot_d));
    return worst;
  }

  double time() const { return static_cast<double>(tick) * config_.dt; }
  const CoordinationParams& params() const { return config_.params; }
  /// Applies a fault to every receiver's model (each vehicle runs its own copy of the model).
  template <class Fault>
  bool ApplyToNetworks(Fault fault) {
    bool ok = true;
    for (CoordinationReceiver& r : receivers_) ok = fault(r.network()) && ok;
    return ok;
  }

 private:
  FleetConfig config_;
  std::vector<GuidanceCore> cores_;
  std::vector<CoordinationReceiver> receivers_;

 public:
  std::uint64_t tick = 0;
  double gamma_dot_d = 1.0;
  std::vector<VirtualTime> times;                    ///< γ_i, γ̇_i of the next tick; tests may set them
  std::vector<Eigen::Vector3d> e_p_W;                ///< offset of the default measured state [m]
  std::vector<std::optional<VehicleState>> measured; ///< a test's own measured state, if set
  std::vector<GuidanceOutput> outputs;
};

}  // namespace fleet::vehicle::test
