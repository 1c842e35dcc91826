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
#include "simulator/core/disturbance.hpp"

namespace fleet::sim {

namespace {

// The autopilot's failsafe position hold knows its own airframe (the simulated one).
vehicle::PathFollowingParams FailsafeParams(const mission::AirframeSpec& airframe) {
  vehicle::PathFollowingParams p;
  p.mass = airframe.mass;
  p.linear_drag = airframe.linear_drag;
  p.thrust_max = airframe.MaxThrust();
  return p;
}

constexpr std::size_t kMaxAgeSamples = 1 << 22;  // command ages kept for sim_stats.json

using Clock = std::chrono::steady_clock;
using dds_edge::ToIdl;

constexpr auto kPollPeriod = std::chrono::milliseconds(20);
// Lockstep ticks and commands are best effort (config/dds/fleet.xml): an unanswered tick is written again
// after this long; a vehicle answers a repeated tick with the command it already computed, so a
// lost packet costs this much wall time and changes nothing in the run.
constexpr auto kResendAfter = std::chrono::milliseconds(50);
constexpr auto kFinalAckTimeout = std::chrono::seconds(2);
constexpr double kSteadyAfter = 1.0;  // [s] of mission time: the real-time factor ignores start-up
constexpr std::size_t kTruthBatchCapacity = 256;  // the IDL bound of SimTruth.states
constexpr std::size_t kTruthObstacleCapacity = 1024;  // the IDL bound of SimTruth.obstacles
constexpr std::size_t kMaxObstacleTracks = 16;        // the IDL bound of MeasuredState.obstacles
constexpr int kTruthBatchTicks = 10;              // at most 0.1 s of a default run per batch: stays live

std::uint64_t RecordEvery(const mission::SimulationSpec& simulation) {
  if (simulation.record_period <= 0.0) return 1;
  return std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::llround(simulation.record_period / simulation.dt_ctrl)));
}

// The mission's obstacles as the world's core takes them.
ObstacleField MakeObstacleField(const mission::Mission& mission) {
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
  return ObstacleField(std::move(obstacles));
}

ObstacleSensingSpec ObstacleSensing(const mission::ObstacleSensingSpec& sensing) {
  ObstacleSensingSpec spec = sensing;
  spec.max_tracks = kMaxObstacleTracks;
  return spec;
}

std::string Join(const std::vector<std::uint16_t>& ids) {
  std::string out;
  for (std::uint16_t id : ids) out += (out.empty() ? "" : ", ") + std::to_string(id);
  return out;
}

}  // namespace

