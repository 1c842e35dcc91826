#include "simulator/dds/sim_node.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "idl/transport/conversions.hpp"
#include "idl/transport/process.hpp"
#include "idl/transport/validate.hpp"
#include "simulator/core/command_check.hpp"

namespace fleet::sim {

namespace {

constexpr std::size_t kMaxAgeSamples = 1 << 22;  // command ages kept for sim_stats.json

using dds_edge::ToIdl;

constexpr auto kPollPeriod = std::chrono::milliseconds(20);
// Lockstep ticks and commands are best effort (config/dds/fleet.xml): an unanswered tick is written again
// after this long; a vehicle answers a repeated tick with the command it already computed, so a
// lost packet costs this much wall time and changes nothing in the run.
constexpr auto kResendAfter = std::chrono::milliseconds(50);
constexpr auto kFinalAckTimeout = std::chrono::seconds(2);
constexpr auto kReportEvery = std::chrono::seconds(2);  // start-up: "waiting: ..."
constexpr double kSteadyAfter = 1.0;  // [s] of mission time: the real-time factor ignores start-up
constexpr std::size_t kTruthBatchCapacity = 256;  // the IDL bound of SimTruth.states
constexpr std::size_t kTruthObstacleCapacity = 1024;  // the IDL bound of SimTruth.obstacles
using dds_edge::kMaxObstacleTracks;  // the IDL bound of MeasuredState.obstacles
constexpr int kTruthBatchTicks = 10;              // at most 0.1 s of a default run per batch: stays live

std::uint64_t RecordEvery(const mission::SimulationSpec& simulation) {
  if (simulation.record_period <= 0.0) return 1;
  return std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::llround(simulation.record_period / simulation.dt_ctrl)));
}

// The mission's obstacles as the world's core takes them.
std::vector<ObstacleSpec> WorldObstacles(const mission::Mission& mission) {
  std::vector<ObstacleSpec> obstacles;
  obstacles.reserve(mission.obstacles.size());
  for (const mission::ObstacleSpec& o : mission.obstacles) {
    obstacles.push_back(ObstacleSpec{o.id, o.radius, o.position, o.velocity, o.appear_at});
  }
  if (obstacles.size() > kTruthObstacleCapacity) {
    throw std::invalid_argument(mission.file.string() + ": obstacles: " + std::to_string(obstacles.size()) +
                                " obstacles (at most " + std::to_string(kTruthObstacleCapacity) +
                                " fit a truth message)");
  }
  return obstacles;
}

// The world of the mission: its vehicles on their simulated airframes, the obstacles, the
// disturbances, the sensors, and the failsafe budget.
WorldSpec MakeWorldSpec(const mission::Mission& mission) {
  const mission::SimulationSpec& sim = mission.simulation;
  WorldSpec spec;
  spec.vehicles.reserve(mission.vehicles.size());
  for (const mission::VehicleSpec& v : mission.vehicles) {
    spec.vehicles.push_back(WorldVehicleSpec{
        v.id, v.airframe, v.initial_position,
        CommandBoundsFor(v.airframe, mission.vehicle_model.MaxThrust(), mission.path_following.max_rate)});
  }
  spec.autopilot = mission.autopilot;
  spec.dt_ctrl = sim.dt_ctrl;
  spec.dt_phys = sim.dt_phys;
  spec.seed = sim.seed;
  spec.noise = sim.noise;
  spec.delay = sim.delay;
  spec.obstacles = WorldObstacles(mission);
  spec.obstacle_sensing = mission.obstacle_sensing;
  spec.obstacle_sensing.max_tracks = kMaxObstacleTracks;
  spec.disturbances = mission.disturbances;
  spec.overrun_budget = sim.OverrunBudget();
  return spec;
}

// The clock of the mission's mode: the other is none.
std::optional<LockstepClock> MakeLockstepClock(const mission::SimulationSpec& sim, std::size_t vehicles) {
  if (sim.mode != mission::ClockMode::kLockstep) return std::nullopt;
  return LockstepClock(vehicles, sim.dt_ctrl, sim.start_time + kSteadyAfter,
                       LockstepClock::Timing{sim.vehicle_timeout, sim.max_real_time_factor, kResendAfter, kPollPeriod});
}

std::optional<RealtimeClock> MakeRealtimeClock(const mission::SimulationSpec& sim) {
  if (sim.mode != mission::ClockMode::kRealtime) return std::nullopt;
  return RealtimeClock(sim.dt_ctrl, sim.start_time + kSteadyAfter, kResendAfter);
}

