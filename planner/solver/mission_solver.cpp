#include "planner/solver/mission_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <vector>

#include <Eigen/QR>

#include "planner/trajectory/trajectory.hpp"
#include "planner/solver/ipopt_transition_nlp.hpp"
#include "planner/solver/plan_check.hpp"
#include "planner/solver/inspection_planner.hpp"
#include "planner/solver/road_planner.hpp"
#include "planner/solver/route_planner.hpp"
#include "planner/solver/transition_problem.hpp"

namespace fleet::planner {

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kPi = 3.14159265358979323846;
constexpr int kAngleGrid = 8;         // φ_0, φ_2 ∈ {−π + kπ/4}: 64 shapes per vehicle
constexpr int kAngleSeeds = 4;        // distinct shapes kept per vehicle, shortest first
constexpr double kEndTurnShare = 0.8;  // a start shape's end turns (κ v²) may use this much of a_d_max
constexpr double kTemporalNegativeCurvature = 0.2;  // SolverOptions::negative_curvature (its comment)
constexpr int kDurationBisections = 8;  // shortest feasible T_d of a start shape, to ~0.5 %
constexpr double kMaxDurationScale = 50.0;  // T_d / T_ref when θ_1 ≥ 0 sets no bound (both speeds 0)
// |d| / L grids of the start shapes: the optimum often has a long start tangent (a vehicle
// starting at rest turns early) and a short goal tangent.
constexpr double kStartMagnitudes[] = {0.6, 1.2, 2.4};
constexpr double kGoalMagnitudes[] = {0.35, 0.7, 1.4};
constexpr double kRouteJoinTolerance = 1e-3;  // [m] a route's first point "is" the goal
constexpr int kMaxStartsAfterFeasible = 1;   // extra starts hunting an optimal plan
// Pairs closer than this many E_d (certified, at a start or a solution) get separation rows;
// farther pairs cannot conflict without first coming this near, which the re-solve catches.
constexpr double kPairActivation = 3.0;
constexpr int kMaxPairRounds = 4;  // re-solves of one start after newly near pairs joined
// Goal accelerations (scaled by a_d_max) Ipopt leaves within this are put on a(1) = 0 by a few
// Gauss–Newton steps; larger ones are not a solver's tolerance but an unmet constraint.
constexpr double kGoalPolishFrom = 1e-4;
constexpr int kGoalPolishSteps = 3;
// Start shapes of a vehicle whose goal has zero_acceleration are moved onto a(1) = 0 at their
// T_d first (Gauss–Newton in the vehicle's own variables); this close counts as on it.
constexpr int kGoalProjectionSteps = 30;
constexpr double kGoalProjectionTolerance = 1e-10;
// Such a shape's T_d range is not bounded by θ_1 ≥ 0 of the shape it came from: the shortest
// feasible T_d is bisected below the first of these multiples of arc / v_d_max that is feasible.
constexpr double kGoalProjectionDurations[] = {1.5, 2.2, 3.2, 4.5};

std::string Num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

std::string Pair(const mission::VehicleSpec& a, const mission::VehicleSpec& b) {
  return "vehicles " + std::to_string(a.id) + "-" + std::to_string(b.id);
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// Bad input that no optimiser can fix (a mission built in code skips the loader's checks).
std::optional<std::string> Validate(const mission::Mission& m) {
  if (m.vehicles.empty()) return "the mission has no vehicles";
  if (!(std::isfinite(m.E_d) && m.E_d > 0.0)) return "separation.planning E_d = " + Num(m.E_d) + " (must be > 0)";
  std::set<std::uint16_t> ids;
  for (const mission::VehicleSpec& v : m.vehicles) {
    const std::string name = "vehicle " + std::to_string(v.id);
    if (!ids.insert(v.id).second) return name + ": duplicate id";
    const mission::Limits& l = v.limits;
    for (double x : {l.v_d_max, l.a_d_max}) {
      if (!(std::isfinite(x) && x > 0.0)) return name + ": limits v_d_max/a_d_max must be finite and > 0";
    }
    for (const mission::BoundaryState* s : {&v.start, &v.goal}) {
      const char* which = s == &v.start ? "start" : "goal";
      if (!Finite(s->position)) return name + ": " + which + ".position is not finite";
      if (!(std::isfinite(s->speed) && s->speed >= 0.0 && s->speed <= l.v_d_max)) {
        return name + ": " + which + ".speed = " + Num(s->speed) + " (must be in [0, v_d_max = " + Num(l.v_d_max) + "])";
      }
      if (!(std::abs(s->flight_path_deg) < 90.0)) {
        return name + ": " + which + ".flight_path = " + Num(s->flight_path_deg) + " deg (must be in (-90, 90))";
      }
      if (s->course_deg && !std::isfinite(*s->course_deg)) return name + ": " + which + ".course is not finite";
    }
    // At rest θ_2 = 0, and a(1) = −2 θ_1 p'(1) / T_d vanishes only with θ_1 = 0, which θ_1 ≥ 0's
    // margin excludes: the quadratic timing law cannot stop with zero acceleration.
    if (v.goal.zero_acceleration && !(v.goal.speed > 0.0)) {
      return name + ": goal.zero_acceleration needs goal.speed > 0 (a stop cannot end with zero acceleration)";
    }
    for (const Eigen::Vector3d& p : v.route) {
      if (!Finite(p)) return name + ": a route point is not finite";
    }
  }
  return std::nullopt;
}

// Each vehicle's route as "goal, then the points after it"; a route may or may not repeat the
// goal as its first point. Empty when no vehicle has a route. Error text for inconsistent routes.
std::optional<std::string> NormaliseRoutes(const mission::Mission& m, std::vector<std::vector<Eigen::Vector3d>>* out) {
  out->assign(m.vehicles.size(), {});
  std::size_t with_route = 0;
  for (std::size_t i = 0; i < m.vehicles.size(); ++i) {
    const mission::VehicleSpec& v = m.vehicles[i];
    if (v.route.empty()) continue;
    ++with_route;
    std::vector<Eigen::Vector3d>& points = (*out)[i];
    points.push_back(v.goal.position);
    for (std::size_t k = 0; k < v.route.size(); ++k) {
      if (k == 0 && (v.route[0] - v.goal.position).norm() <= kRouteJoinTolerance) continue;
      if ((v.route[k] - points.back()).norm() <= kRouteJoinTolerance) {
        return "vehicle " + std::to_string(v.id) + ": route point " + std::to_string(k) +
               " repeats the previous point (a route needs distinct consecutive points)";
      }
      points.push_back(v.route[k]);
    }
  }
  if (with_route == 0) {
    out->clear();
    return std::nullopt;
  }
  if (with_route != m.vehicles.size()) {
    std::string without;
    for (const mission::VehicleSpec& v : m.vehicles) {
      if (v.route.empty()) without += (without.empty() ? "" : ", ") + std::to_string(v.id);
    }
    return "routes: " + std::to_string(with_route) + " of " + std::to_string(m.vehicles.size()) +
           " vehicles have a route; vehicles " + without +
           " have none (all vehicles need routes with the same number of points, to share the mission time)";
  }
  const std::size_t legs = (*out)[0].size();
  for (std::size_t i = 0; i < out->size(); ++i) {
    if ((*out)[i].size() != legs) {
      return "routes: vehicle " + std::to_string(m.vehicles[0].id) + " has " + std::to_string(legs - 1) +
             " route legs after its goal, vehicle " + std::to_string(m.vehicles[i].id) + " has " +
             std::to_string((*out)[i].size() - 1) + " (all routes need the same number of points)";
    }
  }
  if (legs < 2) return "routes: a route needs at least one point after the goal";
  return std::nullopt;
}

// Separations the boundary conditions alone already violate (no trajectory can fix them).
std::vector<std::string> BoundaryConflicts(const mission::Mission& m,
                                           const std::vector<std::vector<Eigen::Vector3d>>& routes) {
  std::vector<std::string> out;
  const bool temporal = m.deconfliction == mission::Deconfliction::kTemporal;
  for (std::size_t i = 0; i < m.vehicles.size(); ++i) {
    for (std::size_t j = i + 1; j < m.vehicles.size(); ++j) {
      const mission::VehicleSpec& a = m.vehicles[i];
      const mission::VehicleSpec& b = m.vehicles[j];
      const auto check = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q, const std::string& what) {
        const double d = (p - q).norm();
        if (d < m.E_d) out.push_back(Pair(a, b) + ": " + what + " " + Num(d) + " m apart < E_d " + Num(m.E_d) + " m");
      };
      check(a.start.position, b.start.position, "starts");
      check(a.goal.position, b.goal.position, "goals");
      if (!routes.empty()) {
        for (std::size_t k = 1; k < routes[i].size(); ++k) {
          check(routes[i][k], routes[j][k], "route points " + std::to_string(k));
        }
      }
      if (!temporal) {
        check(a.start.position, b.goal.position, "start of " + std::to_string(a.id) + " and goal of " + std::to_string(b.id));
        check(a.goal.position, b.start.position, "goal of " + std::to_string(a.id) + " and start of " + std::to_string(b.id));
      }
    }
  }
  return out;
}

// Distinct shapes (φ_0, φ_2) of vehicle i from the angle grid at the magnitudes in x, best first:
// those whose end turns fit well inside a_d_max by arc length, then the rest by their end turn.
std::vector<std::pair<double, double>> AngleSeeds(const TransitionProblem& problem, const mission::VehicleSpec& spec,
                                                  int i, std::vector<double> x, int count) {
  const VehicleVariables& idx = problem.variables(i);
  struct Shape {
    bool turn_ok;
    double score;
    double phi_0;
    double phi_2;
  };
  std::vector<Shape> shapes;
  for (int a = 0; a < kAngleGrid; ++a) {
    for (int b = 0; b < kAngleGrid; ++b) {
      const double phi_0 = -kPi + a * 2.0 * kPi / kAngleGrid;
      const double phi_2 = -kPi + b * 2.0 * kPi / kAngleGrid;
      x[static_cast<std::size_t>(idx.phi_0)] = phi_0;
      x[static_cast<std::size_t>(idx.phi_2)] = phi_2;
      const PhQuintic path = problem.Flight(i, x.data()).path;
      const double turn = EndTurnAcceleration(path, spec.start.speed, spec.goal.speed);
      const bool ok = turn <= kEndTurnShare * spec.limits.a_d_max;
      shapes.push_back({ok, ok ? path.arc_length : turn, phi_0, phi_2});
    }
  }
  std::sort(shapes.begin(), shapes.end(), [](const Shape& p, const Shape& q) {
    if (p.turn_ok != q.turn_ok) return p.turn_ok;
    return p.score < q.score;
  });
  std::vector<std::pair<double, double>> seeds;
  double last = -1.0;
  for (const Shape& s : shapes) {
    if (std::abs(s.score - last) > 1e-9 * std::abs(s.score)) seeds.emplace_back(s.phi_0, s.phi_2);
    last = s.score;
    if (static_cast<int>(seeds.size()) == count) break;
  }
  return seeds;
}

// Minimum-norm Gauss–Newton steps x ← x − J⁺ c(x) towards c(x) = 0 in the columns marked `free`
// (the others stay), never across a bound: a column whose step would cross one leaves the step.
// A step that does not reduce max |c| is halved, up to 4 times, else the iteration ends; it also
// ends at `tolerance`. `residual(x, &J)` gives c and its Jacobian (rows × x.size()). Returns
// max |c| at the final x.
template <typename Residual>
double GaussNewtonOnto(const Residual& residual, const std::vector<char>& free, const std::vector<double>& lower,
                       const std::vector<double>& upper, int steps, double tolerance, std::vector<double>* x) {
  Eigen::MatrixXd jacobian;
  Eigen::VectorXd c = residual(*x, &jacobian);
  double norm = c.size() > 0 ? c.lpNorm<Eigen::Infinity>() : 0.0;
  for (int step = 0; step < steps && norm > tolerance; ++step) {
    for (std::size_t k = 0; k < free.size(); ++k) {
      if (!free[k]) jacobian.col(static_cast<Eigen::Index>(k)).setZero();
    }
    Eigen::VectorXd delta = jacobian.completeOrthogonalDecomposition().solve(c);
    for (int pass = 0; pass < 2; ++pass) {  // free the step from the bounds it would cross
      bool blocked = false;
      for (Eigen::Index k = 0; k < delta.size(); ++k) {
        const std::size_t v = static_cast<std::size_t>(k);
        if ((*x)[v] - delta(k) < lower[v] || (*x)[v] - delta(k) > upper[v]) {
          jacobian.col(k).setZero();
          blocked = true;
        }
      }
      if (!blocked) break;
      delta = jacobian.completeOrthogonalDecomposition().solve(c);
    }
    bool reduced = false;
    for (int halving = 0; halving <= 4 && !reduced; ++halving, delta *= 0.5) {
      std::vector<double> next = *x;
      for (std::size_t k = 0; k < next.size(); ++k) {
        next[k] = std::clamp(next[k] - delta(static_cast<Eigen::Index>(k)), lower[k], upper[k]);
      }
      Eigen::MatrixXd next_jacobian;
      const Eigen::VectorXd next_c = residual(next, &next_jacobian);
      const double next_norm = next_c.lpNorm<Eigen::Infinity>();
      if (!(next_norm < norm)) continue;
      *x = std::move(next);
      c = next_c;
      jacobian = std::move(next_jacobian);
      norm = next_norm;
      reduced = true;
    }
    if (!reduced) break;
  }
  return norm;
}

// Vehicle i's shape in x moved onto a(1) = 0 at x's T_d (the common duration stays), from where
// it is; returns max |a(1)| / a_d_max at the end (≤ kGoalProjectionTolerance: on it).
double ProjectOntoZeroGoalAcceleration(const TransitionProblem& problem, int i, const std::vector<double>& lower,
                                       const std::vector<double>& upper, std::vector<double>* x) {
  std::vector<char> free(x->size(), 0);
  for (int k : problem.variables(i).all) free[static_cast<std::size_t>(k)] = 1;
  const auto residual = [&](const std::vector<double>& at, Eigen::MatrixXd* jacobian) {
    return Eigen::VectorXd(problem.GoalAcceleration(i, at.data(), jacobian));
  };
  return GaussNewtonOnto(residual, free, lower, upper, kGoalProjectionSteps, kGoalProjectionTolerance, x);
}

// A start shape of one vehicle: its variables, arc length and the range of T_d in which it
// meets its (tightened) limits; low = +inf when it meets them at no T_d.
struct Candidate {
  double phi_0 = 0.0;
  double phi_2 = 0.0;
  double d_i = 1.0;  // |d_i| / L
  double d_f = 1.0;
  double arc = 0.0;
  double low = std::numeric_limits<double>::infinity();
  double high = 0.0;
};

// For a vehicle whose goal has zero_acceleration every T_d's flight is the shape projected onto
// a(1) = 0 at that T_d (ProjectOntoZeroGoalAcceleration), as make_start will fly it.
Candidate Evaluate(const TransitionProblem& problem, const mission::VehicleSpec& spec, int i, std::vector<double> x,
                   double margin, const std::vector<double>& lower, const std::vector<double>& upper) {
  const VehicleVariables& idx = problem.variables(i);
  Candidate c;
  c.phi_0 = x[static_cast<std::size_t>(idx.phi_0)];
  c.phi_2 = x[static_cast<std::size_t>(idx.phi_2)];
  c.d_i = x[static_cast<std::size_t>(idx.d_i)];
  c.d_f = x[static_cast<std::size_t>(idx.d_f)];
  const std::size_t t_index = static_cast<std::size_t>(problem.duration_index());
  const double t_ref = problem.reference_duration();
  x[t_index] = 1.0;
  const TransitionFlight probe = problem.Flight(i, x.data());
  c.arc = probe.path.arc_length;
  const double theta_ends = probe.theta[0] + probe.theta[2];
  c.high = (theta_ends > 0.0 ? 3.0 / theta_ends : kMaxDurationScale * t_ref) * (1.0 - 1e-3);
  const double boundary_speed = std::max(spec.start.speed, spec.goal.speed);
  const bool project = problem.zero_goal_acceleration(i);
  const auto flight_at = [&](double t, bool* on) {
    std::vector<double> at = x;
    at[t_index] = t / t_ref;
    *on = !project || ProjectOntoZeroGoalAcceleration(problem, i, lower, upper, &at) <= kGoalProjectionTolerance;
    return problem.Flight(i, at.data());
  };
  const auto feasible = [&](double t) {
    bool on = false;
    const TransitionFlight f = flight_at(t, &on);
    return on && FlightWithinLimits(f.path, f.theta, f.duration, spec.limits, margin, boundary_speed);
  };
  // Bisect between the arc at v_d_max (too fast, unless feasible already) and the slowest
  // feasible duration among a few probes below the θ_1 ≥ 0 bound (projected shapes: the
  // fastest among a few probes above the arc at v_d_max; θ_1 ≥ 0 is checked with the limits).
  double lo = c.arc / spec.limits.v_d_max;
  double hi = 0.0;
  if (project) {
    c.high = kMaxDurationScale * t_ref;  // make_start checks the projection at its own T_d
    for (double f : kGoalProjectionDurations) {
      if (feasible(f * lo)) {
        hi = f * lo;
        break;
      }
    }
  } else {
    for (double f : {1.0, 0.7, 0.5, 0.35}) {
      if (f * c.high > lo && feasible(f * c.high)) {
        hi = f * c.high;
        break;
      }
    }
  }
  if (!(hi > 0.0)) return c;
  if (feasible(lo)) {
    c.low = lo;
  } else {
    for (int k = 0; k < kDurationBisections; ++k) {
      const double mid = std::sqrt(lo * hi);
      (feasible(mid) ? hi : lo) = mid;
    }
    c.low = hi;
  }
  if (project) {  // rank projected shapes by the arc they fly
    bool on = false;
    c.arc = flight_at(c.low, &on).path.arc_length;
  }
  return c;
}

// Start shapes of vehicle i, best first: for each magnitude pair of a small grid the best angle
// seed, then the next angle seeds with the best magnitudes. Best: the shortest feasible T_d (time
// cost) or the shortest arc among those feasible at some T_d (length cost).
std::vector<Candidate> VehicleCandidates(const TransitionProblem& problem, const mission::VehicleSpec& spec, int i,
                                         const std::vector<double>& base, double margin, bool time_cost,
                                         const std::vector<double>& lower, const std::vector<double>& upper) {
  const VehicleVariables& idx = problem.variables(i);
  const auto better = [time_cost](const Candidate& a, const Candidate& b) {
    const bool fa = std::isfinite(a.low);
    const bool fb = std::isfinite(b.low);
    if (fa != fb) return fa;
    if (time_cost && fa) return a.low < b.low;
    return a.arc < b.arc;
  };
  std::vector<Candidate> out;
  std::vector<double> x = base;
  for (double a : kStartMagnitudes) {
    for (double b : kGoalMagnitudes) {
      x[static_cast<std::size_t>(idx.d_i)] = a;
      x[static_cast<std::size_t>(idx.d_f)] = b;
      const auto angles = AngleSeeds(problem, spec, i, x, 1);
      x[static_cast<std::size_t>(idx.phi_0)] = angles.front().first;
      x[static_cast<std::size_t>(idx.phi_2)] = angles.front().second;
      out.push_back(Evaluate(problem, spec, i, x, margin, lower, upper));
    }
  }
  std::sort(out.begin(), out.end(), better);
  const Candidate best = out.front();
  x[static_cast<std::size_t>(idx.d_i)] = best.d_i;
  x[static_cast<std::size_t>(idx.d_f)] = best.d_f;
  const auto angles = AngleSeeds(problem, spec, i, x, kAngleSeeds);
  for (std::size_t k = 1; k < angles.size(); ++k) {
    x[static_cast<std::size_t>(idx.phi_0)] = angles[k].first;
    x[static_cast<std::size_t>(idx.phi_2)] = angles[k].second;
    out.push_back(Evaluate(problem, spec, i, x, margin, lower, upper));
  }
  std::stable_sort(out.begin(), out.end(), better);
  return out;
}

// A re-solve with more pairs starts from the previous round's solution and multipliers: the
// vehicles' rows and the pairs it had keep theirs, a new pair's rows start at 0 (inactive). Both
// problems are of one mission, so the vehicles' rows (however many each vehicle has: goal
// accelerations) are the same rows before pair_row(0) in both; nullopt if the sizes disagree.
std::optional<IpoptWarmStart> WarmStartFrom(const IpoptMultipliers& previous,
                                            const std::vector<std::pair<int, int>>& previous_pairs,
                                            const TransitionProblem& next) {
  const std::size_t previous_rows =
      static_cast<std::size_t>(next.pair_row(0)) + previous_pairs.size() * static_cast<std::size_t>(next.rows_per_pair());
  if (previous.lambda.size() != previous_rows) return std::nullopt;
  IpoptWarmStart warm;
  warm.multipliers.z_lower = previous.z_lower;
  warm.multipliers.z_upper = previous.z_upper;
  std::vector<double>& lambda = warm.multipliers.lambda;
  lambda.assign(static_cast<std::size_t>(next.num_constraints()), 0.0);
  const int per_pair = next.rows_per_pair();
  std::copy(previous.lambda.begin(), previous.lambda.begin() + next.pair_row(0), lambda.begin());
  for (int p = 0; p < static_cast<int>(next.pairs().size()); ++p) {
    const std::pair<int, int>& pair = next.pairs()[static_cast<std::size_t>(p)];
    const auto found = std::find(previous_pairs.begin(), previous_pairs.end(), pair);
    if (found == previous_pairs.end()) continue;
    const int old_row = next.pair_row(static_cast<int>(found - previous_pairs.begin()));
    std::copy(previous.lambda.begin() + old_row, previous.lambda.begin() + old_row + per_pair,
              lambda.begin() + next.pair_row(p));
  }
  return warm;
}

// Ipopt meets the goal-acceleration equalities to its tolerance (~1e-7 a_d_max); minimum-norm
// Gauss–Newton steps in the scaled variables put them at rounding, moving x by about as little,
// which is far inside the solve margin of every inequality row (the re-check confirms it).
std::vector<double> PolishGoalAccelerations(const TransitionProblem& problem, std::vector<double> x,
                                            const std::vector<double>& lower, const std::vector<double>& upper) {
  const Eigen::VectorXd c = problem.GoalAccelerations(x.data());
  if (c.size() == 0 || !(c.lpNorm<Eigen::Infinity>() <= kGoalPolishFrom)) return x;
  const auto residual = [&](const std::vector<double>& at, Eigen::MatrixXd* jacobian) {
    return problem.GoalAccelerations(at.data(), jacobian);
  };
  GaussNewtonOnto(residual, std::vector<char>(x.size(), 1), lower, upper, kGoalPolishSteps, 1e-15, &x);
  return x;
}

struct Attempt {
  mission::FleetPlan plan;
  std::vector<std::string> violations;
  IpoptRun run;
  int start = 0;
  std::string route_error;  // the route legs could not be planned (then the only violation)
};

// Each vehicle's route as "goal, then the points after it" (NormaliseRoutes); empty: no routes.
using Routes = std::vector<std::vector<Eigen::Vector3d>>;

// What the stages of one SolveMission call share: the mission, the options and the call's clock
// (the progress lines' times and solve_time_s).
struct Call {
  const mission::Mission& mission;
  const SolverOptions& options;
  Clock::time_point begin;
  double Elapsed() const { return std::chrono::duration<double>(Clock::now() - begin).count(); }
  void Progress(const std::string& line) const {
    if (options.progress) options.progress(line);
  }
};

// A status and message the call ends with before any start is solved.
struct Refusal {
  mission::PlanStatus status;
  std::string message;
};

// Bad input (an error: no optimiser can fix it) and separations the boundary conditions alone
// violate (infeasible: no trajectory can fix them) end the call before any start is built.
// Fills `routes` on the way (the conflicts are checked at the route points too).
std::optional<Refusal> CheckInput(const mission::Mission& mission, Routes* routes) {
  if (auto error = Validate(mission)) return Refusal{mission::PlanStatus::kError, *error};
  if (auto error = NormaliseRoutes(mission, routes)) return Refusal{mission::PlanStatus::kError, *error};
  const std::vector<std::string> conflicts = BoundaryConflicts(mission, *routes);
  if (!conflicts.empty()) {
    std::string message = "the boundary conditions violate the separation:";
    for (const std::string& c : conflicts) message += " " + c + ";";
    message.pop_back();
    return Refusal{mission::PlanStatus::kInfeasible, message};
  }
  return std::nullopt;
}

// A road search: the sweep does not depend on the transition (it begins at each goal, straight
// at the sweep speed, which the transition meets with zero acceleration), so it is planned once,
// before the starts. A sweep with an error is returned unreported (the caller ends the call).
RoadSweep PlanSweep(const Call& call) {
  const mission::Mission& mission = call.mission;
  std::vector<RoadLane> lanes;
  for (std::size_t i = 0; i < mission.vehicles.size(); ++i) {
    lanes.push_back({mission.vehicles[i].id, mission::LaneOffset(*mission.road, i, mission.vehicles.size()),
                     mission.vehicles[i].limits});
  }
  RoadSweep sweep = PlanRoadSweep(*mission.road, lanes, mission.E_d, call.options.margin);
  if (sweep.error) return sweep;
  std::string turns;
  for (const RoadTurn& t : sweep.turns) {
    turns += ", corner " + std::to_string(t.corner) + " (" + Num(t.turn_deg) + " deg) R " + Num(t.half_window) +
             " m, peak " + Num(t.peak_speed) + " m/s " + Num(t.peak_acceleration) + " m/s²";
  }
  call.Progress("road sweep: " + Num(sweep.duration) + " s, lanes " + Num(sweep.min_separation) + " m apart" + turns +
                " (" + Num(1e3 * call.Elapsed()) + " ms)");
  return sweep;
}

TransitionProblemOptions ProblemOptions(const SolverOptions& options) {
  TransitionProblemOptions problem_options;
  problem_options.margin = options.margin;
  problem_options.pieces = options.pieces;
  problem_options.separation_pieces = options.separation_pieces;
  problem_options.threads = options.threads;
  return problem_options;
}

IpoptSettings MakeIpoptSettings(const Call& call) {
  const SolverOptions& options = call.options;
  IpoptSettings settings;
  settings.tolerance = options.tolerance;
  settings.max_iterations = options.max_iterations;
  settings.max_cpu_time_s = options.max_time_per_start_s;
  settings.print_level = options.ipopt_print_level;
  settings.exact_hessian = options.exact_hessian;
  settings.negative_curvature = options.negative_curvature.value_or(
      call.mission.deconfliction == mission::Deconfliction::kTemporal ? kTemporalNegativeCurvature : 1.0);
  settings.stall_iterations = options.stall_iterations;
  settings.extra_options = options.ipopt_options;
  return settings;
}

// The start shapes of every vehicle (VehicleCandidates, best first) around the base point, the
// variable bounds every start is clamped to, and the common T_d of the first start.
struct StartShapes {
  std::vector<double> base;
  std::vector<double> lower;
  std::vector<double> upper;
  std::vector<std::vector<Candidate>> candidates;  // per vehicle
  double common = 0.0;                             // T_d of the first start [s]
};

bool Covers(const Candidate& c, double t) { return t >= c.low && t <= c.high; }

// The base point: |d| = chord, free courses along the chord, T_d = T_ref.
std::vector<double> BasePoint(const TransitionProblem& problem) {
  std::vector<double> base(static_cast<std::size_t>(problem.num_variables()), 0.0);
  for (int i = 0; i < problem.num_vehicles(); ++i) {
    const VehicleVariables& idx = problem.variables(i);
    base[static_cast<std::size_t>(idx.d_i)] = 1.0;
    base[static_cast<std::size_t>(idx.d_f)] = 1.0;
    if (idx.course_start >= 0) base[static_cast<std::size_t>(idx.course_start)] = problem.ChordCourse(i);
    if (idx.course_goal >= 0) base[static_cast<std::size_t>(idx.course_goal)] = problem.ChordCourse(i);
  }
  base[static_cast<std::size_t>(problem.duration_index())] = 1.0;
  return base;
}

// The common T_d of the first start: the shortest at which every vehicle has a start shape
// within its limits (θ_1 ≥ 0 included), scanning the shapes' own shortest durations.
double FirstDuration(const TransitionProblem& problem, const mission::Mission& mission,
                     const std::vector<std::vector<Candidate>>& candidates) {
  const int n = problem.num_vehicles();
  double common = 0.0;
  std::vector<double> trial;
  for (const auto& list : candidates) {
    for (const Candidate& c : list) {
      if (std::isfinite(c.low)) trial.push_back(c.low);
    }
  }
  std::sort(trial.begin(), trial.end());
  int best_coverage = -1;
  for (double t : trial) {
    int coverage = 0;
    for (const auto& list : candidates) {
      coverage += std::any_of(list.begin(), list.end(), [&](const Candidate& c) { return Covers(c, t); }) ? 1 : 0;
    }
    if (coverage > best_coverage) {
      best_coverage = coverage;
      common = t;
    }
    if (coverage == n) break;
  }
  if (!(common > 0.0)) {  // no shape meets the limits at any T_d: the brief's rule of thumb
    for (int i = 0; i < n; ++i) {
      common = std::max(common, problem.reference_length(i) /
                                    (0.6 * mission.vehicles[static_cast<std::size_t>(i)].limits.v_d_max));
    }
  }
  return common;
}

// The starts are built from shapes known to meet each vehicle's limits (header comment, "Start
// shapes"): Ipopt from an arbitrary point rarely found a feasible plan.
StartShapes PlanStartShapes(const Call& call, const TransitionProblem& problem) {
  const mission::Mission& mission = call.mission;
  const int n = problem.num_vehicles();
  StartShapes shapes;
  shapes.base = BasePoint(problem);
  const bool time_cost = mission.cost == mission::Cost::kTime;
  shapes.lower.resize(shapes.base.size());
  shapes.upper.resize(shapes.base.size());
  problem.VariableBounds(shapes.lower.data(), shapes.upper.data());
  for (int i = 0; i < n; ++i) {
    shapes.candidates.push_back(VehicleCandidates(problem, mission.vehicles[static_cast<std::size_t>(i)], i,
                                                  shapes.base, call.options.margin, time_cost, shapes.lower,
                                                  shapes.upper));
  }
  shapes.common = FirstDuration(problem, mission, shapes.candidates);
  call.Progress("start shapes for " + std::to_string(n) + " vehicle(s) in " + Num(1e3 * call.Elapsed()) +
                " ms, first T_d " + Num(shapes.common) + " s");
  return shapes;
}

// Start k (header comment, "Multi-start"): the T_d scale, which covering shape each vehicle takes
// (best, second, ...), and whether to perturb it. One pseudo-random sequence over the starts of a
// call, from the seed: the same mission gives the same starts.
class StartMaker {
 public:
  StartMaker(const Call& call, const TransitionProblem& problem, const StartShapes& shapes)
      : call_(call), problem_(problem), shapes_(shapes), rng_(call.options.seed) {}

