#include "simulator/core/disturbance.hpp"

#include <gtest/gtest.h>

namespace fleet::sim {
namespace {

TEST(DisturbanceTest, ForceIsTheSumOfTheActiveOnesOfThatVehicle) {
  std::vector<DisturbanceSpec> d(3);
  d[0] = {2, 1.0, 2.0, Eigen::Vector3d(-10, 0, 0)};   // vehicle 2, [1, 3)
  d[1] = {2, 2.5, 1.0, Eigen::Vector3d(0, 4, 1)};     // vehicle 2, [2.5, 3.5)
  d[2] = {3, 0.0, 10.0, Eigen::Vector3d(0, 0, -5)};   // another vehicle
  EXPECT_EQ(DisturbanceForce(d, 2, 0.999), Eigen::Vector3d::Zero());
  EXPECT_EQ(DisturbanceForce(d, 2, 1.0), Eigen::Vector3d(-10, 0, 0));   // from `at` on
  EXPECT_EQ(DisturbanceForce(d, 2, 2.7), Eigen::Vector3d(-10, 4, 1));   // both
  EXPECT_EQ(DisturbanceForce(d, 2, 3.0), Eigen::Vector3d(0, 4, 1));     // the first has ended
  EXPECT_EQ(DisturbanceForce(d, 2, 3.5), Eigen::Vector3d::Zero());
  EXPECT_EQ(DisturbanceForce(d, 1, 2.7), Eigen::Vector3d::Zero());      // no disturbance of its own
  EXPECT_EQ(DisturbanceForce(d, 3, 9.0), Eigen::Vector3d(0, 0, -5));
}

}  // namespace
}  // namespace fleet::sim