// One vehicle's part of the tick, filled in place: its obstacle sequence keeps its capacity.
void FillMeasuredState(const VehicleMeasurement& m, const fleet::RadioState& radio, fleet::MeasuredState* s) {
  s->vehicle_id(m.id);
  s->p_W(ToIdl(m.state.p_W));
  s->v_W(ToIdl(m.state.v_W));
  s->q_WB(ToIdl(m.state.q_WB));
  s->w_B(ToIdl(m.state.w_B));
  s->t_measured(m.t_measured);
  s->radio(radio);
  s->obstacles().clear();
  for (const ObstacleTrack& track : m.tracks) {
    fleet::ObstacleTrack& out = s->obstacles().emplace_back();
    out.obstacle_id(track.id);
    out.t(track.t);
    out.p_W(ToIdl(track.p_W));
    out.v_W(ToIdl(track.v_W));
    out.radius(track.radius);
    out.present(true);
  }
}

std::string Join(const std::vector<std::uint16_t>& ids) {
  std::string out;
  for (std::uint16_t id : ids) out += (out.empty() ? "" : ", ") + std::to_string(id);
  return out;
}

std::string VehicleName(std::uint16_t id) { return "vehicle " + std::to_string(id); }

}  // namespace

SimNode::SimNode(const mission::Mission& mission, int domain_id, SimOptions options)
    : mission_(mission),
      options_(std::move(options)),
      record_every_(RecordEvery(mission.simulation)),
      world_(MakeWorldSpec(mission)),
      lockstep_(MakeLockstepClock(mission.simulation, world_.size())),
      realtime_(MakeRealtimeClock(mission.simulation)),
      clock_(lockstep_ ? static_cast<TickClock*>(&*lockstep_) : &*realtime_),
      links_(world_.size()),
      participant_(domain_id, dds_edge::kSimParticipantName, dds_edge::ParticipantRole::kMain,
                   dds_edge::Identity(dds_edge::kSimIdentity, mission.security_pki)),
      tick_writer_(participant_, dds_edge::kSimTickTopic),
      truth_writer_(participant_, dds_edge::kSimTruthTopic),
      event_writer_(participant_, dds_edge::kEventTopic),
      // A vehicle's command (and the coordination state the world radio carries in it) only from
      // that vehicle's own partition.
      command_reader_(participant_, dds_edge::kVehicleCommandTopic, dds_edge::FromVehicles<fleet::VehicleCommand>(),
                      dds_edge::ValidateSample<fleet::VehicleCommand>,
                      [this](const fleet::VehicleCommand& c) { OnCommand(c); }),
      status_reader_(std::make_unique<dds_edge::Reader<fleet::VehicleStatus, fleet::VehicleStatusPubSubType>>(
          participant_, dds_edge::kVehicleStatusTopic, dds_edge::FromVehicles<fleet::VehicleStatus>(),
          dds_edge::ValidateSample<fleet::VehicleStatus>,
          [this](const fleet::VehicleStatus& s) { OnStatus(s); })),
      event_reader_(std::make_unique<dds_edge::Reader<fleet::Event, fleet::EventPubSubType>>(
          participant_, dds_edge::kEventTopic, dds_edge::EventsFrom({dds_edge::kRecorderIdentity}),
          dds_edge::ValidateSample<fleet::Event>,
          [this](const fleet::Event& e) { OnRecorderEvent(e); })),
      // A trajectory sets the run's length: on its own (validated) and as the mission's.
      trajectory_reader_(participant_, dds_edge::kTrajectoryTopic,
                         dds_edge::FromRole<fleet::Trajectory>(dds_edge::kPlannerIdentity),
                         [this](const fleet::Trajectory& t) -> std::optional<std::string> {
                           if (auto why = dds_edge::Validate(t)) return why;
                           return mission::CheckReceivedPlan(dds_edge::ToVehiclePlan(t), mission_);
                         },
                         [this](const fleet::Trajectory& t) { OnTrajectory(t); }) {
  ReserveMessages();
  participant_.Enable();  // joins the domain with its writers and readers, the vehicles' slots made
}

void SimNode::ReserveMessages() {
  // The tick is filled in place (PublishTick): one state per vehicle, each with room for its tracks.
  tick_message_.states().resize(world_.size());
  tick_message_.live().reserve(world_.size());
  truth_message_.states().reserve(kTruthBatchCapacity);
  if (world_.obstacles().empty()) return;
  for (fleet::MeasuredState& s : tick_message_.states()) s.obstacles().reserve(kMaxObstacleTracks);
  truth_message_.obstacles().reserve(kTruthObstacleCapacity);
  const mission::ObstacleSensingSpec& sensing = mission_.obstacle_sensing;
  spdlog::info("{} obstacle(s); each vehicle senses those whose centre is within {} m of it (track noise "
               "sigma {} m, {} m/s)", world_.obstacles().size(), sensing.detection_range,
               sensing.track_noise.position, sensing.track_noise.velocity);
}

