#include "vehicle/core/connectivity.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

namespace fleet::vehicle {
namespace {

using Ids = std::vector<std::uint16_t>;
using Kind = Topology::Kind;

// Eigenvalues and products of small matrices: rounding only.
constexpr double kRounding = 1e-12;

Topology Make(Kind kind, std::vector<std::pair<std::uint16_t, std::uint16_t>> edges = {}) {
  Topology t;
  t.kind = kind;
  t.edges = std::move(edges);
  return t;
}

// Second-smallest eigenvalue of a Laplacian, from its full spectrum (no Q involved).
double AlgebraicConnectivity(const Eigen::MatrixXd& laplacian) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(laplacian, Eigen::EigenvaluesOnly);
  return solver.eigenvalues()(1);
}

// The path 1 – 2 – 3 with weights w1 on (1,2), w2 on (2,3): λ_2 = (w1 + w2) − √((w1+w2)² − 3 w1 w2)
// (the non-zero eigenvalues have sum 2(w1 + w2) and product 3 w1 w2).
double PathLambda2(double w1, double w2) {
  return (w1 + w2) - std::sqrt((w1 + w2) * (w1 + w2) - 3.0 * w1 * w2);
}

// Switching between the two halves of the line 1–2–3, each for `half` seconds: each graph is
// disconnected, their union is connected.
GraphSchedule AlternatingHalves(double half) {
  const Ids ids{1, 2, 3};
  GraphSchedule s;
  s.pieces.push_back({0.0, AdjacencyMatrix(Make(Kind::kEdges, {{1, 2}}), ids)});
  s.pieces.push_back({half, AdjacencyMatrix(Make(Kind::kEdges, {{2, 3}}), ids)});
  s.period = 2.0 * half;
  return s;
}

GraphSchedule Constant(const Eigen::MatrixXd& adjacency) {
  GraphSchedule s;
  s.pieces.push_back({0.0, adjacency});
  return s;
}

// Independent μ(T): window starts on a uniform grid of spacing h, window integral by the
// midpoint rule with the same step h (it shares neither the exact piece integration nor the
// breakpoint search). With every switch time and T on the grid the midpoint rule is exact for
// the piecewise-constant L, and the grid contains the true minimiser — but also every other
// start, so a minimum away from the breakpoints would show up below the exact value.
double SampledPeLevel(const GraphSchedule& s, double T, double h) {
  const int n = s.size();
  const Eigen::MatrixXd q = ConsensusProjector(n);
  std::vector<Eigen::MatrixXd> laplacians;
  for (const GraphPiece& piece : s.pieces) laplacians.push_back(Laplacian(piece.adjacency));
  auto piece_at = [&](double tau) {
    if (s.period > 0.0) tau = std::fmod(tau, s.period);
    std::size_t active = 0;
    for (std::size_t p = 0; p < s.pieces.size(); ++p) {
      if (s.pieces[p].start <= tau) active = p;
    }
    return active;
  };
  const double span = s.period > 0.0 ? s.period : s.pieces.back().start + T;
  const int starts = static_cast<int>(std::lround(span / h));
  const int steps = static_cast<int>(std::lround(T / h));
  double mu = 1e300;
  Eigen::MatrixXd sum(n, n);
  for (int i = 0; i < starts; ++i) {
    sum.setZero();
    for (int k = 0; k < steps; ++k) sum += h * laplacians[piece_at((i + k + 0.5) * h)];
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(q * sum * q.transpose() / (n * T),
                                                         Eigen::EigenvaluesOnly);
    mu = std::min(mu, solver.eigenvalues()(0));
  }
  return mu;
}

TEST(ConnectivityTest, ProjectorIsAnOrthonormalBasisOfTheDisagreement) {
  for (int n = 1; n <= 7; ++n) {
    const Eigen::MatrixXd q = ConsensusProjector(n);
    ASSERT_EQ(q.rows(), n - 1);
    ASSERT_EQ(q.cols(), n);
    EXPECT_LT((q * Eigen::VectorXd::Ones(n)).norm(), kRounding) << "n = " << n;
    EXPECT_LT((q * q.transpose() - Eigen::MatrixXd::Identity(n - 1, n - 1)).norm(), kRounding);
    // QᵀQ = I − 11ᵀ/N: the projector onto 1⊥.
    const Eigen::MatrixXd p = Eigen::MatrixXd::Identity(n, n) - Eigen::MatrixXd::Constant(n, n, 1.0 / n);
    EXPECT_LT((q.transpose() * q - p).norm(), kRounding) << "n = " << n;
  }
}

TEST(ConnectivityTest, AdjacencyAndLaplacianOfEachKind) {
  const Ids ids{4, 2, 9};  // id order 2, 4, 9 → indices 1, 0, 2
  const Eigen::MatrixXd line = AdjacencyMatrix(Make(Kind::kLine), ids);
  Eigen::MatrixXd expected(3, 3);
  expected << 0, 1, 1,  //
      1, 0, 0,          //
      1, 0, 0;          // 2–4–9: index 0 (id 4) in the middle
  EXPECT_EQ(line, expected);
  EXPECT_EQ(AdjacencyMatrix(Make(Kind::kRing), ids), AdjacencyMatrix(Make(Kind::kAllToAll), ids));
  const Eigen::MatrixXd l = Laplacian(line);
  EXPECT_LT((l * Eigen::VectorXd::Ones(3)).norm(), kRounding);
  EXPECT_EQ(l(0, 0), 2.0);
  EXPECT_EQ(l(1, 2), 0.0);
  EXPECT_THROW(AdjacencyMatrix(Make(Kind::kEdges, {{4, 5}}), ids), std::invalid_argument);
  EXPECT_TRUE(CheckTopology(Make(Kind::kEdges, {{4, 4}}), ids).has_value());
  EXPECT_FALSE(CheckTopology(Make(Kind::kEdges, {{4, 9}}), ids).has_value());
}

// λ_min(Q L Qᵀ) is the algebraic connectivity λ_2(L) for any undirected weighted graph.
TEST(ConnectivityTest, ProjectedLaplacianGivesAlgebraicConnectivity) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> weight(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 5;
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < i; ++j) a(i, j) = a(j, i) = weight(rng) < 0.5 ? 0.0 : weight(rng);
    }
    const Eigen::MatrixXd q = ConsensusProjector(n);
    const Eigen::MatrixXd l = Laplacian(a);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(q * l * q.transpose(), Eigen::EigenvaluesOnly);
    EXPECT_NEAR(solver.eigenvalues()(0), AlgebraicConnectivity(l), 1e-10) << "trial " << trial;
  }
}

