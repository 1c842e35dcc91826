// Time per certified minimum-distance call on degree-15 curves at 1e-6 m, and the dense
// sampling that would be needed to reach the same accuracy (without any guarantee).
//
//   build/bench/min_distance_bench [--benchmark_filter=...]
//
// Counters: `expansions` = nodes split per call; `samples` = samples per curve the dense
// search needed to come within the tolerance of the certified minimum (found by doubling).

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "planner/trajectory/bernstein_bounds.hpp"
#include "planner/trajectory/bezier.hpp"
#include "planner/trajectory/min_distance.hpp"
#include "planner/trajectory/ph_quintic.hpp"
#include "planner/trajectory/timing_law.hpp"

namespace fleet::planner {
namespace {

constexpr double kTolerance = 1e-6;  // [m]
constexpr int kCases = 16;

Eigen::Matrix3Xd RandomCurve(std::mt19937& rng, int degree, double half_width) {
  std::uniform_real_distribution<double> u(-half_width, half_width);
  Eigen::Matrix3Xd m(3, degree + 1);
  for (int k = 0; k <= degree; ++k) m.col(k) = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return m;
}

// A PH quintic from p_i to p_f with a random timing law of duration T ending at ζ = 1.
struct Flight {
  PhQuintic path;
  TimingCoefficients theta;
};

Flight RandomFlight(std::mt19937& rng, const Eigen::Vector3d& p_i, const Eigen::Vector3d& p_f,
                    double duration) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d d_i = 50.0 * Eigen::Vector3d(1.0, 0.5 * u(rng), 0.1 * u(rng)).normalized();
  const Eigen::Vector3d d_f = 50.0 * Eigen::Vector3d(0.5 * u(rng), 1.0, 0.1 * u(rng)).normalized();
  Flight f{PhQuinticHermite(p_i, p_f, d_i, d_f, 0.3 * u(rng), 0.3 * u(rng)), {}};
  const double w0 = 1.0 + 0.4 * u(rng), w1 = 1.0 + 0.4 * u(rng), w2 = 1.0 + 0.4 * u(rng);
  const double scale = 3.0 / (duration * (w0 + w1 + w2));
  f.theta = {w0 * scale, w1 * scale, w2 * scale};
  return f;
}

// Relative trajectories p_a(τ) − p_b(τ) of two vehicles crossing a 50 m square (degree 15).
std::vector<Eigen::Matrix3Xd> RelativeTrajectories() {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<Eigen::Matrix3Xd> cases;
  constexpr double kDuration = 18.0;
  for (int i = 0; i < kCases; ++i) {
    const Flight a = RandomFlight(rng, Eigen::Vector3d(0, u(rng), 1), Eigen::Vector3d(45, 45 + u(rng), 10), kDuration);
    const Flight b = RandomFlight(rng, Eigen::Vector3d(u(rng), -10, 1), Eigen::Vector3d(50 + u(rng), 40, 10), kDuration);
    cases.push_back(RelativeTrajectory(TrajectoryCurve(a.path.control_points, a.theta, kDuration),
                                       TrajectoryCurve(b.path.control_points, b.theta, kDuration)));
  }
  return cases;
}

struct CurvePair {
  Eigen::Matrix3Xd first;
  Eigen::Matrix3Xd second;
};

// Degree-15 curve pairs: random control polygons in a 20 m cube, one shifted by 8 m.
std::vector<CurvePair> RandomPairs() {
  std::mt19937 rng(7);
  std::vector<CurvePair> cases;
  for (int i = 0; i < kCases; ++i) {
    CurvePair pair{RandomCurve(rng, 15, 10.0), RandomCurve(rng, 15, 10.0)};
    pair.second.row(0).array() += 8.0;
    cases.push_back(pair);
  }
  return cases;
}

// Spatial paths of two vehicles (PH quintics elevated to degree 15) for spatial deconfliction.
std::vector<CurvePair> PathPairs() {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<CurvePair> cases;
  for (int i = 0; i < kCases; ++i) {
    const Flight a = RandomFlight(rng, Eigen::Vector3d(0, u(rng), 1), Eigen::Vector3d(45, 45 + u(rng), 10), 18.0);
    const Flight b = RandomFlight(rng, Eigen::Vector3d(u(rng), -10, 1), Eigen::Vector3d(50 + u(rng), 40, 10), 18.0);
    cases.push_back({ElevateBezier(a.path.control_points, 10), ElevateBezier(b.path.control_points, 10)});
  }
  return cases;
}

// Dense sampling of |c(s)| at n+1 uniform parameters.
double SampledMinToOrigin(const Eigen::Matrix3Xd& curve, int n) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i) {
    best = std::min(best, EvaluateBezier(curve, static_cast<double>(i) / n).norm());
  }
  return best;
}