// ---------------------------------------------------------------------------------------------
// Listeners

void SimNode::OnCommand(const fleet::VehicleCommand& command) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::optional<std::size_t> found = world_.IndexOf(command.vehicle_id());
  if (!found) {
    if (++unknown_commands_ <= 5) {
      spdlog::warn("command from unknown vehicle id {} ignored (the mission has no such vehicle)",
                   command.vehicle_id());
    }
    return;
  }
  const std::size_t index = *found;
  Link& link = links_[index];
  if (final_tick_ && command.tick() == *final_tick_) {  // a vehicle saw the final tick
    if (world_.live(index) && !link.final_acked) {
      link.final_acked = true;
      ++final_acks_;
      clock_done_.notify_one();
    }
    return;
  }
  if (!options_.drop_commands.empty() && DropOnce(options_.drop_commands, command.tick(), index)) {
    spdlog::info("test fault: vehicle {}'s answer to tick {} lost", command.vehicle_id(), command.tick());
    return;
  }
  const ThrustRateCommand applied{command.thrust(), dds_edge::ToEigen(command.w_B())};
  if (auto why = CheckCommand(command.tick(), clock_->k(), applied, world_.command_bounds(index))) {
    command_rejections_.Reject(VehicleName(command.vehicle_id()) + ": " + *why);
    return;
  }
  CommandSlot& slot = link.slot;
  if (slot.tick && *slot.tick >= command.tick()) return;  // stale or repeated
  slot.tick = command.tick();
  slot.command = applied;
  slot.guidance = command.guidance();
  slot.radio = command.radio();
  slot.received = WallClock::now();
  // The last awaited answer completes the tick right here, on the DDS delivery thread: a hand-off
  // to the main thread would put one more thread wake-up on the lockstep critical path.
  if (lockstep_ && !clock_->finished() && command.tick() == clock_->k() && lockstep_->Answer(index)) EndTick();
}

void SimNode::OnRecorderEvent(const fleet::Event& event) {
  if (event.source() != "recorder" || event.event() != "recorder_ready") return;
  std::lock_guard<std::mutex> lock(mutex_);
  recorder_ready_ = true;
}

void SimNode::OnStatus(const fleet::VehicleStatus& status) {
  // The newest status counts: a vehicle that joined the domain again (a hung DDS-Security
  // handshake) says it is not ready until its plan has come again.
  std::lock_guard<std::mutex> lock(mutex_);
  if (const auto index = world_.IndexOf(status.vehicle_id())) links_[*index].ready = status.ready();
}

void SimNode::OnTrajectory(const fleet::Trajectory& trajectory) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!world_.IndexOf(trajectory.vehicle_id())) {
    spdlog::warn("trajectory for unknown vehicle id {} ignored", trajectory.vehicle_id());
    return;
  }
  plan_durations_[trajectory.vehicle_id()] = dds_edge::TrajectoryDuration(trajectory);
}

// ---------------------------------------------------------------------------------------------
// The whole run

int SimNode::Run(const std::atomic<bool>& stop) {
  if (!WaitUntilReady(stop)) return NotStarted(stop);
  BeginRun();
  if (lockstep_) {
    RunLockstep(stop);
  } else {
    RunRealtime(stop);
  }
  return Shutdown(stop);
}

// ---------------------------------------------------------------------------------------------
// Stage 1: the start-up handshake

bool SimNode::WaitUntilReady(const std::atomic<bool>& stop) {
  const double timeout = mission_.simulation.startup_timeout;
  const auto deadline = WallClock::now() + WallSeconds(timeout);
  auto next_report = WallClock::now() + kReportEvery;
  spdlog::info("waiting for {} vehicle(s) to be ready (startup_timeout {} s)", world_.size(), timeout);
  std::vector<std::uint16_t> ids;
  for (std::size_t i = 0; i < world_.size(); ++i) ids.push_back(world_.id(i));
  const std::set<std::string> fleet_names = dds_edge::FleetParticipantNames(ids, false);
  while (!stop.load()) {
    if (HandshakeHangs(fleet_names)) return false;
    const Readiness r = LookAtReadiness();
    if (r.missing.empty() && r.unmatched.empty() && r.recorder && r.with_plan == world_.size()) return true;
    const auto now = WallClock::now();
    if (now > deadline) {
      if (const std::optional<bool> start = StartAfterTimeout(r)) return *start;
    }
    if (now > next_report) {
      ReportWaiting(r);
      next_report = now + kReportEvery;
    }
    std::this_thread::sleep_for(kPollPeriod);
  }
  return false;
}

