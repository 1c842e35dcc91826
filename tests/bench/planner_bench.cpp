// Cooperative trajectory generation (Eq. 6): solve times and success rates, printed as tables.
// Figures, not assertions: the machine may be shared, so CPU time is printed beside wall time.
//
//   build/bench/planner_bench [--seeds S] [--first-seed F] [--sizes 2,3,5,8,12,16] [--costs length,time]
//                             [--deconfliction temporal|spatial] [--table1-runs R] [--pieces K] [--threads T]
//                             [--negative-curvature W]
//                             [--separation-pieces K] [--ipopt name=value ...] [--limited-memory]
//                             [--stall ITERATIONS] [--verbose]
//
// Table I: the article's transition (config/table1_transition.yaml, built here in code too), median
// over R runs for each cost. Scaling: N vehicles with goals on a line 3 m apart (speed 4 m/s,
// course 0) and starts at rest drawn in a box behind them (at least 2.5 m apart, seeded), E_d = 2 m,
// temporal deconfliction. "success" counts plans with status optimal/feasible that also pass an
// independent re-check here: CheckPlanConstraints and a dense sampling of every trajectory
// (speed, acceleration, separation, boundary conditions).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/trajectory.hpp"
#include "config/loader/mission.hpp"
#include "config/loader/plan_file.hpp"
#include "planner/solver/mission_solver.hpp"
#include "planner/solver/plan_check.hpp"

namespace {

using fleet::mission::Cost;
using fleet::mission::Deconfliction;
using fleet::mission::FleetPlan;
using fleet::mission::Mission;
using fleet::mission::PlanStatus;
using fleet::mission::VehicleSpec;

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Max(const std::vector<double>& v) { return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end()); }

VehicleSpec MakeVehicle(std::uint16_t id, const Eigen::Vector3d& start, const Eigen::Vector3d& goal) {
  VehicleSpec v;
  v.id = id;
  v.start.position = start;
  v.start.speed = 0.0;  // at rest, course free
  v.goal.position = goal;
  v.goal.speed = 4.0;
  v.goal.course_deg = 0.0;
  v.goal.flight_path_deg = 0.0;
  v.limits = {6.76, 4.28, 10.0, 12.0};
  v.initial_position = start;
  return v;
}

Mission TableOne(Cost cost) {
  Mission m;
  m.name = "table1";
  m.deconfliction = Deconfliction::kTemporal;
  m.E_d = 2.0;
  m.E = 1.0;
  m.cost = cost;
  m.vehicles = {MakeVehicle(1, {0, 2.5, 1}, {45, 60, 10}), MakeVehicle(2, {5, 5, 1}, {45, 63, 10}),
                MakeVehicle(3, {3, 1, 1}, {45, 66, 10})};
  return m;
}

// Goals on a line 3 m apart at x = 40 m, z = 10 m; starts at rest in a box x ∈ [0, 10],
// y ∈ [-2, 3N + 2], z ∈ [0.5, 2.5], at least 2.5 m apart.
Mission RandomRow(int n, unsigned seed, Cost cost, Deconfliction deconfliction) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0.0, 10.0);
  std::uniform_real_distribution<double> uy(-2.0, 3.0 * n + 2.0);
  std::uniform_real_distribution<double> uz(0.5, 2.5);
  Mission m;
  m.name = "row";
  m.deconfliction = deconfliction;
  m.E_d = 2.0;
  m.E = 1.0;
  m.cost = cost;
  std::vector<Eigen::Vector3d> starts;
  while (static_cast<int>(starts.size()) < n) {
    const Eigen::Vector3d p(ux(rng), uy(rng), uz(rng));
    bool ok = true;
    for (const auto& q : starts) ok = ok && (p - q).norm() >= 2.5;
    if (ok) starts.push_back(p);
  }
  for (int i = 0; i < n; ++i) {
    m.vehicles.push_back(MakeVehicle(static_cast<std::uint16_t>(i + 1), starts[static_cast<std::size_t>(i)],
                                     Eigen::Vector3d(40.0, 3.0 * i, 10.0)));
  }
  return m;
}

