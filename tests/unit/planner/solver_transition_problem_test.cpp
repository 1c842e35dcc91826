// The NLP of Eq. (6): the flights the variables make (boundary conditions of Eq. 7, ζ(1) = 1),
// the certified constraint values against dense sampling, and the Danskin Jacobian and the
// envelope Hessian against finite differences of the certified values.

#include "planner/solver/transition_problem.hpp"

#include <cmath>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "planner/trajectory/bezier.hpp"
#include "planner/trajectory/trajectory.hpp"

namespace fleet::planner {
namespace {

constexpr double kPi = 3.14159265358979323846;

mission::VehicleSpec Vehicle(std::uint16_t id, const Eigen::Vector3d& start, const Eigen::Vector3d& goal) {
  mission::VehicleSpec v;
  v.id = id;
  v.start.position = start;
  v.start.speed = 0.0;  // free course
  v.goal.position = goal;
  v.goal.speed = 4.0;
  v.goal.course_deg = 0.0;
  v.limits = {6.76, 4.28, 10.0, 12.0};
  return v;
}

// The article's Table I transition.
mission::Mission TableOne(mission::Deconfliction deconfliction) {
  mission::Mission m;
  m.deconfliction = deconfliction;
  m.E_d = 2.0;
  m.vehicles = {Vehicle(1, {0, 2.5, 1}, {45, 60, 10}), Vehicle(2, {5, 5, 1}, {45, 63, 10}),
                Vehicle(3, {3, 1, 1}, {45, 66, 10})};
  return m;
}

// A generic (not optimal, not symmetric) point: curved paths, T_d near the reference.
std::vector<double> GenericPoint(const TransitionProblem& problem, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x(static_cast<std::size_t>(problem.num_variables()));
  for (int i = 0; i < problem.num_vehicles(); ++i) {
    const VehicleVariables& v = problem.variables(i);
    x[static_cast<std::size_t>(v.d_i)] = 1.2 + 0.3 * u(rng);
    x[static_cast<std::size_t>(v.d_f)] = 0.9 + 0.2 * u(rng);
    x[static_cast<std::size_t>(v.phi_0)] = 0.5 * u(rng);
    x[static_cast<std::size_t>(v.phi_2)] = 0.5 * u(rng);
    if (v.course_start >= 0) x[static_cast<std::size_t>(v.course_start)] = problem.ChordCourse(i) + 0.2 * u(rng);
  }
  x[static_cast<std::size_t>(problem.duration_index())] = 1.3;
  return x;
}

TEST(SolverTransitionProblemTest, LayoutIsFourPerVehiclePlusFreeCoursesPlusOne) {
  const TransitionProblem problem(TableOne(mission::Deconfliction::kTemporal));
  // 4 per vehicle, one free start course each, one common T_d.
  EXPECT_EQ(problem.num_variables(), 3 * 5 + 1);
  mission::Mission m = TableOne(mission::Deconfliction::kTemporal);
  for (auto& v : m.vehicles) v.start.course_deg = 45.0;
  EXPECT_EQ(TransitionProblem(m).num_variables(), 4 * 3 + 1);  // the article's 4N + 1
  // Rows: per vehicle θ_1 ≥ 0 and K speed and K acceleration pieces; per pair K' pieces.
  TransitionProblemOptions options;
  EXPECT_EQ(problem.num_constraints(), 3 * (1 + 2 * options.pieces) + 3 * options.separation_pieces);
}

TEST(SolverTransitionProblemTest, FlightsMeetTheBoundaryConditionsAndEndAtZetaOne) {
  const mission::Mission m = TableOne(mission::Deconfliction::kTemporal);
  const TransitionProblem problem(m);
  std::mt19937 rng(5);
  constexpr double kExact = 1e-9;  // constructions are exact to rounding on 100 m scales
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<double> x = GenericPoint(problem, rng);
    for (int i = 0; i < problem.num_vehicles(); ++i) {
      const mission::VehicleSpec& spec = m.vehicles[static_cast<std::size_t>(i)];
      const Segment s = problem.MakeTransitionSegment(i, x.data());
      ASSERT_FALSE(CheckSegment(s).has_value()) << *CheckSegment(s);
      const TrajectoryPoint start = EvaluateSegment(s, 0.0);
      const TrajectoryPoint goal = EvaluateSegment(s, s.duration);
      EXPECT_LT((start.p_W - spec.start.position).norm(), kExact);
      EXPECT_LT((goal.p_W - spec.goal.position).norm(), kExact);
      EXPECT_NEAR(start.v_W.norm(), spec.start.speed, kExact);
      EXPECT_NEAR(goal.v_W.norm(), spec.goal.speed, kExact);
      EXPECT_NEAR(goal.zeta, 1.0, kExact);
      // Goal course 0, flight path 0: the velocity at the goal points along +x.
      EXPECT_NEAR(goal.v_W.normalized().x(), 1.0, kExact);
      // Free start course: the tangent is horizontal (flight_path 0) at the variable's heading.
      const Eigen::Vector3d t0 = (s.spatial[1] - s.spatial[0]).normalized();
      const double course = x[static_cast<std::size_t>(problem.variables(i).course_start)];
      EXPECT_NEAR(t0.x(), std::cos(course), kExact);
      EXPECT_NEAR(t0.y(), std::sin(course), kExact);
      EXPECT_NEAR(t0.z(), 0.0, kExact);
    }
  }
}

TEST(SolverTransitionProblemTest, FrameRotationKeepsThePythagoreanHodograph) {
  // |p'(ζ)| must equal σ(ζ) after the rotation back to the world frame, for chords in every
  // direction (including −x, the quaternion square root's branch cut in the world frame).
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d a(u(rng), u(rng), u(rng));
    const Eigen::Vector3d chord = trial == 0 ? Eigen::Vector3d(-30, 0, 0) : Eigen::Vector3d(30 * u(rng), 30 * u(rng), 10 * u(rng));
    const Eigen::Vector3d d_i = 25.0 * (chord.normalized() + 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized();
    const Eigen::Vector3d d_f = 25.0 * (chord.normalized() + 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized();
    const PhQuintic p = PhQuinticHermiteInFrame(FrameAlong(chord), a, a + chord, d_i, d_f, u(rng), u(rng));
    EXPECT_LT((p.control_points.col(0) - a).norm(), 1e-12);
    EXPECT_LT((p.control_points.col(5) - (a + chord)).norm(), 1e-12);
    EXPECT_LT((5.0 * (p.control_points.col(1) - p.control_points.col(0)) - d_i).norm(), 1e-9);
    EXPECT_LT((5.0 * (p.control_points.col(5) - p.control_points.col(4)) - d_f).norm(), 1e-9);
    const auto hodograph = DerivativeBezier(p.control_points);
    for (int k = 0; k <= 20; ++k) {
      const double zeta = k / 20.0;
      EXPECT_NEAR(EvaluateBezier(hodograph, zeta).norm(), EvaluateBezier(p.sigma, zeta)(0), 1e-9 * 30.0);
    }
  }
}

TEST(SolverTransitionProblemTest, ConstraintValuesMatchDenseSampling) {
  const mission::Mission m = TableOne(mission::Deconfliction::kTemporal);
  const TransitionProblem problem(m);
  std::mt19937 rng(21);
  const std::vector<double> x = GenericPoint(problem, rng);
  const std::vector<ConstraintPoint> points = problem.Constraints(x.data());
  TransitionProblemOptions options;
  const int K = options.pieces;
  const int Ks = options.separation_pieces;
  std::vector<Trajectory> flights;
  for (int i = 0; i < 3; ++i) flights.emplace_back(std::vector<Segment>{problem.MakeTransitionSegment(i, x.data())});
  const double T = flights[0].duration();
  // Each row is the extremum over its own piece of τ: compare with a dense sample of that piece.
  constexpr int kSamplesPerPiece = 4000;
  constexpr double kSampling = 1e-5;  // relative: extrema are quadratic, samples 6e-5 apart in τ
  for (int i = 0; i < 3; ++i) {
    const auto& limits = m.vehicles[static_cast<std::size_t>(i)].limits;
    for (int k = 0; k < K; ++k) {
      double v_max = 0.0;
      double a_max = 0.0;
      for (int s = 0; s <= kSamplesPerPiece; ++s) {
        const double tau = (k + static_cast<double>(s) / kSamplesPerPiece) / K;
        const TrajectoryPoint p = flights[static_cast<std::size_t>(i)].Evaluate(tau * T);
        v_max = std::max(v_max, p.v_W.norm());
        a_max = std::max(a_max, p.a_W.squaredNorm());
      }
      const int speed_row = i * (1 + 2 * K) + 1 + k;
      const int accel_row = i * (1 + 2 * K) + 1 + K + k;
      EXPECT_GE(points[static_cast<std::size_t>(speed_row)].value, v_max / limits.v_d_max * (1 - 1e-8));
      EXPECT_NEAR(points[static_cast<std::size_t>(speed_row)].value, v_max / limits.v_d_max, kSampling);
      EXPECT_GE(points[static_cast<std::size_t>(accel_row)].value,
                a_max / (limits.a_d_max * limits.a_d_max) * (1 - 1e-8));
      EXPECT_NEAR(points[static_cast<std::size_t>(accel_row)].value, a_max / (limits.a_d_max * limits.a_d_max),
                  kSampling * std::max(1.0, points[static_cast<std::size_t>(accel_row)].value));
    }
  }
  int row = 3 * (1 + 2 * K);
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      for (int k = 0; k < Ks; ++k, ++row) {
        double d_min = 1e9;
        for (int s = 0; s <= kSamplesPerPiece; ++s) {
          const double t = (k + static_cast<double>(s) / kSamplesPerPiece) / Ks * T;
          d_min = std::min(d_min, (flights[static_cast<std::size_t>(i)].Evaluate(t).p_W -
                                   flights[static_cast<std::size_t>(j)].Evaluate(t).p_W).norm());
        }
        EXPECT_LE(points[static_cast<std::size_t>(row)].value, d_min / m.E_d * (1 + 1e-8)) << problem.DescribeRow(row);
        EXPECT_NEAR(points[static_cast<std::size_t>(row)].value, d_min / m.E_d, kSampling) << problem.DescribeRow(row);
      }
    }
  }
}