bool SimNode::HandshakeHangs(const std::set<std::string>& fleet_names) {
  const auto stuck = participant_.StuckHandshakes(fleet_names);
  if (stuck.empty()) return false;
  spdlog::warn("DDS-Security: the handshake with {} hangs (Fast DDS 2.9.1); joining the domain again", stuck.front());
  rejoin_ = true;
  return true;
}

SimNode::Readiness SimNode::LookAtReadiness() {
  Readiness r;
  std::vector<std::string> ready_names;  // the ready vehicles' participants
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = 0; i < world_.size(); ++i) {
      if (!links_[i].ready) {
        r.missing.push_back(i);
      } else {
        ready_names.push_back(dds_edge::VehicleParticipantName(world_.id(i)));
      }
      r.with_plan += plan_durations_.count(world_.id(i));
    }
    r.recorder = !options_.wait_for_recorder || (recorder_ready_ && truth_writer_.matched() >= 1);
  }
  // The ready vehicles whose tick reader or command writer is not matched yet, by participant
  // name: a count would also count a stranger with a vehicle's rights in place of a vehicle.
  for (const auto& names : {tick_writer_.unmatched(ready_names), command_reader_.unmatched(ready_names)}) {
    r.unmatched.insert(names.begin(), names.end());
  }
  return r;
}

std::optional<bool> SimNode::StartAfterTimeout(const Readiness& r) {
  const double timeout = mission_.simulation.startup_timeout;
  if (r.missing.size() == world_.size()) {
    spdlog::error("no vehicle became ready within {} s (startup_timeout): is the planner running and "
                  "are the vehicles on domain {}?", timeout, participant_.domain_id());
    return false;
  }
  if (options_.wait_for_recorder && truth_writer_.matched() < 1) {
    spdlog::error("no recorder within {} s (startup_timeout)", timeout);
    return false;
  }
  if (!r.recorder) {
    spdlog::warn("the recorder is not ready (it lacks a plan, or does not hear every vehicle yet): its summary "
                 "and events may lack them");
  }
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i : r.missing) {
    if (mission_.simulation.late_vehicles == mission::LateVehicles::kProceed) {
      StartWithoutVehicle(i);
    } else {
      DeclareLost(i, -1.0, "not ready within startup_timeout = " + std::to_string(timeout) + " s");
    }
  }
  if (r.unmatched.empty()) return true;
  return std::nullopt;
}

void SimNode::ReportWaiting(const Readiness& r) const {
  std::vector<std::uint16_t> missing;
  for (std::size_t i : r.missing) missing.push_back(world_.id(i));
  std::string not_matched;
  for (const std::string& name : r.unmatched) not_matched += (not_matched.empty() ? "" : ", ") + name;
  spdlog::info("waiting: {}/{} vehicles ready{}, {} with a plan{}; tick readers {}, command writers {} matched{}",
               world_.size() - missing.size(), world_.size(),
               missing.empty() ? "" : " (missing: " + Join(missing) + ")", r.with_plan,
               options_.wait_for_recorder && truth_writer_.matched() < 1 ? ", no recorder yet" : "",
               tick_writer_.matched(), command_reader_.matched(),
               not_matched.empty() ? "" : " (ready but not matched: " + not_matched + ")");
}

int SimNode::NotStarted(const std::atomic<bool>& stop) {
  if (rejoin_ && !stop.load()) return dds_edge::kExitRejoin;
  PublishEvent(-1.0, "run_end", stop.load() ? "interrupted before start" : "could not start");
  event_writer_.WaitForAcknowledgments(std::chrono::seconds(2));
  return stop.load() ? 130 : 1;
}

void SimNode::StartWithoutVehicle(std::size_t i) {
  if (!world_.live(i)) return;  // already late (or lost)
  world_.StartLate(i);
  const std::string why = fmt::format("not ready within startup_timeout = {} s: the run starts without it, its "
                                      "autopilot holding it where it was spawned (late_vehicles: proceed)",
                                      mission_.simulation.startup_timeout);
  spdlog::warn("vehicle {} {}", world_.id(i), why);
  PublishEvent(-1.0, "vehicle_late", VehicleName(world_.id(i)) + ": " + why);
}

