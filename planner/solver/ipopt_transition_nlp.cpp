#include "planner/solver/ipopt_transition_nlp.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>

#include <IpIpoptApplication.hpp>
#include <IpIpoptCalculatedQuantities.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <IpUtils.hpp>
#include <time.h>

// Ipopt 3.11.9 times each of its tasks (function evaluations, factorisations, line-search steps)
// with CpuTime() and SysTime(), one getrusage system call each at every start and end: about 300
// calls per iteration, 31 000 in the two Table I solves (strace -c), a third of Ipopt's time on
// this machine (perf), for statistics nobody prints (print_level 0). Ipopt 3.13 made that timing
// optional (timing_statistics); 3.11 has no switch. Its calls to these two functions go through
// the PLT, so the definitions here take the place of the library's in every executable that
// links this file: CpuTime reads the monotonic clock (vDSO: no system call), so `max_cpu_time`
// bounds a solve's wall time (never less than its CPU time: the solver is single-threaded), and
// SysTime is 0. tests/unit/planner/ipopt_clock_test.cpp checks the replacement is the one called.
namespace Ipopt {
Number CpuTime() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<Number>(now.tv_sec) + 1e-9 * static_cast<Number>(now.tv_nsec);
}
Number SysTime() { return 0.0; }
}  // namespace Ipopt

// MUMPS 5.5 ends every call (each factorisation and each solve, several per Ipopt iteration)
// with DMUMPS_COMPUTE_MEMORY_SAVE, which sizes the file a save (JOB = 7) would write by walking
// the 186 fields of its structure through string comparisons: 18 % of a Table I solve (perf),
// for RINFO(7–8) / RINFOG(17–18) and KEEP8(55–58), which only a save reads. Ipopt never saves.
// The library's own calls go through the PLT, so this definition takes their place, as the
// clock above does: it reports an empty save file. ipopt_clock_test.cpp checks it is called.
namespace {
std::atomic<long> mumps_save_sizings{0};
}  // namespace
extern "C" void SkipMumpsSaveSizing(void* /*id*/, std::int64_t* file_size, std::int64_t* structure_size) __asm__(
    "__dmumps_save_restore_MOD_dmumps_compute_memory_save");
extern "C" void SkipMumpsSaveSizing(void* /*id*/, std::int64_t* file_size, std::int64_t* structure_size) {
  *file_size = 0;
  *structure_size = 0;
  mumps_save_sizings.fetch_add(1, std::memory_order_relaxed);
}

namespace fleet::planner {
long MumpsSaveSizingsSkipped() { return mumps_save_sizings.load(std::memory_order_relaxed); }
}  // namespace fleet::planner