  std::vector<double> operator()(int k) {
    const TransitionProblem& problem = problem_;
    const int n = problem.num_vehicles();
    std::vector<double> x = shapes_.base;
    double scale = call_.mission.cost == mission::Cost::kTime ? 1.0 : 1.05;
    if (k == 1) scale = 1.4;
    if (k == 3) scale = 1.2;
    if (k >= 5) scale = duration_scale_(rng_);
    const double duration = shapes_.common * scale;
    for (int i = 0; i < n; ++i) {
      const auto& list = shapes_.candidates[static_cast<std::size_t>(i)];
      std::vector<const Candidate*> fit;
      for (const Candidate& c : list) {
        if (Covers(c, duration)) fit.push_back(&c);
      }
      int rank = 0;
      if (k == 2) rank = 1;
      if (k == 4) rank = 2;
      if (k >= 5) rank = std::uniform_int_distribution<int>(0, 3)(rng_);
      Candidate c = fit.empty() ? list.front() : *fit[static_cast<std::size_t>(std::min<int>(rank, static_cast<int>(fit.size()) - 1))];
      if (k == 3 || k >= 5) {
        c.phi_0 += angle_noise_(rng_);
        c.phi_2 += angle_noise_(rng_);
        c.d_i *= magnitude_factor_(rng_);
        c.d_f *= magnitude_factor_(rng_);
      }
      Place(i, c, duration, &x);
      if (problem.zero_goal_acceleration(i)) OntoZeroGoalAcceleration(i, duration, fit, &x);
    }
    x[static_cast<std::size_t>(problem.duration_index())] = duration / problem.reference_duration();
    for (std::size_t v = 0; v < x.size(); ++v) x[v] = std::clamp(x[v], shapes_.lower[v], shapes_.upper[v]);
    return x;
  }

