#pragma once
/// The fleet-plan/1 file (docs/file_formats.md): read, write, check against a mission.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "planner/trajectory/trajectory.hpp"
#include "config/loader/mission.hpp"

namespace fleet::mission {

enum class PlanStatus { kOptimal, kFeasible, kInfeasible, kError };

std::string ToString(PlanStatus status);

struct VehiclePlan {
  std::uint16_t id = 0;
  Limits limits;  ///< only v_d_max and a_d_max are stored in the file
  std::vector<planner::Segment> segments;
  std::vector<planner::Detour> detours;  ///< a replan's detours (plan_<k>.json); usually none

  planner::Trajectory trajectory() const { return planner::Trajectory(segments, detours); }
};

struct FleetPlan {
  PlanStatus status = PlanStatus::kError;
  std::string message;
  double solve_time_s = 0.0;
  Deconfliction deconfliction = Deconfliction::kTemporal;
  double min_separation = 0.0;  ///< [m]
  std::vector<VehiclePlan> vehicles;

  const VehiclePlan* Find(std::uint16_t id) const;
};

class PlanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads a fleet-plan/1 file; throws PlanError naming the file and the field.
FleetPlan ReadPlan(const std::filesystem::path& file);
FleetPlan ParsePlan(const std::string& json_text, const std::string& origin);

/// Writes the plan as fleet-plan/1 JSON (full double precision, so a read-back is exact).
void WritePlan(const FleetPlan& plan, const std::filesystem::path& file);
std::string PlanToJson(const FleetPlan& plan);

/// Every problem of the plan against the mission (empty: consistent): each mission vehicle has
/// exactly one plan entry and no unknown ids; segments pass Trajectory::Check; every vehicle's
/// total duration is the same (1e-6 s); the first point is the vehicle's start.position and the
/// end of the first segment its goal.position (within kBoundaryTolerance), the last point the
/// last route point when a route is given.
std::vector<std::string> CheckPlanAgainstMission(const FleetPlan& plan, const Mission& mission);
inline constexpr double kBoundaryTolerance = 1e-3;  // [m]

/// Why one vehicle's trajectory received from another process (fleet/trajectory, fleet/replan)
/// does not belong to this mission, or nullopt: its vehicle is the mission's; the limits it states
/// are not looser than the mission's v_d_max and a_d_max (kLimitsRelativeTolerance), so a trajectory
/// within them (the sample validator certifies that) is within the mission's; Trajectory::Check;
/// its first point, the end of its first segment and its last point as CheckPlanAgainstMission
/// wants them. Detours (a replan) leave the segments' points as they are.
std::optional<std::string> CheckReceivedPlan(const VehiclePlan& plan, const Mission& mission);
inline constexpr double kLimitsRelativeTolerance = 1e-9;

}  // namespace fleet::mission
