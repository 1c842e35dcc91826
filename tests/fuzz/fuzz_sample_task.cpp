// libFuzzer target: a task from the ground station (fleet::TaskCommand, fleet/task) through the
// sample validator (dds_edge::Validate), the conversion and the onboard planning of its leg
// (vehicle::PlanTaskLeg) on a vehicle sweeping a lane between two others.
//
// Input: structured bytes that change a valid task (fuzz_support.hpp). Oracle: an accepted
// sample never makes PlanTaskLeg throw; a leg it returns is finite, starts no earlier than it
// may, ends inside the plan, passes the trajectory check, and its certified speed and
// acceleration are within the limits; a refusal always says why.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fleet/task.h"
#include "fuzz_support.hpp"
#include "idl/transport/conversions.hpp"
#include "idl/transport/validate.hpp"
#include "vehicle/core/task_leg.hpp"

namespace {

using namespace fleet;
constexpr const char* kTarget = "fuzz_sample_task";

planner::Trajectory Lane(double y) {
  planner::Segment s;
  s.duration = 35.0;
  const Eigen::Vector3d a(45, y, 10), b(185, y, 10);
  for (int k = 0; k <= 5; ++k) s.spatial[static_cast<std::size_t>(k)] = a + (b - a) * k / 5.0;
  s.timing = {1.0 / 35.0, 1.0 / 35.0, 1.0 / 35.0};
  return planner::Trajectory({s});
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const planner::Trajectory own = Lane(66.0);
  static const std::vector<planner::Trajectory> others = {Lane(60.0), Lane(63.0)};
  fuzz::Mutator mu(data, size);
  fleet::TaskCommand c;
  c.task_id(1);
  c.vehicle_id(3);
  c.apply_at(-1.0);
  c.kind(mu.Bool() ? fleet::TASK_ROAD : fleet::TASK_INSPECT);
  c.point_x(110);
  c.point_y(72);
  c.point_z(10);
  c.radius(0.5);
  for (const auto& [x, y] : {std::pair{88.0, 68.0}, std::pair{106.0, 77.0}}) {
    fleet::GroundPoint q;
    q.x(x);
    q.y(y);
    c.polyline().push_back(q);
  }
  double gamma = 5.0;
  while (mu.More()) {
    switch (mu.Pick(10)) {
      case 0: c.task_id(mu.Integer(c.task_id())); break;
      case 1: c.apply_at(mu.Number(c.apply_at())); break;
      case 2: fuzz::SetRawEnum(c.kind(), mu.Integer<std::uint32_t>(1)); break;
      case 3: c.point_x(mu.Number(c.point_x())); break;
      case 4: c.point_y(mu.Number(c.point_y())); break;
      case 5: c.point_z(mu.Number(c.point_z())); break;
      case 6: c.radius(mu.Number(c.radius())); break;
      case 7: gamma = mu.Number(gamma); break;
      case 8: {
        const std::size_t n = mu.Bool() ? mu.Pick(6) : mu.Pick(70);
        c.polyline().resize(n);
        break;
      }
      default: {
        if (c.polyline().empty()) break;
        fleet::GroundPoint& q = c.polyline()[mu.Pick(c.polyline().size())];
        if (mu.Bool()) {
          q.x(mu.Number(q.x()));
        } else {
          q.y(mu.Number(q.y()));
        }
        break;
      }
    }
  }
  if (dds_edge::Validate(c)) return 0;
  const vehicle::Task task = dds_edge::ToCore(c);
  vehicle::TaskLegParams params;
  params.footprint_width = 6.0;
  const double gamma_low = gamma + 0.3;
  vehicle::TaskLeg leg;
  try {
    leg = vehicle::PlanTaskLeg(own, gamma_low, gamma, gamma, task, params, others, {}, nullptr, {1, 2});
  } catch (const std::exception& e) {
    fuzz::Fail(kTarget, std::string("PlanTaskLeg threw: ") + e.what());
  }
  if (!leg.trajectory) {
    if (leg.why.empty()) fuzz::Fail(kTarget, "a refused task without a reason");
    return 0;
  }
  const planner::Detour& d = leg.detour;
  if (!d.offset.allFinite() || !std::isfinite(d.start) || !std::isfinite(d.duration)) {
    fuzz::Fail(kTarget, "a leg that is not finite");
  }
  if (std::isfinite(gamma) && d.start < std::max(gamma_low, 0.0) - 1e-9) fuzz::Fail(kTarget, "a leg that starts too early");
  if (d.start + d.duration > own.duration() + 1e-9) fuzz::Fail(kTarget, "a leg past the plan's end");
  if (leg.trajectory->Check(planner::Trajectory::Continuity::kC2)) fuzz::Fail(kTarget, "a leg that fails the check");
  if (leg.speed_bound > params.settings.speed_fraction * params.v_limit ||
      leg.acceleration_bound > params.settings.speed_fraction * params.a_limit) {
    fuzz::Fail(kTarget, "a leg beyond the limits");
  }
  return 0;
}