 private:
  // Vehicle i's shape at T_d = duration into `at`. Never start with θ_1 < 0 (ζ would run
  // backwards): lengthen the end tangents instead.
  void Place(int i, Candidate shape, double duration, std::vector<double>* at) const {
    const TransitionProblem& problem = problem_;
    const mission::VehicleSpec& spec = call_.mission.vehicles[static_cast<std::size_t>(i)];
    const VehicleVariables& idx = problem.variables(i);
    const double ends = duration * (spec.start.speed / shape.d_i + spec.goal.speed / shape.d_f) /
                        (3.0 * problem.reference_length(i));
    constexpr double kMaxEnds = 0.999;
    if (ends > kMaxEnds) {
      shape.d_i *= ends / kMaxEnds;
      shape.d_f *= ends / kMaxEnds;
    }
    (*at)[static_cast<std::size_t>(idx.phi_0)] = shape.phi_0;
    (*at)[static_cast<std::size_t>(idx.phi_2)] = shape.phi_2;
    (*at)[static_cast<std::size_t>(idx.d_i)] = shape.d_i;
    (*at)[static_cast<std::size_t>(idx.d_f)] = shape.d_f;
    (*at)[static_cast<std::size_t>(problem.duration_index())] = duration / problem.reference_duration();
    for (std::size_t v = 0; v < at->size(); ++v) (*at)[v] = std::clamp((*at)[v], shapes_.lower[v], shapes_.upper[v]);
  }

