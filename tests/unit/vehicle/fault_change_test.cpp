// ApplyFaultChange (vehicle/core/fault_change.hpp): a fault command applied to the receiver-side
// fault model from its tick on, or refused with the reason.

#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "vehicle/core/fault_change.hpp"

namespace fleet::vehicle {
namespace {

NetworkFaultModel ThreeVehicles() { return NetworkFaultModel(NetworkSpec{}, std::vector<std::uint16_t>{1, 2, 3}, 0.01); }

TEST(FaultChangeTest, AppliesFromItsTick) {
  NetworkFaultModel network = ThreeVehicles();
  FaultChange cut;
  cut.kind = FaultChange::Kind::kCut;
  cut.links = {{1, 2}};
  EXPECT_EQ(ApplyFaultChange(network, cut, 10, 63), "cut 1->2");
  EXPECT_TRUE(network.LinkUp(1, 2, 9));
  EXPECT_FALSE(network.LinkUp(1, 2, 10));
  EXPECT_TRUE(network.LinkUp(2, 1, 10));  // directed
  FaultChange line;
  line.kind = FaultChange::Kind::kTopology;
  line.topology = "line";
  EXPECT_EQ(ApplyFaultChange(network, line, 20, 63), "topology line");
  EXPECT_FALSE(network.LinkUp(1, 3, 20));
  FaultChange loss;
  loss.loss = 0.5;
  EXPECT_EQ(ApplyFaultChange(network, loss, 30, 63), "loss 0.5 on all links");
  EXPECT_DOUBLE_EQ(network.LinkLoss(2, 3, 30), 0.5);
}

TEST(FaultChangeTest, RefusesWhatTheModelCannotTake) {
  NetworkFaultModel network = ThreeVehicles();
  FaultChange star;
  star.kind = FaultChange::Kind::kTopology;
  star.topology = "star";  // used to become all_to_all silently
  EXPECT_EQ(ApplyFaultChange(network, star, 0, 63), "rejected (topology star): an unknown vehicle, or a value out of range");
  FaultChange delay;
  delay.kind = FaultChange::Kind::kDelay;
  delay.delay_ticks = 63;
  EXPECT_EQ(ApplyFaultChange(network, delay, 0, 63), "delay 63 ticks");
  for (const std::int64_t ticks : {std::int64_t{64}, std::int64_t{-1}, std::int64_t{std::numeric_limits<std::int32_t>::max()},
                                   std::numeric_limits<std::int64_t>::max()}) {
    delay.delay_ticks = ticks;
    EXPECT_NE(ApplyFaultChange(network, delay, 0, 63).rfind("rejected", 0), std::string::npos) << ticks;
  }
  FaultChange unknown;
  unknown.kind = FaultChange::Kind::kCut;
  unknown.links = {{1, 9}};
  EXPECT_EQ(ApplyFaultChange(network, unknown, 0, 63), "rejected (cut 1->9): an unknown vehicle, or a value out of range");
}

}  // namespace
}  // namespace fleet::vehicle
