#include "vehicle/dds/vehicle_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

#include <spdlog/spdlog.h>

#include "idl/transport/conversions.hpp"
#include "idl/transport/process.hpp"
#include "idl/transport/validate.hpp"
#include "vehicle/dds/dds_radio.hpp"
#include "config/loader/vehicle_params.hpp"

namespace fleet::vehicle {

namespace {

// The participants a vehicle's participants (its own, and a DDS radio's own if it has one) exchange
// samples with: the planner, the simulator, the recorder and, with the DDS radio, the participants
// the other vehicles' radios are on. A hung DDS-Security handshake with any other (another
// vehicle's participant under the world radio) costs nothing, and rejoining for it would only race
// with the run's start (StuckHandshakes).
std::set<std::string> PeersNeeded(const mission::Mission& mission, std::uint16_t id, RadioKind radio,
                                  bool own_radio_participant) {
  std::set<std::string> names{"planner", "sim", "recorder"};
  if (radio != RadioKind::kDds || !mission.coordination.enabled) return names;
  for (const mission::VehicleSpec& v : mission.vehicles) {
    if (v.id == id) continue;
    names.insert(own_radio_participant ? dds_edge::RadioParticipantName(v.id) : dds_edge::VehicleParticipantName(v.id));
  }
  return names;
}

constexpr auto kHandshakePeriod = std::chrono::milliseconds(100);  // status while waiting for ticks

const mission::VehicleSpec& FindSpec(const mission::Mission& mission, std::uint16_t id) {
  const mission::VehicleSpec* spec = mission.FindVehicle(id);
  if (spec == nullptr) {
    throw mission::MissionError(mission.file.string() + ": no vehicle with id " + std::to_string(id));
  }
  return *spec;
}

fleet::VehicleMode ToIdl(GuidanceMode mode) {
  switch (mode) {
    case GuidanceMode::kWaiting: return fleet::MODE_WAITING;
    case GuidanceMode::kFollowing: return fleet::MODE_FOLLOWING;
    case GuidanceMode::kBraking: return fleet::MODE_BRAKING;
    case GuidanceMode::kHolding: return fleet::MODE_HOLDING;
    case GuidanceMode::kFailsafe: break;
  }
  return fleet::MODE_FAILSAFE;
}

// Lockstep computes a detour on the tick thread (the same tick in every run); realtime on a
// thread of its own, off the control path.
std::unique_ptr<DetourExecutor> DetourExecutorFor(const mission::Mission& mission) {
  if (mission.simulation.mode == mission::ClockMode::kLockstep) return std::make_unique<InlineDetourExecutor>();
  return std::make_unique<AsyncDetourExecutor>();
}

VehicleState ToCore(const fleet::MeasuredState& s) {
  VehicleState state;
  state.p_W = dds_edge::ToEigen(s.p_W());
  state.v_W = dds_edge::ToEigen(s.v_W());
  state.q_WB = dds_edge::ToEigen(s.q_WB());
  state.w_B = dds_edge::ToEigen(s.w_B());
  return state;
}

}  // namespace

VehicleNode::VehicleNode(const mission::Mission& mission, std::uint16_t id, int domain_id, RadioKind radio,
                         std::optional<double> stall_at, double stall_for)
    : mission_(mission),
      spec_(FindSpec(mission, id)),
      id_(id),
      name_(dds_edge::VehicleParticipantName(id)),
      own_radio_participant_(radio == RadioKind::kDds &&
                             DdsRadioHasOwnParticipant(mission.simulation.mode == mission::ClockMode::kLockstep)),
      fleet_names_(PeersNeeded(mission, id, radio, own_radio_participant_)),
      stack_(OnboardParamsFor(mission, id), DetourExecutorFor(mission), *this),
      stall_at_(stall_at),
      stall_for_(stall_for),
      tick_guard_(InputGuardParamsFor(mission, id)),
      participant_(domain_id, name_, dds_edge::ParticipantRole::kMain,
                   dds_edge::Identity(dds_edge::VehicleIdentity(id), mission.security_pki)),
      command_writer_(participant_, dds_edge::kVehicleCommandTopic),
      status_writer_(participant_, dds_edge::kVehicleStatusTopic),
      event_writer_(participant_, dds_edge::kEventTopic),
      replan_writer_(participant_, dds_edge::kReplanTopic),
      trajectory_reader_(participant_, dds_edge::kTrajectoryTopic,
                         dds_edge::FromRole<fleet::Trajectory>(dds_edge::kPlannerIdentity),
                         [this](const fleet::Trajectory& m) { return CheckTrajectory(m); },
                         [this](const fleet::Trajectory& m) { OnTrajectory(m); }),
      // From every partition, so that a task from anybody but the ground station gets an answer.
      task_reader_(participant_, dds_edge::kTaskTopic,
                   dds_edge::From<fleet::TaskCommand>{
                       {"*"}, [this](const fleet::TaskCommand& c, const std::string& p) { return CheckTaskOrigin(c, p); }},
                   dds_edge::ValidateSample<fleet::TaskCommand>, [this](const fleet::TaskCommand& c) { OnTask(c); }),
      // No radio link (and no fault commands) when coordination is off: γ̇ = γ̇_d = 1.
      coordination_(mission.coordination.enabled
                        ? std::make_unique<CoordinationLink>(
                              domain_id, participant_, own_radio_participant_, mission, id, radio, stack_.pace(),
                              [this](double t, const std::string& e, const std::string& d) { PublishEvent(t, e, d); })
                        : nullptr),
      tick_reader_(participant_, dds_edge::kSimTickTopic, dds_edge::FromRole<fleet::SimTick>(dds_edge::kSimIdentity),
                   dds_edge::ValidateSample<fleet::SimTick>,
                   [this](const fleet::SimTick& t) { OnTick(t); }, dds_edge::Delivery::kNewest) {
  state_ids_.reserve(mission.vehicles.size());
  tracks_.reserve(dds_edge::kMaxObstacleTracks);  // the tick path converts into it without allocating
  participant_.Enable();  // joins the domain with its writers and readers
}

std::optional<std::string> VehicleNode::CheckTrajectory(const fleet::Trajectory& message) const {
  if (auto why = dds_edge::Validate(message)) return why;
  return mission::CheckReceivedPlan(dds_edge::ToVehiclePlan(message), mission_);
}

void VehicleNode::OnTrajectory(const fleet::Trajectory& message) {
  if (message.vehicle_id() != id_) {
    // Another vehicle's plan: where it will be at every γ, the free space a detour may use.
    stack_.ReceiveFleetPlan(message.vehicle_id(), dds_edge::ToCore(message), message.plan_id());
    return;
  }
  stack_.ReceivePlan(dds_edge::ToCore(message), message.plan_id());
  wake_.notify_one();
}

void VehicleNode::AcknowledgeTask(const fleet::TaskCommand& command) {
  // The tool now knows it was heard; the answer comes at the task's tick.
  PublishEvent(last_tick_t_.load(), "task_received",
               "task " + std::to_string(command.task_id()) + ": filed, planned at " +
                   (command.apply_at() < 0.0 ? std::string("the next tick") : "t = " + std::to_string(command.apply_at()) + " s"));
}

void VehicleNode::OnTask(const fleet::TaskCommand& command) {
  if (command.vehicle_id() != id_) return;
  spdlog::info("task {} received ({}, at t = {} s)", command.task_id(),
               command.kind() == fleet::TASK_ROAD ? "road" : "inspect", command.apply_at());
  stack_.ReceiveTask(dds_edge::ToCore(command));
  AcknowledgeTask(command);
}

std::optional<std::string> VehicleNode::CheckTaskOrigin(const fleet::TaskCommand& command, const std::string& partition) {
  if (partition == dds_edge::kGroundIdentity) return std::nullopt;
  if (command.vehicle_id() == id_) {
    stack_.ReceiveTask(dds_edge::ToCore(command), "it came from '" + partition +
                                            "', not from the ground station: only the ground role may task a vehicle");
    AcknowledgeTask(command);
  }
  return "a task from partition '" + partition + "', not from the ground station";
}

void VehicleNode::OnTick(const fleet::SimTick& tick) {
  // Runs on the DDS delivery thread: in lockstep the tick → command round trip is the clock's
  // critical path, and handing the tick to another thread added a wake-up that cut the
  // real-time factor by about 40 % (scripts/bench.sh). Step is short, never blocks, never throws.
  std::lock_guard<std::mutex> lock(guidance_mutex_);
  // Against the mission and the ticks acted on: a refused tick changes nothing.
  if (tick.states().size() > state_ids_.capacity()) {
    tick_rejections_.Reject(std::to_string(tick.states().size()) + " states (the mission has " +
                            std::to_string(state_ids_.capacity()) + " vehicles)");
    return;
  }
  state_ids_.clear();
  for (const fleet::MeasuredState& s : tick.states()) state_ids_.push_back(s.vehicle_id());
  const TickHeader header{tick.tick(), tick.t(), tick.mission_start(), tick.lockstep(), tick.final_tick()};
  const double now_s = static_cast<double>(dds_edge::MonotonicNs()) * 1e-9;
  TickKind kind = TickKind::kNew;
  if (auto why = tick_guard_.Check(header, tick.live(), state_ids_, now_s, kind)) {
    tick_rejections_.Reject(*why);
    return;
  }
  if (kind == TickKind::kNew) tick_guard_.Accept(header, now_s);
  if (finished_.load()) {
    if (tick.final_tick() && exit_code_.load() == 0) AnswerFinalTick(tick);  // the first answer was lost
    return;
  }
  if (!joined_) {
    // late_vehicles: proceed, and the run started without this vehicle: it goes on telling the
    // simulator whether it is ready (Run) and joins when a tick lists it.
    if (!tick.final_tick() && !OwnSlot(tick) && mission_.simulation.late_vehicles == mission::LateVehicles::kProceed) {
      if (!waiting_logged_) {
        spdlog::warn("t = {:.2f} s: the run started without this vehicle (late_vehicles: proceed); it joins once "
                     "the simulator has its readiness", tick.t());
        waiting_logged_ = true;
      }
      return;
    }
    if (waiting_logged_) spdlog::info("t = {:.2f} s: joined the run", tick.t());
    joined_ = true;
  }
  ticking_.store(true);
  last_tick_ns_.store(std::chrono::steady_clock::now().time_since_epoch().count());
  last_tick_t_.store(tick.t());
  if (!tick.lockstep() && !realtime_priority_) {
    // Realtime: this thread, and the radio's listener above it, before compilers and the
    // other vehicles on a loaded host (dds_edge::SetRealtimePriority). Lockstep never waits on
    // the wall clock and keeps the default policy.
    realtime_priority_ = true;
    dds_edge::SetRealtimePriority(dds_edge::kTickPriority, "vehicle tick handler");
    if (coordination_) coordination_->SetRealtime();
  }
  int exit_code = 0;
  if (!Step(tick, exit_code)) {
    exit_code_.store(exit_code);
    finished_.store(true);
    wake_.notify_one();
  }
}

int VehicleNode::Run(const std::atomic<bool>& stop) {
  spdlog::info("vehicle {} up on domain {}, waiting for its trajectory and the simulator",
               id_, participant_.domain_id());
  while (!stop.load() && !finished_.load()) {
    if (!ticking_.load()) {
      // Before the clock runs: tell the simulator whether this vehicle is ready.
      std::lock_guard<std::mutex> lock(guidance_mutex_);
      if (!ticking_.load()) {
        PublishReadiness();
        std::vector<std::string> stuck = participant_.StuckHandshakes(fleet_names_);
        if (stuck.empty() && coordination_) stuck = coordination_->StuckHandshakes(fleet_names_);
        if (!stuck.empty()) {
          spdlog::warn("DDS-Security: the handshake with {} hangs (Fast DDS 2.9.1); joining the domain again",
                       stuck.front());
          return dds_edge::kExitRejoin;
        }
      }
    }
    if (ticking_.load()) {
      const double silent = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch() -
                                                          std::chrono::nanoseconds(last_tick_ns_.load()))
                                .count();
      if (silent > mission_.simulation.ClockTimeout()) {
        // In flight the autopilot's failsafe holds the vehicle; this process can do nothing
        // more without the clock, so it says so and stops instead of hanging.
        spdlog::error("lost the simulator's clock: no tick for {:.1f} s (simulation.clock_timeout {:.1f} s); stopping",
                      silent, mission_.simulation.ClockTimeout());
        PublishEvent(last_tick_t_.load(), "clock_lost", "no tick for " + std::to_string(silent) + " s after t = " +
                                                         std::to_string(last_tick_t_.load()) + " s");
        exit_code_.store(3);
        finished_.store(true);
        break;
      }
    }
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait_for(lock, kHandshakePeriod, [&] { return stop.load() || finished_.load(); });
  }
  command_writer_.WaitForAcknowledgments(std::chrono::milliseconds(500));
  status_writer_.WaitForAcknowledgments(std::chrono::milliseconds(500));
  event_writer_.WaitForAcknowledgments(std::chrono::milliseconds(500));
  if (coordination_) spdlog::info("coordination latency: {}", coordination_->LatencyReport());
  const std::uint64_t refused = trajectory_reader_.rejected() + tick_reader_.rejected() + tick_rejections_.count() +
                                track_rejections_.count() + (coordination_ ? coordination_->rejected() : 0);
  if (refused > 0) {
    spdlog::warn("samples refused: {} trajectories, {} ticks by the validator and {} by the tick checks, {} obstacle "
                 "tracks, {} coordination messages", trajectory_reader_.rejected(), tick_reader_.rejected(),
                 tick_rejections_.count(), track_rejections_.count(), coordination_ ? coordination_->rejected() : 0);
  }
  spdlog::info("vehicle {} stops", id_);
  return exit_code_.load();
}

