// libFuzzer target: what a vehicle's radio receives — a neighbour's
// coordination state (fleet::CoordinationState, the DDS radio) and a fault command
// (fleet::FaultCommand, fleet_fault) — through the sample validator (dds_edge::Validate), the
// radio's arrival window (CheckArrivalTick) and the CoordinationGuard, or ApplyFaultChange.
//
// Input: the first byte picks the sample; the rest are structured bytes that change a valid one
// (fuzz_support.hpp). Oracle: an accepted state keeps the shared pace's gamma_dot_d within the
// fleet's limits and the coordination law finite; an accepted fault command is applied without
// crashing, and the fault model still answers.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fleet/coordination.h"
#include "fuzz_support.hpp"
#include "idl/transport/validate.hpp"
#include "vehicle/core/coordination_law.hpp"
#include "vehicle/core/fault_change.hpp"
#include "vehicle/core/input_guard.hpp"
#include "vehicle/core/network_fault_model.hpp"
#include "vehicle/core/shared_pace.hpp"
#include "config/loader/vehicle_params.hpp"

namespace {

using namespace fleet;
constexpr const char* kTarget = "fuzz_sample_coordination";
constexpr std::uint16_t kOwn = 1;

void FuzzCoordination(fuzz::Mutator& mu) {
  const mission::Mission& m = fuzz::TheMission();
  const std::uint64_t k = mu.provider().ConsumeIntegralInRange<std::uint64_t>(1, 100000);
  const bool lockstep = mu.Bool();
  const double t = static_cast<double>(k) * m.simulation.dt_ctrl;
  fleet::CoordinationState s;  // vehicle 2's state of the previous tick, relaying its request
  s.sender(2);
  s.tick(k - 1);
  s.gamma(std::max(0.0, t - m.simulation.dt_ctrl - m.simulation.start_time));
  s.gamma_dot(1.0);
  s.gamma_d(s.gamma());
  s.gamma_dot_d(1.0);
  s.pace_origin(3);
  s.pace_epoch(2);
  s.pace_t0(std::max(m.simulation.start_time, t - 1.0));
  s.pace_accel(-0.2);
  s.pace_ramp(2.0);
  s.pace_hold(1.0);
  s.sent_ns(12345);
  while (mu.More()) {
    switch (mu.Pick(13)) {
      case 0: s.sender(mu.Integer(s.sender())); break;
      case 1: s.tick(mu.Integer(s.tick())); break;
      case 2: s.gamma(mu.Number(s.gamma())); break;
      case 3: s.gamma_dot(mu.Number(s.gamma_dot())); break;
      case 4: s.gamma_d(mu.Number(s.gamma_d())); break;
      case 5: s.gamma_dot_d(mu.Number(s.gamma_dot_d())); break;
      case 6: s.pace_origin(mu.Integer(s.pace_origin())); break;
      case 7: s.pace_epoch(mu.Integer(s.pace_epoch())); break;
      case 8: s.pace_t0(mu.Number(s.pace_t0())); break;
      case 9: s.pace_accel(mu.Number(s.pace_accel())); break;
      case 10: s.pace_ramp(mu.Number(s.pace_ramp())); break;
      case 11: s.pace_hold(mu.Number(s.pace_hold())); break;
      default: s.sent_ns(mu.Integer(s.sent_ns())); break;
    }
  }
  if (dds_edge::Validate(s)) return;
  if (vehicle::CheckArrivalTick(s.tick(), k, lockstep)) return;  // not even filed
  const vehicle::InputGuardParams params = vehicle::InputGuardParamsFor(m, kOwn);
  const vehicle::CoordinationGuard guard(params);
  const vehicle::RadioMessage message{
      s.sender(), s.tick(), s.gamma(), s.gamma_dot(),
      vehicle::PaceRequest{s.pace_origin(), s.pace_epoch(),
                           vehicle::PaceProfile{s.pace_t0(), s.pace_accel(), s.pace_ramp(), s.pace_hold()}}};
  if (guard.Check(message, k)) return;

  // Accepted: the pace it relays and the law it enters.
  vehicle::SharedPace pace;
  if (message.pace.valid()) pace.Offer(message.pace, t);
  const vehicle::VirtualTimeLimits& fleet = params.fleet_limits;
  for (const double when : {t, t + 0.5, t + 3.0, t + 1e4}) {
    const double gamma_dot_d = pace.GammaDotD(when);
    if (!(gamma_dot_d >= fleet.gamma_dot_min - 1e-6 && gamma_dot_d <= fleet.gamma_dot_max * (1.0 + 1e-6) + 1e-6) ||
        !std::isfinite(pace.GammaD(when, m.simulation.start_time))) {
      fuzz::Fail(kTarget, "an accepted message sets gamma_dot_d = " + std::to_string(gamma_dot_d) + " at t = " +
                              std::to_string(when) + ", outside the fleet's limits");
    }
  }
  const vehicle::CoordinationLaw law(vehicle::GuidanceParamsFor(m, kOwn).coordination);
  vehicle::CoordinationInput input;
  input.gamma_dot_d = pace.GammaDotD(t);
  input.gamma_ddot_d = pace.GammaDDotD(t);
  const double gamma_j = message.gamma;
  input.gamma_neighbours = vehicle::GammaSpan(&gamma_j, 1);
  const vehicle::CoordinationOutput out =
      law.Step(vehicle::VirtualTime{std::max(0.0, t - m.simulation.start_time), 1.0, 0.0}, input, m.simulation.dt_ctrl);
  if (!std::isfinite(out.time.gamma) || !std::isfinite(out.time.gamma_dot) || !std::isfinite(out.gamma_ddot)) {
    fuzz::Fail(kTarget, "an accepted message makes the coordination law not finite");
  }
}

void FuzzFault(fuzz::Mutator& mu) {
  static const char* const kTopologies[] = {"all_to_all", "ring", "line", "edges"};
  fleet::FaultCommand c;
  c.command_id(1);
  c.apply_at(-1.0);
  c.kind(fleet::FAULT_LOSS);
  c.loss(0.3);
  c.delay_ticks(2);
  c.topology("ring");
  fleet::Link link;
  link.from(1);
  link.to(2);
  c.links().push_back(link);
  while (mu.More()) {
    switch (mu.Pick(9)) {
      case 0: fuzz::SetRawEnum(c.kind(), mu.Integer<std::uint32_t>(static_cast<std::uint32_t>(fleet::FAULT_TOPOLOGY))); break;
      case 1: c.apply_at(mu.Number(c.apply_at())); break;
      case 2: c.loss(mu.Number(c.loss())); break;
      case 3: c.delay_ticks(mu.Integer(c.delay_ticks())); break;
      case 4: c.topology(mu.Text(kTopologies, 32)); break;
      case 5:
        if (c.links().size() < 64) c.links().push_back(link);
        break;
      case 6:
        if (!c.links().empty()) c.links().pop_back();
        break;
      case 7:
        if (!c.links().empty()) {
          fleet::Link& l = c.links()[mu.Pick(c.links().size())];
          l.from(mu.Integer(l.from()));
        }
        break;
      default:
        if (!c.links().empty()) {
          fleet::Link& l = c.links()[mu.Pick(c.links().size())];
          l.to(mu.Integer(l.to()));
        }
        break;
    }
  }
  if (dds_edge::Validate(c)) return;
  // Accepted: converted and applied as the coordination link does.
  vehicle::FaultChange change;
  switch (c.kind()) {
    case fleet::FAULT_LOSS: change.kind = vehicle::FaultChange::Kind::kLoss; break;
    case fleet::FAULT_CUT: change.kind = vehicle::FaultChange::Kind::kCut; break;
    case fleet::FAULT_RESTORE: change.kind = vehicle::FaultChange::Kind::kRestore; break;
    case fleet::FAULT_TOPOLOGY: change.kind = vehicle::FaultChange::Kind::kTopology; break;
    case fleet::FAULT_DELAY: change.kind = vehicle::FaultChange::Kind::kDelay; break;
  }
  change.loss = c.loss();
  change.delay_ticks = c.delay_ticks();
  change.topology = c.topology().to_string();
  for (const fleet::Link& l : c.links()) change.links.emplace_back(l.from(), l.to());
  const mission::Mission& m = fuzz::TheMission();
  std::vector<std::uint16_t> ids;
  for (const mission::VehicleSpec& v : m.vehicles) ids.push_back(v.id);
  vehicle::NetworkFaultModel network(m.network, ids, m.simulation.dt_ctrl);
  (void)vehicle::ApplyFaultChange(network, change, 10, 63);
  for (std::uint64_t tick : {9u, 10u, 11u, 500u}) {
    for (const std::uint16_t from : ids) {
      for (const std::uint16_t to : ids) {
        (void)network.Delivered(from, to, tick);
        (void)network.LinkUp(from, to, tick);
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Mutator mu(data, size);
  if (mu.Bool()) {
    FuzzCoordination(mu);
  } else {
    FuzzFault(mu);
  }
  return 0;
}