TEST(ConnectivityTest, ConstantGraphsHaveTheirAlgebraicConnectivityOverN) {
  for (int n = 2; n <= 6; ++n) {
    Ids ids;
    for (int i = 1; i <= n; ++i) ids.push_back(static_cast<std::uint16_t>(i));
    // All-to-all: λ_2 = N, μ = 1 for every T.
    const GraphSchedule all = Constant(AdjacencyMatrix(Make(Kind::kAllToAll), ids));
    EXPECT_NEAR(PeLevel(all, 0.3), 1.0, kRounding) << "n = " << n;
    EXPECT_NEAR(PeLevel(all, 7.0), 1.0, kRounding) << "n = " << n;
    // Path: λ_2 = 2(1 − cos(π/N)).
    const GraphSchedule line = Constant(AdjacencyMatrix(Make(Kind::kLine), ids));
    EXPECT_NEAR(PeLevel(line, 1.0), 2.0 * (1.0 - std::cos(M_PI / n)) / n, kRounding) << "n = " << n;
  }
  // One vehicle: nothing to agree on.
  EXPECT_EQ(PeLevel(Constant(Eigen::MatrixXd::Zero(1, 1)), 1.0), 1.0);
}

// Eq. (23) with switching: every graph is disconnected, the union is connected. For a window
// 1 < T ≤ 2 (pieces of 1 s) the worst window holds one whole piece and T − 1 of the other:
// μ(T) = λ_2(path with weights 1, T − 1) / (3T); for T ≤ 1 a window may see only one half: 0.
TEST(ConnectivityTest, SwitchingDisconnectedGraphsWithConnectedUnion) {
  const GraphSchedule s = AlternatingHalves(1.0);
  for (const double T : {0.25, 0.5, 1.0}) EXPECT_NEAR(PeLevel(s, T), 0.0, kRounding) << "T = " << T;
  for (const double T : {1.1, 1.5, 1.9, 2.0}) {
    EXPECT_NEAR(PeLevel(s, T), PathLambda2(1.0, T - 1.0) / (3.0 * T), kRounding) << "T = " << T;
  }
  // Whole periods: the average graph, μ = λ_2(path) / (3 · 2) = 1/6 for T = 2, 4, 6.
  for (const double T : {2.0, 4.0, 6.0}) EXPECT_NEAR(PeLevel(s, T), 1.0 / 6.0, kRounding) << "T = " << T;
  EXPECT_GT(PeLevel(s, 2.0), 0.1);
}