  // Start on a(1) = 0: the chosen shape projected there, or else the first other shape
  // (fitting ones first) whose projection meets the limits at this T_d and keeps E_d
  // from the vehicles placed before it. Projected shapes of neighbours need not stay
  // as parallel as the shapes they came from, and a start through a collision is where
  // Ipopt failed most with these rows.
  void OntoZeroGoalAcceleration(int i, double duration, const std::vector<const Candidate*>& fit,
                                std::vector<double>* x) const {
    const TransitionProblem& problem = problem_;
    const mission::Mission& mission = call_.mission;
    const mission::VehicleSpec& spec = mission.vehicles[static_cast<std::size_t>(i)];
    const auto& list = shapes_.candidates[static_cast<std::size_t>(i)];
    std::vector<const Candidate*> order;
    for (const Candidate* other : fit) order.push_back(other);
    for (const Candidate& other : list) {
      if (std::find(order.begin(), order.end(), &other) == order.end()) order.push_back(&other);
    }
    const auto separated = [&](const std::vector<double>& at) {
      const std::vector<Segment> mine = {problem.MakeTransitionSegment(i, at.data())};
      for (int j = 0; j < i; ++j) {
        const std::vector<Segment> other = {problem.MakeTransitionSegment(j, at.data())};
        if (CertifiedSeparation(mine, other, mission.deconfliction, 1e-6 * mission.E_d) < mission.E_d) return false;
      }
      return true;
    };
    std::optional<std::vector<double>> chosen;
    int chosen_quality = -1;  // 0: on a(1) = 0, 1: and within the limits, 2: and separated
    for (std::size_t t = 0; t <= order.size() && chosen_quality < 2; ++t) {
      std::vector<double> trial = *x;
      if (t > 0) Place(i, *order[t - 1], duration, &trial);
      if (ProjectOntoZeroGoalAcceleration(problem, i, shapes_.lower, shapes_.upper, &trial) > kGoalProjectionTolerance) {
        continue;
      }
      const TransitionFlight f = problem.Flight(i, trial.data());
      int quality = FlightWithinLimits(f.path, f.theta, f.duration, spec.limits, call_.options.margin,
                                       std::max(spec.start.speed, spec.goal.speed))
                        ? 1
                        : 0;
      if (quality == 1 && separated(trial)) quality = 2;
      if (quality > chosen_quality) {
        chosen = std::move(trial);
        chosen_quality = quality;
      }
    }
    if (chosen) *x = std::move(*chosen);
  }

