#include "vehicle/core/network_fault_model.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "vehicle/core/connectivity.hpp"

namespace fleet::vehicle {
namespace {

using Ids = std::vector<std::uint16_t>;
using Kind = Topology::Kind;

constexpr double kDt = 0.01;  // [s]
constexpr int kDraws = 100000;

Topology Make(Kind kind, std::vector<std::pair<std::uint16_t, std::uint16_t>> edges = {}) {
  Topology t;
  t.kind = kind;
  t.edges = std::move(edges);
  return t;
}

NetworkSpec Network(const Topology& topology) {
  NetworkSpec spec;
  spec.topology = topology;
  return spec;
}

// Binomial 3σ band of a frequency estimated from n draws of probability p.
double ThreeSigma(double p, int n) { return 3.0 * std::sqrt(p * (1.0 - p) / n); }

// Vehicle ids deliberately out of order: ring and line follow the ids, not the list.
const Ids kIds{3, 1, 2, 5};

TEST(NetworkFaultModelTest, TopologyKindsGiveExactNeighbours) {
  const NetworkFaultModel all(Network(Make(Kind::kAllToAll)), kIds, kDt);
  EXPECT_EQ(all.Neighbours(1, 0), (Ids{3, 2, 5}));
  EXPECT_EQ(all.Neighbours(5, 0), (Ids{3, 1, 2}));

  // Ring 1–2–3–5–1.
  const NetworkFaultModel ring(Network(Make(Kind::kRing)), kIds, kDt);
  EXPECT_EQ(ring.Neighbours(1, 0), (Ids{2, 5}));
  EXPECT_EQ(ring.Neighbours(2, 0), (Ids{3, 1}));
  EXPECT_EQ(ring.Neighbours(3, 0), (Ids{2, 5}));
  EXPECT_EQ(ring.Neighbours(5, 0), (Ids{3, 1}));

  // Line 1–2–3–5.
  const NetworkFaultModel line(Network(Make(Kind::kLine)), kIds, kDt);
  EXPECT_EQ(line.Neighbours(1, 0), (Ids{2}));
  EXPECT_EQ(line.Neighbours(2, 0), (Ids{3, 1}));
  EXPECT_EQ(line.Neighbours(3, 0), (Ids{2, 5}));
  EXPECT_EQ(line.Neighbours(5, 0), (Ids{3}));

  const NetworkFaultModel edges(Network(Make(Kind::kEdges, {{1, 5}, {5, 2}})), kIds, kDt);
  EXPECT_EQ(edges.Neighbours(1, 0), (Ids{5}));
  EXPECT_EQ(edges.Neighbours(5, 0), (Ids{1, 2}));
  EXPECT_EQ(edges.Neighbours(2, 0), (Ids{5}));
  EXPECT_EQ(edges.Neighbours(3, 0), (Ids{}));

  // Two vehicles: a ring is one link; one vehicle: nobody.
  const NetworkFaultModel pair(Network(Make(Kind::kRing)), Ids{4, 9}, kDt);
  EXPECT_EQ(pair.Neighbours(4, 0), (Ids{9}));
  EXPECT_EQ(pair.Neighbours(9, 0), (Ids{4}));
  const NetworkFaultModel alone(Network(Make(Kind::kRing)), Ids{4}, kDt);
  EXPECT_EQ(alone.Neighbours(4, 0), (Ids{}));

  // Perfect network: every allowed link delivers, nothing else does.
  for (std::uint64_t k = 0; k < 100; ++k) {
    EXPECT_TRUE(line.Delivered(1, 2, k));
    EXPECT_TRUE(line.Delivered(2, 1, k));
    EXPECT_FALSE(line.Delivered(1, 3, k));
    EXPECT_FALSE(line.Delivered(1, 1, k));
    EXPECT_FALSE(line.Delivered(1, 42, k));
  }
}

TEST(NetworkFaultModelTest, ScheduleSwitchesAtItsTimesAndCycles) {
  NetworkSpec spec = Network(Make(Kind::kAllToAll));
  spec.schedule.push_back({1.0, Make(Kind::kLine)});
  spec.schedule.push_back({4.0, Make(Kind::kEdges, {{1, 3}})});
  const Ids ids{1, 2, 3};
  const NetworkFaultModel once(spec, ids, kDt);
  EXPECT_EQ(once.Neighbours(1, 99), (Ids{2, 3}));  // before the first entry: the base topology
  EXPECT_EQ(once.Neighbours(1, 100), (Ids{2}));    // line from 1.0 s
  EXPECT_EQ(once.Neighbours(1, 399), (Ids{2}));
  EXPECT_EQ(once.Neighbours(1, 400), (Ids{3}));    // 400 · 0.01 = 3.9999999999999996 counts as 4.0
  EXPECT_EQ(once.Neighbours(1, 100000), (Ids{3}));  // no period: the last entry holds

  spec.switch_period = 6.0;
  const NetworkFaultModel cycling(spec, ids, kDt);
  EXPECT_EQ(cycling.Neighbours(1, 599), (Ids{3}));
  EXPECT_EQ(cycling.Neighbours(1, 600), (Ids{2, 3}));  // new cycle starts with the base topology
  EXPECT_EQ(cycling.Neighbours(1, 700), (Ids{2}));
  EXPECT_EQ(cycling.Neighbours(1, 1000), (Ids{3}));
  EXPECT_EQ(cycling.Neighbours(1, 6 * 100000 + 150), (Ids{2}));

  spec.switch_period = 3.0;  // the entry at 4.0 would never apply
  EXPECT_THROW(NetworkFaultModel(spec, ids, kDt), std::invalid_argument);
}

// The fault model (in ticks) and the graph schedule of the PE analysis (in seconds) are two
// implementations of the same switching rule: they must agree at every tick.
TEST(NetworkFaultModelTest, AgreesWithTheGraphScheduleOfTheAnalysis) {
  NetworkSpec spec = Network(Make(Kind::kRing));
  spec.schedule.push_back({0.5, Make(Kind::kEdges, {{1, 2}})});
  spec.schedule.push_back({1.25, Make(Kind::kEdges, {{2, 3}, {3, 4}})});
  spec.schedule.push_back({1.25, Make(Kind::kLine)});  // same time: the later entry wins
  spec.schedule.push_back({2.0, Make(Kind::kAllToAll)});
  spec.switch_period = 2.5;
  const Ids ids{1, 2, 3, 4};
  const NetworkFaultModel model(spec, ids, kDt);
  const GraphSchedule graphs = GraphScheduleFromNetwork(spec, ids);
  for (std::uint64_t k = 0; k < 1000; ++k) {
    // Piece active at the tick's time, located independently in seconds (mid-tick avoids ties).
    const double t = std::fmod((k + 0.5) * kDt, graphs.period);
    std::size_t active = 0;
    for (std::size_t p = 0; p < graphs.pieces.size(); ++p) {
      if (graphs.pieces[p].start <= t) active = p;
    }
    for (std::size_t i = 0; i < ids.size(); ++i) {
      for (std::size_t j = 0; j < ids.size(); ++j) {
        const bool expected = i != j && graphs.pieces[active].adjacency(i, j) > 0.0;
        ASSERT_EQ(model.LinkUp(ids[i], ids[j], k), expected) << "k = " << k << " " << i << "→" << j;
      }
    }
  }
}

TEST(NetworkFaultModelTest, SameSeedSameDecisionsInAnyOrder) {
  NetworkSpec spec = Network(Make(Kind::kAllToAll));
  spec.loss = 0.4;
  spec.seed = 77;
  const Ids ids{1, 2, 3};
  const NetworkFaultModel first(spec, ids, kDt);
  const NetworkFaultModel second(spec, ids, kDt);
  spec.seed = 78;
  const NetworkFaultModel other_seed(spec, ids, kDt);
  int differ = 0;
  for (std::uint64_t k = 0; k < 2000; ++k) {
    // Query the second model backwards in time: the answer depends on nothing but the tick.
    const std::uint64_t back = 1999 - k;
    ASSERT_EQ(first.Delivered(1, 2, back), second.Delivered(1, 2, back));
    ASSERT_EQ(first.Delivered(3, 1, k), second.Delivered(3, 1, k));
    ASSERT_EQ(first.Delivered(1, 2, k),
              !(NetworkFaultModel::LossDraw(77, 1, 2, k) < 0.4));
    differ += first.Delivered(1, 2, k) != other_seed.Delivered(1, 2, k);
  }
  // Independent draws with p = 0.4 differ with probability 2 · 0.4 · 0.6 = 0.48.
  EXPECT_NEAR(differ / 2000.0, 0.48, ThreeSigma(0.48, 2000));
}

TEST(NetworkFaultModelTest, DropRateWithinThreeSigma) {
  for (const double p : {0.05, 0.3, 0.9}) {
    NetworkSpec spec = Network(Make(Kind::kAllToAll));
    spec.loss = p;
    spec.seed = 2024;
    const NetworkFaultModel model(spec, Ids{1, 2}, kDt);
    int dropped = 0;
    for (std::uint64_t k = 0; k < kDraws; ++k) dropped += !model.Delivered(1, 2, k);
    EXPECT_NEAR(static_cast<double>(dropped) / kDraws, p, ThreeSigma(p, kDraws)) << "p = " << p;
  }
  // The draw itself is uniform: its mean and the fraction below 1/4 (3σ bands).
  double sum = 0.0;
  int below = 0;
  for (std::uint64_t k = 0; k < kDraws; ++k) {
    const double u = NetworkFaultModel::LossDraw(5, 4, 7, k);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    below += u < 0.25;
  }
  EXPECT_NEAR(sum / kDraws, 0.5, 3.0 * std::sqrt(1.0 / 12.0 / kDraws));
  EXPECT_NEAR(static_cast<double>(below) / kDraws, 0.25, ThreeSigma(0.25, kDraws));
}

// Drops on different links (either direction of one pair, links sharing a sender, links
// sharing a receiver) and on consecutive ticks of one link are independent: each joint drop
// frequency is p² within its 3σ band.
TEST(NetworkFaultModelTest, DifferentLinksDropIndependently) {
  const double p = 0.3;
  NetworkSpec spec = Network(Make(Kind::kAllToAll));
  spec.loss = p;
  spec.seed = 9;
  const NetworkFaultModel model(spec, Ids{1, 2, 3}, kDt);
  struct Pair {
    std::uint16_t from_a, to_a, from_b, to_b;
    std::uint64_t lag;
  };
  const Pair pairs[] = {{1, 2, 2, 1, 0}, {1, 2, 1, 3, 0}, {1, 3, 2, 3, 0}, {1, 2, 1, 2, 1}};
  for (const Pair& pr : pairs) {
    int both = 0;
    for (std::uint64_t k = 0; k < kDraws; ++k) {
      both += !model.Delivered(pr.from_a, pr.to_a, k) && !model.Delivered(pr.from_b, pr.to_b, k + pr.lag);
    }
    EXPECT_NEAR(static_cast<double>(both) / kDraws, p * p, ThreeSigma(p * p, kDraws))
        << pr.from_a << "→" << pr.to_a << " vs " << pr.from_b << "→" << pr.to_b << " lag " << pr.lag;
  }
}

TEST(NetworkFaultModelTest, LossZeroNeverDropsLossOneAlwaysDrops) {
  NetworkSpec spec = Network(Make(Kind::kAllToAll));
  spec.loss = 1.0;
  NetworkFaultModel model(spec, Ids{1, 2}, kDt);
  ASSERT_TRUE(model.SetLoss(0.0, 5000));
  for (std::uint64_t k = 0; k < 10000; ++k) {
    ASSERT_EQ(model.Delivered(1, 2, k), k >= 5000) << "k = " << k;
  }
}

// A message sent at tick k is usable from k + delay + 1 (the +1: lockstep uses tick k−1's
// messages at tick k).
TEST(NetworkFaultModelTest, DelaySemantics) {
  NetworkSpec spec = Network(Make(Kind::kAllToAll));
  spec.delay_ticks = 3;
  NetworkFaultModel model(spec, Ids{1, 2}, kDt);
  EXPECT_EQ(model.DelayTicks(0), 3);
  EXPECT_EQ(model.UsableTick(10), 14u);
  ASSERT_TRUE(model.SetDelay(0, 100));
  ASSERT_TRUE(model.SetDelay(7, 200));
  EXPECT_FALSE(model.SetDelay(-1, 300));
  EXPECT_EQ(model.UsableTick(99), 103u);
  EXPECT_EQ(model.UsableTick(100), 101u);
  EXPECT_EQ(model.UsableTick(199), 200u);
  EXPECT_EQ(model.UsableTick(200), 208u);
  EXPECT_EQ(model.max_delay_ticks(), 7);

  spec.delay_ticks = 0;
  const NetworkFaultModel none(spec, Ids{1, 2}, kDt);
  EXPECT_EQ(none.UsableTick(41), 42u);
}

TEST(NetworkFaultModelTest, RuntimeChangesTakeEffectFromTheirTick) {
  NetworkSpec spec = Network(Make(Kind::kAllToAll));
  spec.loss = 0.1;
  const Ids ids{1, 2, 3};
  NetworkFaultModel model(spec, ids, kDt);

  ASSERT_TRUE(model.SetLinkLoss(1, 2, 0.7, 50));
  ASSERT_TRUE(model.SetLoss(0.2, 100));  // all links, clears the 1→2 override
  ASSERT_TRUE(model.SetLinkLoss(2, 1, 0.9, 100));  // same tick, later call: applies after
  EXPECT_DOUBLE_EQ(model.LinkLoss(1, 2, 49), 0.1);
  EXPECT_DOUBLE_EQ(model.LinkLoss(1, 2, 50), 0.7);
  EXPECT_DOUBLE_EQ(model.LinkLoss(2, 1, 50), 0.1);  // directed
  EXPECT_DOUBLE_EQ(model.LinkLoss(1, 2, 100), 0.2);
  EXPECT_DOUBLE_EQ(model.LinkLoss(2, 1, 100), 0.9);
  EXPECT_TRUE(std::isnan(model.LinkLoss(1, 9, 0)));

  ASSERT_TRUE(model.CutLink(1, 3, 30));
  ASSERT_TRUE(model.RestoreLink(1, 3, 60));
  EXPECT_TRUE(model.LinkUp(1, 3, 29));
  EXPECT_FALSE(model.LinkUp(1, 3, 30));
  EXPECT_TRUE(model.LinkUp(3, 1, 30));  // the other direction is untouched
  EXPECT_TRUE(model.LinkUp(1, 3, 60));
  for (std::uint64_t k = 30; k < 60; ++k) EXPECT_FALSE(model.Delivered(1, 3, k));

  ASSERT_TRUE(model.SetTopology(Make(Kind::kLine), 200));
  EXPECT_EQ(model.Neighbours(1, 199), (Ids{2, 3}));
  EXPECT_EQ(model.Neighbours(1, 200), (Ids{2}));
  EXPECT_EQ(model.Neighbours(3, 200), (Ids{2}));

  // Bad arguments change nothing.
  EXPECT_FALSE(model.SetLoss(1.5, 0));
  EXPECT_FALSE(model.SetLoss(std::nan(""), 0));
  EXPECT_FALSE(model.SetLinkLoss(1, 1, 0.5, 0));
  EXPECT_FALSE(model.SetLinkLoss(1, 9, 0.5, 0));
  EXPECT_FALSE(model.CutLink(9, 1, 0));
  EXPECT_FALSE(model.RestoreLink(2, 2, 0));
  EXPECT_FALSE(model.SetTopology(Make(Kind::kEdges, {{1, 9}}), 0));
  EXPECT_FALSE(model.SetTopology(Make(Kind::kEdges, {{2, 2}}), 0));
  EXPECT_DOUBLE_EQ(model.LinkLoss(1, 2, 0), 0.1);
  EXPECT_EQ(model.Neighbours(1, 0), (Ids{2, 3}));
}

TEST(NetworkFaultModelTest, SetTopologyReplacesTheSchedule) {
  NetworkSpec spec = Network(Make(Kind::kAllToAll));
  spec.schedule.push_back({0.0, Make(Kind::kEdges, {{1, 2}})});
  spec.schedule.push_back({1.0, Make(Kind::kEdges, {{2, 3}})});
  spec.switch_period = 2.0;
  NetworkFaultModel model(spec, Ids{1, 2, 3}, kDt);
  EXPECT_EQ(model.Neighbours(3, 150), (Ids{2}));
  ASSERT_TRUE(model.SetTopology(Make(Kind::kEdges, {{1, 3}}), 120));
  for (std::uint64_t k = 120; k < 1000; k += 37) EXPECT_EQ(model.Neighbours(3, k), (Ids{1})) << k;
}

TEST(NetworkFaultModelTest, ConstructorValidates) {
  const NetworkSpec ok = Network(Make(Kind::kAllToAll));
  EXPECT_NO_THROW(NetworkFaultModel(ok, Ids{1, 2}, kDt));
  EXPECT_THROW(NetworkFaultModel(ok, Ids{1, 2}, 0.0), std::invalid_argument);
  EXPECT_THROW(NetworkFaultModel(ok, Ids{1, 1}, kDt), std::invalid_argument);
  auto with = [&](auto edit) {
    NetworkSpec s = ok;
    edit(s);
    return s;
  };
  EXPECT_THROW(NetworkFaultModel(with([](auto& s) { s.loss = -0.1; }), Ids{1, 2}, kDt), std::invalid_argument);
  EXPECT_THROW(NetworkFaultModel(with([](auto& s) { s.delay_ticks = -1; }), Ids{1, 2}, kDt), std::invalid_argument);
  EXPECT_THROW(NetworkFaultModel(with([](auto& s) { s.neighbor_timeout = 0.0; }), Ids{1, 2}, kDt),
               std::invalid_argument);
  EXPECT_THROW(NetworkFaultModel(with([](auto& s) { s.topology = Make(Kind::kEdges, {{1, 7}}); }), Ids{1, 2}, kDt),
               std::invalid_argument);
  EXPECT_THROW(NetworkFaultModel(with([](auto& s) {
                 s.schedule.push_back({2.0, Make(Kind::kLine)});
                 s.schedule.push_back({1.0, Make(Kind::kLine)});
               }),
                                 Ids{1, 2}, kDt),
               std::invalid_argument);
}

TEST(NetworkFaultModelTest, QueriesDoNotAllocate) {
  NetworkSpec spec = Network(Make(Kind::kRing));
  spec.loss = 0.2;
  spec.schedule.push_back({0.0, Make(Kind::kLine)});
  spec.switch_period = 1.0;
  NetworkFaultModel model(spec, Ids{1, 2, 3, 4}, kDt);
  ASSERT_TRUE(model.SetLinkLoss(1, 2, 0.5, 10));
  ASSERT_TRUE(model.SetDelay(2, 20));
  const std::size_t before = test::AllocationCount();
  int delivered = 0;
  for (std::uint64_t k = 0; k < 500; ++k) {
    delivered += model.Delivered(1, 2, k) + model.Delivered(3, 2, k);
    delivered += static_cast<int>(model.UsableTick(k) - k);
  }
  EXPECT_EQ(test::AllocationCount(), before);
  EXPECT_GT(delivered, 0);
}

}  // namespace
}  // namespace fleet::vehicle
