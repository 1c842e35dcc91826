#include "simulator/viewer/live_feed.hpp"

#include <chrono>

#include <spdlog/spdlog.h>

#include "config/loader/plan_file.hpp"
#include "idl/transport/conversions.hpp"
#include "idl/transport/validate.hpp"
#include "idl/transport/run_identity.hpp"

namespace fleet::view {

namespace {

// The recorded topics and the events, read BEST_EFFORT: the "lockstep" kind's reader (BEST_EFFORT,
// VOLATILE, KEEP_LAST 16, no multicast) on the same topic names (live_feed.hpp says why).
constexpr dds_edge::TopicInfo kTruthView{dds_edge::kSimTruthTopic.name, dds_edge::QosKind::kLockstep};
constexpr dds_edge::TopicInfo kReplanView{dds_edge::kReplanTopic.name, dds_edge::QosKind::kLockstep};
constexpr dds_edge::TopicInfo kEventView{dds_edge::kEventTopic.name, dds_edge::QosKind::kLockstep};

}  // namespace

// How long each look for the mission's run listens to discovery (a stop waits for it at most).
constexpr std::chrono::milliseconds kRunSearch{2000};

std::optional<std::string> WaitForRun(int domain_id, const std::string& mission_file,
                                      const std::optional<std::string>& run, const std::atomic<bool>& stop) {
  if (run || !dds_edge::ProcessRun().empty()) {
    return dds_edge::JoinRun(domain_id, dds_edge::Identity{}, mission_file, run, std::chrono::milliseconds(0));
  }
  const std::string hash = dds_edge::MissionHash(mission_file);
  bool said = false;
  while (!stop.load()) {
    std::vector<std::string> runs;
    for (const std::string& r : dds_edge::FindRuns(domain_id, dds_edge::Identity{}, hash, kRunSearch)) {
      if (dds_edge::MissionHashOfRun(r) == hash) runs.push_back(r);
    }
    if (runs.size() == 1) {
      dds_edge::SetProcessRun(runs.front());
      return runs.front();
    }
    if (runs.size() > 1) {
      std::string seen;
      for (const std::string& r : runs) seen += (seen.empty() ? "" : ", ") + r;
      throw dds_edge::DdsError("several runs of mission " + mission_file + " on DDS domain " + std::to_string(domain_id) +
                               ": " + seen + "; choose one with --run ID (run_mission.sh prints it)");
    }
    if (!said) {
      spdlog::info("waiting for a run of mission {} (hash {}) on DDS domain {}", mission_file, hash, domain_id);
      said = true;
    }
  }
  return std::nullopt;
}

LiveFeed::LiveFeed(const mission::Mission& mission, int domain_id, ViewModel& model, std::mutex& mutex)
    : mission_(mission),
      model_(model),
      mutex_(mutex),
      // No identity: no partition of its own (it writes nothing) and no DDS-Security credentials.
      participant_(domain_id, "viewer"),
      truth_reader_(participant_, kTruthView, dds_edge::FromRole<fleet::SimTruth>(dds_edge::kSimIdentity),
                    [this](const fleet::SimTruth& m) { return CheckTruth(m); },
                    [this](const fleet::SimTruth& m) { OnTruth(m); }),
      trajectory_reader_(participant_, dds_edge::kTrajectoryTopic,
                         dds_edge::FromRole<fleet::Trajectory>(dds_edge::kPlannerIdentity),
                         [this](const fleet::Trajectory& m) { return CheckPlan(m); },
                         [this](const fleet::Trajectory& m) { OnPlan(m, false); }),
      replan_reader_(participant_, kReplanView, dds_edge::FromVehicles<fleet::Trajectory>(),
                     [this](const fleet::Trajectory& m) { return CheckPlan(m); },
                     [this](const fleet::Trajectory& m) { OnPlan(m, true); }),
      event_reader_(participant_, kEventView,
                    dds_edge::EventsFrom({dds_edge::kPlannerIdentity, dds_edge::kSimIdentity, dds_edge::kRecorderIdentity,
                                          dds_edge::kFaultToolIdentity, dds_edge::kGroundIdentity,
                                          dds_edge::kAnyVehiclePartition}),
                    dds_edge::ValidateSample<fleet::Event>, [this](const fleet::Event& m) { OnEvent(m); }) {
  for (const mission::VehicleSpec& v : mission_.vehicles) vehicles_.insert(v.id);
  for (const mission::ObstacleSpec& o : mission_.obstacles) obstacles_.insert(o.id);
  participant_.Enable();
}

std::uint64_t LiveFeed::rejected() const {
  return truth_reader_.rejected() + trajectory_reader_.rejected() + replan_reader_.rejected() +
         event_reader_.rejected();
}

std::optional<std::string> LiveFeed::CheckTruth(const fleet::SimTruth& m) const {
  if (auto why = dds_edge::Validate(m)) return why;
  for (const fleet::TrueState& s : m.states()) {
    if (vehicles_.count(s.vehicle_id()) == 0) return "vehicle " + std::to_string(s.vehicle_id()) + " is not the mission's";
  }
  for (const fleet::ObstacleTruth& o : m.obstacles()) {
    if (obstacles_.count(o.obstacle_id()) == 0) {
      return "obstacle " + std::to_string(o.obstacle_id()) + " is not the mission's";
    }
  }
  return std::nullopt;
}

std::optional<std::string> LiveFeed::CheckPlan(const fleet::Trajectory& m) const {
  if (auto why = dds_edge::Validate(m)) return why;
  return mission::CheckReceivedPlan(dds_edge::ToVehiclePlan(m), mission_);
}

void LiveFeed::OnTruth(const fleet::SimTruth& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const fleet::TrueState& s : m.states()) {
    model_.AddState({s.t(), s.vehicle_id(), dds_edge::ToEigen(s.p_W()), dds_edge::ToEigen(s.v_W()), s.alive()});
    if (s.has_guidance()) {
      const fleet::GuidanceRecord& g = s.guidance();
      model_.AddGuidance({g.t(), s.vehicle_id(), g.gamma(), g.gamma_dot(), g.plan_id(), dds_edge::ModeName(g.mode())});
    }
  }
  if (!m.obstacles().empty()) {
    // The batch's newest tick (obstacles come in tick order).
    const double t = m.obstacles().back().t();
    std::vector<ObstacleSample> present;
    for (const fleet::ObstacleTruth& o : m.obstacles()) {
      if (o.t() == t) present.push_back({o.t(), o.obstacle_id(), dds_edge::ToEigen(o.p_W()), o.radius()});
    }
    model_.SetObstacles(t, std::move(present));
  }
}

void LiveFeed::OnPlan(const fleet::Trajectory& m, bool replan) {
  // Sampled outside the lock (a few hundred evaluations).
  std::vector<Eigen::Vector3d> points = SamplePath(dds_edge::ToCore(m));
  std::lock_guard<std::mutex> lock(mutex_);
  model_.SetPath(m.vehicle_id(), m.plan_id(), replan, std::move(points), model_.t());
}

void LiveFeed::OnEvent(const fleet::Event& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  model_.AddEvent({m.t(), m.source().to_string(), m.event().to_string(), m.detail().to_string()});
  if (m.source() == "sim" && m.event() == "run_end") model_.SetFinished(true);
  if (m.source() == "sim" && m.event() == "run_start") model_.SetFinished(false);
}

}  // namespace fleet::view
