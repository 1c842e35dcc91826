#pragma once
/// IDL <-> core conversions shared by several processes (the rest live in each process's edge).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fleet/common.h"
#include "fleet/status.h"
#include "fleet/task.h"
#include "fleet/trajectory.h"
#include "planner/trajectory/trajectory.hpp"
#include "config/loader/plan_file.hpp"
#include "vehicle/core/task_leg.hpp"

namespace fleet::dds_edge {

inline Eigen::Vector3d ToEigen(const fleet::Vector3& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Quaterniond ToEigen(const fleet::Quaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }

inline fleet::Vector3 ToIdl(const Eigen::Vector3d& v) {
  fleet::Vector3 out;
  out.x(v.x());
  out.y(v.y());
  out.z(v.z());
  return out;
}

inline fleet::Quaternion ToIdl(const Eigen::Quaterniond& q) {
  fleet::Quaternion out;
  out.w(q.w());
  out.x(q.x());
  out.y(q.y());
  out.z(q.z());
  return out;
}

/// The trajectory message for one vehicle's plan. Throws std::length_error past 64 segments.
fleet::Trajectory ToIdl(const mission::VehiclePlan& plan, std::uint32_t plan_id);

/// Total duration of a trajectory message [s]: the sum of its segments' durations.
double TrajectoryDuration(const fleet::Trajectory& message);

/// The plan entry of a message: its id, stated limits (v_d_max, a_d_max), segments and detours
/// (no validation: see Validate, mission::CheckReceivedPlan).
mission::VehiclePlan ToVehiclePlan(const fleet::Trajectory& message);

/// The core trajectory of a message (no validation: see Validate).
planner::Trajectory ToCore(const fleet::Trajectory& message);
/// A task as the vehicle plans it (the sample validated first: Validate(TaskCommand)).
vehicle::Task ToCore(const fleet::TaskCommand& message);

/// The guidance mode's name in the records and the view ("waiting", "following", ...).
const char* ModeName(fleet::VehicleMode mode);

}  // namespace fleet::dds_edge