SimNode::SimNode(const mission::Mission& mission, int domain_id, SimOptions options)
    : mission_(mission),
      options_(std::move(options)),
      obstacle_field_(MakeObstacleField(mission)),
      record_every_(RecordEvery(mission.simulation)),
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
          [this](const fleet::Event& e) {
            if (e.source() != "recorder" || e.event() != "recorder_ready") return;
            std::lock_guard<std::mutex> lock(mutex_);
            recorder_ready_ = true;
          })),
      // A trajectory sets the run's length: on its own (validated) and as the mission's.
      trajectory_reader_(participant_, dds_edge::kTrajectoryTopic,
                         dds_edge::FromRole<fleet::Trajectory>(dds_edge::kPlannerIdentity),
                         [this](const fleet::Trajectory& t) -> std::optional<std::string> {
                           if (auto why = dds_edge::Validate(t)) return why;
                           return mission::CheckReceivedPlan(dds_edge::ToVehiclePlan(t), mission_);
                         },
                         [this](const fleet::Trajectory& t) { OnTrajectory(t); }) {
  const auto& sim = mission.simulation;
  vehicles_.reserve(mission.vehicles.size());
  for (const mission::VehicleSpec& spec : mission.vehicles) {
    index_of_[spec.id] = vehicles_.size();
    vehicles_.push_back(Vehicle{spec.id, Quadrotor(spec.airframe, mission.autopilot, spec.initial_position),
                                SensorModel(sim.noise, sim.delay, sim.dt_ctrl, sim.seed, spec.id), true,
                                ThrustRateCommand{}, std::nullopt, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                fleet::RadioState{}, vehicle::PathFollowingController(FailsafeParams(spec.airframe)),
                                std::nullopt, 0, std::nullopt, {},
                                CommandBoundsFor(spec.airframe,
                                                 mission.vehicle_model.MaxThrust(),
                                                 mission.path_following.max_rate)});
    vehicles_.back().command.thrust = vehicles_.back().body.HoverThrust();
    if (!obstacle_field_.empty()) {
      vehicles_.back().obstacle_sensor.emplace(ObstacleSensing(mission.obstacle_sensing), sim.seed, spec.id,
                                               obstacle_field_.size());
      vehicles_.back().sensed_ids.reserve(kMaxObstacleTracks);
    }
  }
  live_count_ = vehicles_.size();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    slots_.assign(vehicles_.size(), CommandSlot{});
    ready_.assign(vehicles_.size(), false);
    awaiting_.assign(vehicles_.size(), false);
    final_acked_.assign(vehicles_.size(), false);
  }
  // The tick is filled in place (PublishTick): one state per vehicle, each with room for its tracks.
  tick_message_.states().resize(vehicles_.size());
  tick_message_.live().reserve(vehicles_.size());
  truth_message_.states().reserve(kTruthBatchCapacity);
  if (!obstacle_field_.empty()) {
    for (fleet::MeasuredState& s : tick_message_.states()) s.obstacles().reserve(kMaxObstacleTracks);
    truth_message_.obstacles().reserve(kTruthObstacleCapacity);
    obstacle_states_.reserve(obstacle_field_.size());
    spdlog::info("{} obstacle(s); each vehicle senses those whose centre is within {} m of it (track noise "
                 "sigma {} m, {} m/s)", obstacle_field_.size(), mission.obstacle_sensing.detection_range,
                 mission.obstacle_sensing.track_noise.position, mission.obstacle_sensing.track_noise.velocity);
  }
  participant_.Enable();  // joins the domain with its writers and readers, the vehicles' slots made
}

void SimNode::OnCommand(const fleet::VehicleCommand& command) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = index_of_.find(command.vehicle_id());
  if (it == index_of_.end()) {
    if (++unknown_commands_ <= 5) {
      spdlog::warn("command from unknown vehicle id {} ignored (the mission has no such vehicle)",
                   command.vehicle_id());
    }
    return;
  }
  const std::size_t index = it->second;
  if (final_tick_ && command.tick() == *final_tick_) {  // a vehicle saw the final tick
    if (vehicles_[index].alive && !final_acked_[index]) {
      final_acked_[index] = true;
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
  if (auto why = CheckCommand(command.tick(), clock_.k, applied, vehicles_[index].command_bounds)) {
    command_rejections_.Reject("vehicle " + std::to_string(command.vehicle_id()) + ": " + *why);
    return;
  }
  CommandSlot& slot = slots_[index];
  if (slot.tick && *slot.tick >= command.tick()) return;  // stale or repeated
  slot.tick = command.tick();
  slot.command = applied;
  slot.guidance = command.guidance();
  slot.radio = command.radio();
  slot.received = Clock::now();
  // The last awaited answer completes the tick right here, on the DDS delivery thread: a hand-off
  // to the main thread would put one more thread wake-up on the lockstep critical path.
  if (!clock_.finished && awaited_count_ > 0 && command.tick() == clock_.k && awaiting_[index]) {
    awaiting_[index] = false;
    if (--awaited_count_ == 0) EndTick();
  }
}

void SimNode::OnStatus(const fleet::VehicleStatus& status) {
  // The newest status counts: a vehicle that joined the domain again (a hung DDS-Security
  // handshake) says it is not ready until its plan has come again.
  std::lock_guard<std::mutex> lock(mutex_);
  if (const auto it = index_of_.find(status.vehicle_id()); it != index_of_.end()) {
    ready_[it->second] = status.ready();
    vehicles_[it->second].join_ready = status.ready();
  }
}

void SimNode::OnTrajectory(const fleet::Trajectory& trajectory) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (index_of_.count(trajectory.vehicle_id()) == 0) {
    spdlog::warn("trajectory for unknown vehicle id {} ignored", trajectory.vehicle_id());
    return;
  }
  plan_durations_[trajectory.vehicle_id()] = dds_edge::TrajectoryDuration(trajectory);
}

