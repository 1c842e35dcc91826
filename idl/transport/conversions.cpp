#include "idl/transport/conversions.hpp"

#include <stdexcept>

namespace fleet::dds_edge {

namespace {
constexpr std::size_t kMaxSegments = 64;  // bounds of the IDL sequences
constexpr std::size_t kMaxDetours = 8;
}

fleet::Trajectory ToIdl(const mission::VehiclePlan& plan, std::uint32_t plan_id) {
  if (plan.segments.size() > kMaxSegments) {
    throw std::length_error("vehicle " + std::to_string(plan.id) + ": " + std::to_string(plan.segments.size()) +
                            " segments (at most " + std::to_string(kMaxSegments) + " fit a trajectory message)");
  }
  fleet::Trajectory message;
  message.vehicle_id(plan.id);
  message.plan_id(plan_id);
  message.v_d_max(plan.limits.v_d_max);
  message.a_d_max(plan.limits.a_d_max);
  message.segments().reserve(plan.segments.size());
  for (const planner::Segment& segment : plan.segments) {
    fleet::TrajectorySegment s;
    s.duration(segment.duration);
    for (std::size_t k = 0; k < 6; ++k) s.spatial()[k] = ToIdl(segment.spatial[k]);
    for (std::size_t k = 0; k < 3; ++k) s.timing()[k] = segment.timing[k];
    message.segments().push_back(s);
  }
  if (plan.detours.size() > kMaxDetours) {
    throw std::length_error("vehicle " + std::to_string(plan.id) + ": " + std::to_string(plan.detours.size()) +
                            " detours (at most " + std::to_string(kMaxDetours) + " fit a trajectory message)");
  }
  for (const planner::Detour& detour : plan.detours) {
    if (detour.offset.cols() > planner::kMaxDetourPoints) {
      throw std::length_error("vehicle " + std::to_string(plan.id) + ": a detour of " +
                              std::to_string(detour.offset.cols()) + " control points (at most " +
                              std::to_string(planner::kMaxDetourPoints) + ")");
    }
    fleet::TrajectoryDetour d;
    d.start(detour.start);
    d.duration(detour.duration);
    d.leg(detour.leg);
    for (Eigen::Index k = 0; k < detour.offset.cols(); ++k) d.offset().push_back(ToIdl(Eigen::Vector3d(detour.offset.col(k))));
    message.detours().push_back(d);
  }
  return message;
}

double TrajectoryDuration(const fleet::Trajectory& message) {
  double duration = 0.0;
  for (const fleet::TrajectorySegment& s : message.segments()) duration += s.duration();
  return duration;
}

planner::Trajectory ToCore(const fleet::Trajectory& message) {
  std::vector<planner::Segment> segments;
  segments.reserve(message.segments().size());
  for (const fleet::TrajectorySegment& s : message.segments()) {
    planner::Segment segment;
    segment.duration = s.duration();
    for (std::size_t k = 0; k < 6; ++k) segment.spatial[k] = ToEigen(s.spatial()[k]);
    for (std::size_t k = 0; k < 3; ++k) segment.timing[k] = s.timing()[k];
    segments.push_back(segment);
  }
  std::vector<planner::Detour> detours;
  for (const fleet::TrajectoryDetour& d : message.detours()) {
    planner::Detour detour;
    detour.start = d.start();
    detour.duration = d.duration();
    detour.leg = d.leg();
    detour.offset.resize(3, static_cast<Eigen::Index>(d.offset().size()));
    for (std::size_t k = 0; k < d.offset().size(); ++k) detour.offset.col(static_cast<Eigen::Index>(k)) = ToEigen(d.offset()[k]);
    detours.push_back(std::move(detour));
  }
  return planner::Trajectory(std::move(segments), std::move(detours));
}

mission::VehiclePlan ToVehiclePlan(const fleet::Trajectory& message) {
  const planner::Trajectory trajectory = ToCore(message);
  mission::VehiclePlan plan;
  plan.id = message.vehicle_id();
  plan.limits.v_d_max = message.v_d_max();
  plan.limits.a_d_max = message.a_d_max();
  plan.segments = trajectory.segments();
  plan.detours = trajectory.detours();
  return plan;
}

vehicle::Task ToCore(const fleet::TaskCommand& message) {
  vehicle::Task task;
  task.id = message.task_id();
  task.vehicle = message.vehicle_id();
  task.apply_at = message.apply_at();
  task.kind = message.kind() == fleet::TASK_ROAD ? vehicle::TaskKind::kRoad : vehicle::TaskKind::kInspect;
  task.point = Eigen::Vector3d(message.point_x(), message.point_y(), message.point_z());
  task.radius = message.radius();
  for (const fleet::GroundPoint& q : message.polyline()) task.road.emplace_back(q.x(), q.y());
  return task;
}

const char* ModeName(fleet::VehicleMode mode) {
  switch (mode) {
    case fleet::MODE_WAITING: return "waiting";
    case fleet::MODE_FOLLOWING: return "following";
    case fleet::MODE_BRAKING: return "braking";
    case fleet::MODE_HOLDING: return "holding";
    case fleet::MODE_FAILSAFE: return "failsafe";
  }
  return "unknown";
}

}  // namespace fleet::dds_edge