  const Call& call_;
  const TransitionProblem& problem_;
  const StartShapes& shapes_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> angle_noise_{0.0, 0.3};
  std::uniform_real_distribution<double> magnitude_factor_{0.8, 1.25};
  std::uniform_real_distribution<double> duration_scale_{1.02, 1.8};
};

// Separation rows only for the pairs that come near each other (header comment, "Pairs"): the
// pairs closer than `activation` at the start or at a round's solution; a pair never leaves.
class ActivePairs {
 public:
  ActivePairs(int n, double activation)
      : n_(n), activation_(activation), is_active_(static_cast<std::size_t>(n * n), 0) {}

  // Adds the pairs nearer than the activation distance in `separations` (every pair, i < j
  // order); returns how many joined.
  int Add(const std::vector<double>& separations) {
    int added = 0;
    std::size_t p = 0;
    for (int i = 0; i < n_; ++i) {
      for (int j = i + 1; j < n_; ++j, ++p) {
        char& flag = is_active_[static_cast<std::size_t>(i * n_ + j)];
        if (!flag && separations[p] < activation_) {
          flag = 1;
          pairs_.emplace_back(i, j);
          ++added;
        }
      }
    }
    std::sort(pairs_.begin(), pairs_.end());
    return added;
  }

  const std::vector<std::pair<int, int>>& pairs() const { return pairs_; }

