#include "vehicle/core/neighbour_table.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"

namespace fleet::vehicle {
namespace {

constexpr double kDt = 0.01;       // [s]
constexpr double kTimeout = 0.5;   // [s] = 50 ticks
constexpr double kRounding = 1e-12;

TEST(NeighbourTableTest, TimeoutInTicksAbsorbsRounding) {
  const NeighbourTable table({1, 2}, kDt, kTimeout);
  EXPECT_EQ(table.timeout_ticks(), 50u);  // 0.5 / 0.01 = 49.999999999999993 in doubles
  EXPECT_THROW(NeighbourTable({1, 1}, kDt, kTimeout), std::invalid_argument);
  EXPECT_THROW(NeighbourTable({1}, 0.0, kTimeout), std::invalid_argument);
  EXPECT_THROW(NeighbourTable({1}, kDt, 0.0), std::invalid_argument);
  EXPECT_THROW(NeighbourTable({1}, kDt, kTimeout, 0), std::invalid_argument);
}

TEST(NeighbourTableTest, SampleIsUsableFromItsUsableTick) {
  NeighbourTable table({1, 2}, kDt, kTimeout, 8, AgeCompensation::kNone);
  ASSERT_EQ(table.Record(2, 3.0, 1.0, 10, 13), RecordStatus::kOk);  // delay 2 (+1)
  EXPECT_EQ(table.Fresh(12).size(), 0u);
  const GammaSpan at13 = table.Fresh(13);
  ASSERT_EQ(at13.size(), 1u);
  EXPECT_EQ(at13[0], 3.0);
  EXPECT_EQ(table.fresh_ids()[0], 2);
  EXPECT_EQ(table.fresh_count(), 1u);
}

TEST(NeighbourTableTest, ExtrapolatesByTheAgeOfTheSample) {
  NeighbourTable table({7}, kDt, kTimeout);  // kExtrapolate
  ASSERT_EQ(table.Record(7, 2.0, 0.8, 100, 101), RecordStatus::kOk);
  // At tick 105 the sample is 5 ticks old: γ_j + γ̇_j · 5 dt.
  const GammaSpan g = table.Fresh(105);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_NEAR(g[0], 2.0 + 0.8 * 5 * kDt, kRounding);
  // A non-finite γ̇_j falls back to the raw γ_j.
  ASSERT_EQ(table.Record(7, 2.5, std::numeric_limits<double>::quiet_NaN(), 106, 107), RecordStatus::kOk);
  EXPECT_EQ(table.Fresh(110)[0], 2.5);
}

TEST(NeighbourTableTest, KeepsTheLatestStampWhenDelaysReorderMessages) {
  NeighbourTable table({1}, kDt, kTimeout, 8, AgeCompensation::kNone);
  // Sent at 20 with delay 5 (usable 26), sent at 22 with delay 0 (usable 23).
  ASSERT_EQ(table.Record(1, 20.0, 1.0, 20, 26), RecordStatus::kOk);
  ASSERT_EQ(table.Record(1, 22.0, 1.0, 22, 23), RecordStatus::kOk);
  EXPECT_EQ(table.Fresh(23)[0], 22.0);
  EXPECT_EQ(table.Fresh(26)[0], 22.0);  // the older one arriving later does not replace it
  EXPECT_EQ(table.Record(1, 22.0, 1.0, 22, 23), RecordStatus::kDuplicate);
}

// A neighbour silent for longer than neighbor_timeout is dropped; it comes back when it
// delivers again.
TEST(NeighbourTableTest, TimeoutDropsASilentNeighbour) {
  NeighbourTable table({1, 2}, kDt, kTimeout);
  ASSERT_EQ(table.Record(1, 1.0, 1.0, 99, 100), RecordStatus::kOk);
  ASSERT_EQ(table.Record(2, 1.0, 1.0, 99, 100), RecordStatus::kOk);
  // Only vehicle 2 keeps talking.
  for (std::uint64_t k = 100; k <= 200; ++k) {
    const GammaSpan g = table.Fresh(k);
    const bool one_fresh = k - 100 <= 50;  // last delivery at tick 100, timeout 50 ticks
    ASSERT_EQ(g.size(), one_fresh ? 2u : 1u) << "k = " << k;
    if (!one_fresh) {
      EXPECT_EQ(table.fresh_ids()[0], 2);
    }
    ASSERT_EQ(table.Record(2, 1.0 + (k - 99) * kDt, 1.0, k, k + 1), RecordStatus::kOk);
  }
  ASSERT_EQ(table.Record(1, 2.0, 1.0, 200, 201), RecordStatus::kOk);
  EXPECT_EQ(table.Fresh(201).size(), 2u);

  table.Forget(2);
  EXPECT_EQ(table.Fresh(201).size(), 1u);
  table.Clear();
  EXPECT_EQ(table.Fresh(201).size(), 0u);
}

TEST(NeighbourTableTest, RejectsUnknownNonFiniteAndOverflow) {
  NeighbourTable table({1, 2}, kDt, kTimeout, 2);
  EXPECT_EQ(table.Record(9, 1.0, 1.0, 0, 1), RecordStatus::kUnknownSender);
  EXPECT_EQ(table.Record(1, std::numeric_limits<double>::infinity(), 1.0, 0, 1), RecordStatus::kNotFinite);
  EXPECT_EQ(table.Record(1, 1.0, 1.0, 0, 10), RecordStatus::kOk);
  EXPECT_EQ(table.Record(1, 1.0, 1.0, 1, 11), RecordStatus::kOk);
  EXPECT_EQ(table.Record(1, 1.0, 1.0, 2, 12), RecordStatus::kQueueFull);
  EXPECT_EQ(table.Fresh(11).size(), 1u);  // frees the queue
  EXPECT_EQ(table.Record(1, 1.0, 1.0, 2, 12), RecordStatus::kOk);
}

TEST(NeighbourTableTest, RecordAndFreshDoNotAllocate) {
  NeighbourTable table({1, 2, 3, 4}, kDt, kTimeout, 4);
  const std::size_t before = test::AllocationCount();
  double sum = 0.0;
  for (std::uint64_t k = 1; k < 200; ++k) {
    for (std::uint16_t id = 1; id <= 4; ++id) table.Record(id, k * kDt, 1.0, k, k + 2);
    for (const double g : table.Fresh(k)) sum += g;
  }
  EXPECT_EQ(test::AllocationCount(), before);
  EXPECT_GT(sum, 0.0);
}

}  // namespace
}  // namespace fleet::vehicle
