#include "vehicle/core/coordination_law.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"

namespace fleet::vehicle {
namespace {

// Same formula evaluated in another order: only rounding may differ.
constexpr double kRounding = 1e-12;
constexpr double kDt = 0.01;  // [s], the default control period
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

CoordinationInput NoNeighbours() { return CoordinationInput{}; }

TEST(VirtualTimeLimitsTest, DefaultsFollowEq17AndEq19WithEquality) {
  const planner::Limits limits;  // 6.76, 4.28, 10, 12
  const VirtualTimeLimits l = VirtualTimeLimits::FromLimits(limits);
  EXPECT_FALSE(l.gamma_dot_max_reduced);
  EXPECT_EQ(l.gamma_dot_min, 0.0);
  EXPECT_NEAR(l.gamma_dot_max * limits.v_d_max, limits.v_max, kRounding);  // Eq. (17)
  EXPECT_NEAR(l.gamma_ddot_max * limits.v_d_max + l.gamma_dot_max * l.gamma_dot_max * limits.a_d_max,
              limits.a_max, kRounding);  // Eq. (19)
  // Hand value: 10/6.76 = 1.479290, (12 − 2.188299 · 4.28)/6.76 = 0.389657.
  EXPECT_NEAR(l.gamma_dot_max, 1.479290, 1e-6);
  EXPECT_NEAR(l.gamma_ddot_max, 0.389657, 1e-6);
}

TEST(VirtualTimeLimitsTest, ReducesGammaDotMaxWhenEq19LeavesNoAcceleration) {
  // γ̇_max = 10/5 = 2 would need 2² · 4 = 16 > a_max = 12.
  planner::Limits limits;
  limits.v_d_max = 5.0;
  limits.a_d_max = 4.0;
  limits.v_max = 10.0;
  limits.a_max = 12.0;
  const VirtualTimeLimits l = VirtualTimeLimits::FromLimits(limits);
  EXPECT_TRUE(l.gamma_dot_max_reduced);
  EXPECT_NEAR(l.gamma_dot_max, std::sqrt((12.0 + 4.0) / (2.0 * 4.0)), kRounding);
  EXPECT_NEAR(l.gamma_ddot_max, (12.0 - 4.0) / (2.0 * 5.0), kRounding);
  EXPECT_GT(l.gamma_dot_max, 1.0);  // the planned pace stays reachable
  EXPECT_LE(l.gamma_dot_max * limits.v_d_max, limits.v_max);  // Eq. (17)
  EXPECT_LE(l.gamma_ddot_max * limits.v_d_max + l.gamma_dot_max * l.gamma_dot_max * limits.a_d_max,
            limits.a_max + kRounding);  // Eq. (19)

  // a_max ≤ a_d_max (Eq. 8 violated): still a positive γ̈_max within Eq. (19).
  limits.a_max = 3.0;
  const VirtualTimeLimits m = VirtualTimeLimits::FromLimits(limits);
  EXPECT_TRUE(m.gamma_dot_max_reduced);
  EXPECT_GT(m.gamma_ddot_max, 0.0);
  EXPECT_LE(m.gamma_ddot_max * limits.v_d_max + m.gamma_dot_max * m.gamma_dot_max * limits.a_d_max,
            limits.a_max + kRounding);

  limits.v_max = -1.0;
  EXPECT_THROW(VirtualTimeLimits::FromLimits(limits), std::invalid_argument);
}

TEST(CoordinationLawTest, ConstructorRejectsBadParameters) {
  const auto bad = [](auto edit) {
    CoordinationParams p;
    edit(p);
    return p;
  };
  EXPECT_NO_THROW(CoordinationLaw(CoordinationParams{}));
  EXPECT_THROW(CoordinationLaw(bad([](CoordinationParams& p) { p.a = 0.0; })), std::invalid_argument);
  EXPECT_THROW(CoordinationLaw(bad([](CoordinationParams& p) { p.b = kNaN; })), std::invalid_argument);
  EXPECT_THROW(CoordinationLaw(bad([](CoordinationParams& p) { p.epsilon = 0.0; })), std::invalid_argument);
  EXPECT_THROW(CoordinationLaw(bad([](CoordinationParams& p) { p.alpha_gain = -1.0; })), std::invalid_argument);
  EXPECT_THROW(CoordinationLaw(bad([](CoordinationParams& p) { p.limits.gamma_dot_max = 0.0; })),
               std::invalid_argument);
  EXPECT_THROW(CoordinationLaw(bad([](CoordinationParams& p) { p.limits.gamma_ddot_max = 0.0; })),
               std::invalid_argument);
}

TEST(CoordinationLawTest, InitialConditionIsEq25) {
  const VirtualTime t0 = CoordinationLaw::InitialTime();
  EXPECT_EQ(t0.gamma, 0.0);
  EXPECT_EQ(t0.gamma_dot, 1.0);
  EXPECT_EQ(t0.gamma_ddot, 0.0);
  // At the planned pace with nobody to coordinate with, nothing changes: γ advances by dt.
  const CoordinationLaw law;
  const CoordinationOutput out = law.Step(t0, NoNeighbours(), kDt);
  EXPECT_EQ(out.status, CoordinationStatus::kOk);
  EXPECT_NEAR(out.time.gamma, kDt, kRounding);
  EXPECT_EQ(out.time.gamma_dot, 1.0);
  EXPECT_EQ(out.time.gamma_ddot, 0.0);
}

// Alone, γ̈ = −b(γ̇ − 1); integrating a constant γ̈ per tick gives the recursion
//   γ̇_{k+1} − 1 = r (γ̇_k − 1),  r = 1 − b dt,
//   γ_{k+1} = γ_k + γ̇_k dt − ½ b (γ̇_k − 1) dt²,
// whose closed form is checked here; the continuous solution 1 + δ e^{−bt} within O(dt).
TEST(CoordinationLawTest, SpeedTrackingMatchesClosedForm) {
  const CoordinationLaw law;  // b = 2
  const double b = law.params().b;
  const double delta = 0.1;  // b δ = 0.2 < γ̈_max = 0.39: no saturation
  VirtualTime time{0.0, 1.0 + delta, 0.0};
  const int steps = 300;
  for (int k = 0; k < steps; ++k) time = law.Step(time, NoNeighbours(), kDt).time;

  const double r = 1.0 - b * kDt;
  const double rk = std::pow(r, steps);
  EXPECT_NEAR(time.gamma_dot, 1.0 + delta * rk, kRounding);
  const double gamma_closed = steps * kDt + delta * kDt * (1.0 - 0.5 * b * kDt) * (1.0 - rk) / (1.0 - r);
  EXPECT_NEAR(time.gamma, gamma_closed, 1e-11);  // 300 additions of O(1e-2) each

  // Continuous time: γ̇ − 1 = δ e^{−bt}, γ = t + (δ/b)(1 − e^{−bt}). The recursion's factor
  // r = 1 − b dt instead of e^{−b dt} shifts the integral of γ̇ − 1 by ~ b dt/2 = 1 % of δ/b,
  // i.e. 5e-4 s in γ, and γ̇ by δ e^{−bt}(1 − e^{−k(b dt)²/2}) ≈ 1.5e-5.
  const double t = steps * kDt;
  constexpr double kEulerTolerance = 1e-3;  // [-] and [s], twice the estimate above
  EXPECT_NEAR(time.gamma_dot, 1.0 + delta * std::exp(-b * t), kEulerTolerance);
  EXPECT_NEAR(time.gamma, t + delta / b * (1.0 - std::exp(-b * t)), kEulerTolerance);
}

TEST(CoordinationLawTest, AlphaSlowsTheTargetOfAVehicleBehindIt) {
  const CoordinationLaw law;
  const CoordinationParams& p = law.params();
  CoordinationInput input;
  input.v_c_W = Eigen::Vector3d(3.0, 4.0, 0.0);  // |v_c| = 5 m/s
  // Vehicle 0.1 m behind its target along v_c: e_p = p_c − p points along v_c (Eq. 20).
  input.e_p_W = 0.1 * input.v_c_W.normalized() + Eigen::Vector3d(0.0, 0.0, 0.3);  // + lateral
  const VirtualTime t0 = CoordinationLaw::InitialTime();
  const CoordinationOutput behind = law.Step(t0, input, kDt);
  const double alpha_expected = p.alpha_gain * input.v_c_W.dot(input.e_p_W) / (5.0 + p.epsilon);
  EXPECT_NEAR(behind.alpha_bar, alpha_expected, kRounding);
  EXPECT_GT(behind.alpha_bar, 0.0);
  EXPECT_NEAR(behind.gamma_ddot_raw, -alpha_expected, kRounding);
  EXPECT_LT(behind.time.gamma_dot, 1.0);

  input.e_p_W = -input.e_p_W;  // ahead of its target: the target speeds up
  const CoordinationOutput ahead = law.Step(t0, input, kDt);
  EXPECT_LT(ahead.alpha_bar, 0.0);
  EXPECT_GT(ahead.time.gamma_dot, 1.0);

  input.e_p_W = Eigen::Vector3d(0.0, 0.0, 2.0);  // purely lateral error: no along-track term
  EXPECT_EQ(law.Step(t0, input, kDt).alpha_bar, 0.0);
}

// A constant along-track error e (e.g. a tracking lag, or a position sample older than the
// target) is a constant ᾱ: alone, the target settles at γ̇ = γ̇_d − ᾱ/b, a pace error, not a
// coordination error.
TEST(CoordinationLawTest, SteadyAlongTrackErrorBiasesThePace) {
  const CoordinationLaw law;
  const CoordinationParams& p = law.params();
  CoordinationInput input;
  input.v_c_W = Eigen::Vector3d(5.0, 0.0, 0.0);
  input.e_p_W = Eigen::Vector3d(0.05, 0.0, 0.0);  // 5 cm behind
  VirtualTime time = CoordinationLaw::InitialTime();
  for (int k = 0; k < 2000; ++k) time = law.Step(time, input, kDt).time;  // 20 s ≫ 1/b
  const double alpha = p.alpha_gain * 5.0 * 0.05 / (5.0 + p.epsilon);
  EXPECT_NEAR(time.gamma_dot, 1.0 - alpha / p.b, 1e-9);  // (1 − b dt)^2000 ≈ 2e-18
}

TEST(CoordinationLawTest, ConsensusPullsTowardsNeighbours) {
  const CoordinationLaw law;
  const std::array<double, 2> neighbours{0.15, 0.05};  // both ahead of γ_i = 0
  CoordinationInput input;
  input.gamma_neighbours = neighbours;
  const CoordinationOutput out = law.Step(CoordinationLaw::InitialTime(), input, kDt);
  EXPECT_EQ(out.neighbours_used, 2);
  EXPECT_NEAR(out.consensus, -0.2, kRounding);
  EXPECT_NEAR(out.gamma_ddot_raw, law.params().a * 0.2, kRounding);  // catch up
  EXPECT_GT(out.time.gamma_dot, 1.0);

  // γ̇_d, γ̈_d enter as in Eq. (24): at γ̇ = γ̇_d only the feed-forward remains.
  CoordinationInput paced;
  paced.gamma_dot_d = 0.8;
  paced.gamma_ddot_d = -0.1;
  const CoordinationOutput o = law.Step(VirtualTime{2.0, 0.8, 0.0}, paced, kDt);
  EXPECT_NEAR(o.gamma_ddot_raw, -0.1, kRounding);
}

TEST(CoordinationLawTest, DisabledTracksOnlyTheDesiredPace) {
  CoordinationParams params;
  params.enabled = false;
  const CoordinationLaw law(params);
  const std::array<double, 1> neighbours{5.0};
  CoordinationInput input;
  input.gamma_neighbours = neighbours;
  input.v_c_W = Eigen::Vector3d(5.0, 0.0, 0.0);
  input.e_p_W = Eigen::Vector3d(3.0, 0.0, 0.0);
  const CoordinationOutput out = law.Step(CoordinationLaw::InitialTime(), input, kDt);
  EXPECT_EQ(out.gamma_ddot_raw, 0.0);
  EXPECT_EQ(out.time.gamma_dot, 1.0);
}

// Saturation (Eqs. 17, 19): random, often extreme inputs over many ticks never push γ̇ out of
// [0, γ̇_max] or the per-tick change of γ̇ beyond γ̈_max dt; both bounds are actually reached.
TEST(CoordinationLawTest, SaturationHoldsUnderExtremeInputs) {
  const CoordinationLaw law;
  const VirtualTimeLimits& l = law.params().limits;
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> wide(-20.0, 20.0);
  std::bernoulli_distribution flip(0.002);  // change sign of the push every ~500 ticks
  double push = 10.0;
  VirtualTime time = CoordinationLaw::InitialTime();
  bool hit_max = false;
  bool hit_min = false;
  constexpr double kBoundSlack = 1e-12;  // rounding of γ̇ + γ̈ dt
  for (int k = 0; k < 20000; ++k) {
    if (flip(rng)) push = -push;
    std::array<double, 3> neighbours{time.gamma + push + wide(rng), time.gamma + push, wide(rng)};
    CoordinationInput input;
    input.gamma_neighbours = neighbours;
    input.gamma_dot_d = 1.0 + 0.5 * wide(rng) / 20.0;
    input.v_c_W = Eigen::Vector3d(wide(rng), wide(rng), wide(rng));
    input.e_p_W = Eigen::Vector3d(wide(rng), wide(rng), wide(rng));
    const CoordinationOutput out = law.Step(time, input, kDt);
    ASSERT_GE(out.time.gamma_dot, l.gamma_dot_min) << "k = " << k;
    ASSERT_LE(out.time.gamma_dot, l.gamma_dot_max) << "k = " << k;
    ASSERT_LE(std::abs(out.time.gamma_ddot), l.gamma_ddot_max) << "k = " << k;
    ASSERT_LE(std::abs(out.time.gamma_dot - time.gamma_dot), l.gamma_ddot_max * kDt + kBoundSlack)
        << "k = " << k;
    ASSERT_GE(out.time.gamma, time.gamma) << "targets never run backwards, k = " << k;
    hit_max = hit_max || out.time.gamma_dot == l.gamma_dot_max;
    hit_min = hit_min || out.time.gamma_dot == l.gamma_dot_min;
    time = out.time;
  }
  EXPECT_TRUE(hit_max);
  EXPECT_TRUE(hit_min);
}

// A bound reached within a tick: constant γ̈ until it, then γ̇ held.
TEST(CoordinationLawTest, IntegratesExactlyUpToTheBound) {
  const CoordinationLaw law;
  const VirtualTimeLimits& l = law.params().limits;
  const double gap = 0.001;  // γ̇_max − γ̇ < γ̈_max dt = 0.0039: hit within the tick
  const VirtualTime start{1.0, l.gamma_dot_max - gap, 0.0};
  const std::array<double, 1> far_ahead{100.0};
  CoordinationInput input;
  input.gamma_neighbours = far_ahead;
  const CoordinationOutput out = law.Step(start, input, kDt);
  EXPECT_TRUE(out.gamma_ddot_saturated);
  EXPECT_TRUE(out.gamma_dot_saturated);
  const double t_hit = gap / l.gamma_ddot_max;
  const double gamma_expected = 1.0 + start.gamma_dot * t_hit + 0.5 * l.gamma_ddot_max * t_hit * t_hit +
                                l.gamma_dot_max * (kDt - t_hit);
  EXPECT_NEAR(out.time.gamma, gamma_expected, kRounding);
  EXPECT_EQ(out.time.gamma_dot, l.gamma_dot_max);
  EXPECT_EQ(out.time.gamma_ddot, 0.0);  // held at the bound

  // Stopped target pushed backwards stays stopped; γ does not move.
  const VirtualTime stopped{3.0, 0.0, 0.0};
  const std::array<double, 1> far_behind{-100.0};
  input.gamma_neighbours = far_behind;
  const CoordinationOutput held = law.Step(stopped, input, kDt);
  EXPECT_EQ(held.time.gamma, 3.0);
  EXPECT_EQ(held.time.gamma_dot, 0.0);
  EXPECT_EQ(held.time.gamma_ddot, 0.0);

  // An own γ̇ above γ̇_max is clamped first.
  const CoordinationOutput clamped = law.Step(VirtualTime{0.0, 5.0, 0.0}, CoordinationInput{}, kDt);
  EXPECT_LE(clamped.time.gamma_dot, l.gamma_dot_max);
}

TEST(CoordinationLawTest, NonFiniteInputsAreIgnoredWithAStatus) {
  const CoordinationLaw law;
  const VirtualTime t0{1.0, 1.05, 0.0};
  const std::array<double, 2> good{1.1, 0.9};
  CoordinationInput clean;
  clean.gamma_neighbours = good;
  clean.v_c_W = Eigen::Vector3d(4.0, 0.0, 0.0);
  const CoordinationOutput reference = law.Step(t0, clean, kDt);
  ASSERT_EQ(reference.status, CoordinationStatus::kOk);

  const std::array<double, 4> with_nan{1.1, kNaN, 0.9, std::numeric_limits<double>::infinity()};
  CoordinationInput noisy = clean;
  noisy.gamma_neighbours = with_nan;
  const CoordinationOutput skipped = law.Step(t0, noisy, kDt);
  EXPECT_EQ(skipped.status, CoordinationStatus::kInputIgnored);
  EXPECT_EQ(skipped.neighbours_used, 2);
  EXPECT_EQ(skipped.neighbours_skipped, 2);
  EXPECT_EQ(skipped.time.gamma, reference.time.gamma);
  EXPECT_EQ(skipped.time.gamma_dot, reference.time.gamma_dot);

  CoordinationInput bad_e_p = clean;
  bad_e_p.e_p_W = Eigen::Vector3d(kNaN, 0.0, 0.0);  // treated as e_p = 0 (the clean case)
  const CoordinationOutput e_p_out = law.Step(t0, bad_e_p, kDt);
  EXPECT_EQ(e_p_out.status, CoordinationStatus::kInputIgnored);
  EXPECT_TRUE(e_p_out.e_p_ignored);
  EXPECT_EQ(e_p_out.time.gamma_dot, reference.time.gamma_dot);

  CoordinationInput bad_pace = clean;
  bad_pace.gamma_dot_d = kNaN;   // → 1, the default of `clean`
  bad_pace.gamma_ddot_d = kNaN;  // → 0
  const CoordinationOutput pace_out = law.Step(t0, bad_pace, kDt);
  EXPECT_EQ(pace_out.status, CoordinationStatus::kInputIgnored);
  EXPECT_EQ(pace_out.time.gamma_dot, reference.time.gamma_dot);

  for (const double dt : {0.0, -kDt, kNaN}) {
    const CoordinationOutput o = law.Step(t0, clean, dt);
    EXPECT_EQ(o.status, CoordinationStatus::kBadStep) << "dt = " << dt;
    EXPECT_EQ(o.time.gamma, t0.gamma);
  }
  EXPECT_EQ(law.Step(VirtualTime{kNaN, 1.0, 0.0}, clean, kDt).status, CoordinationStatus::kBadStep);
}

TEST(CoordinationLawTest, StepDoesNotAllocate) {
  const CoordinationLaw law;
  const std::array<double, 3> neighbours{0.1, -0.2, 0.3};
  CoordinationInput input;
  input.gamma_neighbours = neighbours;
  input.v_c_W = Eigen::Vector3d(1.0, 2.0, 3.0);
  input.e_p_W = Eigen::Vector3d(0.1, 0.0, -0.1);
  VirtualTime time = CoordinationLaw::InitialTime();
  const std::size_t before = test::AllocationCount();
  for (int k = 0; k < 100; ++k) time = law.Step(time, input, kDt).time;
  EXPECT_EQ(test::AllocationCount(), before);
  EXPECT_TRUE(std::isfinite(time.gamma));
}

}  // namespace
}  // namespace fleet::vehicle
