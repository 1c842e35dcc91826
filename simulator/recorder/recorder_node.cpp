#include "simulator/recorder/recorder_node.hpp"

#include <chrono>
#include <fstream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "idl/transport/conversions.hpp"
#include "idl/transport/validate.hpp"

namespace fleet::sim {

namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kDrainPeriod = std::chrono::milliseconds(20);
constexpr auto kFlushPeriod = std::chrono::milliseconds(500);   // "flushed at least once a second"
constexpr auto kGraceAfterEnd = std::chrono::milliseconds(1500);  // late rows from other writers

/// A CSV field, quoted when it holds a comma, quote or newline.
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += (c == '"') ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return quoted + "\"";
}

std::optional<std::uint16_t> LostVehicleId(const std::string& detail) {
  // Sim detail: "vehicle <id>: <reason>".
  unsigned id = 0;
  if (std::sscanf(detail.c_str(), "vehicle %u", &id) == 1 && id > 0 && id <= 65535) return static_cast<std::uint16_t>(id);
  return std::nullopt;
}

}  // namespace

RecorderNode::RecorderNode(const mission::Mission& mission, const std::filesystem::path& run_dir, int domain_id)
    : mission_(mission),
      run_dir_(run_dir),
      summary_(mission),
      filter_(mission),
      states_(Open("states.csv", "t,id,px,py,pz,vx,vy,vz,qw,qx,qy,qz,wx,wy,wz,ax,ay,az,alive")),
      guidance_(Open("guidance.csv", "t,id,gamma,gamma_dot,gamma_dot_d,pcx,pcy,pcz,vcx,vcy,vcz,mode,path_error,plan_id,"
                          "gamma_ddot,neighbours")),
      events_(Open("events.csv", "t,source,event,detail")),
      obstacles_(Open("obstacles.csv", "t,id,px,py,pz,radius,vx,vy,vz")),
      participant_(domain_id, "recorder", dds_edge::ParticipantRole::kMain,
                   dds_edge::Identity(dds_edge::kRecorderIdentity, mission.security_pki)),
      event_writer_(participant_, dds_edge::kEventTopic),
      truth_reader_(participant_, dds_edge::kSimTruthTopic, dds_edge::FromRole<fleet::SimTruth>(dds_edge::kSimIdentity),
                    [this](const fleet::SimTruth& m) { return CheckTruth(m); },
                    [this](const fleet::SimTruth& m) {
                      std::lock_guard<std::mutex> lock(mutex_);
                      truth_queue_.push_back(m);
                    }),
      event_reader_(participant_, dds_edge::kEventTopic,
                    dds_edge::EventsFrom({dds_edge::kPlannerIdentity, dds_edge::kSimIdentity, dds_edge::kRecorderIdentity,
                                          dds_edge::kFaultToolIdentity, dds_edge::kGroundIdentity,
                                          dds_edge::kAnyVehiclePartition}),
                    dds_edge::ValidateSample<fleet::Event>,
                    [this](const fleet::Event& m) {
                      std::lock_guard<std::mutex> lock(mutex_);
                      event_queue_.push_back(m);
                      if (m.source() == "sim" && m.event() == "run_start") run_started_ = true;
                      if (m.source() == "sim" && m.event() == "run_end") {
                        run_end_ = m.t();
                        run_completed_ = m.detail() == "completed";
                      }
                    }),
      trajectory_reader_(participant_, dds_edge::kTrajectoryTopic,
                         dds_edge::FromRole<fleet::Trajectory>(dds_edge::kPlannerIdentity),
                         [this](const fleet::Trajectory& m) { return CheckPlan(m); },
                         [this](const fleet::Trajectory& m) {
                           ReceivedPlan plan = FromMessage(m, false);
                           std::lock_guard<std::mutex> lock(mutex_);
                           plan_queue_.push_back(std::move(plan));
                         }),
      replan_reader_(participant_, dds_edge::kReplanTopic, dds_edge::FromVehicles<fleet::Trajectory>(),
                     [this](const fleet::Trajectory& m) { return CheckPlan(m); },
                     [this](const fleet::Trajectory& m) {
                       ReceivedPlan plan = FromMessage(m, true);
                       std::lock_guard<std::mutex> lock(mutex_);
                       plan_queue_.push_back(std::move(plan));
                     }) {
  try {
    mcap_ = std::make_unique<RunMcap>(run_dir_ / "run.mcap", mission_);
  } catch (const std::exception& e) {
    spdlog::error("run.mcap: {}; the run is recorded without it", e.what());
  }
  participant_.Enable();  // joins the domain with its writers and readers
}