// Jacobian (Danskin) and Hessian (envelope) against central differences of the certified values
// with the extremisers found anew at every perturbed point.
void CheckDerivatives(mission::Deconfliction deconfliction, unsigned seed, bool zero_acceleration = false) {
  mission::Mission m = TableOne(deconfliction);
  m.vehicles[0].goal.zero_acceleration = zero_acceleration;  // vehicles with and without the rows
  m.vehicles[2].goal.zero_acceleration = zero_acceleration;
  const TransitionProblem problem(m);
  std::mt19937 rng(seed);
  const std::vector<double> x = GenericPoint(problem, rng);
  const int n = problem.num_variables();
  const auto points = problem.Constraints(x.data());
  const int vehicle_rows = problem.pair_row(0);

  std::vector<double> jacobian(problem.jacobian_structure().size());
  problem.Jacobian(x.data(), points, jacobian.data());
  constexpr double kStep = 1e-5;
  // Central differences of certified extrema: O(h²) truncation plus the extremum's resolution
  // (1e-9 relative) over h, ~1e-4 relative in the worst case.
  constexpr double kJacobianTolerance = 2e-4;
  for (std::size_t e = 0; e < jacobian.size(); ++e) {
    const auto [row, col] = problem.jacobian_structure()[e];
    if (row >= vehicle_rows && points[static_cast<std::size_t>(row)].value * m.E_d < 1e-3) continue;  // |Δ| kink at 0
    std::vector<double> plus = x;
    std::vector<double> minus = x;
    plus[static_cast<std::size_t>(col)] += kStep;
    minus[static_cast<std::size_t>(col)] -= kStep;
    const double fd = (problem.Constraints(plus.data())[static_cast<std::size_t>(row)].value -
                       problem.Constraints(minus.data())[static_cast<std::size_t>(row)].value) /
                      (2.0 * kStep);
    EXPECT_NEAR(jacobian[e], fd, kJacobianTolerance * (1.0 + std::abs(fd))) << problem.DescribeRow(row) << ", column " << col;
  }

  std::vector<double> gradient(static_cast<std::size_t>(n));
  problem.CostGradient(x.data(), gradient.data());
  for (int c = 0; c < n; ++c) {
    std::vector<double> plus = x;
    std::vector<double> minus = x;
    plus[static_cast<std::size_t>(c)] += kStep;
    minus[static_cast<std::size_t>(c)] -= kStep;
    const double fd = (problem.Cost(plus.data()) - problem.Cost(minus.data())) / (2.0 * kStep);
    EXPECT_NEAR(gradient[static_cast<std::size_t>(c)], fd, 1e-7) << "cost, column " << c;
  }

  // Lagrangian with random multipliers on the rows whose extremum is well away from zero distance.
  std::uniform_real_distribution<double> u(0.1, 1.0);
  std::vector<double> lambda(static_cast<std::size_t>(problem.num_constraints()));
  for (std::size_t r = 0; r < lambda.size(); ++r) lambda[r] = points[r].value > 0.25 ? u(rng) : 0.0;
  for (int i = 0; i < problem.num_vehicles(); ++i) {  // goal accelerations: equalities, any value and sign
    if (!problem.zero_goal_acceleration(i)) continue;
    for (int r = problem.vehicle_row(i + 1) - 3; r < problem.vehicle_row(i + 1); ++r) {
      lambda[static_cast<std::size_t>(r)] = (r % 2 == 0 ? 1.0 : -1.0) * u(rng);
    }
  }
  constexpr double kObjFactor = 0.7;
  std::vector<double> hessian(problem.hessian_structure().size());
  problem.LagrangianHessian(x.data(), points, kObjFactor, lambda.data(), hessian.data());
  const auto lagrangian_gradient = [&](const std::vector<double>& at) {
    std::vector<double> g(static_cast<std::size_t>(n));
    problem.CostGradient(at.data(), g.data());
    for (double& v : g) v *= kObjFactor;
    const auto p = problem.Constraints(at.data());
    std::vector<double> J(problem.jacobian_structure().size());
    problem.Jacobian(at.data(), p, J.data());
    for (std::size_t e = 0; e < J.size(); ++e) {
      const auto [row, col] = problem.jacobian_structure()[e];
      g[static_cast<std::size_t>(col)] += lambda[static_cast<std::size_t>(row)] * J[e];
    }
    return g;
  };
  double largest = 0.0;
  for (double h : hessian) largest = std::max(largest, std::abs(h));
  // Second derivatives from differences of differences: agreement to ~1 % of the largest entry
  // is what a Newton step needs and what the two step sizes allow.
  const double kHessianTolerance = 1e-2 * largest;
  for (std::size_t e = 0; e < hessian.size(); ++e) {
    const auto [r, c] = problem.hessian_structure()[e];
    std::vector<double> plus = x;
    std::vector<double> minus = x;
    plus[static_cast<std::size_t>(c)] += kStep;
    minus[static_cast<std::size_t>(c)] -= kStep;
    const double fd = (lagrangian_gradient(plus)[static_cast<std::size_t>(r)] -
                       lagrangian_gradient(minus)[static_cast<std::size_t>(r)]) /
                      (2.0 * kStep);
    EXPECT_NEAR(hessian[e], fd, kHessianTolerance) << "Hessian (" << r << ", " << c << ")";
  }
  EXPECT_GT(largest, 1.0);  // the check compared something
}