double SampledMinBetween(const Eigen::Matrix3Xd& c1, const Eigen::Matrix3Xd& c2, int n,
                         std::vector<Eigen::Vector3d>* p1, std::vector<Eigen::Vector3d>* p2) {
  p1->resize(static_cast<std::size_t>(n) + 1);
  p2->resize(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) {
    (*p1)[static_cast<std::size_t>(i)] = EvaluateBezier(c1, static_cast<double>(i) / n);
    (*p2)[static_cast<std::size_t>(i)] = EvaluateBezier(c2, static_cast<double>(i) / n);
  }
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& a : *p1) {
    for (const Eigen::Vector3d& b : *p2) best = std::min(best, (a - b).squaredNorm());
  }
  return std::sqrt(best);
}

// The smallest power-of-two sample count whose sampled minimum is within the tolerance of the
// certified minimum (the certified upper bound is attained, so it is ≥ the true minimum).
int SamplesForPoint(const Eigen::Matrix3Xd& curve, double certified_lower, int cap) {
  int n = 16;
  while (n < cap && SampledMinToOrigin(curve, n) - certified_lower > kTolerance) n *= 2;
  return n;
}

int SamplesForPair(const CurvePair& pair, double certified_lower, int cap) {
  std::vector<Eigen::Vector3d> p1, p2;
  int n = 16;
  while (n < cap && SampledMinBetween(pair.first, pair.second, n, &p1, &p2) - certified_lower > kTolerance) n *= 2;
  return n;
}

