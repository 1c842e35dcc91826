#pragma once
/// The clearance of a motion: a trajectory flown at a pace (γ(t) of a PaceProfile, perhaps with a
/// stop) against a predicted obstacle, certified by subdivision in time. Over [τ_a, τ_b] the
/// vehicle lies on the path piece p_d([γ(τ_a), γ(τ_b)]) (γ is non-decreasing) and the obstacle on
/// the segment [p_o(τ_a), p_o(τ_b)] (it moves at constant velocity), so the certified distance
/// between the two sets (MinDistanceBetweenCurves) bounds the distance at every τ inside from
/// below; an interval whose bound is below the threshold is halved until its bound is within
/// `tolerance` of a distance attained. What the StopGuard checks every tick, and what certifies
/// a detour flown at a pace other than γ̇ = 1. Plain C++, no DDS.

#include <array>
#include <limits>

#include "planner/trajectory/trajectory.hpp"
#include "planner/trajectory/trajectory_curves.hpp"
#include "vehicle/core/obstacle_tracker.hpp"
#include "vehicle/core/pace_profile.hpp"

namespace fleet::vehicle {

/// γ(τ) for τ ≥ t of a vehicle at γ at t flying γ̇ = γ̇_d(τ) of `profile` (γ̇_d = 1 without one),
/// braking at −g from t_brake on (never, when t_brake is +∞) until γ̇ = 0, then at rest.
/// Pieces of constant γ̈: γ is exact, continuous and non-decreasing.
class PaceMotion {
 public:
  PaceMotion(double t, double gamma, const PaceProfile* profile,
             double t_brake = std::numeric_limits<double>::infinity(), double g = 1.0);
  double GammaAt(double tau) const;
  double start() const { return pieces_[0].t; }

 private:
  struct Piece {
    double t = 0.0, gamma = 0.0, rate = 0.0, accel = 0.0;
  };
  void Add(double t, double rate, double accel);
  std::array<Piece, 10> pieces_{};
  int count_ = 0;
};

/// Certified lower bound of min_{τ ∈ [t_a, t_b]} |p_d(γ(τ)) − p_o(τ)| (centre to centre) for the
/// trajectory of `curves` flown by `motion` and the obstacle prediction: either ≥ threshold, or
/// within `tolerance` of a distance attained (interval halving as described above; +∞ for an
/// empty trajectory).
double MotionClearance(const planner::TrajectoryCurves& curves, const planner::Trajectory& trajectory,
                       const PaceMotion& motion, const ObstaclePrediction& obstacle, double t_a, double t_b,
                       double threshold, double tolerance);

}  // namespace fleet::vehicle