TEST(SolverTransitionProblemTest, TemporalDerivativesMatchFiniteDifferences) {
  CheckDerivatives(mission::Deconfliction::kTemporal, 3);
  CheckDerivatives(mission::Deconfliction::kTemporal, 4);
}

TEST(SolverTransitionProblemTest, SpatialDerivativesMatchFiniteDifferences) {
  CheckDerivatives(mission::Deconfliction::kSpatial, 3);
}

TEST(SolverTransitionProblemTest, GoalAccelerationDerivativesMatchFiniteDifferences) {
  CheckDerivatives(mission::Deconfliction::kTemporal, 3, true);
  CheckDerivatives(mission::Deconfliction::kSpatial, 5, true);
}

// The AD Jacobian and cost gradient against central differences of the same pointwise functions
// (each row at its fixed extremiser) at random points, both deconflictions, free and given courses.
void CheckAutomaticDerivatives(mission::Deconfliction deconfliction, unsigned seed, bool zero_acceleration = false) {
  mission::Mission m = TableOne(deconfliction);
  m.vehicles[2].goal.course_deg.reset();  // a free goal course too: 7 local coordinates
  m.vehicles[1].goal.zero_acceleration = zero_acceleration;  // goal rows with a given course
  m.vehicles[2].goal.zero_acceleration = zero_acceleration;  // and with a free one
  const TransitionProblem problem(m);
  std::mt19937 rng(seed);
  // Central differences with h = 1e-6 on O(1) quantities: ~1e-10 absolute; 1e-6 relative (floor
  // 1e-6 absolute for entries that vanish) leaves room for that and nothing more.
  constexpr double kRelative = 1e-6;
  for (int trial = 0; trial < 5; ++trial) {
    const std::vector<double> x = GenericPoint(problem, rng);
    const auto points = problem.Constraints(x.data());
    std::vector<double> exact(problem.jacobian_structure().size());
    std::vector<double> differences(exact.size());
    problem.Jacobian(x.data(), points, exact.data());
    problem.JacobianByDifferences(x.data(), points, differences.data());
    for (std::size_t e = 0; e < exact.size(); ++e) {
      const auto [row, col] = problem.jacobian_structure()[e];
      EXPECT_NEAR(exact[e], differences[e], kRelative * std::max(1.0, std::abs(differences[e])))
          << problem.DescribeRow(row) << ", column " << col << ", trial " << trial;
    }
    std::vector<double> gradient(static_cast<std::size_t>(problem.num_variables()));
    std::vector<double> gradient_differences(gradient.size());
    problem.CostGradient(x.data(), gradient.data());
    problem.CostGradientByDifferences(x.data(), gradient_differences.data());
    for (std::size_t c = 0; c < gradient.size(); ++c) {
      EXPECT_NEAR(gradient[c], gradient_differences[c], kRelative * std::max(1.0, std::abs(gradient_differences[c])))
          << "cost, column " << c << ", trial " << trial;
    }
  }
}

