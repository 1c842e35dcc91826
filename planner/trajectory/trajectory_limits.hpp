#pragma once
/// The check every receiver of a trajectory makes before it may reach a control law (the
/// vehicle's virtual target, the simulator's run length, the recorder's figures): well-formed
/// (Trajectory::Check), of sane size, and within the limits it states.
///
/// "Within its limits" is decided on the exact Bézier pieces of the trajectory, detours included
/// (TrajectoryCurves): a trajectory is refused when a speed or acceleration it certainly attains
/// (a value evaluated, the lower end of a certified bracket of the maximum: bernstein_bounds.hpp)
/// exceeds v_d_max or a_d_max by more than kLimitRelativeSlack. A receiver refuses only what is
/// wrong for sure; the planner's own re-check (plan_check.hpp) is the strict one, on certified
/// upper bounds. Cheap bounds first (the end values of each piece are attained, the largest
/// Bernstein coefficient bounds it), subdivision only in between, on a bounded budget.

#include <optional>
#include <string>

#include "planner/trajectory/trajectory.hpp"

namespace fleet::planner {

/// No plan is longer than this [s] (11.6 days): a longer one is a corrupt or hostile sample, and
/// would keep the simulator's clock running for ever.
inline constexpr double kMaxTrajectoryDuration = 1e6;
/// No control point lies farther than this from the origin, per coordinate [m] (the planners'
/// frames are local; Bernstein algebra on larger numbers loses every digit).
inline constexpr double kMaxTrajectoryCoordinate = 1e7;
/// A speed or acceleration attained above limit × (1 + this) is a violation.
inline constexpr double kLimitRelativeSlack = 1e-6;

/// Why a received trajectory is unusable, or nullopt: v_d_max and a_d_max finite and > 0;
/// Trajectory::Check (kC0); total duration ≤ kMaxTrajectoryDuration; every control point (segments
/// and detours) within kMaxTrajectoryCoordinate; and nowhere a speed above v_d_max or an
/// acceleration above a_d_max (see above). Allocates (Bézier algebra): not for a per-tick path.
std::optional<std::string> CheckReceivedTrajectory(const Trajectory& trajectory, double v_d_max, double a_d_max);

}  // namespace fleet::planner