void SimNode::BeginRun() {
  const mission::SimulationSpec& sim = mission_.simulation;
  bool late = false;
  std::size_t live = 0;
  double plan_duration = 0.0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    late = world_.late_count() > 0;
    live = world_.live_count();
    for (const auto& [id, d] : plan_durations_) plan_duration = std::max(plan_duration, d);
  }
  // The start-up readers are not needed in flight (one thread less on the lockstep path), but a
  // late vehicle's readiness is (late_vehicles: proceed). Deleted without mutex_ held: deleting a
  // reader waits for its listener, which takes mutex_.
  if (!late) status_reader_.reset();
  event_reader_.reset();
  const double duration = sim.duration.value_or(sim.start_time + plan_duration + sim.end_margin);
  const auto ticks = static_cast<std::uint64_t>(std::llround(duration / sim.dt_ctrl));
  const char* mode = lockstep_ ? "lockstep" : "realtime";
  spdlog::info("run starts: {} vehicle(s), {} mode, {:.2f} s ({} ticks of {} s, physics {} s)", live, mode, duration,
               ticks, sim.dt_ctrl, sim.dt_phys);
  PublishEvent(0.0, "run_start",
               std::to_string(live) + " vehicles, " + mode + ", duration " + std::to_string(duration) + " s");
  std::lock_guard<std::mutex> lock(mutex_);
  // Realtime: every applied command's age is kept; reserved here, not grown on the tick path.
  if (realtime_) command_ages_.reserve(std::min<std::size_t>(kMaxAgeSamples, ticks * world_.size()));
  clock_->Start(ticks, WallClock::now());
}

// ---------------------------------------------------------------------------------------------
// Stage 2: the run loop

void SimNode::RunLockstep(const std::atomic<bool>& stop) {
  // Event-driven: the last command of a tick ends it (OnCommand); this thread only watches for
  // silent vehicles, lost packets and, when paced, the next tick's due time.
  std::unique_lock<std::mutex> lock(mutex_);
  BeginTick();
  while (!clock_->finished() && !stop.load()) {
    const auto now = WallClock::now();
    if (lockstep_->paused()) {
      if (now < lockstep_->due()) {
        clock_done_.wait_until(lock, lockstep_->WakeAt(now));
      } else {
        lockstep_->Resume();
        BeginTick();
      }
      continue;
    }
    if (lockstep_->TimedOut(now)) {
      DeclareSilentLost();
      EndTick();
      continue;
    }
    if (lockstep_->ResendDue(now)) ResendTick(now);
    clock_done_.wait_until(lock, lockstep_->WakeAt(now));
  }
  clock_->Finish();  // also when stopped: a late command must not end a tick now
}

void SimNode::RunRealtime(const std::atomic<bool>& stop) {
  // The wall clock paces the periods: whatever came by the end of one is flown in the next.
  std::unique_lock<std::mutex> lock(mutex_);
  while (!clock_->finished() && !stop.load()) {
    BeginTick();
    const auto period_end = realtime_->PeriodEnd();
    lock.unlock();
    std::this_thread::sleep_until(period_end);
    lock.lock();
    realtime_->EndPeriod(WallClock::now());
    DeclareLongSilentLost();
    EndTick();
  }
  clock_->Finish();
}

void SimNode::BeginTick() {
  const auto now = WallClock::now();
  if (world_.late_count() > 0) JoinLateVehicles();
  if (lockstep_ && world_.live_count() == 0 && world_.late_count() == 0) {
    // Nobody is left to answer a tick: the lockstep clock would advance one vehicle_timeout per
    // tick for the rest of the mission. The run ends here, said once, as lost vehicles do.
    spdlog::error("t = {:.2f} s: every vehicle is lost; the run ends", clock_->t());
    PublishEvent(clock_->t(), "fleet_lost", "no live vehicle is left to answer the clock");
    fleet_lost_ = true;
    clock_->Finish();
    clock_done_.notify_one();
    return;
  }
  if (lockstep_) {
    lockstep_->Await(now, [this](std::size_t i) { return world_.live(i); });
  } else {
    clock_->BeginTick(now);
  }
  PublishTick(false);
}