TEST(SolverTransitionProblemTest, AutomaticJacobianMatchesCentralDifferencesTemporal) {
  CheckAutomaticDerivatives(mission::Deconfliction::kTemporal, 11);
}

TEST(SolverTransitionProblemTest, AutomaticJacobianMatchesCentralDifferencesSpatial) {
  CheckAutomaticDerivatives(mission::Deconfliction::kSpatial, 12);
}

TEST(SolverTransitionProblemTest, AutomaticJacobianOfGoalAccelerationRowsMatchesCentralDifferences) {
  CheckAutomaticDerivatives(mission::Deconfliction::kTemporal, 13, true);
  CheckAutomaticDerivatives(mission::Deconfliction::kSpatial, 14, true);
}

// zero_acceleration adds three equality rows a(1)_c / a_d_max = 0 to that vehicle only, after its
// acceleration rows; the other vehicles' rows, and the pairs', keep their layout relative to them.
TEST(SolverTransitionProblemTest, ZeroGoalAccelerationAddsThreeEqualityRowsToItsVehicle) {
  const int K = TransitionProblemOptions{}.pieces;
  const TransitionProblem plain(TableOne(mission::Deconfliction::kTemporal));
  for (int i = 0; i <= 3; ++i) EXPECT_EQ(plain.vehicle_row(i), i * (1 + 2 * K));
  EXPECT_EQ(plain.pair_row(0), plain.vehicle_row(3));
  for (int r = 0; r < plain.num_constraints(); ++r) {
    EXPECT_EQ(plain.DescribeRow(r).find("goal acceleration"), std::string::npos) << plain.DescribeRow(r);
  }

  mission::Mission m = TableOne(mission::Deconfliction::kTemporal);
  m.vehicles[1].goal.zero_acceleration = true;
  const TransitionProblem problem(m);
  EXPECT_EQ(problem.num_constraints(), plain.num_constraints() + 3);
  EXPECT_EQ(problem.num_variables(), plain.num_variables());
  EXPECT_EQ(problem.vehicle_row(1), 1 + 2 * K);
  EXPECT_EQ(problem.vehicle_row(2), 2 * (1 + 2 * K) + 3);
  EXPECT_EQ(problem.pair_row(0), 3 * (1 + 2 * K) + 3);
  EXPECT_FALSE(problem.zero_goal_acceleration(0));
  EXPECT_TRUE(problem.zero_goal_acceleration(1));
  const int first = problem.vehicle_row(2) - 3;
  EXPECT_EQ(problem.DescribeRow(first - 1), "vehicle 2 acceleration (piece 4)");
  EXPECT_EQ(problem.DescribeRow(first), "vehicle 2 goal acceleration x");
  EXPECT_EQ(problem.DescribeRow(first + 2), "vehicle 2 goal acceleration z");
  EXPECT_EQ(problem.DescribeRow(problem.vehicle_row(2)), "vehicle 3 theta_1 >= 0");
  std::vector<double> lower(static_cast<std::size_t>(problem.num_constraints()));
  std::vector<double> upper(lower.size());
  problem.ConstraintBounds(lower.data(), upper.data());
  std::vector<double> plain_lower(static_cast<std::size_t>(plain.num_constraints()));
  std::vector<double> plain_upper(plain_lower.size());
  plain.ConstraintBounds(plain_lower.data(), plain_upper.data());
  for (int r = 0; r < problem.num_constraints(); ++r) {
    const auto k = static_cast<std::size_t>(r);
    if (r >= first && r < first + 3) {
      EXPECT_EQ(lower[k], 0.0);
      EXPECT_EQ(upper[k], 0.0);
      continue;
    }
    const auto same = static_cast<std::size_t>(r < first ? r : r - 3);  // the row without the flag
    EXPECT_EQ(lower[k], plain_lower[same]) << problem.DescribeRow(r);
    EXPECT_EQ(upper[k], plain_upper[same]) << problem.DescribeRow(r);
    EXPECT_EQ(problem.DescribeRow(r), plain.DescribeRow(static_cast<int>(same)));
  }

  // Values: the flight's acceleration at τ = 1 (EvaluateSegment, independent code) over a_d_max;
  // every other row as without the flag, bit for bit.
  std::mt19937 rng(31);
  const std::vector<double> x = GenericPoint(problem, rng);
  const auto points = problem.Constraints(x.data());
  const auto plain_points = plain.Constraints(x.data());
  const Segment s = problem.MakeTransitionSegment(1, x.data());
  const Eigen::Vector3d a = EvaluateSegment(s, s.duration).a_W;
  EXPECT_GT(a.norm(), 0.1);  // a generic point: the rows are not trivially met
  for (int c = 0; c < 3; ++c) {
    const ConstraintPoint& p = points[static_cast<std::size_t>(first + c)];
    EXPECT_NEAR(p.value, a(c) / m.vehicles[1].limits.a_d_max, 1e-9);
    EXPECT_EQ(p.s1, 1.0);
    EXPECT_FALSE(p.interior1);
  }
  const Eigen::VectorXd goal = problem.GoalAccelerations(x.data());
  ASSERT_EQ(goal.size(), 3);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(goal(c), points[static_cast<std::size_t>(first + c)].value, 1e-12);
  for (int r = 0; r < problem.num_constraints(); ++r) {
    if (r >= first && r < first + 3) continue;
    EXPECT_EQ(points[static_cast<std::size_t>(r)].value, plain_points[static_cast<std::size_t>(r < first ? r : r - 3)].value)
        << problem.DescribeRow(r);
  }
}

