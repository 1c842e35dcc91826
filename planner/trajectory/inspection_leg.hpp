#pragma once
/// The leg that takes a vehicle over a point of interest and back to its lane: an additive
/// detour (Trajectory's Detour) Δ(s) = h Σ_{k=3}^{n−3} b^n_k(s), n = 10 — a plateau whose first and
/// last three control points are zero, so the lane is left and rejoined C² — over a window of W
/// seconds from `begin`, with h chosen so that the lane plus Δ passes through the point at t*
/// exactly. Used by the ground planner for the mission file's points of interest
/// (planner/solver/inspection_planner.hpp) and by a vehicle for a point given in flight
/// (vehicle/core/task_leg.hpp); each certifies it by its own rules.

#include <array>
#include <optional>

#include <Eigen/Core>

#include "planner/trajectory/trajectory.hpp"

namespace fleet::planner {

/// The window widths W tried, shortest first [s].
inline constexpr std::array<double, 11> kInspectionWindows = {4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 15.0, 18.0, 22.0, 27.0};

/// The leg over [begin, begin + window] through `point` at trajectory time t_star, where the lane
/// (`lane`, detours included) is at lane.Evaluate(t_star); nullopt when t* lies so near an end of
/// the window that the plateau there is below 0.05 of its height (the leg would be steep).
std::optional<Detour> InspectionLeg(const Trajectory& lane, double begin, double window, double t_star,
                                    const Eigen::Vector3d& point);

}  // namespace fleet::planner