void SimNode::EndTick() {
  const std::uint64_t k = clock_->k();
  ApplyCommands(k);
  if (k % record_every_ == 0) RecordTruth(k);  // the state at t_k with the guidance that answered tick k
  world_.AdvancePeriod(k);
  if (realtime_) {
    for (std::size_t i = 0; i < world_.size(); ++i) {
      if (const auto age = world_.command_age(i); age && command_ages_.size() < kMaxAgeSamples) {
        command_ages_.push_back(*age);
      }
    }
  }
  PublishWorldEvents();
  ReportProgress(world_.TickTime(k));
  if (!lockstep_) {
    if (!clock_->Next()) clock_done_.notify_one();
    return;
  }
  switch (lockstep_->End()) {
    case LockstepClock::Then::kFinished:
    case LockstepClock::Then::kPause:  // paced: the main thread begins the tick when it is due
      clock_done_.notify_one();
      break;
    case LockstepClock::Then::kBegin:
      BeginTick();
      break;
  }
}

void SimNode::ApplyCommands(std::uint64_t k) {
  for (std::size_t i = 0; i < world_.size(); ++i) {
    Link& link = links_[i];
    const CommandSlot& slot = link.slot;
    if (world_.live(i) && slot.tick && (*slot.tick == k || realtime_)) {
      world_.Fly(i, *slot.tick, slot.command);
      link.guidance = slot.guidance;
      link.radio = slot.radio;  // tick k's state, everybody's with tick k + 1 (the world radio)
    }
  }
}

void SimNode::JoinLateVehicles() {
  const double t = clock_->t();
  for (std::size_t i = 0; i < world_.size(); ++i) {
    if (world_.status(i) != VehicleStatus::kLate || !links_[i].ready) continue;
    world_.Join(i);
    spdlog::info("t = {:.2f} s: vehicle {} is ready and joins the run", t, world_.id(i));
    PublishEvent(t, "vehicle_joined", fmt::format("vehicle {} joins at t = {:.2f} s", world_.id(i), t));
  }
}

void SimNode::DeclareSilentLost() {
  for (std::size_t i = 0; i < world_.size(); ++i) {
    if (!lockstep_->awaiting(i)) continue;
    DeclareLost(i, clock_->t(),
                "no command for tick " + std::to_string(clock_->k()) + " within vehicle_timeout = " +
                    std::to_string(mission_.simulation.vehicle_timeout) + " s");
  }
}

void SimNode::DeclareLongSilentLost() {
  const auto now = WallClock::now();
  const auto timeout = std::chrono::duration<double>(mission_.simulation.vehicle_timeout);
  for (std::size_t i = 0; i < world_.size(); ++i) {
    const CommandSlot& slot = links_[i].slot;
    if (world_.live(i) && slot.tick && now - slot.received > timeout) {
      DeclareLost(i, clock_->t(), "silent for more than vehicle_timeout");
    }
  }
}

void SimNode::DeclareLost(std::size_t i, double t, const std::string& reason) {
  if (!world_.DeclareLost(i)) return;  // its autopilot now flies hover thrust, zero rates
  links_[i].guidance.reset();
  spdlog::warn("t = {:.2f} s: vehicle {} lost: {}", t, world_.id(i), reason);
  PublishEvent(t, "vehicle_lost", VehicleName(world_.id(i)) + ": " + reason);
}

void SimNode::PublishTick(bool final_tick) {
  tick_message_.tick(clock_->k());
  tick_message_.t(clock_->t());
  tick_message_.mission_start(mission_.simulation.start_time);
  tick_message_.final_tick(final_tick);
  tick_message_.lockstep(lockstep_.has_value());
  tick_message_.sent_ns(dds_edge::MonotonicNs());
  tick_message_.live().clear();
  auto& states = tick_message_.states();
  std::size_t n = 0;
  for (const VehicleMeasurement& m : world_.Measure(clock_->k())) {
    tick_message_.live().push_back(m.id);
    if (n == states.size()) states.emplace_back();  // not after the constructor's resize
    FillMeasuredState(m, links_[m.index].radio, &states[n++]);
  }
  states.resize(n);  // a lost vehicle leaves the tick
  PublishWorldEvents();  // the obstacles sensed, if that changed (rare)
  clock_->Sent(WallClock::now());
  if (!options_.drop_ticks.empty() && DropOnce(options_.drop_ticks, clock_->k(), std::string::npos)) {
    spdlog::info("test fault: tick {} lost", clock_->k());
    return;
  }
  tick_writer_.Write(tick_message_);
}

void SimNode::ResendTick(WallClock::time_point now) {
  if (++resent_ticks_ <= 5 || resent_ticks_ % 100 == 0) {
    spdlog::info("tick {} unanswered for {} ms: written again ({} so far)", clock_->k(),
                 std::chrono::duration_cast<std::chrono::milliseconds>(now - clock_->sent_at()).count(),
                 resent_ticks_);
  }
  tick_writer_.Write(tick_message_);
  clock_->Sent(now);
}