bool SimNode::WaitUntilReady(const std::atomic<bool>& stop) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(mission_.simulation.startup_timeout));
  auto next_report = Clock::now() + std::chrono::seconds(2);
  spdlog::info("waiting for {} vehicle(s) to be ready (startup_timeout {} s)", vehicles_.size(),
               mission_.simulation.startup_timeout);
  std::vector<std::uint16_t> ids;
  for (const Vehicle& v : vehicles_) ids.push_back(v.id);
  const std::set<std::string> fleet = dds_edge::FleetParticipantNames(ids, false);
  while (!stop.load()) {
    if (const auto stuck = participant_.StuckHandshakes(fleet); !stuck.empty()) {
      spdlog::warn("DDS-Security: the handshake with {} hangs (Fast DDS 2.9.1); joining the domain again",
                   stuck.front());
      rejoin_ = true;
      return false;
    }
    std::vector<std::uint16_t> missing;
    std::vector<std::string> ready_names;  // the ready vehicles' participants
    std::size_t with_plan = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (std::size_t i = 0; i < vehicles_.size(); ++i) {
        if (!ready_[i]) {
          missing.push_back(vehicles_[i].id);
        } else {
          ready_names.push_back(dds_edge::VehicleParticipantName(vehicles_[i].id));
        }
        with_plan += plan_durations_.count(vehicles_[i].id);
      }
    }
    // The ready vehicles whose tick reader or command writer is not matched yet, by participant
    // name: a count would also count a stranger with a vehicle's rights in place of a vehicle.
    std::set<std::string> unmatched;
    for (const auto& names : {tick_writer_.unmatched(ready_names), command_reader_.unmatched(ready_names)}) {
      unmatched.insert(names.begin(), names.end());
    }
    const int ready = static_cast<int>(vehicles_.size() - missing.size());
    bool recorder = !options_.wait_for_recorder;
    if (!recorder) {
      std::lock_guard<std::mutex> lock(mutex_);
      recorder = recorder_ready_ && truth_writer_.matched() >= 1;
    }
    const bool matched = unmatched.empty() && recorder;
    if (missing.empty() && matched && with_plan == vehicles_.size()) return true;

    const auto now = Clock::now();
    if (now > deadline) {
      if (ready == 0) {
        spdlog::error("no vehicle became ready within {} s (startup_timeout): is the planner running and "
                      "are the vehicles on domain {}?", mission_.simulation.startup_timeout, participant_.domain_id());
        return false;
      }
      if (options_.wait_for_recorder && truth_writer_.matched() < 1) {
        spdlog::error("no recorder within {} s (startup_timeout)", mission_.simulation.startup_timeout);
        return false;
      }
      if (!recorder) {
        spdlog::warn("the recorder is not ready (it lacks a plan, or does not hear every vehicle yet): its summary "
                     "and events may lack them");
      }
      for (std::uint16_t id : missing) {
        Vehicle& v = vehicles_[index_of_[id]];
        if (mission_.simulation.late_vehicles == mission::LateVehicles::kProceed) {
          std::lock_guard<std::mutex> lock(mutex_);
          StartWithoutVehicle(v);
        } else {
          DeclareLost(v, -1.0,
                      "not ready within startup_timeout = " + std::to_string(mission_.simulation.startup_timeout) + " s");
        }
      }
      if (unmatched.empty()) return true;
    }
    if (now > next_report) {
      std::string not_matched;
      for (const std::string& name : unmatched) not_matched += (not_matched.empty() ? "" : ", ") + name;
      spdlog::info("waiting: {}/{} vehicles ready{}, {} with a plan{}; tick readers {}, command writers {} matched{}",
                   ready, vehicles_.size(), missing.empty() ? "" : " (missing: " + Join(missing) + ")", with_plan,
                   options_.wait_for_recorder && truth_writer_.matched() < 1 ? ", no recorder yet" : "",
                   tick_writer_.matched(), command_reader_.matched(),
                   not_matched.empty() ? "" : " (ready but not matched: " + not_matched + ")");
      next_report = now + std::chrono::seconds(2);
    }
    std::this_thread::sleep_for(kPollPeriod);
  }
  return false;
}

