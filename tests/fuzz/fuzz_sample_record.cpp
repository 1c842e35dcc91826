// libFuzzer target: what the recorder receives besides trajectories — a batch of true states
// (fleet::SimTruth) and an event (fleet::Event) — through the sample validator
// (dds_edge::Validate) and the RecordFilter against the mission.
//
// Input: the first byte picks the sample; the rest are structured bytes that change a valid one
// (fuzz_support.hpp). Oracle: the rows of an accepted batch enter the run summary, and
// summary.json is computed from them without an exception.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fleet/lockstep.h"
#include "fleet/status.h"
#include "fuzz_support.hpp"
#include "idl/transport/conversions.hpp"
#include "idl/transport/validate.hpp"
#include "simulator/analysis/record_filter.hpp"
#include "simulator/analysis/run_summary.hpp"

namespace {

using namespace fleet;
constexpr const char* kTarget = "fuzz_sample_record";

fleet::SimTruth Baseline() {
  const mission::Mission& m = fuzz::TheMission();
  fleet::SimTruth truth;
  for (std::uint64_t k = 100; k < 103; ++k) {
    const double t = static_cast<double>(k) * m.simulation.dt_ctrl;
    for (const mission::VehicleSpec& v : m.vehicles) {
      fleet::TrueState s;
      s.tick(k);
      s.t(t);
      s.vehicle_id(v.id);
      s.p_W(dds_edge::ToIdl(v.initial_position + Eigen::Vector3d(0.1 * static_cast<double>(k - 100), 0, 0)));
      s.v_W(dds_edge::ToIdl(Eigen::Vector3d(1, 0, 0)));
      s.q_WB(dds_edge::ToIdl(Eigen::Quaterniond::Identity()));
      s.alive(true);
      s.has_guidance(true);
      s.guidance().tick(k);
      s.guidance().t(t);
      s.guidance().mode(fleet::MODE_FOLLOWING);
      s.guidance().gamma(t - m.simulation.start_time);
      s.guidance().gamma_dot(1.0);
      s.guidance().p_c(s.p_W());
      s.guidance().neighbours_used({static_cast<std::uint16_t>(v.id == 1 ? 2 : 1)});
      truth.states().push_back(s);
    }
    fleet::ObstacleTruth o;
    o.tick(k);
    o.t(t);
    o.obstacle_id(4);
    o.p_W(dds_edge::ToIdl(Eigen::Vector3d(15, 10, 4)));
    o.radius(0.5);
    truth.obstacles().push_back(o);
  }
  return truth;
}

void FuzzTruth(fuzz::Mutator& mu) {
  const bool with_plans = mu.Bool();
  fleet::SimTruth truth = Baseline();
  while (mu.More()) {
    auto& states = truth.states();
    fleet::TrueState* s = states.empty() ? nullptr : &states[mu.Pick(states.size())];
    switch (mu.Pick(14)) {
      case 0: if (s) s->vehicle_id(mu.Integer(s->vehicle_id())); break;
      case 1: if (s) s->tick(mu.Integer(s->tick())); break;
      case 2: if (s) s->t(mu.Number(s->t())); break;
      case 3: if (s) s->p_W().x(mu.Number(s->p_W().x())); break;
      case 4: if (s) s->v_W().y(mu.Number(s->v_W().y())); break;
      case 5: if (s) s->a_W().z(mu.Number(s->a_W().z())); break;
      case 6: if (s) s->q_WB().w(mu.Number(s->q_WB().w())); break;
      case 7: if (s) s->alive(mu.Bool()); break;
      case 8: if (s) s->has_guidance(mu.Bool()); break;
      case 9:
        if (s) {
          fleet::GuidanceRecord& g = s->guidance();
          switch (mu.Pick(5)) {
            case 0: g.gamma(mu.Number(g.gamma())); break;
            case 1: g.t(mu.Number(g.t())); break;
            case 2: fuzz::SetRawEnum(g.mode(), mu.Integer<std::uint32_t>(1)); break;
            case 3: g.neighbours_used().push_back(mu.Integer<std::uint16_t>(2)); break;
            default: g.p_c().y(mu.Number(g.p_c().y())); break;
          }
        }
        break;
      case 10:
        if (s && states.size() < 256) states.push_back(*s);
        break;
      case 11:
        if (s) states.erase(states.begin() + static_cast<long>(mu.Pick(states.size())));
        break;
      case 12:
        if (!truth.obstacles().empty()) {
          fleet::ObstacleTruth& o = truth.obstacles()[mu.Pick(truth.obstacles().size())];
          switch (mu.Pick(4)) {
            case 0: o.obstacle_id(mu.Integer(o.obstacle_id())); break;
            case 1: o.radius(mu.Number(o.radius())); break;
            case 2: o.t(mu.Number(o.t())); break;
            default: o.p_W().x(mu.Number(o.p_W().x())); break;
          }
        }
        break;
      default:
        if (!truth.obstacles().empty()) truth.obstacles().pop_back();
        break;
    }
  }
  // The recorder's validator (RecorderNode::CheckTruth).
  if (dds_edge::Validate(truth)) return;
  const mission::Mission& m = fuzz::TheMission();
  const sim::RecordFilter filter(m);
  for (const fleet::TrueState& s : truth.states()) {
    if (filter.CheckVehicle(s.vehicle_id())) return;
  }
  for (const fleet::ObstacleTruth& o : truth.obstacles()) {
    if (filter.CheckObstacle(o.obstacle_id())) return;
  }
  // Accepted: the rows the recorder files (RecorderNode::Drain), then the summary.
  sim::RunSummary summary(m);
  for (const fleet::TrueState& s : truth.states()) {
    summary.AddTruth(sim::TruthRow{s.tick(), s.t(), s.vehicle_id(), dds_edge::ToEigen(s.p_W()), dds_edge::ToEigen(s.v_W()),
                                   dds_edge::ToEigen(s.a_W()), s.alive()});
    if (s.has_guidance()) {
      const fleet::GuidanceRecord& g = s.guidance();
      sim::GuidanceRow row;
      row.tick = g.tick();
      row.t = g.t();
      row.id = s.vehicle_id();
      row.gamma = g.gamma();
      row.gamma_dot = g.gamma_dot();
      row.gamma_ddot = g.gamma_ddot();
      row.p_c_W = dds_edge::ToEigen(g.p_c());
      row.following = g.mode() == fleet::MODE_FOLLOWING || g.mode() == fleet::MODE_BRAKING || g.mode() == fleet::MODE_HOLDING;
      row.neighbours_used.assign(g.neighbours_used().begin(), g.neighbours_used().end());
      summary.AddGuidance(row);
    }
  }
  for (const fleet::ObstacleTruth& o : truth.obstacles()) {
    summary.AddObstacle(sim::ObstacleRow{o.tick(), o.t(), o.obstacle_id(), dds_edge::ToEigen(o.p_W()),
                                         dds_edge::ToEigen(o.v_W()), o.radius()});
  }
  if (with_plans) {  // the figures against the plans (path error, progress) cost the most
    for (const mission::VehicleSpec& v : m.vehicles) {
      summary.SetTrajectory(v.id, planner::Trajectory({fuzz::PlanSegment(v.id)}));
    }
  }
  summary.SetRunEnd(1.03, true);
  try {
    (void)summary.ToJson().dump();
  } catch (const std::exception& e) {
    fuzz::Fail(kTarget, std::string("summary.json of an accepted batch throws: ") + e.what());
  }
}

void FuzzEvent(fuzz::Mutator& mu) {
  static const char* const kNames[] = {"vehicle_lost", "run_start", "run_end", "recorder_ready", "replan"};
  fleet::Event e;
  e.t(1.5);
  e.source("sim");
  e.event("vehicle_lost");
  e.detail("vehicle 2: silent for more than vehicle_timeout");
  while (mu.More()) {
    switch (mu.Pick(4)) {
      case 0: e.t(mu.Number(e.t())); break;
      case 1: e.source(mu.Text(kNames, 64)); break;
      case 2: e.event(mu.Text(kNames, 64)); break;
      default: e.detail(mu.provider().ConsumeRandomLengthString(512)); break;
    }
  }
  (void)dds_edge::Validate(e);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Mutator mu(data, size);
  if (mu.Bool()) {
    FuzzTruth(mu);
  } else {
    FuzzEvent(mu);
  }
  return 0;
}