std::optional<std::string> RecorderNode::CheckTruth(const fleet::SimTruth& m) const {
  if (auto why = dds_edge::Validate(m)) return why;
  for (std::size_t i = 0; i < m.states().size(); ++i) {
    if (auto why = filter_.CheckVehicle(m.states()[i].vehicle_id())) return "states[" + std::to_string(i) + "]: " + *why;
  }
  for (std::size_t i = 0; i < m.obstacles().size(); ++i) {
    if (auto why = filter_.CheckObstacle(m.obstacles()[i].obstacle_id())) {
      return "obstacles[" + std::to_string(i) + "]: " + *why;
    }
  }
  return std::nullopt;
}

std::optional<std::string> RecorderNode::CheckPlan(const fleet::Trajectory& m) const {
  if (auto why = dds_edge::Validate(m)) return why;
  return mission::CheckReceivedPlan(dds_edge::ToVehiclePlan(m), mission_);
}

RecorderNode::ReceivedPlan RecorderNode::FromMessage(const fleet::Trajectory& m, bool replan) {
  ReceivedPlan plan;
  plan.id = m.vehicle_id();
  plan.plan_id = m.plan_id();
  plan.trajectory = dds_edge::ToCore(m);
  plan.limits.v_d_max = m.v_d_max();
  plan.limits.a_d_max = m.a_d_max();
  plan.replan = replan;
  plan.message = m;
  return plan;
}

void RecorderNode::WriteReplan(const ReceivedPlan& plan) {
  mission::FleetPlan fleet_plan;
  fleet_plan.status = mission::PlanStatus::kFeasible;
  fleet_plan.deconfliction = mission_.deconfliction;
  ++replans_written_;
  // Named by the tick the detour applies from (the message's plan_id), so a lockstep run names
  // its files the same way every time; two replans at one tick share the file (written again).
  auto& replanned = replanned_at_[plan.plan_id];
  replanned.insert(plan.id);
  std::string who;
  for (const std::uint16_t id : replanned) who += (who.empty() ? "" : ", ") + std::to_string(id);
  fleet_plan.message = "replan at tick " + std::to_string(plan.plan_id) + ": vehicle " + who +
                       " (detours), the other vehicles' plans unchanged";
  for (const mission::VehicleSpec& v : mission_.vehicles) {
    const auto it = flown_.find(v.id);
    if (it != flown_.end()) fleet_plan.vehicles.push_back(it->second);
  }
  const std::filesystem::path file = run_dir_ / ("plan_" + std::to_string(plan.plan_id) + ".json");
  try {
    mission::WritePlan(fleet_plan, file);
    spdlog::info("{}: {}", file.string(), fleet_plan.message);
  } catch (const std::exception& e) {
    spdlog::error("cannot write {}: {}", file.string(), e.what());
  }
}

RecorderNode::~RecorderNode() {
  for (File* f : {&states_, &guidance_, &events_, &obstacles_}) {
    if (f->handle != nullptr) std::fclose(f->handle);
  }
}

RecorderNode::File RecorderNode::Open(const char* name, const char* header) {
  std::filesystem::create_directories(run_dir_);
  File file{std::fopen((run_dir_ / name).c_str(), "w"), run_dir_ / name};
  if (file.handle == nullptr) throw std::runtime_error("cannot write " + file.path.string());
  // A large buffer: one write(2) per hundreds of rows (the file is flushed once a second anyway).
  std::setvbuf(file.handle, nullptr, _IOFBF, std::size_t{1} << 20);
  std::fprintf(file.handle, "%s\n", header);
  return file;
}