bool VehicleNode::Step(const fleet::SimTick& tick, int& exit_code) {
  const double t = tick.t();
  if (answered_tick_ && tick.tick() <= *answered_tick_) {
    // Lockstep: the simulator repeats a tick whose answer it did not get; the answer is the one
    // already computed (stepping again would change the run). Older ticks are stale.
    if (tick.tick() == *answered_tick_ && !tick.final_tick()) command_writer_.Write(command_);
    return true;
  }
  if (tick.final_tick()) {
    spdlog::info("final tick at t = {:.2f} s", t);
    AnswerFinalTick(tick);
    return false;
  }
  const auto& live = tick.live();
  const std::optional<std::size_t> slot = OwnSlot(tick);
  if (!slot) {
    spdlog::error("the simulator declared vehicle {} lost at t = {:.2f} s; stopping", id_, t);
    exit_code = 2;
    return false;
  }
  if (stall_at_ && t >= *stall_at_) {
    spdlog::warn("t = {:.2f} s: stalling the tick handler {:.2f} s (test fault --stall)", t, stall_for_);
    std::this_thread::sleep_for(std::chrono::duration<double>(stall_for_));
    stall_at_.reset();
  }
  if (!tick.lockstep()) CheckTickAge(tick);

  OnboardInput input;
  input.tick = tick.tick();
  input.t = t;
  input.mission_start = tick.mission_start();
  input.lockstep = tick.lockstep();
  mission_start_ = tick.mission_start();
  const auto& states = tick.states();
  VehicleState state;
  tracks_.clear();
  if (*slot < states.size() && states[*slot].vehicle_id() == id_) {  // live and states: one entry per live vehicle
    const fleet::MeasuredState& own = states[*slot];
    state = ToCore(own);
    input.state = &state;
    input.state_age = std::max(0.0, t - own.t_measured());
    for (const fleet::ObstacleTrack& o : own.obstacles()) {
      if (!o.present()) continue;
      tracks_.push_back(ObstacleTrack{o.obstacle_id(), o.t(), dds_edge::ToEigen(o.p_W()), dds_edge::ToEigen(o.v_W()),
                                      o.radius()});
    }
    input.tracks = &tracks_;
  }
  const bool started = stack_.BeginTick(t, tick.mission_start());
  live_.assign(live.begin(), live.end());
  if (coordination_) {
    if (started) input.neighbours = coordination_->Gather(tick.tick(), t, tick, live_);
    else coordination_->Idle(tick.tick(), t, tick);
  }
  const GuidanceOutput out = stack_.Step(input);

  command_.vehicle_id(id_);
  command_.tick(tick.tick());
  command_.thrust(out.command.thrust);
  command_.w_B(dds_edge::ToIdl(out.command.w_B));
  // Own state of tick k to the neighbours (they use it at tick k + 1): the world radio carries
  // it in this command.
  command_.radio(fleet::RadioState{});
  if (started && coordination_) {
    const SharedPace& pace = stack_.pace();
    OutgoingState own;
    own.time = out.time;
    own.gamma_d = pace.GammaD(t, tick.mission_start());
    own.gamma_dot_d = pace.GammaDotD(t);
    own.pace = pace.held();
    coordination_->Send(tick.tick(), own, command_);
  }
  FillGuidance(command_.guidance(), tick.tick(), t, &out);
  answered_tick_ = tick.tick();
  command_writer_.Write(command_);
  return true;
}

