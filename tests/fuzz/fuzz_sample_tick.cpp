// libFuzzer target: a simulator tick (fleet::SimTick) as vehicle 1 receives it — the sample
// validator (dds_edge::Validate), the TickGuard against the mission and the newest tick acted on,
// then what the tick carries: the obstacle tracks (TickGuard::CheckTrack, the tracker) and the
// world radio's coordination states (CoordinationGuard, the shared pace).
//
// Input: structured bytes that change a valid tick (fuzz_support.hpp). Oracle: whatever passes
// the checks drives the guidance core (the control law) to a finite command, the shared pace to
// a gamma_dot_d within the fleet's limits, and the tracker to a finite prediction.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "idl/transport/conversions.hpp"
#include "idl/transport/validate.hpp"
#include "vehicle/core/onboard_stack.hpp"
#include "vehicle/core/input_guard.hpp"
#include "vehicle/core/obstacle_tracker.hpp"
#include "vehicle/core/shared_pace.hpp"
#include "config/loader/vehicle_params.hpp"

namespace {

using namespace fleet;
constexpr const char* kTarget = "fuzz_sample_tick";
constexpr std::uint16_t kOwn = 1;

fleet::SimTick Baseline(std::uint64_t k, bool lockstep) {
  const mission::Mission& m = fuzz::TheMission();
  const double dt = m.simulation.dt_ctrl;
  fleet::SimTick tick;
  tick.tick(k);
  tick.t(static_cast<double>(k) * dt);
  tick.mission_start(m.simulation.start_time);
  tick.lockstep(lockstep);
  tick.sent_ns(1000);
  for (const mission::VehicleSpec& v : m.vehicles) {
    tick.live().push_back(v.id);
    fleet::MeasuredState s;
    s.vehicle_id(v.id);
    const planner::TrajectoryPoint p =
        planner::Trajectory({fuzz::PlanSegment(v.id)}).Evaluate(std::max(0.0, tick.t() - m.simulation.start_time));
    s.p_W(dds_edge::ToIdl(p.p_W));
    s.v_W(dds_edge::ToIdl(p.v_W));
    s.q_WB(dds_edge::ToIdl(Eigen::Quaterniond::Identity()));
    s.w_B(dds_edge::ToIdl(Eigen::Vector3d(0.01, -0.02, 0.0)));
    s.t_measured(tick.t() - dt);
    fleet::RadioState radio;
    radio.valid(k > 0);
    radio.tick(k > 0 ? k - 1 : 0);
    radio.gamma(std::max(0.0, tick.t() - dt - m.simulation.start_time));
    radio.gamma_dot(1.0);
    if (v.id == 2) {  // vehicle 2 holds a speed adjustment, relayed by everybody
      radio.pace().origin(2);
      radio.pace().epoch(1);
      radio.pace().t0(tick.t() - 0.5);
      radio.pace().accel(0.1);
      radio.pace().ramp(1.0);
      radio.pace().hold(2.0);
    }
    s.radio(radio);
    if (v.id == kOwn) {
      fleet::ObstacleTrack o;
      o.obstacle_id(4);
      o.t(tick.t());
      o.p_W(dds_edge::ToIdl(Eigen::Vector3d(15, 10, 4)));
      o.v_W(dds_edge::ToIdl(Eigen::Vector3d(0, -1, 0)));
      o.radius(0.5);
      o.present(true);
      s.obstacles().push_back(o);
    }
    tick.states().push_back(s);
  }
  return tick;
}

void Mutate(fuzz::Mutator& mu, fleet::SimTick& tick) {
  while (mu.More()) {
    auto& states = tick.states();
    fleet::MeasuredState* s = states.empty() ? nullptr : &states[mu.Pick(states.size())];
    switch (mu.Pick(22)) {
      case 0: tick.tick(mu.Integer(tick.tick())); break;
      case 1: tick.t(mu.Number(tick.t())); break;
      case 2: tick.mission_start(mu.Number(tick.mission_start())); break;
      case 3: tick.final_tick(mu.Bool()); break;
      case 4: tick.lockstep(mu.Bool()); break;
      case 5:
        if (!tick.live().empty()) {
          std::uint16_t& id = tick.live()[mu.Pick(tick.live().size())];
          id = mu.Integer(id);
        }
        break;
      case 6:
        if (!tick.live().empty()) tick.live().erase(tick.live().begin() + static_cast<long>(mu.Pick(tick.live().size())));
        break;
      case 7:
        if (tick.live().size() < 8) tick.live().push_back(mu.Integer<std::uint16_t>(3));
        break;
      case 8:
        if (!states.empty()) states.erase(states.begin() + static_cast<long>(mu.Pick(states.size())));
        break;
      case 9:
        if (s != nullptr && states.size() < 8) states.push_back(*s);
        break;
      case 10:
        if (s) s->vehicle_id(mu.Integer(s->vehicle_id()));
        break;
      case 11:
        if (s) {
          fleet::Vector3& v = mu.Bool() ? s->p_W() : s->v_W();
          switch (mu.Pick(3)) {
            case 0: v.x(mu.Number(v.x())); break;
            case 1: v.y(mu.Number(v.y())); break;
            default: v.z(mu.Number(v.z())); break;
          }
        }
        break;
      case 12:
        if (s) {
          fleet::Quaternion& q = s->q_WB();
          switch (mu.Pick(4)) {
            case 0: q.w(mu.Number(q.w())); break;
            case 1: q.x(mu.Number(q.x())); break;
            case 2: q.y(mu.Number(q.y())); break;
            default: q.z(mu.Number(q.z())); break;
          }
        }
        break;
      case 13:
        if (s) s->w_B().x(mu.Number(s->w_B().x()));
        break;
      case 14:
        if (s) s->t_measured(mu.Number(s->t_measured()));
        break;
      case 15:
        if (s) {
          fleet::RadioState& r = s->radio();
          switch (mu.Pick(4)) {
            case 0: r.valid(mu.Bool()); break;
            case 1: r.tick(mu.Integer(r.tick())); break;
            case 2: r.gamma(mu.Number(r.gamma())); break;
            default: r.gamma_dot(mu.Number(r.gamma_dot())); break;
          }
        }
        break;
      case 16:
        if (s) {
          fleet::PaceShare& p = s->radio().pace();
          switch (mu.Pick(6)) {
            case 0: p.origin(mu.Integer(p.origin())); break;
            case 1: p.epoch(mu.Integer(p.epoch())); break;
            case 2: p.t0(mu.Number(p.t0())); break;
            case 3: p.accel(mu.Number(p.accel())); break;
            case 4: p.ramp(mu.Number(p.ramp())); break;
            default: p.hold(mu.Number(p.hold())); break;
          }
        }
        break;
      case 17:
      case 18:
        if (s && !s->obstacles().empty()) {
          fleet::ObstacleTrack& o = s->obstacles()[mu.Pick(s->obstacles().size())];
          switch (mu.Pick(7)) {
            case 0: o.obstacle_id(mu.Integer(o.obstacle_id())); break;
            case 1: o.t(mu.Number(o.t())); break;
            case 2: o.p_W().x(mu.Number(o.p_W().x())); break;
            case 3: o.v_W().y(mu.Number(o.v_W().y())); break;
            case 4: o.radius(mu.Number(o.radius())); break;
            case 5: o.present(mu.Bool()); break;
            default: o.p_W().z(mu.Number(o.p_W().z())); break;
          }
        }
        break;
      case 19:
        if (s && s->obstacles().size() < 16 && !s->obstacles().empty()) s->obstacles().push_back(s->obstacles()[0]);
        break;
      case 20:
        tick.sent_ns(mu.Integer(tick.sent_ns()));
        break;
      default:
        if (s) s->w_B().z(mu.Number(s->w_B().z()));
        break;
    }
  }
}

void CheckFinite(bool ok, const std::string& what) {
  if (!ok) fuzz::Fail(kTarget, "an accepted tick " + what);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const mission::Mission& m = fuzz::TheMission();
  fuzz::Mutator mu(data, size);
  const bool lockstep = mu.Bool();
  const std::uint64_t previous = mu.provider().ConsumeIntegralInRange<std::uint64_t>(0, 20000);
  fleet::SimTick tick = Baseline(previous + 1, lockstep);
  Mutate(mu, tick);

  // The vehicle's chain: the reader's validator, then the tick checks.
  if (dds_edge::Validate(tick)) return 0;
  const vehicle::InputGuardParams params = vehicle::InputGuardParamsFor(m, kOwn);
  vehicle::TickGuard guard(params);
  const vehicle::TickHeader before{previous, static_cast<double>(previous) * m.simulation.dt_ctrl,
                                   m.simulation.start_time, lockstep, false};
  guard.Accept(before, 0.0);
  std::vector<std::uint16_t> state_ids;
  for (const fleet::MeasuredState& s : tick.states()) state_ids.push_back(s.vehicle_id());
  const vehicle::TickHeader header{tick.tick(), tick.t(), tick.mission_start(), tick.lockstep(), tick.final_tick()};
  vehicle::TickKind kind = vehicle::TickKind::kNew;
  if (guard.Check(header, tick.live(), state_ids, 0.001, kind) || kind != vehicle::TickKind::kNew) return 0;

  // Accepted: the pace, the tracks and the control law behind it.
  const double t = tick.t();
  vehicle::SharedPace pace;
  const vehicle::CoordinationGuard messages(params);
  std::vector<double> gammas;
  std::vector<vehicle::PaceRequest> offers;
  for (const fleet::MeasuredState& s : tick.states()) {
    const fleet::RadioState& r = s.radio();
    if (s.vehicle_id() == kOwn || !r.valid() || r.tick() >= tick.tick()) continue;  // as the world radio
    const fleet::PaceShare& p = r.pace();
    const vehicle::RadioMessage message{
        s.vehicle_id(), r.tick(), r.gamma(), r.gamma_dot(),
        vehicle::PaceRequest{p.origin(), p.epoch(), vehicle::PaceProfile{p.t0(), p.accel(), p.ramp(), p.hold()}}};
    if (messages.Check(message, tick.tick())) continue;
    if (message.pace.valid()) {
      pace.Offer(message.pace, t);
      offers.push_back(message.pace);
    }
    gammas.push_back(message.gamma);
  }
  const vehicle::VirtualTimeLimits& fleet = params.fleet_limits;
  for (const double when : {t, t + 0.5, t + 5.0, t + 100.0}) {
    const double gamma_dot_d = pace.GammaDotD(when);
    CheckFinite(std::isfinite(gamma_dot_d) && std::isfinite(pace.GammaDDotD(when)) &&
                    std::isfinite(pace.GammaD(when, m.simulation.start_time)),
                "makes the shared pace not finite");
    CheckFinite(gamma_dot_d >= fleet.gamma_dot_min - 1e-6 && gamma_dot_d <= fleet.gamma_dot_max * (1.0 + 1e-6) + 1e-6,
                "sets gamma_dot_d = " + std::to_string(gamma_dot_d) + " outside the fleet's limits");
  }

  const auto own = std::find_if(tick.states().begin(), tick.states().end(),
                                [](const fleet::MeasuredState& s) { return s.vehicle_id() == kOwn; });
  if (own == tick.states().end()) return 0;  // not live: the vehicle stops
  vehicle::ObstacleTracker tracker;
  for (const fleet::ObstacleTrack& o : own->obstacles()) {
    if (!o.present() || vehicle::TickGuard::CheckTrack(o.t(), t)) continue;
    tracker.Update(vehicle::ObstacleTrack{o.obstacle_id(), o.t(), dds_edge::ToEigen(o.p_W()), dds_edge::ToEigen(o.v_W()),
                                          o.radius()});
    if (const auto prediction = tracker.Predict(o.obstacle_id(), t, 10.0)) {
      CheckFinite(prediction->curve.allFinite() && std::isfinite(prediction->radius),
                  "gives a non-finite prediction of obstacle " + std::to_string(o.obstacle_id()) + " tracked at (" +
                      std::to_string(o.p_W().x()) + ", " + std::to_string(o.p_W().y()) + ", " +
                      std::to_string(o.p_W().z()) + ") m moving (" + std::to_string(o.v_W().x()) + ", " +
                      std::to_string(o.v_W().y()) + ", " + std::to_string(o.v_W().z()) + ") m/s, radius " +
                      std::to_string(o.radius()) + " m");
    }
  }

  // The onboard stack fleet_vehicle runs, on this tick: the pace offers the link would file, the
  // tracks sensed (avoidance on, whatever the mission says), the neighbours' γ_j.
  struct NullSink final : vehicle::OnboardSink {
    void Event(double, const std::string&, const std::string&) override {}
    void Log(vehicle::LogLevel, const std::string&) override {}
    void TrackRejected(const std::string&) override {}
    void Replanned(std::uint64_t, const planner::Trajectory&) override {}
  } sink;
  vehicle::OnboardParams onboard = vehicle::OnboardParamsFor(m, kOwn);
  onboard.avoid_obstacles = true;
  vehicle::OnboardStack stack(onboard, std::make_unique<vehicle::InlineDetourExecutor>(), sink);
  stack.ReceivePlan(planner::Trajectory({fuzz::PlanSegment(kOwn)}), 1);
  if (!stack.PrepareBeforeStart()) fuzz::Fail(kTarget, "the stack refused the fuzz plan");
  vehicle::VehicleState state;
  state.p_W = dds_edge::ToEigen(own->p_W());
  state.v_W = dds_edge::ToEigen(own->v_W());
  state.q_WB = dds_edge::ToEigen(own->q_WB());
  state.w_B = dds_edge::ToEigen(own->w_B());
  std::vector<vehicle::ObstacleTrack> tracks;
  for (const fleet::ObstacleTrack& o : own->obstacles()) {
    if (!o.present()) continue;
    tracks.push_back(vehicle::ObstacleTrack{o.obstacle_id(), o.t(), dds_edge::ToEigen(o.p_W()),
                                            dds_edge::ToEigen(o.v_W()), o.radius()});
  }
  vehicle::OnboardInput input;
  input.tick = tick.tick();
  input.t = t;
  input.mission_start = tick.mission_start();
  input.lockstep = true;
  input.state = &state;
  input.state_age = std::max(0.0, t - own->t_measured());
  input.tracks = &tracks;
  input.neighbours = vehicle::GammaSpan(gammas.data(), gammas.size());
  for (int step = 0; step < 3; ++step) {  // a few ticks on the same input: the integrators too
    stack.BeginTick(input.t, input.mission_start);
    if (step == 0) {
      for (const vehicle::PaceRequest& request : offers) stack.pace().Offer(request, t);
    }
    const vehicle::GuidanceOutput out = stack.Step(input);
    CheckFinite(std::isfinite(out.command.thrust) && out.command.w_B.allFinite(),
                "makes the control law command thrust " + std::to_string(out.command.thrust));
    CheckFinite(std::isfinite(out.time.gamma) && std::isfinite(out.time.gamma_dot), "makes gamma not finite");
    ++input.tick;
    input.t += m.simulation.dt_ctrl;
  }
  return 0;
}
