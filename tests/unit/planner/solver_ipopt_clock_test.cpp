// Ipopt's task clock (ipopt_transition_nlp.cpp): the library's own calls reach the replacement,
// which reads the monotonic clock. Checked through max_cpu_time: a solve whose evaluations sleep
// uses almost no CPU, so only a wall clock makes it run out of "CPU" time. Likewise MUMPS' own
// calls reach the replacement of its save-file sizing (counted).

#include <chrono>
#include <thread>

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <IpUtils.hpp>
#include <gtest/gtest.h>

#include "planner/solver/ipopt_transition_nlp.hpp"

namespace {

using Ipopt::Index;
using Ipopt::Number;

// Rosenbrock's function from (−1.2, 1): some 20 Newton iterations, each evaluation sleeping.
class SleepyRosenbrock : public Ipopt::TNLP {
 public:
  explicit SleepyRosenbrock(std::chrono::milliseconds nap) : nap_(nap) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = 2;
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = 3;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number*, Number*) override {
    for (int k = 0; k < 2; ++k) {
      x_l[k] = -1e19;
      x_u[k] = 1e19;
    }
    return true;
  }
  bool get_starting_point(Index, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    x[0] = -1.2;
    x[1] = 1.0;
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    std::this_thread::sleep_for(nap_);
    f = 100.0 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]) + (1.0 - x[0]) * (1.0 - x[0]);
    return true;
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* g) override {
    g[0] = -400.0 * x[0] * (x[1] - x[0] * x[0]) - 2.0 * (1.0 - x[0]);
    g[1] = 200.0 * (x[1] - x[0] * x[0]);
    return true;
  }
  bool eval_g(Index, const Number*, bool, Index, Number*) override { return true; }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index*, Index*, Number*) override { return true; }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number*, bool, Index, Index* rows,
              Index* cols, Number* values) override {
    if (values == nullptr) {
      rows[0] = 0, cols[0] = 0;
      rows[1] = 1, cols[1] = 0;
      rows[2] = 1, cols[2] = 1;
      return true;
    }
    values[0] = obj_factor * (1200.0 * x[0] * x[0] - 400.0 * x[1] + 2.0);
    values[1] = obj_factor * (-400.0 * x[0]);
    values[2] = obj_factor * 200.0;
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index, const Number*, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {}

 private:
  std::chrono::milliseconds nap_;
};

Ipopt::ApplicationReturnStatus Solve(std::chrono::milliseconds nap, double max_cpu_time) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("max_cpu_time", max_cpu_time);
  EXPECT_EQ(app->Initialize(), Ipopt::Solve_Succeeded);
  Ipopt::SmartPtr<Ipopt::TNLP> nlp = new SleepyRosenbrock(nap);
  return app->OptimizeTNLP(nlp);
}

TEST(IpoptClock, ReadsTheMonotonicClock) {
  const Number before = Ipopt::CpuTime();
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  // Asleep, a process uses no CPU time: only a wall clock advances by the nap.
  EXPECT_GE(Ipopt::CpuTime() - before, 0.029);
  EXPECT_EQ(Ipopt::SysTime(), 0.0);
}

TEST(IpoptClock, BoundsTheSolveOfTheLibraryByWallTime) {
  // The control: awake, the solve converges well inside the bound.
  EXPECT_EQ(Solve(std::chrono::milliseconds(0), 10.0), Ipopt::Solve_Succeeded);
  // Asleep 10 ms per evaluation over some 20 iterations: ≥ 0.2 s of wall time, a few ms of CPU.
  // Ipopt's own clock (getrusage) would let it converge; the replacement stops it at 0.05 s.
  EXPECT_EQ(Solve(std::chrono::milliseconds(10), 0.05), Ipopt::Maximum_CpuTime_Exceeded);
}

TEST(MumpsSaveSizing, TheLibrarysCallsReachTheReplacement) {
  const long before = fleet::planner::MumpsSaveSizingsSkipped();
  ASSERT_EQ(Solve(std::chrono::milliseconds(0), 10.0), Ipopt::Solve_Succeeded);
  // Some 20 iterations, each a factorisation and solves: every MUMPS call ends with a sizing.
  EXPECT_GE(fleet::planner::MumpsSaveSizingsSkipped() - before, 20);
}

}  // namespace
