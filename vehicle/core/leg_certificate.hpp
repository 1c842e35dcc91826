#pragma once
/// Certified figures of a trajectory with a candidate additive detour (planner::Detour) over a
/// window of trajectory time, from its exact Bézier pieces (TrajectoryCurves): the clearance to a
/// predicted obstacle, the largest speed or acceleration, and the separation from the other
/// vehicles' plans. Bernstein bounds and subdivision to a stated tolerance, nothing sampled. What
/// both a collision-avoidance detour (detour_planner.hpp) and a task's leg (task_leg.hpp) are
/// certified with. Plain C++, no DDS.

#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/trajectory.hpp"
#include "planner/trajectory/trajectory_curves.hpp"
#include "vehicle/core/obstacle_tracker.hpp"
#include "vehicle/core/pace_profile.hpp"

namespace fleet::vehicle {

/// Relative tolerance of the Bernstein maxima of the speed and acceleration bounds.
inline constexpr double kLegBoundTolerance = 1e-4;

/// A trajectory's clearance to one predicted obstacle, the vehicle at γ_now at t_now.
struct ObstacleClearance {
  const planner::TrajectoryCurves& curves;
  const ObstaclePrediction& obstacle;
  double gamma_now;
  double t_now;
  double tolerance;
  const PaceProfile* pace = nullptr;  ///< the pace flown from t_now; nullptr: γ̇ = 1

  /// When the vehicle is at γ: t_now + (γ − γ_now) at γ̇ = 1, else the pace's arrival time.
  double TimeAt(double gamma) const;
  Eigen::Vector3d ObstacleAtGamma(double gamma) const { return obstacle.At(TimeAt(gamma)); }

  /// Certified lower bound of min |p(γ) − p_o(t(γ))| over [a, b] (centre to centre; p with
  /// `extra` when not null), and where the best attained value lies.
  double Lower(double a, double b, const planner::Detour* extra, double* gamma_best = nullptr,
               Eigen::Vector3d* d_best = nullptr) const;
};

/// Certified upper bound of max |d^order p/dt_d^order| over [a, b] (p with `extra` when not
/// null); `limit` scales the Bernstein maximum's tolerance.
double MaxDerivativeNorm(const planner::TrajectoryCurves& curves, int order, double a, double b,
                         const planner::Detour* extra, double limit);

/// The other vehicles' plans at common γ: a change over [a, b] keeps to this vehicle's side of the
/// surface midway between the two plans, by kept/2: (p_new(γ) − m(γ))·v̂(γ) ≥ kept/2 with
/// v = p_i − p_j the plans' difference and m = (p_i + p_j)/2. Two vehicles that change their
/// trajectories at once, each against the other's plan, then keep (p_i,new − p_j,new)·v̂ ≥ kept, so
/// |p_i,new − p_j,new| ≥ kept = E + fleet_margin; a vehicle on its plan keeps its side by |v|/2 ≥
/// kept/2 whenever the plans are kept apart. Certified as the Bernstein polynomial
/// (p_new − m)·v ≥ (kept/2) max|v| on each piece, the piece halved where that fails (so that
/// max|v| comes close to |v|), eight times at most.
class FleetCheck {
 public:
  /// `own` must outlive this object (`others` are copied); `kept` = E + fleet_margin [m].
  FleetCheck(const planner::TrajectoryCurves& own, const std::vector<planner::Trajectory>& others, double kept,
             double tolerance);

  struct Result {
    bool clear = true;
    std::size_t other = 0;  ///< the first other plan that is not clear (its index in `others`)
    /// Its certified least distance beyond the midway surface, (p_new − m)·v̂ [m], where it fails.
    double distance = std::numeric_limits<double>::infinity();
    double required = 0.0;  ///< kept/2 [m]
  };
  /// Stops at the first plan that is not clear.
  Result Check(double a, double b, const planner::Detour& detour) const;
  bool Clear(double a, double b, const planner::Detour& detour) const { return Check(a, b, detour).clear; }

 private:
  const planner::TrajectoryCurves& own_;
  double kept_;
  double tolerance_;
  std::vector<std::size_t> index_;  // of each kept curve in `others` (empty plans are skipped)
  std::vector<planner::Trajectory> plans_;  // the copies others_ refer to
  std::vector<std::unique_ptr<planner::TrajectoryCurves>> others_;
};

}  // namespace fleet::vehicle
