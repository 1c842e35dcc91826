#pragma once
/// Ipopt's ApplicationReturnStatus as a project enum with a message, so callers of the solver
/// never include Ipopt headers.

#include <string>

namespace fleet::planner {

enum class IpoptStatus {
  kSolveSucceeded,          ///< converged to the requested tolerance
  kSolvedToAcceptableLevel, ///< converged to the "acceptable" tolerances only
  kInfeasibleProblem,       ///< Ipopt detected local infeasibility
  kSearchDirectionTooSmall,
  kDivergingIterates,
  kUserRequestedStop,
  kFeasiblePointFound,
  kMaximumIterationsExceeded,
  kRestorationFailed,
  kErrorInStepComputation,
  kMaximumCpuTimeExceeded,
  kNotEnoughDegreesOfFreedom,
  kInvalidProblemDefinition,
  kInvalidOption,
  kInvalidNumberDetected,
  kException,               ///< an exception inside Ipopt or the callbacks
  kInsufficientMemory,
  kInternalError,
  /// Not an Ipopt code: stopped by IpoptSettings' stall rule — the iterate is feasible and the
  /// cost stationary while a minimax kink keeps the dual infeasibility above `tol`.
  kStalledAtKink,
};

/// Maps Ipopt's integer ApplicationReturnStatus (IpReturnCodes_inc.h) to IpoptStatus;
/// unknown codes map to kInternalError.
IpoptStatus IpoptStatusFromCode(int application_return_status);

/// Ipopt's own name of the status, e.g. "Solve_Succeeded", with a short explanation.
std::string ToString(IpoptStatus status);

/// True for the statuses whose final point Ipopt considers a (local) solution.
inline bool IsConverged(IpoptStatus status) {
  return status == IpoptStatus::kSolveSucceeded || status == IpoptStatus::kSolvedToAcceptableLevel ||
         status == IpoptStatus::kStalledAtKink;
}

}  // namespace fleet::planner