void SimNode::DeclareLost(Vehicle& vehicle, double t, const std::string& reason) {
  if (!vehicle.alive) return;
  vehicle.alive = false;
  vehicle.guidance.reset();
  --live_count_;
  // A lost vehicle's autopilot falls back to hover thrust and zero rates (loss of offboard link).
  vehicle.command = ThrustRateCommand{vehicle.body.HoverThrust(), Eigen::Vector3d::Zero()};
  spdlog::warn("t = {:.2f} s: vehicle {} lost: {}", t, vehicle.id, reason);
  PublishEvent(t, "vehicle_lost", "vehicle " + std::to_string(vehicle.id) + ": " + reason);
}

void SimNode::StartWithoutVehicle(Vehicle& v) {
  v.alive = false;
  v.waiting_to_join = true;
  v.hold_point_W = v.body.state().p_W;
  --live_count_;
  ++late_count_;
  const std::string why = fmt::format("not ready within startup_timeout = {} s: the run starts without it, its "
                                     "autopilot holding it where it was spawned (late_vehicles: proceed)",
                                     mission_.simulation.startup_timeout);
  spdlog::warn("vehicle {} {}", v.id, why);
  PublishEvent(-1.0, "vehicle_late", "vehicle " + std::to_string(v.id) + ": " + why);
}

void SimNode::JoinLateVehicles(double t) {
  for (Vehicle& v : vehicles_) {
    if (!v.waiting_to_join || !v.join_ready) continue;
    v.waiting_to_join = false;
    v.alive = true;
    v.hold_point_W.reset();
    ++live_count_;
    spdlog::info("t = {:.2f} s: vehicle {} is ready and joins the run", t, v.id);
    --late_count_;
    PublishEvent(t, "vehicle_joined", fmt::format("vehicle {} joins at t = {:.2f} s", v.id, t));
  }
}

void SimNode::BeginTick() {
  const auto& sim = mission_.simulation;
  const double t = static_cast<double>(clock_.k) * sim.dt_ctrl;
  if (late_count_ > 0) JoinLateVehicles(t);
  if (!clock_.steady_wall_start && t >= sim.start_time + kSteadyAfter) {
    clock_.steady_wall_start = Clock::now();
    clock_.steady_tick = clock_.k;
  }
  if (sim.mode == mission::ClockMode::kLockstep) {
    awaited_count_ = 0;
    for (std::size_t i = 0; i < vehicles_.size(); ++i) {
      awaiting_[i] = vehicles_[i].alive;
      awaited_count_ += awaiting_[i] ? 1 : 0;
    }
    clock_.deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(sim.vehicle_timeout));
  }
  PublishTick(clock_.k, t, false);
}

void SimNode::EndTick() {
  const auto& sim = mission_.simulation;
  const double t = static_cast<double>(clock_.k) * sim.dt_ctrl;
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    awaiting_[i] = false;
    const CommandSlot& slot = slots_[i];
    if (vehicles_[i].alive && slot.tick && (*slot.tick == clock_.k || sim.mode == mission::ClockMode::kRealtime)) {
      vehicles_[i].command = slot.command;
      vehicles_[i].guidance = slot.guidance;
      vehicles_[i].radio = slot.radio;  // tick k's state, everybody's with tick k + 1 (the world radio)
    }
  }
  awaited_count_ = 0;
  if (sim.mode == mission::ClockMode::kRealtime) HoldOverrunVehicles(t);
  if (late_count_ > 0) {
    for (Vehicle& v : vehicles_) {
      if (v.waiting_to_join) HoldPosition(v);
    }
  }
  // The state at t_k with the guidance that answered tick k.
  if (clock_.k % record_every_ == 0) RecordTruth(clock_.k, t);
  for (Vehicle& v : vehicles_) {
    const Eigen::Vector3d f_W = DisturbanceForce(mission_.disturbances, v.id, t);
    if (f_W != v.disturbance_W) {
      v.body.set_external_wrench(f_W, Eigen::Vector3d::Zero());
      const bool on = f_W != Eigen::Vector3d::Zero();
      PublishEvent(t, on ? "disturbance_applied" : "disturbance_ended",
                   "vehicle " + std::to_string(v.id) + ": force [" + std::to_string(f_W.x()) + ", " +
                       std::to_string(f_W.y()) + ", " + std::to_string(f_W.z()) + "] N");
      v.disturbance_W = f_W;
    }
    const Eigen::Vector3d v_before = v.body.state().v_W;
    v.body.Advance(v.command, sim.dt_ctrl, sim.dt_phys);
    v.a_W = (v.body.state().v_W - v_before) / sim.dt_ctrl;
  }
  if (const auto now = Clock::now(); now >= clock_.next_progress) {
    const double wall = std::chrono::duration<double>(now - clock_.wall_start).count();
    spdlog::info("progress: t = {:.1f} / {:.1f} s, vehicles alive {}/{}, {:.1f}x real time{}", t, clock_.duration,
                 live_count_, vehicles_.size(), t / wall,
                 overruns_ > 0 ? ", overruns " + std::to_string(overruns_) : std::string());
    clock_.next_progress = now + std::chrono::seconds(1);
  }
  ++clock_.k;
  if (clock_.k >= clock_.ticks) {
    clock_.finished = true;
    clock_done_.notify_one();
  } else if (sim.mode == mission::ClockMode::kLockstep) {
    if (sim.max_real_time_factor > 0.0) {
      // Paced: the main thread begins the tick when it is due.
      clock_.due = clock_.wall_start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                                           static_cast<double>(clock_.k) * sim.dt_ctrl / sim.max_real_time_factor));
      clock_.paused = true;
      clock_done_.notify_one();
    } else {
      BeginTick();
    }
  }
}