// Independent check by dense sampling (10^4 samples per segment); returns a problem or "".
std::string SampledCheck(const FleetPlan& plan, const Mission& mission) {
  constexpr int kSamples = 10000;
  constexpr double kSlack = 1e-9;  // samples are attained values: they must be within the limits
  std::vector<fleet::planner::Trajectory> trajectories;
  for (const auto& v : plan.vehicles) trajectories.emplace_back(v.segments);
  for (std::size_t i = 0; i < plan.vehicles.size(); ++i) {
    const VehicleSpec* spec = mission.FindVehicle(plan.vehicles[i].id);
    const auto& traj = trajectories[i];
    for (int k = 0; k <= kSamples; ++k) {
      const auto p = traj.Evaluate(traj.duration() * k / kSamples);
      if (p.v_W.norm() > spec->limits.v_d_max + kSlack) return "speed " + std::to_string(p.v_W.norm());
      if (p.a_W.norm() > spec->limits.a_d_max + kSlack) return "acceleration " + std::to_string(p.a_W.norm());
    }
    if ((traj.Evaluate(0.0).p_W - spec->start.position).norm() > 1e-6) return "start position";
    if (std::abs(traj.Evaluate(0.0).v_W.norm() - spec->start.speed) > 1e-6) return "start speed";
    const auto end = traj.segments().front();
    const auto goal = fleet::planner::EvaluateSegment(end, end.duration);
    if ((goal.p_W - spec->goal.position).norm() > 1e-6) return "goal position";
    if (std::abs(goal.v_W.norm() - spec->goal.speed) > 1e-6) return "goal speed";
  }
  if (mission.deconfliction == Deconfliction::kTemporal) {
    for (std::size_t i = 0; i < trajectories.size(); ++i) {
      for (std::size_t j = i + 1; j < trajectories.size(); ++j) {
        const double T = trajectories[i].duration();
        for (int k = 0; k <= kSamples; ++k) {
          const double t = T * k / kSamples;
          const double d = (trajectories[i].Evaluate(t).p_W - trajectories[j].Evaluate(t).p_W).norm();
          if (d < mission.E_d - kSlack) return "separation " + std::to_string(d);
        }
      }
    }
  }
  return "";
}

struct Outcome {
  bool success = false;
  double wall_s = 0.0;
  double cpu_s = 0.0;
  std::string status;
  std::string detail;
};

int g_pieces = 4;             // --pieces: SolverOptions::pieces
int g_threads = fleet::planner::SolverOptions{}.threads;  // --threads
std::optional<double> g_negative_curvature;  // --negative-curvature (default: the solver's per deconfliction)
int g_separation_pieces = 2;  // --separation-pieces
std::vector<std::pair<std::string, std::string>> g_ipopt;  // --ipopt name=value (repeatable)
bool g_exact_hessian = true;  // --limited-memory: Ipopt's quasi-Newton Hessian instead
int g_stall_iterations = fleet::planner::SolverOptions{}.stall_iterations;  // --stall (0: off)

Outcome Run(const Mission& m, bool verbose) {
  fleet::planner::SolverOptions options;
  options.pieces = g_pieces;
  options.threads = g_threads;
  options.negative_curvature = g_negative_curvature;
  options.separation_pieces = g_separation_pieces;
  options.ipopt_options = g_ipopt;
  options.exact_hessian = g_exact_hessian;
  options.stall_iterations = g_stall_iterations;
  if (verbose) options.progress = [](const std::string& line) { std::printf("      %s\n", line.c_str()); };
  const double cpu0 = CpuSeconds();
  const auto w0 = std::chrono::steady_clock::now();
  const FleetPlan plan = fleet::planner::SolveMission(m, options);
  Outcome o;
  o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  o.cpu_s = CpuSeconds() - cpu0;
  o.status = fleet::mission::ToString(plan.status);
  const bool planned = plan.status == PlanStatus::kOptimal || plan.status == PlanStatus::kFeasible;
  if (!planned) {
    o.detail = plan.message;
    return o;
  }
  const auto violations = fleet::planner::CheckPlanConstraints(plan, m);
  const std::string sampled = SampledCheck(plan, m);
  o.success = violations.empty() && sampled.empty();
  if (!violations.empty()) o.detail = "re-check: " + violations.front();
  if (!sampled.empty()) o.detail += " sampled: " + sampled;
  return o;
}