std::optional<std::size_t> VehicleNode::OwnSlot(const fleet::SimTick& tick) {
  // The simulator lists the live vehicles in mission order: this vehicle's position changes only
  // when another is lost, so the remembered one is checked first (O(1)) and searched only then.
  const auto& live = tick.live();
  if (own_slot_ < live.size() && live[own_slot_] == id_) return own_slot_;
  const auto it = std::find(live.begin(), live.end(), id_);
  if (it == live.end()) return std::nullopt;
  own_slot_ = static_cast<std::size_t>(it - live.begin());
  return own_slot_;
}

void VehicleNode::AnswerFinalTick(const fleet::SimTick& tick) {
  command_.vehicle_id(id_);
  command_.tick(tick.tick());
  command_.radio(fleet::RadioState{});
  command_writer_.Write(command_);
}

void VehicleNode::CheckTickAge(const fleet::SimTick& tick) {
  // The simulator and the vehicle share the host's monotonic clock (on hardware: a synced one).
  const std::uint64_t now_ns = dds_edge::MonotonicNs();
  const double age = now_ns > tick.sent_ns() ? static_cast<double>(now_ns - tick.sent_ns()) * 1e-9 : 0.0;
  const double budget = mission_.simulation.OverrunBudget();
  const bool late = age > budget;
  if (late && !overrun_) {
    spdlog::warn("t = {:.2f} s: overrun: acting on a tick {:.0f} ms old (budget {:.0f} ms); the autopilot holds "
                 "position until commands are fresh", tick.t(), age * 1e3, budget * 1e3);
    PublishEvent(tick.t(), "overrun", "tick " + std::to_string(age) + " s old (budget " + std::to_string(budget) + " s)");
  } else if (!late && overrun_) {
    PublishEvent(tick.t(), "overrun_ended", "ticks fresh again");
  }
  overrun_ = late;
}