// GoalAccelerations' Jacobian (the solver's polish) is the rows' Jacobian laid out densely.
TEST(SolverTransitionProblemTest, GoalAccelerationJacobianIsTheRowsJacobian) {
  mission::Mission m = TableOne(mission::Deconfliction::kTemporal);
  m.vehicles[0].goal.zero_acceleration = true;
  m.vehicles[2].goal.zero_acceleration = true;
  m.vehicles[2].goal.course_deg.reset();
  const TransitionProblem problem(m);
  std::mt19937 rng(41);
  const std::vector<double> x = GenericPoint(problem, rng);
  const auto points = problem.Constraints(x.data());
  std::vector<double> values(problem.jacobian_structure().size());
  problem.Jacobian(x.data(), points, values.data());
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(problem.num_constraints(), problem.num_variables());
  for (std::size_t e = 0; e < values.size(); ++e) {
    dense(problem.jacobian_structure()[e].first, problem.jacobian_structure()[e].second) = values[e];
  }
  Eigen::MatrixXd jacobian;
  const Eigen::VectorXd goal = problem.GoalAccelerations(x.data(), &jacobian);
  ASSERT_EQ(goal.size(), 6);
  const int rows[2] = {problem.vehicle_row(1) - 3, problem.vehicle_row(3) - 3};
  for (int v = 0; v < 2; ++v) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(goal(3 * v + c), points[static_cast<std::size_t>(rows[v] + c)].value, 1e-12);  // AD and double paths
      for (int k = 0; k < problem.num_variables(); ++k) {
        EXPECT_NEAR(jacobian(3 * v + c, k), dense(rows[v] + c, k), 1e-14 * std::max(1.0, std::abs(dense(rows[v] + c, k))))
            << "vehicle slot " << v << ", component " << c << ", column " << k;
      }
    }
  }
}