 private:
  int n_;
  double activation_;
  std::vector<char> is_active_;
  std::vector<std::pair<int, int>> pairs_;
};

// What the multi-start found: the optimal plan, else the cheapest feasible one (each passed the
// re-check); else best_failure, the attempt with the fewest violations (then the smallest), for
// the message.
struct StartsOutcome {
  std::optional<Attempt> feasible;
  std::optional<Attempt> best_failure;
};

// The transition solved from the starts until one passes the re-check (header comment,
// "Multi-start"), each start with its rounds of pairs, its plan assembled with the road sweep
// or route legs and re-checked exactly.
class TransitionStarts {
 public:
  TransitionStarts(const Call& call, const TransitionProblemOptions& problem_options, const TransitionProblem& problem,
                   const StartShapes& shapes, const Routes& routes, const std::optional<RoadSweep>& sweep)
      : call_(call),
        problem_options_(problem_options),
        problem_(problem),
        shapes_(shapes),
        routes_(routes),
        sweep_(sweep),
        settings_(MakeIpoptSettings(call)),
        make_start_(call, problem, shapes) {}

  StartsOutcome Run() {
    const mission::Mission& mission = call_.mission;
    bool free_goal_course = false;
    for (const mission::VehicleSpec& v : mission.vehicles) free_goal_course |= !v.goal.course_deg.has_value();
    StartsOutcome out;
    std::optional<Attempt>& feasible = out.feasible;
    std::optional<Attempt>& best_failure = out.best_failure;
    int since_feasible = 0;
    const int starts = std::max(1, call_.options.max_starts);
    for (int k = 0; k < starts; ++k) {
      const Attempt attempt = Solve(k, starts);
      if (attempt.violations.empty()) {
        const double cost = attempt.run.cost;
        if (attempt.run.status == IpoptStatus::kSolveSucceeded || attempt.run.status == IpoptStatus::kStalledAtKink) {
          feasible = attempt;
          feasible->plan.status = mission::PlanStatus::kOptimal;
          break;
        }
        if (!feasible || cost < feasible->run.cost) feasible = attempt;
        feasible->plan.status = mission::PlanStatus::kFeasible;
        if (++since_feasible > kMaxStartsAfterFeasible) break;
        continue;
      }
      if (feasible) {
        if (++since_feasible > kMaxStartsAfterFeasible) break;
      }
      if (!best_failure || attempt.violations.size() < best_failure->violations.size() ||
          (attempt.violations.size() == best_failure->violations.size() &&
           attempt.run.max_violation < best_failure->run.max_violation)) {
        best_failure = attempt;
      }
      // Route legs depend on the transition only through the goal directions: with every goal
      // course given, another start cannot change a route failure or a conflict between legs.
      if (!routes_.empty() && !free_goal_course) {
        if (!attempt.route_error.empty()) break;
        if (RouteLegsConflict(attempt.plan)) {
          best_failure->violations.insert(best_failure->violations.begin(),
                                          "the route legs conflict (no start of the transition can change them)");
          break;
        }
      }
    }
    return out;
  }

