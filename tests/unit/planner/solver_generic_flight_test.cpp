// The flight written for any scalar (generic_flight.hpp): with double it is the solver's flight
// (TransitionProblem::Flight, PhQuinticHermiteInFrame) to rounding; with the AD scalar its
// derivatives are central differences of the double version.

#include "planner/solver/generic_flight.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "planner/solver/transition_problem.hpp"

namespace fleet::planner {
namespace {

using generic::Dual;

generic::FlightConstants Constants(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  generic::FlightConstants k;
  k.p_start = Eigen::Vector3d(5.0 * u(rng), 5.0 * u(rng), 1.0 + u(rng));
  k.p_goal = Eigen::Vector3d(40.0 + 5.0 * u(rng), 60.0 + 5.0 * u(rng), 10.0 + u(rng));
  k.v_start = 1.0 + u(rng);
  k.v_goal = 4.0 + u(rng);
  k.flight_path_start = 0.2 * u(rng);
  k.flight_path_goal = 0.2 * u(rng);
  k.length = (k.p_goal - k.p_start).norm();
  k.R_WL = FrameAlong(k.p_goal - k.p_start);
  k.reference_duration = 15.0;
  return k;
}

struct Variables {
  double d_i, d_f, phi_0, phi_2, course_start, course_goal, duration;
};

Variables RandomVariables(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return {1.0 + 0.4 * u(rng), 0.8 + 0.3 * u(rng), u(rng), u(rng), 0.9 + 0.3 * u(rng), 0.2 * u(rng), 1.2 + 0.2 * u(rng)};
}

generic::Flight<double> DoubleFlight(const generic::FlightConstants& k, const Variables& v) {
  return generic::BuildFlight<double>(k, v.d_i, v.d_f, v.phi_0, v.phi_2, v.course_start, v.course_goal, v.duration);
}

TEST(SolverGenericFlightTest, DoubleIsTheSolversFlight) {
  std::mt19937 rng(5);
  constexpr double kRounding = 1e-12;  // relative to the coordinates (~60 m)
  for (int trial = 0; trial < 20; ++trial) {
    const generic::FlightConstants k = Constants(rng);
    const Variables v = RandomVariables(rng);
    const generic::Flight<double> f = DoubleFlight(k, v);
    const PhQuintic reference = PhQuinticHermiteInFrame(
        k.R_WL, k.p_start, k.p_goal, v.d_i * k.length * TangentFromAngles(v.course_start, k.flight_path_start),
        v.d_f * k.length * TangentFromAngles(v.course_goal, k.flight_path_goal), v.phi_0, v.phi_2);
    const double scale = k.p_goal.cwiseAbs().maxCoeff();
    EXPECT_LT((f.control_points - reference.control_points).cwiseAbs().maxCoeff(), kRounding * scale);
    EXPECT_LT((f.hodograph - reference.hodograph).cwiseAbs().maxCoeff(), kRounding * scale);
    EXPECT_LT((f.sigma - reference.sigma).cwiseAbs().maxCoeff(), kRounding * scale);
    EXPECT_NEAR(f.arc_length, reference.arc_length, kRounding * scale);
    EXPECT_NEAR(f.duration, v.duration * k.reference_duration, 1e-15 * k.reference_duration);
    EXPECT_NEAR(f.duration * (f.theta[0] + f.theta[1] + f.theta[2]) / 3.0, 1.0, 1e-14);  // ζ(1) = 1
  }
}

TEST(SolverGenericFlightTest, DualDerivativesAreCentralDifferences) {
  std::mt19937 rng(6);
  constexpr double kStep = 1e-6;
  // Central differences on quantities up to ~100: truncation ~1e-12, rounding ~1e-14·100/1e-6.
  constexpr double kRelative = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const generic::FlightConstants k = Constants(rng);
    const Variables v = RandomVariables(rng);
    const double values[7] = {v.d_i, v.d_f, v.phi_0, v.phi_2, v.course_start, v.course_goal, v.duration};
    const auto seeded = [&](int var) { return generic::Seed(values[var], var); };
    const generic::Flight<Dual> f =
        generic::BuildFlight<Dual>(k, seeded(0), seeded(1), seeded(2), seeded(3), seeded(4), seeded(5), seeded(6));
    const double tau = 0.37;
    for (int var = 0; var < 7; ++var) {
      double plus_values[7];
      double minus_values[7];
      std::copy(values, values + 7, plus_values);
      std::copy(values, values + 7, minus_values);
      plus_values[var] += kStep;
      minus_values[var] -= kStep;
      const auto build = [&](const double* x) {
        return generic::BuildFlight<double>(k, x[0], x[1], x[2], x[3], x[4], x[5], x[6]);
      };
      const generic::Flight<double> plus = build(plus_values);
      const generic::Flight<double> minus = build(minus_values);
      const auto check = [&](const Dual& exact, double p, double m, const char* what) {
        const double fd = (p - m) / (2.0 * kStep);
        EXPECT_NEAR(exact.derivatives()(var), fd, kRelative * std::max(1.0, std::abs(fd)))
            << what << ", variable " << var << ", trial " << trial;
      };
      for (int c = 0; c < 6; ++c) {
        for (int r = 0; r < 3; ++r) {
          check(f.control_points(r, c), plus.control_points(r, c), minus.control_points(r, c), "P");
        }
      }
      check(f.arc_length, plus.arc_length, minus.arc_length, "arc length");
      for (int t = 0; t < 3; ++t) check(f.theta[t], plus.theta[t], minus.theta[t], "theta");
      check(generic::SpeedAt(f, tau), generic::SpeedAt(plus, tau), generic::SpeedAt(minus, tau), "speed");
      check(generic::AccelerationSquaredAt(f, tau), generic::AccelerationSquaredAt(plus, tau),
            generic::AccelerationSquaredAt(minus, tau), "acceleration²");
      const generic::Vec3<Dual> p = generic::PositionAtTime(f, tau);
      const Eigen::Vector3d pp = generic::PositionAtTime(plus, tau);
      const Eigen::Vector3d pm = generic::PositionAtTime(minus, tau);
      for (int r = 0; r < 3; ++r) check(p(r), pp(r), pm(r), "position at time");
    }
  }
}

}  // namespace
}  // namespace fleet::planner
