#pragma once
/// Test helper: N virtual times coordinating through the fault model in lockstep, the way the
/// vehicle process wires the cores (DESIGN.md, "Time"): at tick k every vehicle publishes its
/// (γ_i, γ̇_i) of tick k; each receiver records it if the fault model delivers it, usable from
/// UsableTick(k); then each vehicle steps its law with the neighbours fresh at tick k.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "vehicle/core/coordination_law.hpp"
#include "vehicle/core/neighbour_table.hpp"
#include "vehicle/core/network_fault_model.hpp"

namespace fleet::vehicle::test {

/// The gains the fleet tests' closed forms and thresholds were derived with (a = 1, b = 2),
/// independent of the mission-file defaults.
inline CoordinationParams TestGains() {
  CoordinationParams params;
  params.a = 1.0;
  params.b = 2.0;
  return params;
}

struct FleetConfig {
  std::vector<std::uint16_t> ids{1, 2, 3};
  mission::NetworkSpec network;
  CoordinationParams params = TestGains();
  double dt = 0.01;  // [s]
  AgeCompensation compensation = AgeCompensation::kExtrapolate;
};

class CoordinationFleet {
 public:
  explicit CoordinationFleet(const FleetConfig& config)
      : config_(config),
        law_(config.params),
        model_(config.network, config.ids, config.dt),
        times(config.ids.size(), CoordinationLaw::InitialTime()),
        e_p_W(config.ids.size(), Eigen::Vector3d::Zero()),
        v_c_W(config.ids.size(), Eigen::Vector3d::Zero()),
        outputs(config.ids.size()) {
    for (std::size_t i = 0; i < config.ids.size(); ++i) {
      tables_.emplace_back(config.ids, config.dt, config.network.neighbor_timeout,
                           static_cast<std::size_t>(model_.max_delay_ticks()) + 2, config.compensation);
    }
  }

  void Step() {
    const std::vector<std::uint16_t>& ids = config_.ids;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      for (std::size_t j = 0; j < ids.size(); ++j) {
        if (model_.Delivered(ids[i], ids[j], tick)) {
          tables_[j].Record(ids[i], times[i].gamma, times[i].gamma_dot, tick, model_.UsableTick(tick));
        }
      }
    }
    for (std::size_t j = 0; j < ids.size(); ++j) {
      CoordinationInput input;
      input.gamma_dot_d = gamma_dot_d;
      input.gamma_neighbours = tables_[j].Fresh(tick);
      input.e_p_W = e_p_W[j];
      input.v_c_W = v_c_W[j];
      outputs[j] = law_.Step(times[j], input, config_.dt);
    }
    for (std::size_t j = 0; j < ids.size(); ++j) times[j] = outputs[j].time;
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
  const CoordinationLaw& law() const { return law_; }
  NetworkFaultModel& model() { return model_; }

 private:
  FleetConfig config_;
  CoordinationLaw law_;
  NetworkFaultModel model_;
  std::vector<NeighbourTable> tables_;

 public:
  std::uint64_t tick = 0;
  double gamma_dot_d = 1.0;
  std::vector<VirtualTime> times;
  std::vector<Eigen::Vector3d> e_p_W;
  std::vector<Eigen::Vector3d> v_c_W;
  std::vector<CoordinationOutput> outputs;
};

}  // namespace fleet::vehicle::test
