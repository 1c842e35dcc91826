// The simulator's command check (simulator/core/command_check.hpp): a command for a tick the clock
// has not published, or beyond what any of the vehicle's commands can be, never reaches the
// autopilot.

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "simulator/core/command_check.hpp"

namespace fleet::sim {
namespace {

TEST(CommandCheckTest, BoundsAreTheLargerThrustAndTheRateLimitWithTheMargin) {
  const AirframeSpec airframe;  // 4 k_f w_max^2 = 4 * 8.5e-6 * 1100^2 = 41.14 N
  const CommandBounds truth = CommandBoundsFor(airframe, 10.0, 6.0);
  EXPECT_NEAR(truth.thrust_max, kCommandMargin * 41.14, 1e-9);
  EXPECT_DOUBLE_EQ(truth.rate_max, kCommandMargin * 6.0);
  const CommandBounds belief = CommandBoundsFor(airframe, 60.0, 6.0);  // the vehicle believes in more
  EXPECT_DOUBLE_EQ(belief.thrust_max, kCommandMargin * 60.0);
}

TEST(CommandCheckTest, RefusesCommandsFromTheFutureOrBeyondTheAirframe) {
  const CommandBounds bounds{80.0, 12.0};
  const ThrustRateCommand hover{14.7, Eigen::Vector3d(0.1, -0.2, 0.0)};
  EXPECT_EQ(CheckCommand(41, 41, hover, bounds), std::nullopt);
  EXPECT_EQ(CheckCommand(40, 41, hover, bounds), std::nullopt);  // late: the caller drops it as stale
  EXPECT_EQ(CheckCommand(42, 41, hover, bounds), "from the future: for tick 42, the clock is at tick 41");
  EXPECT_EQ(CheckCommand(std::numeric_limits<std::uint64_t>::max(), 41, hover, bounds),
            "from the future: for tick 18446744073709551615, the clock is at tick 41");
  EXPECT_EQ(CheckCommand(41, 41, ThrustRateCommand{80.5, Eigen::Vector3d::Zero()}, bounds),
            "thrust 80.5 N (must be in [0, 80] N)");
  EXPECT_TRUE(CheckCommand(41, 41, ThrustRateCommand{-1.0, Eigen::Vector3d::Zero()}, bounds));
  EXPECT_TRUE(CheckCommand(41, 41, ThrustRateCommand{std::nan(""), Eigen::Vector3d::Zero()}, bounds));
  EXPECT_EQ(CheckCommand(41, 41, ThrustRateCommand{14.7, Eigen::Vector3d(0.0, 0.0, 13.0)}, bounds),
            "|w_B| = 13 rad/s (at most 12 rad/s)");
  EXPECT_TRUE(CheckCommand(41, 41, ThrustRateCommand{14.7, Eigen::Vector3d(1e300, 1e300, 0.0)}, bounds));
  EXPECT_EQ(CheckCommand(41, 41, ThrustRateCommand{80.0, Eigen::Vector3d(0.0, 12.0, 0.0)}, bounds), std::nullopt);
}

}  // namespace
}  // namespace fleet::sim