void SimNode::PublishWorldEvents() {
  for (const WorldEvent& e : world_.events()) {
    const std::string who = VehicleName(world_.id(e.vehicle));
    switch (e.kind) {
      case WorldEventKind::kOverrun: {
        const double budget = mission_.simulation.OverrunBudget();
        spdlog::warn("t = {:.2f} s: vehicle {} overrun: its newest command is {:.0f} ms old (budget {:.0f} ms); "
                     "its autopilot holds position", e.t, world_.id(e.vehicle), e.command_age * 1e3, budget * 1e3);
        PublishEvent(e.t, "overrun", who + ": command " + std::to_string(e.command_age) + " s old (budget " +
                                         std::to_string(budget) + " s); holding position");
        break;
      }
      case WorldEventKind::kOverrunEnded:
        PublishEvent(e.t, "overrun_ended", who + ": commands fresh again");
        break;
      case WorldEventKind::kDisturbanceApplied:
      case WorldEventKind::kDisturbanceEnded:
        PublishEvent(e.t, e.kind == WorldEventKind::kDisturbanceApplied ? "disturbance_applied" : "disturbance_ended",
                     who + ": force [" + std::to_string(e.force_W.x()) + ", " + std::to_string(e.force_W.y()) +
                         ", " + std::to_string(e.force_W.z()) + "] N");
        break;
      case WorldEventKind::kObstaclesSensed: {
        const std::string detail = who + ": " + (e.obstacle_ids.empty() ? std::string("none") : Join(e.obstacle_ids));
        spdlog::info("t = {:.2f} s: obstacles sensed by {}", e.t, detail);
        PublishEvent(e.t, "obstacles_sensed", detail);
        break;
      }
    }
  }
  world_.ClearEvents();
}

void SimNode::ReportProgress(double t) {
  const auto now = WallClock::now();
  if (!clock_->ProgressDue(now)) return;
  spdlog::info("progress: t = {:.1f} / {:.1f} s, vehicles alive {}/{}, {:.1f}x real time{}", t, clock_->duration(),
               world_.live_count(), world_.size(), t / clock_->WallSecondsSince(now),
               world_.overruns() > 0 ? ", overruns " + std::to_string(world_.overruns()) : std::string());
}

void SimNode::RecordTruth(std::uint64_t k) {
  const double t = world_.TickTime(k);
  for (std::size_t i = 0; i < world_.size(); ++i) {
    const VehicleTruth x = world_.Truth(i);
    fleet::TrueState s;
    s.tick(k);
    s.t(t);
    s.vehicle_id(x.id);
    s.p_W(ToIdl(x.state.p_W));
    s.v_W(ToIdl(x.state.v_W));
    s.a_W(ToIdl(x.a_W));
    s.q_WB(ToIdl(x.state.q_WB));
    s.w_B(ToIdl(x.state.w_B));
    for (int r = 0; r < 4; ++r) s.rotor_speed()[static_cast<std::size_t>(r)] = x.state.rotor_speeds(r);
    s.alive(x.live);
    s.has_guidance(x.live && links_[i].guidance.has_value());
    if (s.has_guidance()) s.guidance(*links_[i].guidance);
    truth_message_.states().push_back(s);
  }
  if (!world_.obstacles().empty()) {
    for (const ObstacleState& o : world_.ObstaclesAt(k)) {
      fleet::ObstacleTruth& out = truth_message_.obstacles().emplace_back();
      out.tick(k);
      out.t(t);
      out.obstacle_id(o.id);
      out.p_W(ToIdl(o.p_W));
      out.v_W(ToIdl(o.v_W));
      out.radius(o.radius);
    }
  }
  if (++truth_batch_ticks_ >= kTruthBatchTicks ||
      truth_message_.states().size() + world_.size() > kTruthBatchCapacity ||
      truth_message_.obstacles().size() + world_.obstacles().size() > kTruthObstacleCapacity) {
    FlushTruth();
  }
}

void SimNode::FlushTruth() {
  if (truth_message_.states().empty()) return;
  truth_writer_.Write(truth_message_);
  truth_message_.states().clear();
  truth_message_.obstacles().clear();
  truth_batch_ticks_ = 0;
}

// ---------------------------------------------------------------------------------------------
// Stage 3: shutdown