std::vector<int> ParseList(const std::string& text) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(std::atoi(item.c_str()));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 10;
  int first_seed = 0;  // seeds F … F + S − 1: one case again (with --verbose, --ipopt print_level=5)
  int table1_runs = 11;
  std::vector<int> sizes = {2, 3, 5, 8, 12, 16};
  std::vector<Cost> costs = {Cost::kLength, Cost::kTime};
  Deconfliction deconfliction = Deconfliction::kTemporal;
  bool verbose = false;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    const auto next = [&]() { return a + 1 < argc ? std::string(argv[++a]) : std::string(); };
    if (arg == "--seeds") seeds = std::atoi(next().c_str());
    else if (arg == "--first-seed") first_seed = std::atoi(next().c_str());
    else if (arg == "--sizes") sizes = ParseList(next());
    else if (arg == "--table1-runs") table1_runs = std::atoi(next().c_str());
    else if (arg == "--verbose") verbose = true;
    else if (arg == "--limited-memory") g_exact_hessian = false;
    else if (arg == "--stall") g_stall_iterations = std::atoi(next().c_str());
    else if (arg == "--pieces") g_pieces = std::atoi(next().c_str());
    else if (arg == "--threads") g_threads = std::atoi(next().c_str());
    else if (arg == "--negative-curvature") g_negative_curvature = std::atof(next().c_str());
    else if (arg == "--separation-pieces") g_separation_pieces = std::atoi(next().c_str());
    else if (arg == "--ipopt") {
      const std::string kv = next();
      const auto eq = kv.find('=');
      g_ipopt.emplace_back(kv.substr(0, eq), eq == std::string::npos ? "" : kv.substr(eq + 1));
    }
    else if (arg == "--deconfliction") deconfliction = next() == "spatial" ? Deconfliction::kSpatial : Deconfliction::kTemporal;
    else if (arg == "--costs") {
      costs.clear();
      const std::string list = next();
      if (list.find("length") != std::string::npos) costs.push_back(Cost::kLength);
      if (list.find("time") != std::string::npos) costs.push_back(Cost::kTime);
    } else {
      std::fprintf(stderr, "unknown argument %s\n", arg.c_str());
      return 2;
    }
  }

  std::printf("Table I transition (N = 3, temporal, E_d = 2 m), %d runs per cost\n", table1_runs);
  std::printf("  %-7s %-9s %12s %12s %12s %s\n", "cost", "status", "median [ms]", "max [ms]", "cpu med [ms]", "");
  for (Cost cost : costs) {
    if (table1_runs <= 0) break;
    std::vector<double> wall;
    std::vector<double> cpu;
    Outcome last;
    int ok = 0;
    for (int r = 0; r < table1_runs; ++r) {
      last = Run(TableOne(cost), verbose && r == 0);
      wall.push_back(1e3 * last.wall_s);
      cpu.push_back(1e3 * last.cpu_s);
      ok += last.success ? 1 : 0;
    }
    std::printf("  %-7s %-9s %12.1f %12.1f %12.1f %d/%d re-checked ok %s\n", fleet::mission::ToString(cost).c_str(),
                last.status.c_str(), Median(wall), Max(wall), Median(cpu), ok, table1_runs, last.detail.c_str());
  }

  std::printf("\nScaling: goals in a row 3 m apart, random starts, %s, %d seeds per N\n",
              fleet::mission::ToString(deconfliction).c_str(), seeds);
  std::printf("  %-7s %4s %9s %12s %12s %12s\n", "cost", "N", "success", "median [ms]", "max [ms]", "cpu med [ms]");
  for (Cost cost : costs) {
    for (int n : sizes) {
      std::vector<double> wall;
      std::vector<double> cpu;
      int ok = 0;
      std::string failures;
      for (int s = first_seed; s < first_seed + seeds; ++s) {
        const Outcome o = Run(RandomRow(n, 1000u * static_cast<unsigned>(n) + static_cast<unsigned>(s), cost, deconfliction), verbose);
        wall.push_back(1e3 * o.wall_s);
        cpu.push_back(1e3 * o.cpu_s);
        ok += o.success ? 1 : 0;
        if (!o.success) failures += "\n      seed " + std::to_string(s) + ": " + o.status + " " + o.detail.substr(0, 160);
      }
      std::printf("  %-7s %4d %5d/%-3d %12.1f %12.1f %12.1f%s\n", fleet::mission::ToString(cost).c_str(), n, ok, seeds,
                  Median(wall), Max(wall), Median(cpu), failures.c_str());
      std::fflush(stdout);
    }
  }
  return 0;
}
