// The recorder's filter (simulator/analysis/record_filter.hpp): rows of vehicles or obstacles the
// mission does not have never reach the files or the figures.

#include <gtest/gtest.h>

#include "config/loader/mission.hpp"
#include "simulator/analysis/record_filter.hpp"

namespace fleet::sim {
namespace {

constexpr const char* kMission = R"(
vehicles:
  - id: 3
    start: {position: [0, 0, 1]}
    goal: {position: [10, 0, 1]}
  - id: 8
    start: {position: [0, 5, 1]}
    goal: {position: [10, 5, 1]}
obstacles:
  - {id: 2, radius: 0.5, position: [5, 2, 1]}
)";

TEST(RecordFilterTest, OnlyTheMissionsVehiclesAndObstacles) {
  const RecordFilter filter(mission::ParseMission(kMission, "m.yaml"));
  EXPECT_EQ(filter.CheckVehicle(3), std::nullopt);
  EXPECT_EQ(filter.CheckVehicle(8), std::nullopt);
  EXPECT_EQ(filter.CheckVehicle(4), "vehicle 4 is not in the mission");
  EXPECT_EQ(filter.CheckVehicle(0), "vehicle 0 is not in the mission");
  EXPECT_EQ(filter.CheckObstacle(2), std::nullopt);
  EXPECT_EQ(filter.CheckObstacle(3), "obstacle 3 is not in the mission");
}

}  // namespace
}  // namespace fleet::sim