// Every variable a row's value moves with is in the row's structure: perturbing a variable outside
// the structure leaves the row's certified value unchanged (bit for bit: it is not an input).
TEST(SolverTransitionProblemTest, JacobianStructureCoversEveryNonZero) {
  for (const auto deconfliction : {mission::Deconfliction::kTemporal, mission::Deconfliction::kSpatial}) {
    mission::Mission m = TableOne(deconfliction);
    m.vehicles[1].goal.course_deg.reset();
    const TransitionProblem problem(m);
    std::mt19937 rng(21);
    const std::vector<double> x = GenericPoint(problem, rng);
    const auto base = problem.Constraints(x.data());
    std::vector<std::vector<char>> in(static_cast<std::size_t>(problem.num_constraints()),
                                      std::vector<char>(static_cast<std::size_t>(problem.num_variables()), 0));
    for (const auto& [row, col] : problem.jacobian_structure()) {
      in[static_cast<std::size_t>(row)][static_cast<std::size_t>(col)] = 1;
    }
    for (int col = 0; col < problem.num_variables(); ++col) {
      std::vector<double> moved = x;
      moved[static_cast<std::size_t>(col)] += 1e-3;
      const auto values = problem.Constraints(moved.data());
      for (int row = 0; row < problem.num_constraints(); ++row) {
        if (in[static_cast<std::size_t>(row)][static_cast<std::size_t>(col)]) continue;
        EXPECT_EQ(values[static_cast<std::size_t>(row)].value, base[static_cast<std::size_t>(row)].value)
            << problem.DescribeRow(row) << " moves with column " << col << " outside the structure";
      }
    }
  }
}

