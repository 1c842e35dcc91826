#pragma once
/// The road sweep of a road-search mission: one lane per vehicle, parallel to the road's
/// centreline (mission::RoadSpec), flown side by side, every join C² (position, velocity and
/// acceleration continuous), every vehicle's segments of the same durations.
///
/// Straight stretches are straight PH quintics at the sweep speed (σ constant, θ constant:
/// speed exactly v, acceleration 0). A corner of the centreline with turn Δ is flown through a
/// window of ±R metres of centreline around it, as two PH quintic halves mirrored about the
/// corner's bisector (so the halves join C² by symmetry) of one common duration T each:
///   half 1 (planar, Farouki's complex form p' = w², w = w_0 b_0 + w_1 b_1 + w_2 b_2) starts on
///   the lane at station −R with w_0 = s, w_1 = s k_b real (zero curvature there: it joins the
///   straight's zero acceleration) and ends on the bisector with w_2 = s k e^{iΔ/4} (tangent
///   turned by Δ/2, perpendicular to the bisector); s² puts its end on the bisector;
///   its timing law starts at speed v with zero tangential acceleration (θ_0 = v/σ_0,
///   θ_1 from dv/dt = 0) and ends with zero tangential acceleration (the mirror reverses it);
///   ζ(1) = 1 fixes θ_2.
/// That leaves one equation in (k_b, k) per lane; among its solutions (a grid of k_b, roots in
/// k by bisection) the planner keeps the one with the least certified peak acceleration. The
/// outer lane flies faster through the corner and the inner one slower, so the fleet stays
/// abreast (every lane is at the bisector at the same time).
///
/// The search over R (and T) is the optimisation: the tightest window (closest to the road)
/// whose lanes all meet, certified (Bernstein bounds, Eqs. 9–11, and Eq. 12's separation by
/// subdivision), v ≤ (1 − margin) v_d_max, a ≤ (1 − margin) a_d_max and ≥ (1 + margin) E_d between
/// every pair of lanes. T starts from the centreline lane flying its half at the sweep speed on
/// average and is varied around it when that fails.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/trajectory.hpp"
#include "config/loader/mission.hpp"

namespace fleet::planner {

struct RoadLane {
  std::uint16_t id = 0;
  double offset = 0.0;  ///< to the left of the centreline [m] (mission::LaneOffset)
  mission::Limits limits;
};

/// How one corner is flown.
struct RoadTurn {
  std::size_t corner = 0;      ///< index of the centreline point
  double turn_deg = 0.0;       ///< signed, counter-clockwise positive
  double half_window = 0.0;    ///< R [m] of centreline either side of the corner
  double half_duration = 0.0;  ///< T [s] of each half
  double peak_acceleration = 0.0;  ///< certified, over the lanes [m/s²]
  double peak_speed = 0.0;         ///< certified, over the lanes [m/s]
};

struct RoadSweep {
  std::vector<std::vector<Segment>> segments;  ///< per lane (input order)
  std::vector<RoadTurn> turns;
  double duration = 0.0;                       ///< of the sweep [s], every lane
  double min_separation = 0.0;                 ///< certified lower bound between lanes [m]
  std::optional<std::string> error;            ///< why no sweep, with numbers
};

using mission::LaneEnd;
using mission::LaneStart;

/// Plans the sweep of every lane. Never throws; `error` says why when no sweep is found.
RoadSweep PlanRoadSweep(const mission::RoadSpec& road, const std::vector<RoadLane>& lanes, double E_d,
                        double margin = 1e-3);

}  // namespace fleet::planner