void VehicleNode::FillGuidance(fleet::GuidanceRecord& g, std::uint64_t tick, double t, const GuidanceOutput* out) const {
  g.tick(tick);
  g.t(t);
  const SharedPace& pace = stack_.pace();
  g.plan_id(stack_.plan_id());
  g.gamma_dot_d(pace.GammaDotD(t));
  g.gamma_ddot_d(pace.GammaDDotD(t));
  g.gamma_d(t >= 0.0 ? pace.GammaD(t, mission_start_) : 0.0);
  g.avoiding(stack_.avoiding());
  if (out == nullptr) {
    g.mode(fleet::MODE_WAITING);
    g.gamma(0.0);
    g.gamma_dot(1.0);
    g.gamma_ddot(0.0);
    g.path_error(0.0);
    return;
  }
  g.mode(ToIdl(out->mode));
  g.gamma(out->time.gamma);
  g.gamma_dot(out->time.gamma_dot);
  g.gamma_ddot(out->time.gamma_ddot);
  g.p_c(dds_edge::ToIdl(out->target.p_W));
  g.v_c(dds_edge::ToIdl(out->target.v_W));
  g.path_error(out->path_error);
  if (out->started && coordination_) {
    g.neighbours_used(coordination_->used_ids());  // copy-assigned: reuses the record's capacity
  } else {
    g.neighbours_used().clear();
  }
}

