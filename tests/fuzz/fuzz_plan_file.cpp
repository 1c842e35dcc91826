// libFuzzer target: the fleet-plan/1 reader, fleet::mission::ParsePlan(text, origin)
// (config/loader/plan_file.hpp).
//
// Any text either reads or is refused with a PlanError; nothing else may escape or crash.
// Oracles on an accepted plan: every vehicle's trajectory passes Trajectory::Check (the reader
// promises it); written back (PlanToJson) and read again it is the same plan, number for number
// (the file's "a read-back is exact"); it can be checked against a mission (CheckPlanAgainstMission,
// as the planner does with `mission.plan`) and against its own limits (CheckReceivedTrajectory, as
// every receiver of a trajectory does) without crashing; and a trajectory that passes those
// evaluates to finite numbers everywhere (what the virtual target relies on).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "planner/trajectory/trajectory.hpp"
#include "planner/trajectory/trajectory_limits.hpp"
#include "config/loader/mission.hpp"
#include "config/loader/plan_file.hpp"

namespace {

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_plan_file: %s\n", what.c_str());
  std::abort();
}

// The vehicles of config/given_plan_three.yaml (the plan seeds fit it).
constexpr const char* kMission = R"(
mission:
  name: fuzz
  separation: {planning: 2.0, required: 1.0}
vehicles:
  - id: 1
    start: {position: [0, 0, 2], speed: 0, course: 0}
    goal:  {position: [30, 22, 6], speed: 2, course: 0}
  - id: 2
    start: {position: [0, 6, 2], speed: 0, course: 0}
    goal:  {position: [30, 28, 6], speed: 2, course: 0}
    route: [[40, 28, 6]]
  - id: 3
    start: {position: [0, 12, 2], speed: 0, course: 0}
    goal:  {position: [30, 34, 6], speed: 2, course: 0}
)";

const fleet::mission::Mission& TheMission() {
  static const fleet::mission::Mission mission = fleet::mission::ParseMission(kMission, "/fuzz/mission.yaml");
  return mission;
}

bool SameNumber(double a, double b) { return a == b && std::signbit(a) == std::signbit(b); }

void ExpectSamePlan(const fleet::mission::FleetPlan& a, const fleet::mission::FleetPlan& b) {
  if (a.status != b.status || a.deconfliction != b.deconfliction || !SameNumber(a.solve_time_s, b.solve_time_s) ||
      !SameNumber(a.min_separation, b.min_separation) || a.vehicles.size() != b.vehicles.size()) {
    Fail("the plan read back differs in its header or vehicle count");
  }
  for (std::size_t i = 0; i < a.vehicles.size(); ++i) {
    const auto& u = a.vehicles[i];
    const auto& v = b.vehicles[i];
    bool same = u.id == v.id && SameNumber(u.limits.v_d_max, v.limits.v_d_max) &&
                SameNumber(u.limits.a_d_max, v.limits.a_d_max) && u.segments.size() == v.segments.size() &&
                u.detours.size() == v.detours.size();
    for (std::size_t s = 0; same && s < u.segments.size(); ++s) {
      same = SameNumber(u.segments[s].duration, v.segments[s].duration);
      for (std::size_t k = 0; k < 6; ++k) {
        for (int c = 0; c < 3; ++c) same = same && SameNumber(u.segments[s].spatial[k][c], v.segments[s].spatial[k][c]);
      }
      for (std::size_t k = 0; k < 3; ++k) same = same && SameNumber(u.segments[s].timing[k], v.segments[s].timing[k]);
    }
    for (std::size_t d = 0; same && d < u.detours.size(); ++d) {
      same = SameNumber(u.detours[d].start, v.detours[d].start) &&
             SameNumber(u.detours[d].duration, v.detours[d].duration) &&
             u.detours[d].offset.cols() == v.detours[d].offset.cols();
      for (Eigen::Index k = 0; same && k < u.detours[d].offset.cols(); ++k) {
        for (int c = 0; c < 3; ++c) same = same && SameNumber(u.detours[d].offset(c, k), v.detours[d].offset(c, k));
      }
    }
    if (!same) Fail("vehicle " + std::to_string(u.id) + "'s plan read back differs");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fleet;
  const std::string text(reinterpret_cast<const char*>(data), size);
  mission::FleetPlan plan;
  try {
    plan = mission::ParsePlan(text, "/fuzz/plan.json");
  } catch (const mission::PlanError&) {
    return 0;
  }
  for (const mission::VehiclePlan& v : plan.vehicles) {
    if (auto why = v.trajectory().Check()) Fail("an accepted plan fails Trajectory::Check: " + *why);
  }
  std::string written;
  try {
    written = mission::PlanToJson(plan);
  } catch (const mission::PlanError& e) {
    Fail(std::string("an accepted plan cannot be written: ") + e.what());
  }
  try {
    ExpectSamePlan(plan, mission::ParsePlan(written, "/fuzz/written.json"));
  } catch (const mission::PlanError& e) {
    Fail(std::string("a written plan cannot be read back: ") + e.what());
  }
  (void)mission::CheckPlanAgainstMission(plan, TheMission());
  for (const mission::VehiclePlan& v : plan.vehicles) {
    const planner::Trajectory trajectory = v.trajectory();
    if (planner::CheckReceivedTrajectory(trajectory, v.limits.v_d_max, v.limits.a_d_max)) continue;
    // Accepted by a receiver: the virtual target evaluates it, anywhere in [0, T] and beyond.
    const double T = trajectory.duration();
    for (const double t : {-1.0, 0.0, 0.25 * T, 0.5 * T, 0.999 * T, T, T + 1.0}) {
      const planner::TrajectoryPoint p = trajectory.Evaluate(t);
      if (!p.p_W.allFinite() || !p.v_W.allFinite() || !p.a_W.allFinite()) {
        Fail("vehicle " + std::to_string(v.id) + ": an accepted trajectory is not finite at t = " + std::to_string(t));
      }
    }
  }
  return 0;
}
