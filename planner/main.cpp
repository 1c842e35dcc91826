// fleet_planner: the ground planner — loads or solves the mission's plan, exports and publishes it.
#include <iostream>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "idl/transport/domain.hpp"
#include "idl/transport/participant.hpp"
#include "idl/transport/process.hpp"
#include "idl/transport/run_identity.hpp"
#include "config/loader/mission.hpp"
#include "config/loader/plan_file.hpp"
#include "planner/dds/plan_publisher.hpp"
#include "planner/solver/mission_solver.hpp"

namespace {

/// Exit status of bad input (a command-line error; a malformed file, and any other error, is 1 too)
/// and of a mission that has no feasible plan.
constexpr int kExitBadInput = 1;
constexpr int kExitInfeasible = 2;

/// The plan of the mission: mission.plan when given (checked against the mission), else solved.
fleet::mission::FleetPlan ObtainPlan(const fleet::mission::Mission& mission, int threads) {
  if (!mission.plan) {
    fleet::planner::SolverOptions options;
    options.threads = threads;
    options.progress = [](const std::string& line) { spdlog::info("{}", line); };
    spdlog::info("solving {} ({} vehicles, {} deconfliction, cost {})", mission.file.string(), mission.vehicles.size(),
                 fleet::mission::ToString(mission.deconfliction), fleet::mission::ToString(mission.cost));
    fleet::mission::FleetPlan plan = fleet::planner::SolveMission(mission, options);
    spdlog::info("solve: status {} in {:.3f} s; min separation {:.3f} m (E_d {} m){}",
                 fleet::mission::ToString(plan.status), plan.solve_time_s, plan.min_separation, mission.E_d,
                 plan.message.empty() ? "" : "; " + plan.message);
    return plan;
  }
  fleet::mission::FleetPlan plan = fleet::mission::ReadPlan(*mission.plan);
  const auto problems = fleet::mission::CheckPlanAgainstMission(plan, mission);
  if (!problems.empty()) {
    std::string all;
    for (const auto& p : problems) all += "\n  - " + p;
    throw fleet::mission::PlanError(mission.plan->string() + " does not fit " + mission.file.string() + ":" + all);
  }
  spdlog::info("loaded plan {} ({} vehicles, status {})", mission.plan->string(), plan.vehicles.size(),
               fleet::mission::ToString(plan.status));
  return plan;
}

bool Flyable(fleet::mission::PlanStatus status) {
  return status == fleet::mission::PlanStatus::kOptimal || status == fleet::mission::PlanStatus::kFeasible;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fleet_planner: cooperative trajectory generation for a fleet"};
  std::string mission_file;
  std::optional<std::string> export_file;
  std::optional<int> domain;
  bool no_publish = false;
  bool list_vehicles = false;
  bool print_pki = false;
  bool print_dds_profile = false;
  bool print_mission_hash = false;
  bool print_clock_mode = false;
  std::string log_level = "info";
  int threads = fleet::planner::SolverOptions{}.threads;
  app.add_option("--mission", mission_file, "mission file (YAML)")->required()->check(CLI::ExistingFile);
  app.add_option("--export", export_file, "write the plan (fleet-plan/1 JSON) to this file");
  app.add_flag("--no-publish", no_publish, "do not publish over DDS; exit after the plan is made");
  app.footer("Exit status: 0 plan made (and served until SIGINT/SIGTERM), or --help/--version; 1 bad input "
             "(a command-line error, a missing or malformed file) or error; 2 infeasible.");
  app.add_flag("--list-vehicles", list_vehicles, "validate the mission, print its vehicle ids and exit");
  app.add_flag("--print-security-pki", print_pki,
               "validate the mission, print its security.pki directory (nothing without one) and exit");
  app.add_flag("--print-dds-profile", print_dds_profile,
               "validate the mission, print its dds.profile set (nothing without one) and exit");
  app.add_flag("--print-mission-hash", print_mission_hash,
               "validate the mission, print its hash (the first part of a run identity) and exit");
  app.add_flag("--print-clock-mode", print_clock_mode,
               "validate the mission, print its simulation.mode (lockstep or realtime) and exit");
  app.add_option("--domain", domain, "DDS domain id (default: $FLEET_DOMAIN, else 0)");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off");
  app.add_option("--threads", threads, "threads that evaluate the solver's rows (the plan is the same for any count)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  if (const int rc = fleet::dds_edge::ParseCommandLine(app, argc, argv, kExitBadInput); rc >= 0) return rc;

  try {
    fleet::dds_edge::InitLogging("planner", log_level);
    fleet::dds_edge::InstallStopHandlers();
    const fleet::mission::Mission mission = fleet::mission::LoadMission(mission_file);
    if (list_vehicles) {
      for (const auto& v : mission.vehicles) std::cout << v.id << "\n";
      return 0;
    }
    if (print_pki) {
      if (mission.security_pki) std::cout << mission.security_pki->string() << "\n";
      return 0;
    }
    if (print_mission_hash) {
      std::cout << fleet::dds_edge::MissionHash(mission_file) << "\n";
      return 0;
    }
    if (print_clock_mode) {
      std::cout << fleet::mission::ToString(mission.simulation.mode) << "\n";
      return 0;
    }
    if (print_dds_profile) {
      if (mission.dds_profile) std::cout << *mission.dds_profile << "\n";
      return 0;
    }
    const fleet::mission::FleetPlan plan = ObtainPlan(mission, threads);
    if (export_file) {
      fleet::mission::WritePlan(plan, *export_file);
      spdlog::info("plan written to {}", *export_file);
    }
    if (!Flyable(plan.status)) {
      // Never publish a plan that did not pass the exact re-check: vehicles keep hovering.
      spdlog::error("no plan to fly: status {}: {}", fleet::mission::ToString(plan.status), plan.message);
      return plan.status == fleet::mission::PlanStatus::kInfeasible ? kExitInfeasible : 1;
    }
    if (no_publish) return 0;
    std::vector<std::uint16_t> ids;
    for (const auto& v : mission.vehicles) ids.push_back(v.id);
    const std::set<std::string> fleet_names = fleet::dds_edge::FleetParticipantNames(ids, false);
    for (int attempt = 1;; ++attempt) {
      // Made again (and the plan published again, the same plan id) when a DDS-Security handshake hangs.
      fleet::planner::PlanPublisher publisher(fleet::dds_edge::ResolveDomainId(domain), mission.security_pki);
      publisher.Publish(plan, 1);
      if (!publisher.Serve(fleet::dds_edge::StopRequested(), fleet_names)) return 0;
      if (attempt >= fleet::dds_edge::kMaxRejoins) {
        spdlog::error("DDS-Security: handshakes still hang after {} attempts", attempt);
        return 1;
      }
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
