// The coordination law, the fault model and the neighbour table together: a fleet of virtual
// times (double integrators γ̈ = Eq. 24) exchanging γ over a simulated network.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "coordination_fleet.hpp"
#include "vehicle/core/connectivity.hpp"

namespace fleet::vehicle {
namespace {

using test::CoordinationFleet;
using test::FleetConfig;
using Kind = Topology::Kind;

constexpr double kDt = 0.01;  // [s]

int Ticks(double seconds) { return static_cast<int>(std::lround(seconds / kDt)); }

Topology Make(Kind kind, std::vector<std::pair<std::uint16_t, std::uint16_t>> edges = {}) {
  Topology t;
  t.kind = kind;
  t.edges = std::move(edges);
  return t;
}

FleetConfig Config(Kind kind) {
  FleetConfig config;
  config.network.topology = Make(kind);
  config.dt = kDt;
  return config;
}

// Small offsets keep the law linear (|γ̈| < γ̈_max = 0.39): a Σ|γ_i − γ_j| ≤ 0.25.
void Offset(CoordinationFleet& fleet) {
  fleet.times[1].gamma = 0.1;
  fleet.times[2].gamma = -0.05;
}

// All-to-all, perfect network. In the linear range the disagreement x = γ_1 − γ_2 obeys
// ẍ + b ẋ + a N x = 0 (Σ_j (γ_1 − γ_j) − Σ_j (γ_2 − γ_j) = N x), x(0) = −0.1, ẋ(0) = 0, and the
// mean γ̄ is untouched by consensus: γ̄(t) = γ̄(0) + t.
TEST(TimeCoordinationTest, AllToAllFleetConvergesLikeTheClosedForm) {
  CoordinationFleet fleet(Config(Kind::kAllToAll));
  Offset(fleet);
  const double a = fleet.params().a;
  const double b = fleet.params().b;
  const double mean0 = (0.0 + 0.1 - 0.05) / 3.0;
  const double x0 = -0.1;
  const double omega = std::sqrt(a * 3.0 - b * b / 4.0);  // underdamped for a = 1, b = 2
  // Per-tick integration of a constant γ̈ (first order in dt) plus the one-tick exchange
  // (compensated to O(γ̈ dt²)): ~ b dt/2 = 1 % of |x0| = 1e-3 over the transient (measured 6e-4).
  constexpr double kDiscretisation = 1e-3;  // [s]
  double worst = 0.0;
  for (int k = 0; k < Ticks(15.0); ++k) {
    fleet.Step();
    const double t = fleet.time();
    const double x = std::exp(-b / 2.0 * t) * (x0 * std::cos(omega * t) + b / 2.0 * x0 / omega * std::sin(omega * t));
    worst = std::max(worst, std::abs(fleet.times[0].gamma - fleet.times[1].gamma - x));
    const double mean = (fleet.times[0].gamma + fleet.times[1].gamma + fleet.times[2].gamma) / 3.0;
    ASSERT_NEAR(mean, mean0 + t, 1e-9) << "t = " << t;  // only rounding: consensus sums cancel
    for (const GuidanceOutput& out : fleet.outputs) ASSERT_FALSE(out.coordination.gamma_ddot_saturated);
  }
  EXPECT_LT(worst, kDiscretisation);
  EXPECT_LT(fleet.CoordinationError(), 1e-6);  // e^{−15} · 0.16
  EXPECT_LT(fleet.PaceError(), 1e-6);
}

// Fig. 5 behaviour: vehicle 3 starts 5 m behind its target. Its target slows down and waits
// (ᾱ > 0), the others slow down with it through consensus, then everybody returns to γ̇ = 1,
// coordinated, the mission finishing late. Each vehicle is modelled along its (straight) path
// at V = 5 m/s by a PD path follower with the acceleration feed-forward the core computed at
// the same tick (the gains of PathFollowingParams): s̈ = a_c + kp (s_c − s) + kv (v_c − ṡ).
TEST(TimeCoordinationTest, VehicleHeldBackSlowsEverybody) {
  const double speed = test::kLineSpeed;  // [m/s]
  const double kp = PathFollowingParams{}.kp;
  const double kv = PathFollowingParams{}.kv;
  for (const bool enabled : {true, false}) {
    FleetConfig config = Config(Kind::kAllToAll);
    config.params.enabled = enabled;
    CoordinationFleet fleet(config);
    std::vector<double> s{0.0, 0.0, -5.0};  // along-track positions [m]
    std::vector<double> u{speed, speed, speed};
    double min_gamma_dot_1 = 1.0;
    for (int k = 0; k < Ticks(30.0); ++k) {
      for (int i = 0; i < 3; ++i) {
        VehicleState state;
        state.p_W = Eigen::Vector3d(s[i], 5.0 * i, 2.0);
        state.v_W = Eigen::Vector3d(u[i], 0.0, 0.0);
        fleet.measured[i] = state;
      }
      fleet.Step();
      for (int i = 0; i < 3; ++i) {
        const TargetCommand& c = fleet.outputs[i].target;  // sampled at the tick the state was
        const double acc = c.a_W.x() + kp * (c.p_W.x() - s[i]) + kv * (c.v_W.x() - u[i]);
        s[i] += u[i] * kDt + 0.5 * acc * kDt * kDt;
        u[i] += acc * kDt;
      }
      const double t = fleet.time();
      min_gamma_dot_1 = std::min(min_gamma_dot_1, fleet.times[0].gamma_dot);
      if (enabled && t >= 0.1 && t <= 2.0) {
        for (int i = 0; i < 3; ++i) ASSERT_LT(fleet.times[i].gamma_dot, 1.0) << "vehicle " << i << " t = " << t;
      }
    }
    if (enabled) {
      EXPECT_LT(min_gamma_dot_1, 0.9);  // a clear slow-down of a vehicle that was on time
      EXPECT_LT(fleet.PaceError(), 1e-3);
      EXPECT_LT(fleet.CoordinationError(), 1e-3);
      EXPECT_LT(std::abs(speed * fleet.times[2].gamma - s[2]), 1e-2);  // caught up its target
      EXPECT_LT(fleet.times[0].gamma - fleet.time(), -0.1);  // the mission runs late
    } else {
      // Without coordination nobody waits: every target keeps the planned pace, and vehicle 3
      // has to catch up with its target on its own.
      EXPECT_EQ(min_gamma_dot_1, 1.0);
      EXPECT_NEAR(fleet.times[2].gamma, fleet.time(), 1e-9);
      EXPECT_EQ(fleet.CoordinationError(), 0.0);
    }
  }
}

// Fig. 5d: line 1–2–3 converges more slowly than all-to-all (μ 1/3 vs 1). With a = 1, b = 2
// both decay like e^{−t} in the end (b/2 bounds every mode), but the line's λ = 1 mode is
// critically damped (t e^{−t}): its error is larger at every check and in integral.
TEST(TimeCoordinationTest, AllToAllConvergesFasterThanLine) {
  struct Result {
    double integral = 0.0;  // ∫ Eq. (26) dt over 20 s [s²]
    double at_5s = 0.0;     // Eq. (26) at 5 s [s]
  };
  auto run = [](Kind kind) {
    CoordinationFleet fleet(Config(kind));
    Offset(fleet);
    Result r;
    for (int k = 0; k < Ticks(20.0); ++k) {
      fleet.Step();
      r.integral += fleet.CoordinationError() * kDt;
      if (k + 1 == Ticks(5.0)) r.at_5s = fleet.CoordinationError();
    }
    return r;
  };
  const Result all = run(Kind::kAllToAll);
  const Result line = run(Kind::kLine);
  // Measured: integral 0.177 vs 0.219, at 5 s 1.5e-3 vs 2.9e-3.
  EXPECT_LT(all.integral, 0.9 * line.integral);
  EXPECT_LT(all.at_5s, 0.7 * line.at_5s);
  const std::vector<std::uint16_t> ids{1, 2, 3};
  NetworkSpec all_spec;
  NetworkSpec line_spec;
  line_spec.topology = Make(Kind::kLine);
  EXPECT_GT(PeLevel(GraphScheduleFromNetwork(all_spec, ids), 1.0),
            PeLevel(GraphScheduleFromNetwork(line_spec, ids), 1.0));
}

// Eq. (23): switching between {1–2} and {2–3}, each disconnected, the union connected:
// μ > 0 and the fleet converges. With {1–2} only (vehicle 3 never hears anyone) μ = 0 and
// vehicle 3 keeps its offset. A short neighbour timeout keeps the table from bridging the
// switches with stale (extrapolated) values.
TEST(TimeCoordinationTest, SwitchingTopologiesConvergeIffTheUnionIsConnected) {
  for (const bool union_connected : {true, false}) {
    FleetConfig config = Config(Kind::kAllToAll);
    config.network.schedule.push_back({0.0, Make(Kind::kEdges, {{1, 2}})});
    config.network.schedule.push_back({1.0, Make(Kind::kEdges, {union_connected ? std::pair<std::uint16_t, std::uint16_t>{2, 3}
                                                                                : std::pair<std::uint16_t, std::uint16_t>{1, 2}})});
    config.network.switch_period = 2.0;
    config.network.neighbor_timeout = 0.02;
    CoordinationFleet fleet(config);
    Offset(fleet);
    const double mu = PeLevel(GraphScheduleFromNetwork(config.network, config.ids), 2.0);
    for (int k = 0; k < Ticks(60.0); ++k) fleet.Step();
    if (union_connected) {
      EXPECT_GT(mu, 0.1);  // 1/6
      EXPECT_LT(fleet.CoordinationError(), 1e-4);
      EXPECT_LT(fleet.PaceError(), 1e-4);
    } else {
      EXPECT_LT(mu, 1e-12);
      // γ_3 never moves off its own pace: it keeps its −0.05 against the others' 0.05 average.
      EXPECT_NEAR(fleet.times[2].gamma - fleet.time(), -0.05, 1e-9);
      EXPECT_GT(fleet.CoordinationError(), 0.1);
    }
  }
}

TEST(TimeCoordinationTest, LossyNetworkStillConverges) {
  FleetConfig config = Config(Kind::kRing);
  config.ids = {1, 2, 3, 4, 5};
  config.network.loss = 0.5;
  config.network.seed = 3;
  CoordinationFleet fleet(config);
  fleet.times[1].gamma = 0.08;
  fleet.times[3].gamma = -0.06;
  for (int k = 0; k < Ticks(40.0); ++k) fleet.Step();
  EXPECT_LT(fleet.CoordinationError(), 1e-4);
  EXPECT_LT(fleet.PaceError(), 1e-4);
}

// With a delay of d ticks and raw γ_j, each neighbour looks (d + 1) dt γ̇ behind, and the
// fleet settles at γ̇ = b / (b + a (N − 1)(d + 1) dt) (exact for the lockstep recursion);
// extrapolating γ_j by its age restores γ̇ = 1.
TEST(TimeCoordinationTest, DelayBiasAndItsCompensation) {
  const int delay = 4;
  for (const AgeCompensation compensation : {AgeCompensation::kNone, AgeCompensation::kExtrapolate}) {
    FleetConfig config = Config(Kind::kAllToAll);
    config.network.delay_ticks = delay;
    config.compensation = compensation;
    CoordinationFleet fleet(config);
    Offset(fleet);
    for (int k = 0; k < Ticks(30.0); ++k) fleet.Step();
    const double a = fleet.params().a;
    const double b = fleet.params().b;
    const double expected = compensation == AgeCompensation::kNone ? b / (b + a * 2.0 * (delay + 1) * kDt) : 1.0;
    for (const VirtualTime& t : fleet.times) EXPECT_NEAR(t.gamma_dot, expected, 1e-6);
    EXPECT_LT(fleet.CoordinationError(), 1e-4);
  }
}

// A vehicle whose outgoing links are cut is dropped from its neighbours' sums exactly
// neighbor_timeout after its last delivery, and counted again once its links are restored.
TEST(TimeCoordinationTest, SilentVehicleIsDroppedAfterTheTimeout) {
  FleetConfig config = Config(Kind::kAllToAll);
  CoordinationFleet fleet(config);
  const std::uint64_t cut = 300;
  const std::uint64_t restore = 500;
  for (const std::uint16_t to : {1, 2}) {
    ASSERT_TRUE(fleet.ApplyToNetworks([&](NetworkFaultModel& m) { return m.CutLink(3, to, cut); }));
    ASSERT_TRUE(fleet.ApplyToNetworks([&](NetworkFaultModel& m) { return m.RestoreLink(3, to, restore); }));
  }
  // Last delivery: sent at cut − 1, usable at cut. Fresh while k − cut ≤ 50 ticks.
  for (std::uint64_t k = 0; k < 700; ++k) {
    fleet.Step();
    // Nothing is usable at tick 0: the first messages (of tick 0) are usable at tick 1.
    const bool three_heard = k <= cut + 50 || k >= restore + 1;
    ASSERT_EQ(fleet.outputs[0].coordination.neighbours_used, k == 0 ? 0 : three_heard ? 2 : 1) << "k = " << k;
    ASSERT_EQ(fleet.outputs[2].coordination.neighbours_used, k == 0 ? 0 : 2) << "k = " << k;  // 3 still hears
  }
}

}  // namespace
}  // namespace fleet::vehicle