void RecorderNode::WriteEvent(double t, const std::string& source, const std::string& event, const std::string& detail) {
  std::fprintf(events_.handle, "%.3f,%s,%s,%s\n", t, CsvField(source).c_str(), CsvField(event).c_str(),
               CsvField(detail).c_str());
  // Flushed on every event (a few dozen per run), not every kFlushPeriod as the other files: the
  // launcher and the tests follow events.csv for readiness (run_start) and progress.
  std::fflush(events_.handle);
}

void RecorderNode::WriteGuidance(std::uint16_t id, const fleet::GuidanceRecord& g) {
  const auto& pc = g.p_c();
  const auto& vc = g.v_c();
  // neighbours: the ids whose γ_j entered this tick's law, joined by ';' (a CSV field).
  WriteRow(guidance_.handle, "{:.3f},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{},{:.6f},{},{:.6f},{}\n",
           g.t(), id, g.gamma(), g.gamma_dot(), g.gamma_dot_d(), pc.x(), pc.y(), pc.z(), vc.x(), vc.y(), vc.z(),
           dds_edge::ModeName(g.mode()), g.path_error(), g.plan_id(), g.gamma_ddot(), fmt::join(g.neighbours_used(), ";"));
  GuidanceRow row;
  row.tick = g.tick();
  row.t = g.t();
  row.id = id;
  row.gamma = g.gamma();
  row.gamma_dot = g.gamma_dot();
  row.gamma_ddot = g.gamma_ddot();
  row.p_c_W = dds_edge::ToEigen(pc);
  row.following =
      g.mode() == fleet::MODE_FOLLOWING || g.mode() == fleet::MODE_BRAKING || g.mode() == fleet::MODE_HOLDING;
  row.neighbours_used.assign(g.neighbours_used().begin(), g.neighbours_used().end());
  summary_.AddGuidance(row);
}