// A recording of the same switching, unrolled over 10 periods (not periodic): over the windows
// inside it, μ is the periodic schedule's; a horizon that cuts the last window short keeps the
// windows inside, and one that ends on a long single-link piece shows that piece's μ = 0.
TEST(ConnectivityTest, PeLevelWithinARecordingMatchesThePeriodicSchedule) {
  const GraphSchedule periodic = AlternatingHalves(1.0);
  GraphSchedule recorded;
  for (int k = 0; k < 20; ++k) recorded.pieces.push_back({static_cast<double>(k), periodic.pieces[k % 2].adjacency});
  for (const double T : {0.5, 1.5, 2.0, 4.0}) {
    EXPECT_NEAR(PeLevelWithin(recorded, T, 20.0), PeLevel(periodic, T), kRounding) << "T = " << T;
    EXPECT_NEAR(PeLevelWithin(recorded, T, 19.7), PeLevel(periodic, T), kRounding) << "T = " << T;
  }
  GraphSchedule stuck = recorded;
  stuck.pieces.push_back({20.0, periodic.pieces[0].adjacency});  // 1–2 only, from 20 s to 30 s
  EXPECT_NEAR(PeLevelWithin(stuck, 4.0, 30.0), 0.0, kRounding);
  EXPECT_NEAR(PeLevelWithin(stuck, 4.0, 21.0), PeLevel(periodic, 4.0), kRounding);  // before it matters
  EXPECT_THROW(PeLevelWithin(periodic, 1.0, 4.0), std::invalid_argument);
  EXPECT_THROW(PeLevelWithin(recorded, 2.0, 1.0), std::invalid_argument);
}