void SimNode::HoldOverrunVehicles(double t) {
  const double budget = mission_.simulation.OverrunBudget();
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    Vehicle& v = vehicles_[i];
    const CommandSlot& slot = slots_[i];
    if (!v.alive || !slot.tick) continue;  // before its first command it hovers as spawned
    const double age = static_cast<double>(clock_.k - std::min(clock_.k, *slot.tick)) * mission_.simulation.dt_ctrl;
    if (command_ages_.size() < kMaxAgeSamples) command_ages_.push_back(age);
    const bool late = age > budget + 1e-9;
    if (late && !v.hold_point_W) {
      v.hold_point_W = v.body.state().p_W;
      ++v.overruns;
      ++overruns_;
      spdlog::warn("t = {:.2f} s: vehicle {} overrun: its newest command is {:.0f} ms old (budget {:.0f} ms); "
                   "its autopilot holds position", t, v.id, age * 1e3, budget * 1e3);
      PublishEvent(t, "overrun", "vehicle " + std::to_string(v.id) + ": command " + std::to_string(age) +
                                     " s old (budget " + std::to_string(budget) + " s); holding position");
    } else if (!late && v.hold_point_W) {
      v.hold_point_W.reset();
      PublishEvent(t, "overrun_ended", "vehicle " + std::to_string(v.id) + ": commands fresh again");
    }
    if (v.hold_point_W) {
      HoldPosition(v);  // the point where the commands went stale
      ++held_ticks_;
    }
  }
}

void SimNode::HoldPosition(Vehicle& v) {
  const RigidBodyState& x = v.body.state();
  vehicle::VehicleState state;
  state.p_W = x.p_W;
  state.v_W = x.v_W;
  state.q_WB = x.q_WB;
  state.w_B = x.w_B;
  vehicle::TargetCommand hold;
  hold.p_W = *v.hold_point_W;
  const vehicle::ThrustRateCommand held = v.failsafe.Compute(state, hold).command;
  v.command = ThrustRateCommand{held.thrust, held.w_B};
}

void SimNode::DeclareSilentLost() {
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    if (!awaiting_[i]) continue;
    DeclareLost(vehicles_[i], static_cast<double>(clock_.k) * mission_.simulation.dt_ctrl,
                "no command for tick " + std::to_string(clock_.k) + " within vehicle_timeout = " +
                    std::to_string(mission_.simulation.vehicle_timeout) + " s");
  }
}

void SimNode::DeclareLongSilentLost(double t) {
  const auto now = Clock::now();
  const auto timeout = std::chrono::duration<double>(mission_.simulation.vehicle_timeout);
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    if (vehicles_[i].alive && slots_[i].tick && now - slots_[i].received > timeout) {
      DeclareLost(vehicles_[i], t, "silent for more than vehicle_timeout");
    }
  }
}

