#pragma once
/// Cooperative trajectory generation (Eq. 6): solves a mission's transition with Ipopt (see
/// transition_problem.hpp for the formulation), appends the route segments (route_planner.hpp)
/// and re-checks the result exactly (plan_check.hpp) before calling it feasible.
///
/// Reliability, not luck:
///   * Start shapes: per vehicle, end-derivative magnitudes |d|/L from a small grid, each with the
///     free angles (φ_0, φ_2) from an 8 × 8 grid whose end turns (κ v² at the boundary speeds)
///     fit inside a_d_max, shortest arc first; for each shape the shortest T_d that meets v_d_max,
///     a_d_max and θ_1 ≥ 0 (certified, bisection). The first start takes the shortest T_d at which
///     every vehicle has such a shape, and each vehicle its best shape there.
///   * Multi-start: a start that fails (Ipopt does not converge, or the re-check finds a
///     violation) is followed by others with second/third-best shapes, perturbed angles and
///     magnitudes and other T_d scales (fixed pseudo-random seed: the same mission gives the
///     same plan). A start that converges only to Ipopt's acceptable level gets one more start
///     to find an optimal plan; the better of the two is kept.
///   * Goals with zero_acceleration (a(T_d) = 0, equality rows of TransitionProblem): each start
///     shape of such a vehicle is first moved onto a(1) = 0 at its T_d (minimum-norm Gauss–Newton
///     in the vehicle's own variables; at a(1) = 0 the goal tangent ties |d_f| to T_d, which the
///     shape grid knows nothing of), its T_d range found for the projected shapes; a start takes
///     the first projected shape that meets the limits and keeps E_d from the vehicles placed
///     before it. After Ipopt (which meets the equalities to its tolerance, ~1e-7 a_d_max) a few
///     Gauss–Newton steps put a(1) at rounding before the re-check. On random 3–5 vehicle missions
///     this took the starts needed from 70 to 39 (30 missions; plain missions: 37).
///   * Pairs: only pairs closer than 3 E_d at the start get separation rows (the rest cannot
///     conflict without first coming that near); a pair that comes that near in the solution
///     joins and the solve continues from there (up to 4 rounds), warm-started from the previous
///     round's multipliers (the new pair's rows from 0); a round that runs out of iterations
///     ends the start's rounds (the next start is cheaper). The re-check covers all pairs.
///   * Constraints are solved tightened by `margin`, so a converged plan passes the exact
///     re-check (CheckPlanConstraints) against the true limits; no plan is called feasible
///     without it.
///
/// Status of the returned plan:
///   kOptimal    Ipopt Solve_Succeeded, or the stall rule stopped it at a feasible point whose cost
///               is stationary at a minimax kink (IpoptStatus::kStalledAtKink, IpoptSettings), and
///               the re-check passed;
///   kFeasible   Ipopt stopped otherwise (e.g. acceptable level) but the re-check passed;
///   kInfeasible no start passed the re-check; `message` names the unmet constraints with numbers
///               (of the best attempt) and the plan has no vehicles;
///   kError      the mission cannot be planned as given (bad input, e.g. zero_acceleration at a goal
///               speed of 0, which the quadratic timing law cannot end with); `message` says why;
///               no vehicles.
/// solve_time_s is the wall time of the call; min_separation the certified lower bound of the
/// plan's separation (0 when there is no pair or no plan); limits are copied from the mission.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "config/loader/mission.hpp"
#include "config/loader/plan_file.hpp"

namespace fleet::planner {

struct SolverOptions {
  int max_starts = 8;             ///< Ipopt runs at most (multi-start)
  double tolerance = 1e-6;        ///< Ipopt `tol` on the scaled problem
  int max_iterations = 200;       ///< Ipopt `max_iter` per start (and per pair round)
  double max_time_per_start_s = 30.0;  ///< Ipopt `max_cpu_time` per start [s]: wall time (ipopt_transition_nlp.cpp)
  double margin = 1e-3;           ///< relative tightening of v_d_max, a_d_max, E_d while solving
  int pieces = 4;                 ///< sub-intervals of τ of the speed/acceleration rows (TransitionProblem)
  int separation_pieces = 2;      ///< sub-intervals of τ of the temporal separation rows
  /// Threads that evaluate the rows (TransitionProblemOptions::threads): the plan is the same for
  /// any count, only the wall time differs.
  int threads = 2;
  std::uint64_t seed = 1;         ///< seed of the start perturbations
  /// true: Newton steps with the finite-difference envelope Hessian of the Lagrangian
  /// (TransitionProblem::LagrangianHessian); false: Ipopt's limited-memory quasi-Newton Hessian,
  /// which on these minimax constraints often stalls far from convergence (kept for comparison).
  bool exact_hessian = true;
  /// The share of each Hessian term's negative curvature the Newton steps keep
  /// (TransitionProblem::LagrangianHessian): 1 is the exact Hessian. The exact Lagrangian is
  /// indefinite on the rows' null space at most iterates, so Ipopt factorised about twice per
  /// iteration to correct the inertia; 0 (only each term's convex part) never needs that but
  /// loses the separation rows' curvature and converges slowly with many pairs. nullopt: 0.2 for
  /// temporal deconfliction (chosen on seeds 0–29, checked on seeds 100–129), 1 for spatial (at
  /// N = 16 0.2 solved 5 of 10 seeds per cost, against 9 and 7 of 10 exact); docs/results.md, "Planner
  /// solve times".
  std::optional<double> negative_curvature;
  /// IpoptSettings::stall_iterations: the stall rule's window (0: off, run to `tolerance`).
  int stall_iterations = 5;
  int ipopt_print_level = 0;      ///< Ipopt `print_level` (debugging: 5 prints every iteration)
  /// Expert: further Ipopt options (name, value), e.g. {"mu_strategy", "monotone"}.
  std::vector<std::pair<std::string, std::string>> ipopt_options;
  /// Called with one line per start (and per notable event); may be empty.
  std::function<void(const std::string&)> progress;
};

/// Plans the mission (its `plan` field is ignored: this always solves). Never throws.
mission::FleetPlan SolveMission(const mission::Mission& mission, const SolverOptions& options = {});

}  // namespace fleet::planner