int SimNode::Shutdown(const std::atomic<bool>& stop) {
  const auto wall_end = WallClock::now();
  RealTimeFactor rate;
  double t_end = 0.0;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    rate = clock_->Rate(wall_end);
    t_end = clock_->t();
    for (Link& link : links_) link.guidance.reset();  // nobody answers the final tick
    RecordTruth(clock_->k());
    FlushTruth();
    final_tick_ = clock_->k();
    PublishTick(true);
    AwaitFinalAcks(lock, stop);
  }
  const bool interrupted = stop.load();
  // Only "completed" counts as a completed run (summary.json): a fleet lost ended it early.
  PublishEvent(t_end, "run_end", interrupted ? "interrupted" : fleet_lost_ ? "fleet lost" : "completed");
  spdlog::info("run {}: t = {:.2f} s in {:.2f} s wall; steady real-time factor {:.1f}x; vehicles alive {}/{}",
               interrupted ? "interrupted" : "ends", t_end, rate.run_wall_seconds, rate.factor, world_.live_count(),
               world_.size());
  const std::uint64_t refused = command_reader_.rejected() + command_rejections_.count() + trajectory_reader_.rejected();
  if (refused > 0) {
    spdlog::warn("samples refused: {} commands by the validator and {} by the command checks, {} trajectories",
                 command_reader_.rejected(), command_rejections_.count(), trajectory_reader_.rejected());
  }
  WriteStats(rate);
  truth_writer_.WaitForAcknowledgments(std::chrono::seconds(5));
  event_writer_.WaitForAcknowledgments(std::chrono::seconds(5));
  tick_writer_.WaitForAcknowledgments(std::chrono::seconds(2));
  return interrupted ? 130 : 0;
}

void SimNode::AwaitFinalAcks(std::unique_lock<std::mutex>& lock, const std::atomic<bool>& stop) {
  const auto until = WallClock::now() + kFinalAckTimeout;
  while (final_acks_ < world_.live_count() && !stop.load()) {
    const auto now = WallClock::now();
    if (now >= until) {
      spdlog::warn("{} of {} live vehicle(s) did not answer the final tick", world_.live_count() - final_acks_,
                   world_.live_count());
      return;
    }
    if (now >= clock_->ResendAt()) ResendTick(now);
    clock_done_.wait_until(lock, std::min(until, clock_->ResendAt()));
  }
}

void SimNode::WriteStats(const RealTimeFactor& rate) const {
  if (!options_.stats_file) return;
  nlohmann::json stats = {{"vehicles", world_.size()},
                          {"vehicles_alive", world_.live_count()},
                          {"dt_ctrl", mission_.simulation.dt_ctrl},
                          {"dt_phys", mission_.simulation.dt_phys},
                          {"steady_sim_seconds", rate.sim_seconds},
                          {"steady_wall_seconds", rate.wall_seconds},
                          {"real_time_factor", rate.factor},
                          {"overrun_budget", mission_.simulation.OverrunBudget()},
                          {"overruns", world_.overruns()},
                          {"held_vehicle_ticks", world_.held_ticks()},
                          {"late_ticks", realtime_ ? realtime_->late_ticks() : 0},
                          {"resent_ticks", resent_ticks_}};
  nlohmann::json per_vehicle = nlohmann::json::object();
  for (std::size_t i = 0; i < world_.size(); ++i) per_vehicle[std::to_string(world_.id(i))] = world_.overruns(i);
  stats["overruns_by_vehicle"] = per_vehicle;
  if (!command_ages_.empty()) {
    std::vector<double> ages = command_ages_;
    std::sort(ages.begin(), ages.end());
    const auto at = [&](double q) { return ages[static_cast<std::size_t>(q * static_cast<double>(ages.size() - 1))]; };
    stats["command_age"] = {{"p50", at(0.5)}, {"p99", at(0.99)}, {"max", ages.back()}, {"n", ages.size()}};
  } else {
    stats["command_age"] = nullptr;  // lockstep: every command answers its own tick
  }
  std::ofstream(*options_.stats_file) << stats.dump(2) << "\n";
}

// ---------------------------------------------------------------------------------------------
// Events and test faults

void SimNode::PublishEvent(double t, const std::string& event, const std::string& detail) {
  fleet::Event message;
  message.t(t);
  message.source("sim");
  message.event(event);
  message.detail(detail.substr(0, 500));
  event_writer_.Write(message);
}

bool SimNode::DropOnce(const std::vector<std::uint64_t>& ticks, std::uint64_t k, std::size_t index) {
  if (std::find(ticks.begin(), ticks.end(), k) == ticks.end()) return false;
  return dropped_.emplace(k, index).second;
}

}  // namespace fleet::sim