void RecorderNode::Drain() {
  std::vector<fleet::SimTruth> truths;
  std::vector<fleet::Event> events;
  std::vector<ReceivedPlan> plans;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    truths.swap(truth_queue_);
    events.swap(event_queue_);
    plans.swap(plan_queue_);
  }
  if (!truths.empty()) last_truth_ = Clock::now();
  for (ReceivedPlan& plan : plans) {
    ToMcap([&](RunMcap& f) { f.Plan(plan.message, plan.replan, plan.trajectory); });
    mission::VehiclePlan flown{plan.id, plan.limits, plan.trajectory.segments(), plan.trajectory.detours()};
    if (plan.replan) {
      // A vehicle's detour: the trajectory it flies from now; the figures follow it.
      flown_[plan.id] = std::move(flown);
      WriteReplan(plan);
      summary_.SetTrajectory(plan.id, std::move(plan.trajectory), RunSummary::PlanOrigin::kReplan, plan.plan_id);
      continue;
    }
    // Keep the newest plan per vehicle (TRANSIENT_LOCAL may deliver an older one late).
    const auto known = plan_ids_.find(plan.id);
    if (known != plan_ids_.end() && known->second >= plan.plan_id) continue;
    plan_ids_[plan.id] = plan.plan_id;
    flown_[plan.id] = std::move(flown);
    summary_.SetTrajectory(plan.id, std::move(plan.trajectory));
  }
  for (const fleet::SimTruth& m : truths) {
    ToMcap([&](RunMcap& f) { f.Truth(m); });
    for (const fleet::TrueState& s : m.states()) {
      const auto& p = s.p_W(); const auto& v = s.v_W(); const auto& q = s.q_WB(); const auto& w = s.w_B(); const auto& a = s.a_W();
      WriteRow(states_.handle,
               "{:.3f},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.5f},"
               "{:.5f},{:.5f},{}\n",
               s.t(), s.vehicle_id(), p.x(), p.y(), p.z(), v.x(), v.y(), v.z(), q.w(), q.x(), q.y(), q.z(), w.x(), w.y(),
               w.z(), a.x(), a.y(), a.z(), s.alive() ? 1 : 0);
      summary_.AddTruth(TruthRow{s.tick(), s.t(), s.vehicle_id(), dds_edge::ToEigen(p), dds_edge::ToEigen(v),
                                 dds_edge::ToEigen(a), s.alive()});
      if (s.has_guidance()) WriteGuidance(s.vehicle_id(), s.guidance());
    }
    // The obstacles' true states at the same (recorded) ticks: one row per obstacle present.
    for (const fleet::ObstacleTruth& o : m.obstacles()) {
      const auto& p = o.p_W(); const auto& v = o.v_W();
      WriteRow(obstacles_.handle, "{:.3f},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}\n", o.t(), o.obstacle_id(),
               p.x(), p.y(), p.z(), o.radius(), v.x(), v.y(), v.z());
      summary_.AddObstacle(ObstacleRow{o.tick(), o.t(), o.obstacle_id(), dds_edge::ToEigen(p), dds_edge::ToEigen(v),
                                       o.radius()});
    }
  }
  for (const fleet::Event& e : events) {
    if (e.source() == "recorder" && e.event() == "recorder_ready") {
      if (ready_logged_) continue;  // repeated until the run starts
      ready_logged_ = true;
    }
    WriteEvent(e.t(), e.source().to_string(), e.event().to_string(), e.detail().to_string());
    ToMcap([&](RunMcap& f) { f.Event(e); });
    if (e.event() == "vehicle_lost") {
      if (const auto id = LostVehicleId(e.detail().to_string())) summary_.AddLost(*id, e.t());
    }
  }
}