void SimNode::PublishTick(std::uint64_t k, double t, bool final_tick) {
  tick_message_.tick(k);
  tick_message_.t(t);
  tick_message_.mission_start(mission_.simulation.start_time);
  tick_message_.final_tick(final_tick);
  tick_message_.lockstep(mission_.simulation.mode == mission::ClockMode::kLockstep);
  tick_message_.sent_ns(dds_edge::MonotonicNs());
  tick_message_.live().clear();
  // Filled in place: a state's obstacle sequence keeps its capacity from tick to tick.
  auto& states = tick_message_.states();
  std::size_t n = 0;
  for (Vehicle& v : vehicles_) {
    if (!v.alive) continue;
    tick_message_.live().push_back(v.id);
    const MeasuredState m = v.sensors.Measure(v.body.state());
    if (n == states.size()) states.emplace_back();  // not after the constructor's resize
    fleet::MeasuredState& s = states[n++];
    s.vehicle_id(v.id);
    s.p_W(ToIdl(m.p_W));
    s.v_W(ToIdl(m.v_W));
    s.q_WB(ToIdl(m.q_WB));
    s.w_B(ToIdl(m.w_B));
    s.t_measured(t - static_cast<double>(m.age_ticks) * mission_.simulation.dt_ctrl);
    s.radio(v.radio);
    s.obstacles().clear();
    if (v.obstacle_sensor) {
      // Sensed from the TRUE position at the tick's time (no sensor delay on the tracks).
      const auto& tracks = v.obstacle_sensor->Sense(obstacle_field_, v.body.state().p_W, t);
      bool changed = tracks.size() != v.sensed_ids.size();
      for (std::size_t i = 0; i < tracks.size(); ++i) {
        const ObstacleTrack& track = tracks[i];
        fleet::ObstacleTrack& out = s.obstacles().emplace_back();
        out.obstacle_id(track.id);
        out.t(track.t);
        out.p_W(ToIdl(track.p_W));
        out.v_W(ToIdl(track.v_W));
        out.radius(track.radius);
        out.present(true);
        changed = changed || v.sensed_ids[i] != track.id;
      }
      if (changed) ReportSensed(v, tracks, t);  // rare: strings only then
    }
  }
  states.resize(n);  // a lost vehicle leaves the tick
  clock_.sent_at = Clock::now();
  if (!options_.drop_ticks.empty() && DropOnce(options_.drop_ticks, k, std::string::npos)) {
    spdlog::info("test fault: tick {} lost", k);
    return;
  }
  tick_writer_.Write(tick_message_);
}

void SimNode::ReportSensed(Vehicle& v, const std::vector<ObstacleTrack>& tracks, double t) {
  v.sensed_ids.clear();
  std::string ids;
  for (const ObstacleTrack& track : tracks) {
    v.sensed_ids.push_back(track.id);
    ids += (ids.empty() ? "" : ", ") + std::to_string(track.id);
  }
  const std::string detail = "vehicle " + std::to_string(v.id) + ": " + (ids.empty() ? std::string("none") : ids);
  spdlog::info("t = {:.2f} s: obstacles sensed by {}", t, detail);
  PublishEvent(t, "obstacles_sensed", detail);
}

bool SimNode::DropOnce(const std::vector<std::uint64_t>& ticks, std::uint64_t k, std::size_t index) {
  if (std::find(ticks.begin(), ticks.end(), k) == ticks.end()) return false;
  return dropped_.emplace(k, index).second;
}

void SimNode::ResendTick(Clock::time_point now) {
  if (++resent_ticks_ <= 5 || resent_ticks_ % 100 == 0) {
    spdlog::info("tick {} unanswered for {} ms: written again ({} so far)", clock_.k,
                 std::chrono::duration_cast<std::chrono::milliseconds>(now - clock_.sent_at).count(), resent_ticks_);
  }
  tick_writer_.Write(tick_message_);
  clock_.sent_at = now;
}

void SimNode::AwaitFinalAcks(std::unique_lock<std::mutex>& lock, const std::atomic<bool>& stop) {
  const auto until = Clock::now() + kFinalAckTimeout;
  while (final_acks_ < live_count_ && !stop.load()) {
    const auto now = Clock::now();
    if (now >= until) {
      spdlog::warn("{} of {} live vehicle(s) did not answer the final tick", live_count_ - final_acks_, live_count_);
      return;
    }
    if (now >= clock_.sent_at + kResendAfter) ResendTick(now);
    clock_done_.wait_until(lock, std::min(until, clock_.sent_at + kResendAfter));
  }
}