 private:
  // Start k of `starts`: Ipopt in rounds of pairs, the goal accelerations polished, the plan
  // assembled and re-checked; one progress line.
  Attempt Solve(int k, int starts) {
    const TransitionProblem& problem = problem_;
    const int n = problem.num_vehicles();
    const double t_start = call_.Elapsed();
    Attempt attempt;
    attempt.start = k + 1;
    const std::vector<double> x0 = make_start_(k);
    ActivePairs active(n, kPairActivation * call_.mission.E_d);
    active.Add(Separations(x0));
    int rounds = 0;
    std::string per_round;  // iterations of each round, "131+12"
    SolvePairRounds(x0, &active, &attempt, &rounds, &per_round);
    const std::string goal_polish = PolishGoal(&attempt);
    attempt.plan = Assemble(attempt.run.x, &attempt.route_error);
    if (!attempt.route_error.empty()) {
      attempt.violations.push_back(attempt.route_error);
    } else {
      attempt.violations = CheckPlanConstraints(attempt.plan, call_.mission);
    }
    std::string line = "start " + std::to_string(k + 1) + "/" + std::to_string(starts) + " (T_d0 " +
                       Num(x0[static_cast<std::size_t>(problem.duration_index())] * problem.reference_duration()) +
                       " s, " + std::to_string(active.pairs().size()) + " of " + std::to_string(n * (n - 1) / 2) +
                       " pairs, " + std::to_string(rounds + 1) + " round(s)): Ipopt " +
                       ToString(attempt.run.status) + ", " + std::to_string(attempt.run.iterations) +
                       (rounds > 0 ? " (" + per_round + ")" : std::string()) + " iterations, " +
                       Num(1e3 * (call_.Elapsed() - t_start)) + " ms, cost " +
                       Num(attempt.run.cost) + goal_polish + ", re-check ";
    line += attempt.violations.empty() ? std::string("ok")
                                       : std::to_string(attempt.violations.size()) + " violation(s): " +
                                             attempt.violations.front();
    call_.Progress(line);
    return attempt;
  }

  // Ipopt from x0 on the active pairs; a pair left out that comes near in the solution joins
  // and the solve continues from there, warm-started (its re-check always covers every pair).
  // attempt->run ends with the last round's result and the iterations of all rounds.
  void SolvePairRounds(const std::vector<double>& x0, ActivePairs* active, Attempt* attempt, int* rounds,
                       std::string* per_round) {
    std::vector<double> x = x0;
    int iterations = 0;
    std::vector<std::pair<int, int>> solved_pairs;  // the previous round's, for its multipliers
    for (;; ++*rounds) {
      const TransitionProblem active_problem(call_.mission, problem_options_, active->pairs());
      std::optional<IpoptWarmStart> warm;
      if (*rounds > 0 && !attempt->run.multipliers.lambda.empty()) {
        warm = WarmStartFrom(attempt->run.multipliers, solved_pairs, active_problem);
      }
      attempt->run = RunIpopt(active_problem, x, settings_, warm ? &*warm : nullptr);
      iterations += attempt->run.iterations;
      *per_round += (*rounds > 0 ? "+" : "") + std::to_string(attempt->run.iterations);
      x = attempt->run.x;
      solved_pairs = active->pairs();
      // A round that ran out of iterations did not converge: more pairs from its last iterate
      // rarely rescue it (rounds of 200 + 200 + 200 were the N = 16 worst cases), the next
      // start is the cheaper way on. The re-check below covers every pair either way.
      if (attempt->run.status == IpoptStatus::kMaximumIterationsExceeded) break;
      if (*rounds >= kMaxPairRounds || active->Add(Separations(x)) == 0) break;
    }
    attempt->run.iterations = iterations;
  }

  // Goals with zero_acceleration: Ipopt's a(1) put at rounding before the re-check
  // (PolishGoalAccelerations); returns the progress line's "goal |a|/a_d_max 2e-08 -> 1e-16".
  std::string PolishGoal(Attempt* attempt) const {
    const TransitionProblem& problem = problem_;
    bool zero_goal_acceleration = false;
    for (const mission::VehicleSpec& v : call_.mission.vehicles) zero_goal_acceleration |= v.goal.zero_acceleration;
    if (!zero_goal_acceleration) return std::string();
    const double before = problem.GoalAccelerations(attempt->run.x.data()).lpNorm<Eigen::Infinity>();
    attempt->run.x = PolishGoalAccelerations(problem, attempt->run.x, shapes_.lower, shapes_.upper);
    attempt->run.cost = problem.Cost(attempt->run.x.data());
    return ", goal |a|/a_d_max " + Num(before) + " -> " +
           Num(problem.GoalAccelerations(attempt->run.x.data()).lpNorm<Eigen::Infinity>());
  }

  // The plan a variable vector makes: transition segments, then the road sweep or the route legs
  // (route legs that cannot be planned: `route_error`, the plan without them).
  mission::FleetPlan Assemble(const std::vector<double>& x, std::string* route_error) const {
    const TransitionProblem& problem = problem_;
    const mission::Mission& mission = call_.mission;
    const int n = problem.num_vehicles();
    mission::FleetPlan plan;
    plan.deconfliction = mission.deconfliction;
    std::vector<RouteVehicle> route_vehicles;
    for (int i = 0; i < n; ++i) {
      const mission::VehicleSpec& spec = mission.vehicles[static_cast<std::size_t>(i)];
      mission::VehiclePlan v;
      v.id = spec.id;
      v.limits = spec.limits;
      v.segments.push_back(problem.MakeTransitionSegment(i, x.data()));
      plan.vehicles.push_back(v);
      if (!routes_.empty()) {
        RouteVehicle r;
        r.id = spec.id;
        r.points = routes_[static_cast<std::size_t>(i)];
        r.t_goal = problem.Flight(i, x.data()).t_goal;
        r.speed = spec.goal.speed;
        r.limits = spec.limits;
        route_vehicles.push_back(r);
      }
    }
    if (sweep_) {
      for (int i = 0; i < n; ++i) {
        auto& segments = plan.vehicles[static_cast<std::size_t>(i)].segments;
        const auto& more = sweep_->segments[static_cast<std::size_t>(i)];
        segments.insert(segments.end(), more.begin(), more.end());
      }
    }
    if (!routes_.empty()) {
      const RoutePlan legs = PlanRoutes(route_vehicles, call_.options.margin);
      if (legs.error) {
        *route_error = *legs.error;
      } else {
        for (int i = 0; i < n; ++i) {
          auto& segments = plan.vehicles[static_cast<std::size_t>(i)].segments;
          const auto& more = legs.segments[static_cast<std::size_t>(i)];
          segments.insert(segments.end(), more.begin(), more.end());
        }
      }
    }
    return plan;
  }

  // Certified separations of the transition segments of x, for every pair (i < j order).
  std::vector<double> Separations(const std::vector<double>& x) const {
    const TransitionProblem& problem = problem_;
    const mission::Mission& mission = call_.mission;
    const int n = problem.num_vehicles();
    std::vector<std::vector<Segment>> segments;
    for (int i = 0; i < n; ++i) segments.push_back({problem.MakeTransitionSegment(i, x.data())});
    std::vector<double> out;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        out.push_back(CertifiedSeparation(segments[static_cast<std::size_t>(i)], segments[static_cast<std::size_t>(j)],
                                          mission.deconfliction, 1e-6 * mission.E_d));
      }
    }
    return out;
  }

  // Whether two vehicles' route legs (every segment after the transition) come nearer than E_d.
  bool RouteLegsConflict(const mission::FleetPlan& plan) const {
    const mission::Mission& mission = call_.mission;
    const int n = problem_.num_vehicles();
    bool legs_conflict = false;
    for (int i = 0; i < n && !legs_conflict; ++i) {
      for (int j = i + 1; j < n && !legs_conflict; ++j) {
        const auto& a = plan.vehicles[static_cast<std::size_t>(i)].segments;
        const auto& b = plan.vehicles[static_cast<std::size_t>(j)].segments;
        const std::vector<Segment> legs_a(a.begin() + 1, a.end());
        const std::vector<Segment> legs_b(b.begin() + 1, b.end());
        legs_conflict = CertifiedSeparation(legs_a, legs_b, mission.deconfliction, 1e-6 * mission.E_d) < mission.E_d;
      }
    }
    return legs_conflict;
  }

  const Call& call_;
  const TransitionProblemOptions& problem_options_;
  const TransitionProblem& problem_;  // all pairs: seeds, separations, polish and assembly
  const StartShapes& shapes_;
  const Routes& routes_;
  const std::optional<RoadSweep>& sweep_;
  const IpoptSettings settings_;
  StartMaker make_start_;
};

