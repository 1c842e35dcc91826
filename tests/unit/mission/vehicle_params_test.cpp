// The cores' parameters from a mission file: every field lands where it belongs, the vehicle's
// model defaults to the airframe and may differ from it.

#include "config/loader/vehicle_params.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "config/parameters/parameter.hpp"
#include "simulator/core/obstacle_field.hpp"

namespace fleet::vehicle {
namespace {

constexpr char kMinimal[] = R"(
vehicles:
  - {id: 1, start: {position: [0, 0, 1]}, goal: {position: [10, 0, 1]}}
)";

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

TEST(VehicleParamsTest, FillsEveryCoreFromTheMission) {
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

TEST(VehicleParamsTest, TheVehicleModelOverridesOnlyWhatItNames) {
  const mission::Mission m = mission::ParseMission(
      std::string(kMission) + "vehicle_model: {mass: 1.4, linear_drag: [0.14, 0.14, 0.21]}\n", "test.yaml");
  const GuidanceParams p = GuidanceParamsFor(m, 4);
  EXPECT_EQ(p.path_following.mass, 1.4);
  EXPECT_EQ(p.path_following.linear_drag, Eigen::Vector3d(0.14, 0.14, 0.21));
  EXPECT_NEAR(p.path_following.thrust_max, 4 * 1.0e-5 * 1000.0 * 1000.0, 1e-9);  // from the airframe
  EXPECT_EQ(m.airframe.mass, 2.0);  // the simulated vehicle is unchanged
}

TEST(VehicleParamsTest, UnknownVehicleIsAnErrorNamingTheFile) {
  const mission::Mission m = mission::ParseMission(kMission, "test.yaml");
  try {
    GuidanceParamsFor(m, 7);
    FAIL() << "no error for vehicle 7";
  } catch (const mission::MissionError& e) {
    EXPECT_NE(std::string(e.what()).find("no vehicle with id 7"), std::string::npos) << e.what();
  }
}


// One definition per parameter: a mission that sets nothing flies the cores' own defaults. A
// second default written anywhere on the way (loader, vehicle_params) makes this differ.
TEST(VehicleParamsTest, AnEmptySectionFliesTheCoresOwnDefaults) {
  const mission::Mission m = mission::ParseMission(kMinimal, "test.yaml");
  const AvoidanceParams a = AvoidanceParamsFor(m, 1);
  EXPECT_EQ(a.enabled, AvoidanceParams{}.enabled);
  EXPECT_EQ(a.replan_lead, AvoidanceParams{}.replan_lead);
  EXPECT_EQ(a.collision.d_safe, CollisionParams{}.d_safe);
  EXPECT_EQ(a.collision.t_sep, CollisionParams{}.t_sep);
  EXPECT_EQ(a.collision.horizon, CollisionParams{}.horizon);
  EXPECT_EQ(a.collision.detection_range, sim::ObstacleSensingSpec{}.detection_range);
  EXPECT_EQ(a.speed.margin, SpeedAdjustmentParams{}.margin);
  EXPECT_EQ(a.speed.accel_fraction, SpeedAdjustmentParams{}.accel_fraction);
  EXPECT_EQ(a.speed.range_fraction, SpeedAdjustmentParams{}.range_fraction);
  EXPECT_EQ(a.detour.margin, DetourParams{}.margin);
  EXPECT_EQ(a.detour.max_position, DetourParams{}.max_position);
  EXPECT_EQ(a.detour.max_position_with_plans, DetourParams{}.max_position_with_plans);
  EXPECT_EQ(a.detour.max_velocity, DetourParams{}.max_velocity);
  EXPECT_EQ(a.detour.max_acceleration, DetourParams{}.max_acceleration);
  EXPECT_EQ(a.stop.d_safe, StopGuardParams{}.d_safe);
  const GuidanceParams g = GuidanceParamsFor(m, 1);
  const PathFollowingGains gains;
  EXPECT_EQ(g.path_following.kp, gains.kp);
  EXPECT_EQ(g.path_following.ki, gains.ki);
  EXPECT_EQ(g.path_following.max_tilt_deg, gains.max_tilt_deg);
  EXPECT_EQ(g.path_following.integral_zone, gains.integral_zone);
  EXPECT_EQ(g.coordination.a, CoordinationGains{}.a);
  EXPECT_EQ(g.coordination.epsilon, CoordinationGains{}.epsilon);
  // The believed airframe of an empty mission is the default airframe, thrust limit included.
  EXPECT_EQ(g.path_following.mass, sim::AirframeSpec{}.mass);
  EXPECT_EQ(g.path_following.thrust_max, sim::AirframeSpec{}.MaxThrust());
  EXPECT_EQ(m.obstacle_sensing.track_noise.position, sim::TrackNoise{}.position);
}

TEST(VehicleParamsTest, TheAvoidanceMarginsAreMissionKeys) {
  const mission::Mission m = mission::ParseMission(
      std::string(kMinimal) + "avoidance: {speed_margin: 0.25, detour_margin: 0.15, detection_range: 30}\n",
      "test.yaml");
  const AvoidanceParams a = AvoidanceParamsFor(m, 1);
  EXPECT_EQ(a.speed.margin, 0.25);
  EXPECT_EQ(a.detour.margin, 0.15);
  EXPECT_EQ(a.collision.detection_range, 30.0);
  try {
    mission::ParseMission(std::string(kMinimal) + "avoidance: {detour_margin: -0.1}\n", "test.yaml");
    FAIL() << "a negative detour margin was accepted";
  } catch (const mission::MissionError& e) {
    EXPECT_STREQ(e.what(), "test.yaml: avoidance.detour_margin = -0.1 (must be >= 0)");
  }
}

// The ranges a core declares apply to a struct built in code too (params::Check), with the key
// of the file, nested sections and rules between parameters included.
TEST(VehicleParamsTest, TheCoresRangesCheckStructsBuiltInCode) {
  EXPECT_FALSE(params::Check(AvoidanceSettings{}).has_value());
  AvoidanceSettings a;
  a.max_deviation.velocity = 0.0;
  const auto bad = params::Check(a);
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(bad->key, "max_deviation.velocity");
  EXPECT_EQ(bad->what, " = 0 (must be > 0)");
  PathFollowingGains gains;
  gains.ki = gains.kp * gains.kv;  // Routh–Hurwitz: unstable
  const auto unstable = params::Check(gains);
  ASSERT_TRUE(unstable.has_value());
  EXPECT_EQ(unstable->key, "ki");
  sim::ObstacleSensingSpec sensing;
  sensing.track_noise.velocity = std::nan("");
  const auto noise = params::Check(sensing);
  ASSERT_TRUE(noise.has_value());
  EXPECT_EQ(noise->key, "track_noise.velocity");
}

}  // namespace
}  // namespace fleet::vehicle