void SimNode::RecordTruth(std::uint64_t k, double t) {
  for (const Vehicle& v : vehicles_) {
    const RigidBodyState& x = v.body.state();
    fleet::TrueState s;
    s.tick(k);
    s.t(t);
    s.vehicle_id(v.id);
    s.p_W(ToIdl(x.p_W));
    s.v_W(ToIdl(x.v_W));
    s.a_W(ToIdl(v.a_W));
    s.q_WB(ToIdl(x.q_WB));
    s.w_B(ToIdl(x.w_B));
    for (int r = 0; r < 4; ++r) s.rotor_speed()[static_cast<std::size_t>(r)] = x.rotor_speeds(r);
    s.alive(v.alive);
    s.has_guidance(v.alive && v.guidance.has_value());
    if (s.has_guidance()) s.guidance(*v.guidance);
    truth_message_.states().push_back(s);
  }
  if (!obstacle_field_.empty()) {
    obstacle_field_.PresentAt(t, &obstacle_states_);
    for (const ObstacleState& o : obstacle_states_) {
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
      truth_message_.states().size() + vehicles_.size() > kTruthBatchCapacity ||
      truth_message_.obstacles().size() + obstacle_field_.size() > kTruthObstacleCapacity) {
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

void SimNode::PublishEvent(double t, const std::string& event, const std::string& detail) {
  fleet::Event message;
  message.t(t);
  message.source("sim");
  message.event(event);
  message.detail(detail.substr(0, 500));
  event_writer_.Write(message);
}

int SimNode::Run(const std::atomic<bool>& stop) {
  const auto& sim = mission_.simulation;
  const bool lockstep = sim.mode == mission::ClockMode::kLockstep;
  if (!WaitUntilReady(stop)) {
    if (rejoin_ && !stop.load()) return dds_edge::kExitRejoin;
    PublishEvent(-1.0, "run_end", stop.load() ? "interrupted before start" : "could not start");
    event_writer_.WaitForAcknowledgments(std::chrono::seconds(2));
    return stop.load() ? 130 : 1;
  }
  // The start-up readers are not needed in flight (one thread less on the lockstep path), but a
  // late vehicle's readiness is (late_vehicles: proceed).
  bool late = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    late = late_count_ > 0;
  }
  if (!late) status_reader_.reset();
  event_reader_.reset();
  double plan_duration = 0.0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, d] : plan_durations_) plan_duration = std::max(plan_duration, d);
  }
  const double duration = sim.duration.value_or(sim.start_time + plan_duration + sim.end_margin);
  const auto ticks = static_cast<std::uint64_t>(std::llround(duration / sim.dt_ctrl));
  spdlog::info("run starts: {} vehicle(s), {} mode, {:.2f} s ({} ticks of {} s, physics {} s)", live_count_,
               lockstep ? "lockstep" : "realtime", duration, ticks, sim.dt_ctrl, sim.dt_phys);
  PublishEvent(0.0, "run_start", std::to_string(live_count_) + " vehicles, " + (lockstep ? "lockstep" : "realtime") +
                                     ", duration " + std::to_string(duration) + " s");

  std::uint64_t k = 0;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    clock_.ticks = ticks;
    clock_.duration = duration;
    // Realtime: every applied command's age is kept; reserved here, not grown on the tick path.
    if (!lockstep) command_ages_.reserve(std::min<std::size_t>(kMaxAgeSamples, ticks * vehicles_.size()));
    clock_.wall_start = Clock::now();
    clock_.next_progress = clock_.wall_start + std::chrono::seconds(1);
    if (lockstep) {
      // Event-driven: the last command of a tick ends it (OnCommand); this thread only watches
      // for silent vehicles.
      BeginTick();
      while (!clock_.finished && !stop.load()) {
        const auto now = Clock::now();
        if (clock_.paused) {
          if (now < clock_.due) {
            clock_done_.wait_until(lock, std::min(clock_.due, now + kPollPeriod));
          } else {
            clock_.paused = false;
            BeginTick();
          }
          continue;
        }
        if (awaited_count_ > 0 && now >= clock_.deadline) {
          DeclareSilentLost();
          EndTick();
          continue;
        }
        if (awaited_count_ > 0 && now >= clock_.sent_at + kResendAfter) ResendTick(now);
        clock_done_.wait_until(lock, std::min({clock_.deadline, clock_.sent_at + kResendAfter, now + kPollPeriod}));
      }
    } else {
      while (!clock_.finished && !stop.load()) {
        BeginTick();
        const double t = static_cast<double>(clock_.k) * sim.dt_ctrl;
        lock.unlock();
        const auto due = clock_.wall_start + std::chrono::duration_cast<Clock::duration>(
                                                   std::chrono::duration<double>(t + sim.dt_ctrl));
        std::this_thread::sleep_until(due);
        lock.lock();
        // A tick that ends more than one period after its due time: this loop itself is late.
        if (Clock::now() - due > std::chrono::duration<double>(sim.dt_ctrl)) ++late_ticks_;
        DeclareLongSilentLost(t);
        EndTick();
      }
    }
    clock_.finished = true;  // also when stopped: a late command must not end a tick now
    k = clock_.k;
  }
  const auto wall_end = Clock::now();
  const auto wall_start = clock_.wall_start;
  const auto steady_wall_start = clock_.steady_wall_start;
  const std::uint64_t steady_tick = clock_.steady_tick;
  const double t_end = static_cast<double>(k) * sim.dt_ctrl;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    for (Vehicle& v : vehicles_) v.guidance.reset();  // nobody answers the final tick
    RecordTruth(k, t_end);
    FlushTruth();
    final_tick_ = k;
    PublishTick(k, t_end, true);
    AwaitFinalAcks(lock, stop);
  }
  const bool interrupted = stop.load();
  PublishEvent(t_end, "run_end", interrupted ? "interrupted" : "completed");

  const double wall = std::chrono::duration<double>(wall_end - wall_start).count();
  double rtf = t_end / std::max(wall, 1e-9);
  double steady_sim = t_end, steady_wall = wall;
  if (steady_wall_start && k > steady_tick) {
    steady_sim = static_cast<double>(k - steady_tick) * sim.dt_ctrl;
    steady_wall = std::chrono::duration<double>(wall_end - *steady_wall_start).count();
    rtf = steady_sim / std::max(steady_wall, 1e-9);
  }
  spdlog::info("run {}: t = {:.2f} s in {:.2f} s wall; steady real-time factor {:.1f}x; vehicles alive {}/{}",
               interrupted ? "interrupted" : "ends", t_end, wall, rtf, live_count_, vehicles_.size());
  const std::uint64_t refused = command_reader_.rejected() + command_rejections_.count() + trajectory_reader_.rejected();
  if (refused > 0) {
    spdlog::warn("samples refused: {} commands by the validator and {} by the command checks, {} trajectories",
                 command_reader_.rejected(), command_rejections_.count(), trajectory_reader_.rejected());
  }
  WriteStats(rtf, steady_sim, steady_wall);
  truth_writer_.WaitForAcknowledgments(std::chrono::seconds(5));
  event_writer_.WaitForAcknowledgments(std::chrono::seconds(5));
  tick_writer_.WaitForAcknowledgments(std::chrono::seconds(2));
  return interrupted ? 130 : 0;
}

void SimNode::WriteStats(double rtf, double sim_seconds, double wall_seconds) const {
  if (!options_.stats_file) return;
  nlohmann::json stats = {{"vehicles", vehicles_.size()},
                          {"vehicles_alive", live_count_},
                          {"dt_ctrl", mission_.simulation.dt_ctrl},
                          {"dt_phys", mission_.simulation.dt_phys},
                          {"steady_sim_seconds", sim_seconds},
                          {"steady_wall_seconds", wall_seconds},
                          {"real_time_factor", rtf},
                          {"overrun_budget", mission_.simulation.OverrunBudget()},
                          {"overruns", overruns_},
                          {"held_vehicle_ticks", held_ticks_},
                          {"late_ticks", late_ticks_},
                          {"resent_ticks", resent_ticks_}};
  nlohmann::json per_vehicle = nlohmann::json::object();
  for (const Vehicle& v : vehicles_) per_vehicle[std::to_string(v.id)] = v.overruns;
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

}  // namespace fleet::sim
