#pragma once
/// One Ipopt solve of a TransitionProblem from a given starting point. The Ipopt TNLP adapter
/// lives in the .cpp so that no Ipopt header leaks into the solver's interface.

#include <string>
#include <utility>
#include <vector>

#include "planner/solver/ipopt_status.hpp"
#include "planner/solver/transition_problem.hpp"

namespace fleet::planner {

struct IpoptSettings {
  double tolerance = 1e-6;             ///< Ipopt `tol` on the scaled problem (cost and rows are O(1))
  /// "Acceptable" stop (Solved_To_Acceptable_Level): for `acceptable_iterations` consecutive
  /// iterations the constraints hold to `acceptable_constraint_violation` (absolute, scaled rows:
  /// far inside the solve margin, so the exact re-check still passes), the relative cost change
  /// stays below `acceptable_cost_change` and the overall error below `acceptable_tolerance`.
  /// At a minimax optimum where several extrema are active in one row the dual infeasibility can
  /// stall well above `tolerance`; this ends such runs at a usable point instead of max_iter.
  double acceptable_tolerance = 1e-1;               ///< Ipopt `acceptable_tol`
  double acceptable_constraint_violation = 1e-6;    ///< Ipopt `acceptable_constr_viol_tol`
  double acceptable_cost_change = 1e-7;             ///< Ipopt `acceptable_obj_change_tol`
  int acceptable_iterations = 15;                   ///< Ipopt `acceptable_iter`
  /// Stall rule (an intermediate callback; IpoptStatus::kStalledAtKink): stop at an iterate whose
  /// constraint violation is at most `acceptable_constraint_violation` when over the last
  /// `stall_iterations` iterations the cost stayed within `stall_cost_change` (relative), and the
  /// dual infeasibility is below `stall_dual_infeasibility` with μ below `stall_mu`. At a minimax
  /// optimum a row's maximum jumps between two equal local maxima; Newton steps then cycle
  /// around the optimum (cost constant to 8 digits, dual infeasibility ~1e-5) instead of reaching
  /// `tolerance`. 0 iterations: off.
  int stall_iterations = 5;
  double stall_cost_change = 1e-6;
  double stall_dual_infeasibility = 1e-4;
  double stall_mu = 1e-5;
  int max_iterations = 200;            ///< Ipopt `max_iter`
  double max_cpu_time_s = 30.0;        ///< Ipopt `max_cpu_time` [s]: bounds wall time (see the .cpp)
  /// true: the finite-difference Lagrangian Hessian of TransitionProblem::LagrangianHessian;
  /// false: Ipopt's limited-memory quasi-Newton approximation.
  bool exact_hessian = true;
  /// TransitionProblem::LagrangianHessian's `negative_curvature`: the share of each term's negative
  /// curvature the Newton steps see (1: the exact Hessian; SolverOptions::negative_curvature).
  double negative_curvature = 1.0;
  /// Further Ipopt options (name, value), applied last; a value that reads as an integer or a
  /// number is set as one. An unknown name or a bad value makes the run end kInvalidOption.
  std::vector<std::pair<std::string, std::string>> extra_options;
  int print_level = 0;                 ///< Ipopt `print_level` (0: silent; 5: per-iteration table)
};

/// Multipliers of a solve, for a warm start of a related problem: bound multipliers z_L, z_U
/// (size num_variables) and constraint multipliers λ (size num_constraints), Ipopt's signs.
struct IpoptMultipliers {
  std::vector<double> z_lower;
  std::vector<double> z_upper;
  std::vector<double> lambda;
};

struct IpoptRun {
  IpoptStatus status = IpoptStatus::kInternalError;
  std::vector<double> x;  ///< the final iterate (the start point if Ipopt never evaluated)
  IpoptMultipliers multipliers;  ///< at x (empty if Ipopt never reached finalize_solution)
  double cost = 0.0;      ///< scaled cost at x
  int iterations = 0;
  double max_violation = 0.0;  ///< largest constraint violation at x (scaled rows)
};

/// Warm start (Ipopt warm_start_init_point): the multipliers to start from and the barrier
/// parameter to start with; the bound pushes are small so the start point stays where it is.
struct IpoptWarmStart {
  IpoptMultipliers multipliers;  ///< sizes must match the problem
  double mu_init = 1e-4;          ///< Ipopt `mu_init`
  double bound_push = 1e-6;       ///< Ipopt `warm_start_bound_push` and `warm_start_bound_frac`
  double mult_bound_push = 1e-6;  ///< Ipopt `warm_start_mult_bound_push`
};

/// Solves the problem from x0 (size problem.num_variables()), silently unless
/// settings.print_level > 0. With `warm`, from its multipliers too. Never throws: Ipopt errors
/// come back as the status.
IpoptRun RunIpopt(const TransitionProblem& problem, const std::vector<double>& x0,
                  const IpoptSettings& settings = {}, const IpoptWarmStart* warm = nullptr);

/// How many times MUMPS asked to size a save file and was told "empty" (see the .cpp): grows
/// with every factorisation and solve when the replacement is in place, stays 0 otherwise.
long MumpsSaveSizingsSkipped();

}  // namespace fleet::planner