// Fed a piece at a time, a long recording keeps only the pieces of about the last T seconds,
// and still gives the periodic schedule's μ; a stuck stretch at its end shows, and bad pieces
// are refused naming why.
TEST(ConnectivityTest, StreamingPeLevelKeepsTheLastWindowOnly) {
  const GraphSchedule periodic = AlternatingHalves(1.0);
  constexpr double kStep = 0.5;  // pieces every half second: each half of the period twice
  constexpr int kPieces = 4000;  // 2000 s
  for (const double T : {1.5, 4.0}) {
    StreamingPeLevel level(3, T);
    std::size_t most_kept = 0;
    for (int k = 0; k < kPieces; ++k) {
      level.Add(k * kStep, periodic.pieces[(k / 2) % 2].adjacency);
      most_kept = std::max(most_kept, level.pieces());
    }
    EXPECT_LE(most_kept, static_cast<std::size_t>(T / kStep) + 2) << "T = " << T;
    EXPECT_NEAR(level.Finish(kPieces * kStep), PeLevel(periodic, T), kRounding) << "T = " << T;
    StreamingPeLevel stuck = level;  // then 1–2 only for 10 s
    stuck.Add(kPieces * kStep, periodic.pieces[0].adjacency);
    EXPECT_NEAR(stuck.Finish(kPieces * kStep + 10.0), 0.0, kRounding) << "T = " << T;
  }
  StreamingPeLevel level(3, 1.0);
  EXPECT_THROW(level.Finish(2.0), std::invalid_argument);                       // no pieces
  EXPECT_THROW(level.Add(0.5, periodic.pieces[0].adjacency), std::invalid_argument);  // must start at 0
  level.Add(0.0, periodic.pieces[0].adjacency);
  EXPECT_THROW(level.Add(-1.0, periodic.pieces[1].adjacency), std::invalid_argument);  // backwards
  EXPECT_THROW(level.Add(1.0, Eigen::MatrixXd::Ones(2, 2)), std::invalid_argument);    // wrong size
  EXPECT_THROW(level.Finish(0.5), std::invalid_argument);                              // horizon < T
  EXPECT_THROW(StreamingPeLevel(0, 1.0), std::invalid_argument);
}

TEST(ConnectivityTest, NeverConnectedUnionHasZeroMu) {
  const Ids ids{1, 2, 3};
  GraphSchedule s;
  s.pieces.push_back({0.0, AdjacencyMatrix(Make(Kind::kEdges, {{1, 2}}), ids)});
  s.pieces.push_back({1.0, AdjacencyMatrix(Make(Kind::kEdges, {}), ids)});
  s.pieces.push_back({1.5, AdjacencyMatrix(Make(Kind::kEdges, {{2, 1}}), ids)});
  s.period = 3.0;
  for (const double T : {0.5, 3.0, 10.0, 100.0}) EXPECT_LT(PeLevel(s, T), kRounding) << "T = " << T;
  EXPECT_LT(ChooseWindow(s, 1.0, 2.0).rate, kRounding);
}

// The exact breakpoint minimum against dense sampling of window starts and a fine midpoint
// integral, on an irregular periodic schedule of 4 vehicles and a non-periodic one.
TEST(ConnectivityTest, PeLevelMatchesDenseSampling) {
  const Ids ids{1, 2, 3, 4};
  GraphSchedule periodic;
  periodic.pieces.push_back({0.0, AdjacencyMatrix(Make(Kind::kEdges, {{1, 2}, {3, 4}}), ids)});
  periodic.pieces.push_back({0.7, 0.5 * AdjacencyMatrix(Make(Kind::kEdges, {{2, 3}}), ids)});
  periodic.pieces.push_back({1.1, AdjacencyMatrix(Make(Kind::kRing), ids)});
  periodic.pieces.push_back({2.0, AdjacencyMatrix(Make(Kind::kEdges, {}), ids)});
  periodic.period = 2.6;
  GraphSchedule once = periodic;
  once.period = 0.0;  // the empty graph holds forever after 2.0 s: μ = 0 for every T
  constexpr double kGrid = 0.005;  // [s]: switch times and every T below are multiples
  // The sums of ~10³ terms of size h|L| round at ~1e-13; λ_min is well conditioned.
  constexpr double kSumRounding = 1e-9;
  for (const double T : {0.8, 1.3, 2.6, 4.1}) {
    const double exact = PeLevel(periodic, T);
    EXPECT_NEAR(exact, SampledPeLevel(periodic, T, kGrid), kSumRounding) << "T = " << T;
    EXPECT_LT(PeLevel(once, T), kRounding) << "T = " << T;
  }
  EXPECT_GT(PeLevel(periodic, 2.6), 0.01);  // the union over a period is connected
}