TEST(SolverTransitionProblemTest, BoundsKeepTheBoundaryConditionsAttainable) {
  // Goals 2.001 m apart with E_d = 2: the tightened separation bound may not exceed what the
  // boundary conditions allow.
  mission::Mission m = TableOne(mission::Deconfliction::kTemporal);
  m.vehicles[1].goal.position = m.vehicles[0].goal.position + Eigen::Vector3d(0, 2.001, 0);
  const TransitionProblem problem(m);
  std::vector<double> lower(static_cast<std::size_t>(problem.num_constraints()));
  std::vector<double> upper(lower.size());
  problem.ConstraintBounds(lower.data(), upper.data());
  const int first_pair_row = 3 * (1 + 2 * TransitionProblemOptions{}.pieces);
  EXPECT_NEAR(lower[static_cast<std::size_t>(first_pair_row)], 2.001 / 2.0, 1e-12);
  EXPECT_NEAR(lower[static_cast<std::size_t>(first_pair_row) + 2], 1.0 + TransitionProblemOptions{}.margin, 1e-12);
}

// The solver's Hessian keeps a share w of every term's negative curvature: at w = 0 it is the sum
// of the terms' positive semi-definite parts (so itself positive semi-definite), the exact Hessian
// minus it is negative semi-definite, and any w lies on the line between the two.
TEST(SolverTransitionProblemTest, HessianKeepsTheChosenShareOfNegativeCurvature) {
  for (const auto deconfliction : {mission::Deconfliction::kTemporal, mission::Deconfliction::kSpatial}) {
    const TransitionProblem problem(TableOne(deconfliction));
    std::mt19937 rng(21);
    const std::vector<double> x = GenericPoint(problem, rng);
    const auto points = problem.Constraints(x.data());
    std::uniform_real_distribution<double> u(0.1, 1.0);
    std::vector<double> lambda(static_cast<std::size_t>(problem.num_constraints()));
    for (std::size_t r = 0; r < lambda.size(); ++r) lambda[r] = (r % 3 == 0 ? -1.0 : 1.0) * u(rng);  // both signs
    const int n = problem.num_variables();
    const auto dense = [&](double w) {
      std::vector<double> values(problem.hessian_structure().size());
      problem.LagrangianHessian(x.data(), points, 0.7, lambda.data(), values.data(), w);
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
      for (std::size_t e = 0; e < values.size(); ++e) {
        const auto [r, c] = problem.hessian_structure()[e];
        H(r, c) = values[e];
        H(c, r) = values[e];
      }
      return H;
    };
    const Eigen::MatrixXd exact = dense(1.0);
    const Eigen::MatrixXd convex = dense(0.0);
    const Eigen::MatrixXd between = dense(0.2);
    const double scale = exact.cwiseAbs().maxCoeff();
    const auto eigenvalues = [](const Eigen::MatrixXd& M) { return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues(); };
    ASSERT_LT(eigenvalues(exact).minCoeff(), -1e-3 * scale) << "the point must have negative curvature to remove";
    EXPECT_GT(eigenvalues(convex).minCoeff(), -1e-12 * scale);
    EXPECT_LT(eigenvalues(exact - convex).maxCoeff(), 1e-12 * scale);
    EXPECT_LT((between - (convex + 0.2 * (exact - convex))).cwiseAbs().maxCoeff(), 1e-12 * scale);
  }
}

}  // namespace
}  // namespace fleet::planner
