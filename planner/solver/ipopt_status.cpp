#include "planner/solver/ipopt_status.hpp"

#include <IpReturnCodes.hpp>

namespace fleet::planner {

IpoptStatus IpoptStatusFromCode(int application_return_status) {
  switch (static_cast<Ipopt::ApplicationReturnStatus>(application_return_status)) {
    case Ipopt::Solve_Succeeded: return IpoptStatus::kSolveSucceeded;
    case Ipopt::Solved_To_Acceptable_Level: return IpoptStatus::kSolvedToAcceptableLevel;
    case Ipopt::Infeasible_Problem_Detected: return IpoptStatus::kInfeasibleProblem;
    case Ipopt::Search_Direction_Becomes_Too_Small: return IpoptStatus::kSearchDirectionTooSmall;
    case Ipopt::Diverging_Iterates: return IpoptStatus::kDivergingIterates;
    case Ipopt::User_Requested_Stop: return IpoptStatus::kUserRequestedStop;
    case Ipopt::Feasible_Point_Found: return IpoptStatus::kFeasiblePointFound;
    case Ipopt::Maximum_Iterations_Exceeded: return IpoptStatus::kMaximumIterationsExceeded;
    case Ipopt::Restoration_Failed: return IpoptStatus::kRestorationFailed;
    case Ipopt::Error_In_Step_Computation: return IpoptStatus::kErrorInStepComputation;
    case Ipopt::Maximum_CpuTime_Exceeded: return IpoptStatus::kMaximumCpuTimeExceeded;
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return IpoptStatus::kNotEnoughDegreesOfFreedom;
    case Ipopt::Invalid_Problem_Definition: return IpoptStatus::kInvalidProblemDefinition;
    case Ipopt::Invalid_Option: return IpoptStatus::kInvalidOption;
    case Ipopt::Invalid_Number_Detected: return IpoptStatus::kInvalidNumberDetected;
    case Ipopt::Unrecoverable_Exception:
    case Ipopt::NonIpopt_Exception_Thrown: return IpoptStatus::kException;
    case Ipopt::Insufficient_Memory: return IpoptStatus::kInsufficientMemory;
    case Ipopt::Internal_Error: return IpoptStatus::kInternalError;
  }
  return IpoptStatus::kInternalError;
}

std::string ToString(IpoptStatus status) {
  switch (status) {
    case IpoptStatus::kSolveSucceeded: return "Solve_Succeeded (converged)";
    case IpoptStatus::kSolvedToAcceptableLevel: return "Solved_To_Acceptable_Level (converged to the acceptable tolerance)";
    case IpoptStatus::kInfeasibleProblem: return "Infeasible_Problem_Detected (locally infeasible)";
    case IpoptStatus::kSearchDirectionTooSmall: return "Search_Direction_Becomes_Too_Small";
    case IpoptStatus::kDivergingIterates: return "Diverging_Iterates";
    case IpoptStatus::kUserRequestedStop: return "User_Requested_Stop";
    case IpoptStatus::kFeasiblePointFound: return "Feasible_Point_Found";
    case IpoptStatus::kMaximumIterationsExceeded: return "Maximum_Iterations_Exceeded";
    case IpoptStatus::kRestorationFailed: return "Restoration_Failed";
    case IpoptStatus::kErrorInStepComputation: return "Error_In_Step_Computation";
    case IpoptStatus::kMaximumCpuTimeExceeded: return "Maximum_CpuTime_Exceeded";
    case IpoptStatus::kNotEnoughDegreesOfFreedom: return "Not_Enough_Degrees_Of_Freedom";
    case IpoptStatus::kInvalidProblemDefinition: return "Invalid_Problem_Definition";
    case IpoptStatus::kInvalidOption: return "Invalid_Option";
    case IpoptStatus::kInvalidNumberDetected: return "Invalid_Number_Detected (NaN or Inf in an evaluation)";
    case IpoptStatus::kException: return "exception during the solve";
    case IpoptStatus::kInsufficientMemory: return "Insufficient_Memory";
    case IpoptStatus::kInternalError: return "Internal_Error";
    case IpoptStatus::kStalledAtKink: return "Stalled_At_Kink (feasible, cost stationary at a minimax kink)";
  }
  return "unknown Ipopt status";
}

}  // namespace fleet::planner
