// libFuzzer target: a trajectory sample (fleet::Trajectory, fleet/trajectory and fleet/replan) as
// every receiver checks it — the sample validator (dds_edge::Validate: its form, size and stated
// limits, planner::CheckReceivedTrajectory) and mission::CheckReceivedPlan against the mission.
//
// Input: structured bytes that change a valid trajectory (fuzz_support.hpp): segment control
// points, durations and timing laws, detours, limits, ids, and the sequences' lengths. Oracle: an
// accepted trajectory is taken by the virtual target (VirtualTarget::SetTrajectory) and its
// command, anywhere along it and after its end, is finite; its duration is what the simulator
// may run.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fleet/trajectory.h"
#include "fuzz_support.hpp"
#include "idl/transport/conversions.hpp"
#include "idl/transport/validate.hpp"
#include "planner/trajectory/trajectory_limits.hpp"
#include "config/loader/plan_file.hpp"
#include "vehicle/core/virtual_target.hpp"
#include "config/loader/vehicle_params.hpp"

namespace {

using namespace fleet;
constexpr const char* kTarget = "fuzz_sample_trajectory";

void MutateVector(fuzz::Mutator& mu, fleet::Vector3& v) {
  switch (mu.Pick(3)) {
    case 0: v.x(mu.Number(v.x())); break;
    case 1: v.y(mu.Number(v.y())); break;
    default: v.z(mu.Number(v.z())); break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const mission::Mission& m = fuzz::TheMission();
  fuzz::Mutator mu(data, size);
  const std::uint16_t id = static_cast<std::uint16_t>(1 + mu.Pick(3));
  mission::VehiclePlan plan;
  plan.id = id;
  plan.limits = m.vehicles[id - 1u].limits;
  plan.segments = {fuzz::PlanSegment(id)};
  if (mu.Bool()) {  // an inspection detour, as the planner adds one
    planner::Detour d;
    d.start = 4.0;
    d.duration = 6.0;
    d.offset = Eigen::Matrix3Xd::Zero(3, 8);
    d.offset.col(3) = d.offset.col(4) = Eigen::Vector3d(0.5, -0.5, 0.2);
    plan.detours.push_back(d);
  }
  fleet::Trajectory t = dds_edge::ToIdl(plan, 1);
  while (mu.More()) {
    auto& segments = t.segments();
    auto& detours = t.detours();
    switch (mu.Pick(14)) {
      case 0: t.vehicle_id(mu.Integer(t.vehicle_id())); break;
      case 1: t.plan_id(mu.Integer(t.plan_id())); break;
      case 2: t.v_d_max(mu.Number(t.v_d_max())); break;
      case 3: t.a_d_max(mu.Number(t.a_d_max())); break;
      case 4:
        if (!segments.empty()) {
          fleet::TrajectorySegment& s = segments[mu.Pick(segments.size())];
          s.duration(mu.Number(s.duration()));
        }
        break;
      case 5:
      case 6:
        if (!segments.empty()) MutateVector(mu, segments[mu.Pick(segments.size())].spatial()[mu.Pick(6)]);
        break;
      case 7:
        if (!segments.empty()) {
          double& theta = segments[mu.Pick(segments.size())].timing()[mu.Pick(3)];
          theta = mu.Number(theta);
        }
        break;
      case 8:  // another segment, joined on (or not) to the last
        if (!segments.empty() && segments.size() < 64) {
          fleet::TrajectorySegment next = segments.back();
          const fleet::Vector3 end = next.spatial()[5];
          for (fleet::Vector3& p : next.spatial()) {
            p.x(p.x() - next.spatial()[0].x() + end.x());
          }
          segments.push_back(next);
        }
        break;
      case 9:
        if (!segments.empty()) segments.pop_back();
        break;
      case 10:
        if (!detours.empty()) {
          fleet::TrajectoryDetour& d = detours[mu.Pick(detours.size())];
          if (mu.Bool()) d.start(mu.Number(d.start())); else d.duration(mu.Number(d.duration()));
        }
        break;
      case 11:
        if (!detours.empty() && !detours[0].offset().empty()) {
          auto& offset = detours[mu.Pick(detours.size())].offset();
          if (!offset.empty()) MutateVector(mu, offset[mu.Pick(offset.size())]);
        }
        break;
      case 12:
        if (!detours.empty()) {
          auto& offset = detours[mu.Pick(detours.size())].offset();
          if (mu.Bool() && offset.size() < 32) offset.push_back(offset.empty() ? fleet::Vector3{} : offset.back());
          else if (!offset.empty()) offset.pop_back();
        }
        break;
      default:
        if (!detours.empty() && detours.size() < 8 && mu.Bool()) detours.push_back(detours.back());
        else if (!detours.empty()) detours.pop_back();
        break;
    }
  }

  if (dds_edge::Validate(t)) return 0;
  const mission::VehiclePlan received = dds_edge::ToVehiclePlan(t);
  if (mission::CheckReceivedPlan(received, m)) return 0;

  // Accepted by every receiver: the simulator's run length and the vehicle's virtual target.
  const double duration = dds_edge::TrajectoryDuration(t);
  if (!(duration > 0.0 && duration <= planner::kMaxTrajectoryDuration)) {
    fuzz::Fail(kTarget, "an accepted trajectory lasts " + std::to_string(duration) + " s");
  }
  vehicle::VirtualTarget target(vehicle::GuidanceParamsFor(m, received.id).target);
  if (auto why = target.SetTrajectory(dds_edge::ToCore(t))) {
    fuzz::Fail(kTarget, "the virtual target refuses an accepted trajectory: " + *why);
  }
  for (const double gamma : {0.0, 0.3 * duration, 0.5 * duration, duration, duration + 2.0, duration + 1e3}) {
    for (const double gamma_dot : {0.0, 1.0, 1.4}) {
      const vehicle::TargetCommand c = target.Evaluate(vehicle::VirtualTime{gamma, gamma_dot, 0.1}, true);
      if (!c.p_W.allFinite() || !c.v_W.allFinite() || !c.a_W.allFinite()) {
        fuzz::Fail(kTarget, "an accepted trajectory gives a non-finite target at gamma = " + std::to_string(gamma));
      }
    }
  }
  return 0;
}