// Points of interest: each inspecting vehicle leaves its lane on a certified detour and
// re-converges in time; the others fly on (their trajectories are the detour's constraints).
// Returns why one cannot be inspected (the plan is then not to be handed out).
std::optional<std::string> AddInspectionDetours(const Call& call, mission::FleetPlan* result) {
  const mission::Mission& mission = call.mission;
  for (const mission::PointOfInterestSpec& poi : mission.points_of_interest) {
    const auto inspector = std::find_if(result->vehicles.begin(), result->vehicles.end(),
                                        [&](const mission::VehiclePlan& v) { return v.id == poi.vehicle; });
    std::vector<Trajectory> others;
    for (const mission::VehiclePlan& v : result->vehicles) {
      if (v.id != poi.vehicle) others.push_back(v.trajectory());
    }
    const mission::VehicleSpec* spec = mission.FindVehicle(poi.vehicle);
    const InspectionPlan inspection =
        PlanInspection(inspector->trajectory(), inspector->segments.front().duration, others, poi.position,
                       poi.radius, spec->limits, mission.E_d, call.options.margin);
    if (!inspection.detour) {
      return "point of interest " + std::to_string(poi.id) + " (vehicle " + std::to_string(poi.vehicle) +
             "): " + inspection.why;
    }
    inspector->detours.push_back(*inspection.detour);
    std::sort(inspector->detours.begin(), inspector->detours.end(),
              [](const Detour& a, const Detour& b) { return a.start < b.start; });
    call.Progress("point of interest " + std::to_string(poi.id) + ": vehicle " + std::to_string(poi.vehicle) +
                  " leaves its lane at t_d = " + Num(inspection.detour->start) + " s for " +
                  Num(inspection.detour->duration) + " s, passes " + Num(inspection.pass_distance) +
                  " m from it at t_d = " + Num(inspection.closest_time) + " s (lane " + Num(inspection.lane_distance) +
                  " m away); certified peak " + Num(inspection.peak_speed) + " m/s, " +
                  Num(inspection.peak_acceleration) + " m/s², " + Num(inspection.min_separation) + " m from the others");
  }
  return std::nullopt;
}

// The detours change the plan the starts' re-check passed: no plan is called feasible without an
// exact re-check of what is handed out. Returns the failure's message.
std::optional<std::string> RecheckWithDetours(const mission::Mission& mission, const mission::FleetPlan& result) {
  if (mission.points_of_interest.empty()) return std::nullopt;
  const std::vector<std::string> violations = CheckPlanConstraints(result, mission);
  if (violations.empty()) return std::nullopt;
  return "with the inspection detours the re-check fails: " + violations.front();
}

// The feasible plan's verdict: its certified min separation (into the plan) and the message
// with Ipopt's status, the start, the cost and that separation.
std::string FeasibleVerdict(const Call& call, const TransitionProblem& problem, const Attempt& feasible,
                            mission::FleetPlan* result) {
  const int n = problem.num_vehicles();
  const PlanMeasures measures = MeasurePlan(*result, call.mission.deconfliction);
  result->min_separation = std::isfinite(measures.min_separation) ? measures.min_separation : 0.0;
  const bool time_cost = call.mission.cost == mission::Cost::kTime;
  const std::string cost = time_cost ? "T_d " + Num(result->vehicles.front().segments.front().duration) + " s"
                                     : [&] {
                                         double length = 0.0;
                                         for (int i = 0; i < n; ++i) {
                                           length += problem.Flight(i, feasible.run.x.data()).path.arc_length;
                                         }
                                         return "total length " + Num(length) + " m";
                                       }();
  return "Ipopt " + ToString(feasible.run.status) + " at start " + std::to_string(feasible.start) + " (" +
         std::to_string(feasible.run.iterations) + " iterations); " + cost + ", min separation " +
         Num(result->min_separation) + " m; re-check passed";
}

// No start passed the re-check: the best attempt's violations, with numbers.
std::string InfeasibleVerdict(const Attempt& best_failure) {
  std::string message = "no start gave a plan passing the re-check; best attempt (start " +
                        std::to_string(best_failure.start) + ", Ipopt " + ToString(best_failure.run.status) + "):";
  for (const std::string& v : best_failure.violations) message += " " + v + ";";
  message.pop_back();
  return message;
}

}  // namespace

mission::FleetPlan SolveMission(const mission::Mission& mission, const SolverOptions& options) {
  const Call call{mission, options, Clock::now()};
  mission::FleetPlan result;
  result.deconfliction = mission.deconfliction;
  const auto finish = [&](mission::PlanStatus status, const std::string& message) {
    result.status = status;
    result.message = message;
    result.solve_time_s = call.Elapsed();
    return result;
  };

  try {
    // Input no start could fix ends the call first.
    Routes routes;
    if (auto refusal = CheckInput(mission, &routes)) return finish(refusal->status, refusal->message);

    // The road sweep, once: every start's plan ends with it.
    std::optional<RoadSweep> sweep;
    if (mission.road) {
      sweep = PlanSweep(call);
      if (sweep->error) return finish(mission::PlanStatus::kInfeasible, "road sweep: " + *sweep->error);
    }

    // The transition: start shapes that meet the limits, then Ipopt from the starts, each plan
    // with its sweep or route legs, until one passes the exact re-check.
    const TransitionProblemOptions problem_options = ProblemOptions(options);
    const TransitionProblem problem(mission, problem_options);  // all pairs: seeds and progress
    const StartShapes shapes = PlanStartShapes(call, problem);
    const StartsOutcome outcome = TransitionStarts(call, problem_options, problem, shapes, routes, sweep).Run();
    if (!outcome.feasible) {
      // Never hand out a plan that violates its constraints: the attempt stays inside.
      result.vehicles.clear();
      result.min_separation = 0.0;
      return finish(mission::PlanStatus::kInfeasible, InfeasibleVerdict(*outcome.best_failure));
    }
    result = outcome.feasible->plan;

    // The inspection legs, on the transition's plan, and the re-check of the plan with them.
    std::optional<std::string> failure = AddInspectionDetours(call, &result);
    if (!failure) failure = RecheckWithDetours(mission, result);
    if (failure) {
      result.vehicles.clear();
      return finish(mission::PlanStatus::kInfeasible, *failure);
    }

    return finish(result.status, FeasibleVerdict(call, problem, *outcome.feasible, &result));
  } catch (const std::exception& e) {
    result.vehicles.clear();
    return finish(mission::PlanStatus::kError, std::string("solver error: ") + e.what());
  }
}

}  // namespace fleet::planner