void BM_MinDistanceToPoint_RelativeTrajectory(benchmark::State& state) {
  const std::vector<Eigen::Matrix3Xd> cases = RelativeTrajectories();
  MinDistanceSolver solver;
  std::size_t i = 0;
  double expansions = 0.0;
  for (auto _ : state) {
    const PointDistance r = solver.ToPoint(cases[i % cases.size()], Eigen::Vector3d::Zero(), kTolerance);
    benchmark::DoNotOptimize(r);
    expansions += r.expansions;
    ++i;
  }
  state.counters["expansions"] = benchmark::Counter(expansions, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_MinDistanceToPoint_RelativeTrajectory);

void BM_MinDistanceToPoint_RandomCurve(benchmark::State& state) {
  std::mt19937 rng(5);
  std::vector<Eigen::Matrix3Xd> cases;
  for (int k = 0; k < kCases; ++k) {
    Eigen::Matrix3Xd c = RandomCurve(rng, 15, 10.0);
    c.row(2).array() += 4.0;  // the point (origin) is near but usually off the curve
    cases.push_back(c);
  }
  MinDistanceSolver solver;
  std::size_t i = 0;
  double expansions = 0.0;
  for (auto _ : state) {
    const PointDistance r = solver.ToPoint(cases[i % cases.size()], Eigen::Vector3d::Zero(), kTolerance);
    benchmark::DoNotOptimize(r);
    expansions += r.expansions;
    ++i;
  }
  state.counters["expansions"] = benchmark::Counter(expansions, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_MinDistanceToPoint_RandomCurve);

void BM_DenseSamplingToPoint_RelativeTrajectory(benchmark::State& state) {
  const std::vector<Eigen::Matrix3Xd> cases = RelativeTrajectories();
  std::vector<int> samples;
  for (const auto& c : cases) {
    samples.push_back(SamplesForPoint(c, MinDistanceToPoint(c, Eigen::Vector3d::Zero(), kTolerance).distance_lower, 1 << 22));
  }
  std::size_t i = 0;
  double total = 0.0;
  for (auto _ : state) {
    const std::size_t k = i % cases.size();
    benchmark::DoNotOptimize(SampledMinToOrigin(cases[k], samples[k]));
    total += samples[k];
    ++i;
  }
  state.counters["samples"] = benchmark::Counter(total, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_DenseSamplingToPoint_RelativeTrajectory)->Unit(benchmark::kMicrosecond);

void RunPairs(benchmark::State& state, const std::vector<CurvePair>& cases) {
  MinDistanceSolver solver;
  std::size_t i = 0;
  double expansions = 0.0;
  for (auto _ : state) {
    const CurvePair& p = cases[i % cases.size()];
    const CurveDistance r = solver.BetweenCurves(p.first, p.second, kTolerance);
    benchmark::DoNotOptimize(r);
    expansions += r.expansions;
    ++i;
  }
  state.counters["expansions"] = benchmark::Counter(expansions, benchmark::Counter::kAvgIterations);
}

void BM_MinDistanceBetweenCurves_Random(benchmark::State& state) { RunPairs(state, RandomPairs()); }
BENCHMARK(BM_MinDistanceBetweenCurves_Random);

void BM_MinDistanceBetweenCurves_PhPaths(benchmark::State& state) { RunPairs(state, PathPairs()); }
BENCHMARK(BM_MinDistanceBetweenCurves_PhPaths);

void BM_DenseSamplingBetweenCurves_Random(benchmark::State& state) {
  const std::vector<CurvePair> cases = RandomPairs();
  std::vector<int> samples;
  constexpr int kCap = 1 << 13;  // 8192² pairs per call: beyond that it is hopeless anyway
  for (const auto& p : cases) {
    samples.push_back(SamplesForPair(p, MinDistanceBetweenCurves(p.first, p.second, kTolerance).distance_lower, kCap));
  }
  std::vector<Eigen::Vector3d> p1, p2;
  std::size_t i = 0;
  double total = 0.0;
  for (auto _ : state) {
    const std::size_t k = i % cases.size();
    benchmark::DoNotOptimize(SampledMinBetween(cases[k].first, cases[k].second, samples[k], &p1, &p2));
    total += samples[k];
    ++i;
  }
  state.counters["samples"] = benchmark::Counter(total, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_DenseSamplingBetweenCurves_Random)->Unit(benchmark::kMillisecond)->Iterations(16);

void BM_MaxBernstein_SpeedAndAcceleration(benchmark::State& state) {
  std::mt19937 rng(3);
  std::vector<BernsteinPolynomial> cases;
  for (int k = 0; k < kCases / 2; ++k) {
    const Flight f = RandomFlight(rng, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(45, 45, 10), 18.0);
    cases.push_back(SpeedPolynomial(f.path, f.theta, 18.0));                                // degree 14
    cases.push_back(AccelerationSquaredPolynomial(f.path.control_points, f.theta, 18.0));  // degree 26
  }
  BernsteinBounder bounder;
  std::size_t i = 0;
  double expansions = 0.0;
  for (auto _ : state) {
    const BernsteinExtremum r = bounder.Max(cases[i % cases.size()], kTolerance);
    benchmark::DoNotOptimize(r);
    expansions += r.expansions;
    ++i;
  }
  state.counters["expansions"] = benchmark::Counter(expansions, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_MaxBernstein_SpeedAndAcceleration);

void BM_TimingLawPolynomials(benchmark::State& state) {
  std::mt19937 rng(4);
  const Flight f = RandomFlight(rng, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(45, 45, 10), 18.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(SpeedPolynomial(f.path, f.theta, 18.0));
    benchmark::DoNotOptimize(AccelerationSquaredPolynomial(f.path.control_points, f.theta, 18.0));
    benchmark::DoNotOptimize(TrajectoryCurve(f.path.control_points, f.theta, 18.0));
  }
}
BENCHMARK(BM_TimingLawPolynomials);

}  // namespace
}  // namespace fleet::planner

BENCHMARK_MAIN();