namespace fleet::planner {

namespace {

using Ipopt::Index;
using Ipopt::Number;

/// The TNLP view of a TransitionProblem. Constraint values and their maximisers are cached per
/// x, so the Jacobian (Danskin) uses the maximisers of the same point.
class IpoptTransitionNlp : public Ipopt::TNLP {
 public:
  IpoptTransitionNlp(const TransitionProblem& problem, const std::vector<double>& x0, const IpoptSettings& settings,
                     const IpoptMultipliers* warm)
      : problem_(problem), x0_(x0), final_x_(x0), exact_hessian_(settings.exact_hessian), settings_(settings),
        warm_(warm) {}

  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index, Number obj_value, Number, Number inf_du,
                             Number mu, Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override {
    if (settings_.stall_iterations <= 0) return true;
    if (mode != Ipopt::RegularMode) {  // the restoration phase's cost is another function
      costs_.clear();
      return true;
    }
    costs_.push_back(obj_value);
    const std::size_t window = static_cast<std::size_t>(settings_.stall_iterations) + 1;
    if (costs_.size() < window) return true;
    const auto first = costs_.end() - static_cast<std::ptrdiff_t>(window);
    const auto [low, high] = std::minmax_element(first, costs_.end());
    const bool stationary = *high - *low <= settings_.stall_cost_change * std::max(1e-12, std::abs(obj_value));
    if (!stationary || inf_du > settings_.stall_dual_infeasibility || mu > settings_.stall_mu) return true;
    // The rows' violation of their bounds at the current iterate (not Ipopt's inf_pr, which
    // measures d(x) − s with the slacks s).
    if (ip_cq == nullptr) return true;
    const Number violation = ip_cq->unscaled_curr_nlp_constraint_violation(Ipopt::NORM_MAX);
    if (violation <= settings_.acceptable_constraint_violation) {
      stalled_ = true;
      return false;  // Ipopt ends with User_Requested_Stop at this (feasible) iterate
    }
    return true;
  }

  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index, Index* i_row, Index* j_col, Number* values) override {
    if (!exact_hessian_) return false;
    if (values == nullptr) {
      const auto& structure = problem_.hessian_structure();
      for (std::size_t e = 0; e < structure.size(); ++e) {
        i_row[e] = structure[e].first;
        j_col[e] = structure[e].second;
      }
      return true;
    }
    Update(n, x);
    problem_.LagrangianHessian(x, points_, obj_factor, lambda, values, settings_.negative_curvature);
    return true;
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = problem_.num_variables();
    m = problem_.num_constraints();
    nnz_jac_g = static_cast<Index>(problem_.jacobian_structure().size());
    nnz_h_lag = exact_hessian_ ? static_cast<Index>(problem_.hessian_structure().size()) : 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    problem_.VariableBounds(x_l, x_u);
    problem_.ConstraintBounds(g_l, g_u);
    lower_.assign(g_l, g_l + problem_.num_constraints());
    upper_.assign(g_u, g_u + problem_.num_constraints());
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                          bool init_lambda, Number* lambda) override {
    if (!init_x) return false;
    if ((init_z || init_lambda) && warm_ == nullptr) return false;
    std::copy(x0_.begin(), x0_.begin() + n, x);
    if (init_z) {
      if (warm_->z_lower.size() != static_cast<std::size_t>(n) || warm_->z_upper.size() != static_cast<std::size_t>(n)) {
        return false;
      }
      std::copy(warm_->z_lower.begin(), warm_->z_lower.end(), z_L);
      std::copy(warm_->z_upper.begin(), warm_->z_upper.end(), z_U);
    }
    if (init_lambda) {
      if (warm_->lambda.size() != static_cast<std::size_t>(m)) return false;
      std::copy(warm_->lambda.begin(), warm_->lambda.end(), lambda);
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& obj_value) override {
    obj_value = problem_.Cost(x);
    return std::isfinite(obj_value);
  }

  bool eval_grad_f(Index, const Number* x, bool, Number* grad_f) override {
    problem_.CostGradient(x, grad_f);
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    Update(n, x);
    for (Index r = 0; r < m; ++r) g[r] = points_[static_cast<std::size_t>(r)].value;
    return true;
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index, Index, Index* i_row, Index* j_col,
                  Number* values) override {
    if (values == nullptr) {
      const auto& structure = problem_.jacobian_structure();
      for (std::size_t e = 0; e < structure.size(); ++e) {
        i_row[e] = structure[e].first;
        j_col[e] = structure[e].second;
      }
      return true;
    }
    Update(n, x);
    problem_.Jacobian(x, points_, values);
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L, const Number* z_U,
                         Index m, const Number* g, const Number* lambda, Number obj_value,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    final_x_.assign(x, x + n);
    multipliers_.z_lower.assign(z_L, z_L + n);
    multipliers_.z_upper.assign(z_U, z_U + n);
    multipliers_.lambda.assign(lambda, lambda + m);
    final_cost_ = obj_value;
    max_violation_ = 0.0;
    for (Index r = 0; r < m && r < static_cast<Index>(lower_.size()); ++r) {
      max_violation_ = std::max({max_violation_, lower_[static_cast<std::size_t>(r)] - g[r],
                                 g[r] - upper_[static_cast<std::size_t>(r)]});
    }
  }

  const std::vector<double>& final_x() const { return final_x_; }
  const IpoptMultipliers& multipliers() const { return multipliers_; }
  bool stalled() const { return stalled_; }
  double final_cost() const { return final_cost_; }
  double max_violation() const { return max_violation_; }

 private:
  void Update(Index n, const Number* x) {
    const auto count = static_cast<std::size_t>(n);
    if (cached_x_.size() == count && std::memcmp(cached_x_.data(), x, count * sizeof(double)) == 0) return;
    cached_x_.assign(x, x + n);
    points_ = problem_.Constraints(x);
  }

  const TransitionProblem& problem_;
  std::vector<double> x0_;
  std::vector<double> cached_x_;
  std::vector<ConstraintPoint> points_;
  std::vector<double> lower_;
  std::vector<double> upper_;
  std::vector<double> final_x_;
  double final_cost_ = 0.0;
  double max_violation_ = 0.0;
  bool exact_hessian_ = true;
  IpoptSettings settings_;
  const IpoptMultipliers* warm_ = nullptr;
  std::vector<double> costs_;  // cost of every regular iteration (stall rule)
  bool stalled_ = false;
  IpoptMultipliers multipliers_;
};

}  // namespace

IpoptRun RunIpopt(const TransitionProblem& problem, const std::vector<double>& x0,
                  const IpoptSettings& settings, const IpoptWarmStart* warm) {
  IpoptRun run;
  run.x = x0;
  try {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    auto options = app->Options();
    options->SetIntegerValue("print_level", settings.print_level);
    options->SetStringValue("sb", "yes");
    options->SetStringValue("hessian_approximation", settings.exact_hessian ? "exact" : "limited-memory");
    options->SetStringValue("nlp_scaling_method", "none");  // the problem is scaled to O(1)
    options->SetStringValue("mu_strategy", "adaptive");
    // MUMPS' default work space (1000 % of its estimate) is re-allocated at every factorisation
    // and its page faults dominated the solve time of these small systems; Ipopt enlarges it
    // by itself if MUMPS ever reports too little.
    options->SetIntegerValue("mumps_mem_percent", 10);
    // No maximum-transversal permutation and scaling of the KKT matrix by MUMPS (ICNTL(6), default
    // 7: automatic): the rows and variables are O(1) by construction. Over 30 seeds per N
    // (tests/bench/planner_bench.cpp) it took Table I from 47/41 to 32/34 ms and N = 16 from
    // 659/1193 to 537/702 ms median (worst 6.4/7.2 -> 2.9/4.7 s), with every plan re-checked.
    options->SetIntegerValue("mumps_permuting_scaling", 0);
    options->SetNumericValue("tol", settings.tolerance);
    options->SetNumericValue("acceptable_tol", settings.acceptable_tolerance);
    options->SetIntegerValue("acceptable_iter", settings.acceptable_iterations);
    options->SetNumericValue("acceptable_constr_viol_tol", settings.acceptable_constraint_violation);
    options->SetNumericValue("acceptable_obj_change_tol", settings.acceptable_cost_change);
    options->SetIntegerValue("max_iter", settings.max_iterations);
    options->SetNumericValue("max_cpu_time", settings.max_cpu_time_s);
    if (warm != nullptr) {
      options->SetStringValue("warm_start_init_point", "yes");
      options->SetNumericValue("mu_init", warm->mu_init);
      options->SetNumericValue("warm_start_bound_push", warm->bound_push);
      options->SetNumericValue("warm_start_bound_frac", warm->bound_push);
      options->SetNumericValue("warm_start_slack_bound_push", warm->bound_push);
      options->SetNumericValue("warm_start_slack_bound_frac", warm->bound_push);
      options->SetNumericValue("warm_start_mult_bound_push", warm->mult_bound_push);
    }
    for (const auto& [name, value] : settings.extra_options) {
      char* end = nullptr;
      const long integer = std::strtol(value.c_str(), &end, 10);
      bool ok = false;
      if (!value.empty() && *end == '\0') {
        ok = options->SetIntegerValue(name, static_cast<Index>(integer));
        if (!ok) ok = options->SetNumericValue(name, static_cast<double>(integer));
      } else {
        const double number = std::strtod(value.c_str(), &end);
        ok = !value.empty() && *end == '\0' ? options->SetNumericValue(name, number)
                                            : options->SetStringValue(name, value);
      }
      if (!ok) {
        run.status = IpoptStatus::kInvalidOption;
        return run;
      }
    }
    // An empty name: do not read a stray ipopt.opt from the working directory.
    if (app->Initialize("") != Ipopt::Solve_Succeeded) {
      run.status = IpoptStatus::kInvalidOption;
      return run;
    }
    Ipopt::SmartPtr<IpoptTransitionNlp> nlp =
        new IpoptTransitionNlp(problem, x0, settings, warm != nullptr ? &warm->multipliers : nullptr);
    const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
    run.status = IpoptStatusFromCode(static_cast<int>(status));
    if (run.status == IpoptStatus::kUserRequestedStop && nlp->stalled()) run.status = IpoptStatus::kStalledAtKink;
    run.x = nlp->final_x();
    run.multipliers = nlp->multipliers();
    run.cost = nlp->final_cost();
    run.max_violation = nlp->max_violation();
    if (IsValid(app->Statistics())) run.iterations = app->Statistics()->IterationCount();
  } catch (const std::exception&) {
    run.status = IpoptStatus::kException;
  } catch (...) {
    run.status = IpoptStatus::kException;
  }
  return run;
}

}  // namespace fleet::planner
