// libFuzzer target: what the simulator receives from a vehicle — its command
// (fleet::VehicleCommand) and its readiness (fleet::VehicleStatus) — through the sample validator
// (dds_edge::Validate) and, for a command, CheckCommand against the clock and the airframe.
//
// Input: the first byte picks the sample; the rest are structured bytes that change a valid one
// (fuzz_support.hpp). Oracle: an accepted command, held for a quarter of a second of simulated
// flight, leaves the rigid body's state finite (the autopilot, the mixer and RK4 behind it).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fleet/lockstep.h"
#include "fleet/status.h"
#include "fuzz_support.hpp"
#include "idl/transport/conversions.hpp"
#include "idl/transport/validate.hpp"
#include "simulator/core/command_check.hpp"
#include "simulator/core/quadrotor.hpp"

namespace {

using namespace fleet;
constexpr const char* kTarget = "fuzz_sample_command";

void MutateGuidance(fuzz::Mutator& mu, fleet::GuidanceRecord& g) {
  switch (mu.Pick(12)) {
    case 0: g.tick(mu.Integer(g.tick())); break;
    case 1: g.t(mu.Number(g.t())); break;
    case 2: fuzz::SetRawEnum(g.mode(), mu.Integer<std::uint32_t>(1)); break;
    case 3: g.gamma(mu.Number(g.gamma())); break;
    case 4: g.gamma_dot(mu.Number(g.gamma_dot())); break;
    case 5: g.gamma_dot_d(mu.Number(g.gamma_dot_d())); break;
    case 6: g.gamma_ddot(mu.Number(g.gamma_ddot())); break;
    case 7: g.p_c().x(mu.Number(g.p_c().x())); break;
    case 8: g.v_c().z(mu.Number(g.v_c().z())); break;
    case 9: g.path_error(mu.Number(g.path_error())); break;
    case 10:
      g.neighbours_used().resize(mu.Bool() ? mu.Pick(4) : mu.Pick(300));
      break;
    default: g.gamma_d(mu.Number(g.gamma_d())); break;
  }
}

fleet::GuidanceRecord Guidance(std::uint64_t k, double t) {
  fleet::GuidanceRecord g;
  g.tick(k);
  g.t(t);
  g.mode(fleet::MODE_FOLLOWING);
  g.plan_id(1);
  g.gamma(t - 1.0);
  g.gamma_dot(1.0);
  g.gamma_dot_d(1.0);
  g.gamma_d(t - 1.0);
  g.neighbours_used({2, 3});
  return g;
}

void FuzzCommand(fuzz::Mutator& mu) {
  const mission::Mission& m = fuzz::TheMission();
  const mission::VehicleSpec& spec = m.vehicles[0];
  const std::uint64_t clock = mu.provider().ConsumeIntegralInRange<std::uint64_t>(0, 100000);
  const double t = static_cast<double>(clock) * m.simulation.dt_ctrl;
  sim::Quadrotor body(spec.airframe, m.autopilot, spec.initial_position);
  fleet::VehicleCommand c;
  c.vehicle_id(spec.id);
  c.tick(clock);
  c.thrust(body.HoverThrust());
  c.w_B(dds_edge::ToIdl(Eigen::Vector3d(0.2, -0.1, 0.05)));
  c.radio().valid(true);
  c.radio().tick(clock);
  c.radio().gamma(std::max(0.0, t - 1.0));
  c.radio().gamma_dot(1.0);
  c.guidance(Guidance(clock, t));
  while (mu.More()) {
    switch (mu.Pick(12)) {
      case 0: c.vehicle_id(mu.Integer(c.vehicle_id())); break;
      case 1: c.tick(mu.Integer(c.tick())); break;
      case 2:
      case 3: c.thrust(mu.Number(c.thrust())); break;
      case 4: c.w_B().x(mu.Number(c.w_B().x())); break;
      case 5: c.w_B().y(mu.Number(c.w_B().y())); break;
      case 6: c.w_B().z(mu.Number(c.w_B().z())); break;
      case 7: c.radio().valid(mu.Bool()); break;
      case 8: c.radio().tick(mu.Integer(c.radio().tick())); break;
      case 9: c.radio().pace().ramp(mu.Number(c.radio().pace().ramp())); break;
      case 10: c.radio().pace().origin(mu.Integer(c.radio().pace().origin())); break;
      default: MutateGuidance(mu, c.guidance()); break;
    }
  }
  if (dds_edge::Validate(c)) return;
  const sim::ThrustRateCommand command{c.thrust(), dds_edge::ToEigen(c.w_B())};
  const double believed = m.vehicle_model.MaxThrust();
  const sim::CommandBounds bounds = sim::CommandBoundsFor(spec.airframe, believed, m.path_following.max_rate);
  if (sim::CheckCommand(c.tick(), clock, command, bounds)) return;
  // Accepted: flown for 0.25 s (each period is dt_ctrl / dt_phys RK4 steps).
  for (int period = 0; period < 25; ++period) {
    body.Advance(command, m.simulation.dt_ctrl, m.simulation.dt_phys);
    const sim::RigidBodyState& x = body.state();
    if (!x.p_W.allFinite() || !x.v_W.allFinite() || !x.q_WB.coeffs().allFinite() || !x.w_B.allFinite() ||
        !x.rotor_speeds.allFinite()) {
      fuzz::Fail(kTarget, "an accepted command (thrust " + std::to_string(command.thrust) + " N, |w_B| " +
                              std::to_string(command.w_B.norm()) + " rad/s) makes the rigid body not finite");
    }
  }
}

void FuzzStatus(fuzz::Mutator& mu) {
  fleet::VehicleStatus s;
  s.vehicle_id(2);
  s.ready(true);
  s.guidance(Guidance(0, -1.0));
  while (mu.More()) {
    switch (mu.Pick(3)) {
      case 0: s.vehicle_id(mu.Integer(s.vehicle_id())); break;
      case 1: s.ready(mu.Bool()); break;
      default: MutateGuidance(mu, s.guidance()); break;
    }
  }
  if (dds_edge::Validate(s)) return;
  // Accepted: what the recorder and the simulator read of it.
  const std::int64_t mode = static_cast<std::int64_t>(s.guidance().mode());
  if (mode < fleet::MODE_WAITING || mode > fleet::MODE_FAILSAFE) fuzz::Fail(kTarget, "an accepted status has no mode");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Mutator mu(data, size);
  if (mu.Bool()) {
    FuzzCommand(mu);
  } else {
    FuzzStatus(mu);
  }
  return 0;
}
