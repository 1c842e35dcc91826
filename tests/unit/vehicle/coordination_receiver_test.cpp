// The receiving side of the coordination network: the fault model decides, the neighbour table
// keeps, the law gets the fresh γ of live neighbours.

#include "vehicle/core/coordination_receiver.hpp"

#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"

namespace fleet::vehicle {
namespace {

constexpr double kDt = 0.01;  // [s]

NetworkSpec Perfect() {
  NetworkSpec n;
  n.neighbor_timeout = 0.05;  // 5 ticks
  return n;
}

TEST(CoordinationReceiverTest, FilesWhatTheModelDeliversAndHandsOutTheLiveFreshOnes) {
  NetworkSpec line = Perfect();
  line.topology.kind = Topology::Kind::kLine;  // 1-2-3: vehicle 1 hears 2 only
  CoordinationReceiver r(line, {1, 2, 3}, 1, kDt);
  EXPECT_FALSE(r.Offer(3, 0.5, 1.0, 0));  // no link 3 → 1
  EXPECT_FALSE(r.Offer(1, 0.5, 1.0, 0));  // its own
  EXPECT_TRUE(r.Offer(2, 0.25, 1.0, 0));
  EXPECT_EQ(r.Usable(0, {1, 2, 3}).size(), 0u);  // usable from tick 1
  const GammaSpan at_1 = r.Usable(1, {1, 2, 3});
  ASSERT_EQ(at_1.size(), 1u);
  EXPECT_NEAR(at_1[0], 0.25 + kDt, 1e-12);  // extrapolated over its one tick of age
  EXPECT_EQ(r.used_ids(), std::vector<std::uint16_t>{2});
  EXPECT_EQ(r.Usable(1, {1, 3}).size(), 0u);  // 2 declared lost: out at once
}

TEST(CoordinationReceiverTest, AMessageIsStaleOnceItCanNoLongerBeFresh) {
  CoordinationReceiver r(Perfect(), {1, 2}, 1, kDt);
  // Sent at tick 10, usable at 11, fresh through 11 + 5 = 16.
  EXPECT_FALSE(r.Stale(10, 16));
  EXPECT_TRUE(r.Stale(10, 17));
  ASSERT_TRUE(r.Offer(2, 0.1, 1.0, 10));
  EXPECT_EQ(r.Usable(16, {1, 2}).size(), 1u);
  EXPECT_EQ(r.Usable(17, {1, 2}).size(), 0u);  // what Stale said
}

TEST(CoordinationReceiverTest, OfferAndUsableDoNotAllocate) {
  CoordinationReceiver r(Perfect(), {1, 2, 3, 4}, 1, kDt);
  const std::vector<std::uint16_t> live{1, 2, 3, 4};
  const std::size_t before = test::AllocationCount();
  for (std::uint64_t k = 0; k < 200; ++k) {
    for (std::uint16_t j : {2, 3, 4}) r.Offer(j, 0.01 * static_cast<double>(k), 1.0, k);
    r.Usable(k, live);
  }
  EXPECT_EQ(test::AllocationCount(), before);
}

}  // namespace
}  // namespace fleet::vehicle
