// The cores' parameters from a mission file: every field lands where it belongs, the vehicle's
// model defaults to the airframe and may differ from it.

#include "config/loader/vehicle_params.hpp"

#include <gtest/gtest.h>

namespace fleet::vehicle {
namespace {

constexpr char kMission[] = R"(
vehicles:
  - {id: 4, start: {position: [0, 0, 1]}, goal: {position: [10, 0, 1]},
     limits: {v_d_max: 5, a_d_max: 3, v_max: 8, a_max: 9}, start_delay: 1.25}
airframe: {mass: 2.0, thrust_coefficient: 1.0e-5, rotor_speed_max: 1000, linear_drag: [0.2, 0.2, 0.3]}
path_following: {kp: 5, kv: 4, ki: 1.5, k_R: 9, yaw_deg: 30, max_tilt_deg: 35, max_rate: 4,
                 integral_limit: 2.5, integral_zone: 0.8}
coordination: {a: 1.5, b: 2.5, epsilon: 0.3, alpha_gain: 0.7, enabled: false}
simulation: {dt_ctrl: 0.02, dt_phys: 0.002}
)";

TEST(GuidanceConfigTest, FillsEveryCoreFromTheMission) {
  const mission::Mission m = mission::ParseMission(kMission, "test.yaml");
  const GuidanceParams p = GuidanceParamsFor(m, 4);
  EXPECT_EQ(p.path_following.kp, 5.0);
  EXPECT_EQ(p.path_following.kv, 4.0);
  EXPECT_EQ(p.path_following.ki, 1.5);
  EXPECT_EQ(p.path_following.k_R, 9.0);
  EXPECT_EQ(p.path_following.yaw_deg, 30.0);
  EXPECT_EQ(p.path_following.max_tilt_deg, 35.0);
  EXPECT_EQ(p.path_following.max_rate, 4.0);
  EXPECT_EQ(p.path_following.integral_limit, 2.5);
  EXPECT_EQ(p.path_following.integral_zone, 0.8);
  EXPECT_EQ(p.path_following.v_max, 8.0);
  // No vehicle_model section: the vehicle believes the airframe.
  EXPECT_EQ(p.path_following.mass, 2.0);
  EXPECT_EQ(p.path_following.linear_drag, Eigen::Vector3d(0.2, 0.2, 0.3));
  EXPECT_NEAR(p.path_following.thrust_max, 4 * 1.0e-5 * 1000.0 * 1000.0, 1e-9);
  EXPECT_EQ(p.coordination.a, 1.5);
  EXPECT_EQ(p.coordination.b, 2.5);
  EXPECT_EQ(p.coordination.epsilon, 0.3);
  EXPECT_EQ(p.coordination.alpha_gain, 0.7);
  EXPECT_FALSE(p.coordination.enabled);
  EXPECT_DOUBLE_EQ(p.coordination.limits.gamma_dot_max, VirtualTimeLimits::FromLimits(m.vehicles[0].limits).gamma_dot_max);
  EXPECT_EQ(p.target.a_brake, 1.5);  // half a_d_max
  EXPECT_EQ(p.dt_ctrl, 0.02);
  EXPECT_EQ(p.start_delay, 1.25);
  EXPECT_NO_THROW(GuidanceCore{p});
}

TEST(GuidanceConfigTest, TheVehicleModelOverridesOnlyWhatItNames) {
  const mission::Mission m = mission::ParseMission(
      std::string(kMission) + "vehicle_model: {mass: 1.4, linear_drag: [0.14, 0.14, 0.21]}\n", "test.yaml");
  const GuidanceParams p = GuidanceParamsFor(m, 4);
  EXPECT_EQ(p.path_following.mass, 1.4);
  EXPECT_EQ(p.path_following.linear_drag, Eigen::Vector3d(0.14, 0.14, 0.21));
  EXPECT_NEAR(p.path_following.thrust_max, 4 * 1.0e-5 * 1000.0 * 1000.0, 1e-9);  // from the airframe
  EXPECT_EQ(m.airframe.mass, 2.0);  // the simulated vehicle is unchanged
}

TEST(GuidanceConfigTest, UnknownVehicleIsAnErrorNamingTheFile) {
  const mission::Mission m = mission::ParseMission(kMission, "test.yaml");
  try {
    GuidanceParamsFor(m, 7);
    FAIL() << "no error for vehicle 7";
  } catch (const mission::MissionError& e) {
    EXPECT_NE(std::string(e.what()).find("no vehicle with id 7"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fleet::vehicle