int RecorderNode::Run(const std::atomic<bool>& stop) {
  spdlog::info("recording into {}", run_dir_.string());
  const nlohmann::json network = summary_.NetworkReport();
  if (network.contains("pe_mu")) {
    spdlog::info("network: PE-like connectivity (Eq. 23) mu = {:.4f} over T = {:.3f} s, loss {}, delay {} ticks; "
                 "guaranteed coordination rate {:.4f} 1/s", network["pe_mu"].get<double>(),
                 network["pe_window_T"].get<double>(), mission_.network.loss, mission_.network.delay_ticks,
                 network["guaranteed_rate"].get<double>());
  }
  auto next_flush = Clock::now() + kFlushPeriod;
  std::optional<Clock::time_point> end_seen;
  std::vector<std::uint16_t> ids;
  for (const mission::VehicleSpec& v : mission_.vehicles) ids.push_back(v.id);
  const std::set<std::string> fleet = dds_edge::FleetParticipantNames(ids, false);
  std::vector<std::string> vehicle_names;
  for (const std::uint16_t id : ids) vehicle_names.push_back(dds_edge::VehicleParticipantName(id));
  std::vector<std::string> event_names = vehicle_names;
  event_names.push_back(dds_edge::kSimParticipantName);
  while (!stop.load()) {
    std::this_thread::sleep_for(kDrainPeriod);
    Drain();
    bool started = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      started = run_started_;
    }
    if (!started) {
      if (const auto stuck = participant_.StuckHandshakes(fleet); !stuck.empty()) {
        spdlog::warn("DDS-Security: the handshake with {} hangs (Fast DDS 2.9.1); joining the domain again",
                     stuck.front());
        return dds_edge::kExitRejoin;
      }
    }
    // Ready once it holds every plan and its readers are matched to every vehicle's replan writer
    // and to the event writers of every vehicle and of the simulator, by participant name (a
    // count would also count a stranger with a vehicle's rights). With DDS-Security a reader can
    // stay unmatched to one vehicle (a hung handshake, then rejoined above); fleet/event is
    // TRANSIENT_LOCAL, so a writer matched later still delivers everything it wrote.
    if (!started && plan_ids_.size() == mission_.vehicles.size() && replan_reader_.unmatched(vehicle_names).empty() &&
        event_reader_.unmatched(event_names).empty()) {
      fleet::Event ready;
      ready.t(-1.0);
      ready.source("recorder");
      ready.event("recorder_ready");
      ready.detail("holds the plans of " + std::to_string(plan_ids_.size()) + " vehicle(s)");
      event_writer_.Write(ready);
    }
    const auto now = Clock::now();
    if (now >= next_flush) {
      for (File* f : {&states_, &guidance_, &events_, &obstacles_}) std::fflush(f->handle);
      next_flush = now + kFlushPeriod;
    }
    bool ended = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ended = run_end_.has_value();
    }
    if (ended && !end_seen) end_seen = now;
    if (end_seen && now - *end_seen >= kGraceAfterEnd) break;
    if (!ended && last_truth_ &&
        std::chrono::duration<double>(now - *last_truth_).count() > mission_.simulation.ClockTimeout()) {
      spdlog::error("lost the simulator's clock: no state for {:.1f} s (simulation.clock_timeout); writing the "
                    "summary of what was recorded", std::chrono::duration<double>(now - *last_truth_).count());
      WriteEvent(-1.0, "recorder", "clock_lost", "no true state for more than simulation.clock_timeout");
      break;
    }
  }
  Drain();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (run_end_) summary_.SetRunEnd(*run_end_, run_completed_);
  }
  const std::uint64_t refused =
      truth_reader_.rejected() + event_reader_.rejected() + trajectory_reader_.rejected() + replan_reader_.rejected();
  if (refused > 0) {
    spdlog::warn("samples refused: {} truth batches, {} events, {} trajectories, {} replans", truth_reader_.rejected(),
                 event_reader_.rejected(), trajectory_reader_.rejected(), replan_reader_.rejected());
  }
  if (stop.load()) WriteEvent(-1.0, "recorder", "recorder_stopped", "stopped by a signal before the run ended");
  for (File* f : {&states_, &guidance_, &events_, &obstacles_}) std::fflush(f->handle);
  ToMcap([](RunMcap& f) { f.Close(); });
  mcap_.reset();

  const auto summary_path = run_dir_ / "summary.json";
  const auto temp_path = run_dir_ / "summary.json.tmp";
  const auto summary_begin = Clock::now();
  const nlohmann::json summary = summary_.ToJson();
  spdlog::info("summary computed in {:.1f} ms",
               std::chrono::duration<double, std::milli>(Clock::now() - summary_begin).count());
  if (summary_.late_rows() > 0) {
    spdlog::warn("{} rows reached the recorder more than {} s (simulation time) behind newer ones: they are in the "
                 "CSV files but not in the summary's figures (late_rows)",
                 summary_.late_rows(), RunSummary::kFlushLag);
  }
  const nlohmann::json& n = summary["network"];
  const auto number = [](const nlohmann::json& x, const char* format) {
    return x.is_number() ? fmt::format(fmt::runtime(format), x.get<double>()) : std::string("n/a");
  };
  if (n.contains("pe_mu")) {
    spdlog::info("network: PE-like connectivity (Eq. 23) over T = {:.3f} s: configured mu = {:.4f}, measured mu = {} "
                 "(the neighbours the vehicles used, over {} s)", n["pe_window_T"].get<double>(),
                 n["pe_mu"].get<double>(), number(n["measured_mu"], "{:.4f}"), number(n["measured_interval"], "{:.2f}"));
  }
  {
    std::ofstream out(temp_path);
    out << summary.dump(2) << "\n";
    if (!out) {
      spdlog::error("cannot write {}", summary_path.string());
      return 1;
    }
  }
  std::filesystem::rename(temp_path, summary_path);
  spdlog::info("summary written to {}", summary_path.string());
  return 0;
}

}  // namespace fleet::sim