TEST(ConnectivityTest, LossScalesMuByTheDeliveryRatio) {
  NetworkSpec network;
  network.topology = Make(Kind::kLine);
  const Ids ids{1, 2, 3};
  const double mu_clean = PeLevel(GraphScheduleFromNetwork(network, ids), 1.0);
  network.loss = 0.25;
  const double mu_lossy = PeLevel(GraphScheduleFromNetwork(network, ids), 1.0);
  EXPECT_NEAR(mu_lossy, 0.75 * mu_clean, kRounding);
  EXPECT_NEAR(mu_clean, 1.0 / 3.0, kRounding);
}

TEST(ConnectivityTest, ScheduleFromNetworkFollowsTheFaultModelRules) {
  NetworkSpec network;
  network.topology = Make(Kind::kAllToAll);
  network.schedule.push_back({1.0, Make(Kind::kEdges, {{1, 2}})});
  network.schedule.push_back({2.0, Make(Kind::kEdges, {{2, 3}})});
  network.switch_period = 3.0;
  const GraphSchedule s = GraphScheduleFromNetwork(network, Ids{1, 2, 3});
  ASSERT_EQ(s.pieces.size(), 3u);  // base topology until the first entry
  EXPECT_EQ(s.pieces[0].start, 0.0);
  EXPECT_EQ(s.pieces[0].adjacency.sum(), 6.0);
  EXPECT_EQ(s.pieces[1].start, 1.0);
  EXPECT_EQ(s.pieces[2].start, 2.0);
  EXPECT_EQ(s.period, 3.0);
  network.switch_period = 1.5;
  EXPECT_THROW(GraphScheduleFromNetwork(network, Ids{1, 2, 3}), std::invalid_argument);
}

TEST(ConnectivityTest, GuaranteedRateFormulaAndBestGainRatio) {
  // (a/b) N μ / (T (1 + (a/b) N T)²) with a/b = 0.5, N = 3, μ = 1/3, T = 2: 0.5 / (2 · 16).
  EXPECT_NEAR(GuaranteedRate(1.0, 2.0, 3, 2.0, 1.0 / 3.0), 0.5 / 32.0, kRounding);
  // For fixed T, μ the rate peaks at a/b = 1/(N T) with value μ/(4T²) (article).
  const int n = 3;
  const double T = 1.5;
  const double mu = 0.4;
  const double best = GuaranteedRate(1.0 / (n * T), 1.0, n, T, mu);
  EXPECT_NEAR(best, mu / (4.0 * T * T), kRounding);
  for (double ratio = 0.01; ratio < 10.0; ratio *= 1.1) {
    EXPECT_LE(GuaranteedRate(ratio, 1.0, n, T, mu), best + kRounding) << "a/b = " << ratio;
  }
  EXPECT_THROW(GuaranteedRate(0.0, 1.0, n, T, mu), std::invalid_argument);
}

TEST(ConnectivityTest, ChooseWindowMaximisesTheRateOverItsGrid) {
  const GraphSchedule s = AlternatingHalves(1.0);
  const ConnectivityEstimate best = ChooseWindow(s, 1.0, 2.0, 0.5, 8.0, 64);
  EXPECT_GT(best.mu, 0.0);
  EXPECT_GT(best.T, 1.0);  // shorter windows see a disconnected graph
  EXPECT_NEAR(best.rate, GuaranteedRate(1.0, 2.0, 3, best.T, best.mu), kRounding);
  EXPECT_NEAR(best.mu, PeLevel(s, best.T), kRounding);
  // No other window length in the range does better (a grid offset from the search grid;
  // slack: the search grid spacing is 4.5 %, the rate is smooth near its maximum).
  for (double T = 0.51; T < 8.0; T *= 1.013) {
    EXPECT_LE(GuaranteedRate(1.0, 2.0, 3, T, PeLevel(s, T)), best.rate * 1.01) << "T = " << T;
  }
  const ConnectivityEstimate by_default = ChooseWindow(s, 1.0, 2.0);
  EXPECT_GE(by_default.rate, EvaluateWindow(s, 1.0, 2.0, 2.0).rate);
  EXPECT_GT(by_default.mu, 0.0);
}

}  // namespace
}  // namespace fleet::vehicle