void VehicleNode::Log(LogLevel level, const std::string& message) {
  switch (level) {
    case LogLevel::kInfo: spdlog::info("{}", message); return;
    case LogLevel::kWarn: spdlog::warn("{}", message); return;
    case LogLevel::kError: spdlog::error("{}", message); return;
  }
}

void VehicleNode::Replanned(std::uint64_t tick, const planner::Trajectory& flown) {
  // For the record (plan_<k>.json, k the tick it applies from: the same every lockstep run).
  const mission::VehiclePlan record{id_, spec_.limits, flown.segments(), flown.detours()};
  fleet::Trajectory message = dds_edge::ToIdl(record, static_cast<std::uint32_t>(tick));
  replan_writer_.Write(message);
}

void VehicleNode::PublishReadiness() {
  fleet::VehicleStatus status;
  status.vehicle_id(id_);
  status.ready(stack_.PrepareBeforeStart() && (!coordination_ || coordination_->Connected()));
  FillGuidance(status.guidance(), 0, -1.0, nullptr);
  status_writer_.Write(status);
}

void VehicleNode::PublishEvent(double t, const std::string& event, const std::string& detail) {
  fleet::Event message;
  message.t(t);
  message.source(name_);
  message.event(event);
  message.detail(detail.substr(0, 500));
  event_writer_.Write(message);
}

}  // namespace fleet::vehicle
