#include "vehicle/core/path_following_controller.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "curved_trajectory.hpp"
#include "vehicle/core/virtual_target.hpp"

namespace fleet::vehicle {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kDtPhys = 0.001;  // plant step [s]
constexpr int kPhysPerCtrl = 10;   // controller at 10 ms
constexpr double kRateLag = 0.03;  // first-order rate-autopilot lag [s]
// Closed-form attitude errors are exact up to rounding of a few rotation products.
constexpr double kRounding = 1e-12;

// ---- The plant of the test, independent of the controller ----------------------------------
// m p̈ = thrust R e_z − m g e_z − R (c ⊙ Rᵀ v), q̇ = ½ q ⊗ (0, w), and either w = w_c (perfect
// autopilot) or ẇ = (w_c − w)/τ (first-order rate lag). Mass and drag c may differ from what the
// controller believes.

struct PlantState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Vector4d q = Eigen::Vector4d(1, 0, 0, 0);  // (w, x, y, z)
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();
};

struct PlantDerivative {
  Eigen::Vector3d p_dot, v_dot;
  Eigen::Vector4d q_dot;
  Eigen::Vector3d w_dot;
};

Eigen::Quaterniond ToQuaternion(const Eigen::Vector4d& q) {
  return Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized();
}

// The simulator's default airframe drag [N s/m], body frame (mission AirframeSpec).
const Eigen::Vector3d kAirframeDrag(0.10, 0.10, 0.15);

class Plant {
 public:
  Plant(double mass, double rate_lag, const Eigen::Vector3d& drag = kAirframeDrag)
      : mass_(mass), rate_lag_(rate_lag), drag_(drag) {}

  void Step(PlantState& x, const ThrustRateCommand& u, double dt) const {
    if (rate_lag_ == 0.0) x.w_B = u.w_B;
    const PlantDerivative k1 = Derivative(x, u);
    const PlantDerivative k2 = Derivative(Add(x, k1, dt / 2), u);
    const PlantDerivative k3 = Derivative(Add(x, k2, dt / 2), u);
    const PlantDerivative k4 = Derivative(Add(x, k3, dt), u);
    x.p_W += dt / 6 * (k1.p_dot + 2 * k2.p_dot + 2 * k3.p_dot + k4.p_dot);
    x.v_W += dt / 6 * (k1.v_dot + 2 * k2.v_dot + 2 * k3.v_dot + k4.v_dot);
    x.q += dt / 6 * (k1.q_dot + 2 * k2.q_dot + 2 * k3.q_dot + k4.q_dot);
    x.q.normalize();
    x.w_B += dt / 6 * (k1.w_dot + 2 * k2.w_dot + 2 * k3.w_dot + k4.w_dot);
  }

 private:
  PlantDerivative Derivative(const PlantState& x, const ThrustRateCommand& u) const {
    PlantDerivative d;
    const Eigen::Matrix3d R = ToQuaternion(x.q).toRotationMatrix();
    d.p_dot = x.v_W;
    d.v_dot = u.thrust / mass_ * R.col(2) - 9.81 * Eigen::Vector3d::UnitZ() -
              R * drag_.cwiseProduct(R.transpose() * x.v_W) / mass_;
    const Eigen::Vector3d& w = x.w_B;
    const double qw = x.q(0), qx = x.q(1), qy = x.q(2), qz = x.q(3);
    d.q_dot = 0.5 * Eigen::Vector4d(-qx * w.x() - qy * w.y() - qz * w.z(),
                                    qw * w.x() + qy * w.z() - qz * w.y(),
                                    qw * w.y() + qz * w.x() - qx * w.z(),
                                    qw * w.z() + qx * w.y() - qy * w.x());
    d.w_dot = rate_lag_ > 0.0 ? Eigen::Vector3d((u.w_B - x.w_B) / rate_lag_)
                              : Eigen::Vector3d::Zero();
    return d;
  }

  static PlantState Add(const PlantState& x, const PlantDerivative& d, double h) {
    PlantState y = x;
    y.p_W += h * d.p_dot;
    y.v_W += h * d.v_dot;
    y.q += h * d.q_dot;
    y.w_B += h * d.w_dot;
    return y;
  }

  double mass_;
  double rate_lag_;
  Eigen::Vector3d drag_;
};

VehicleState Measure(const PlantState& x) {
  VehicleState s;
  s.p_W = x.p_W;
  s.v_W = x.v_W;
  s.q_WB = ToQuaternion(x.q);
  s.w_B = x.w_B;
  return s;
}

double TiltDeg(const Eigen::Matrix3d& R_WB) {
  return std::acos(std::clamp(R_WB(2, 2), -1.0, 1.0)) / kDegToRad;
}

double TiltDeg(const Eigen::Vector3d& F_W) {
  return std::acos(std::clamp(F_W.normalized().z(), -1.0, 1.0)) / kDegToRad;
}

struct RunFigures {
  bool all_finite = true;
  double max_tilt_deg = 0.0;           // actual tilt of the body z axis
  double max_command_tilt_deg = 0.0;   // tilt of the limited force F_W
  double max_error_after = 0.0;        // max |p_c − p| from t_after on [m]
  double final_error = 0.0;            // |p_c − p| at the end [m]
  double max_rate = 0.0;               // max |w_c| component [rad/s]
  double along_track_error = 0.0;      // (p_c − p) · v̂_c at the end [m]
};

// Closed loop: target(t) at 10 ms, RK4 plant at 1 ms, zero-order hold in between; the
// controller's integral advances every tick. The plant is what the controller believes unless
// given.
RunFigures Fly(PathFollowingController controller, double rate_lag, PlantState x,
               const std::function<TargetCommand(double)>& target, double duration,
               double t_after, std::optional<Plant> truth = std::nullopt) {
  const Plant plant = truth ? *truth : Plant(controller.params().mass, rate_lag, controller.params().linear_drag);
  RunFigures figures;
  ThrustRateCommand u = controller.HoverCommand();
  const int ticks = static_cast<int>(std::lround(duration / (kDtPhys * kPhysPerCtrl)));
  for (int k = 0; k <= ticks; ++k) {
    const double t = k * kDtPhys * kPhysPerCtrl;
    const TargetCommand c = target(t);
    const PathFollowingOutput out = controller.Compute(Measure(x), c);
    controller.Integrate(out, kDtPhys * kPhysPerCtrl);
    u = out.command;
    figures.along_track_error = c.v_W.norm() > 0.0 ? (c.p_W - x.p_W).dot(c.v_W.normalized()) : 0.0;
    const double error = (c.p_W - x.p_W).norm();
    figures.all_finite = figures.all_finite && out.status == ControllerStatus::kOk &&
                         std::isfinite(u.thrust) && u.w_B.allFinite() && x.p_W.allFinite();
    figures.max_command_tilt_deg = std::max(figures.max_command_tilt_deg, TiltDeg(out.F_W));
    figures.max_rate = std::max(figures.max_rate, u.w_B.cwiseAbs().maxCoeff());
    if (t >= t_after) figures.max_error_after = std::max(figures.max_error_after, error);
    figures.final_error = error;
    if (k == ticks) break;
    for (int i = 0; i < kPhysPerCtrl; ++i) {
      plant.Step(x, u, kDtPhys);
      figures.max_tilt_deg =
          std::max(figures.max_tilt_deg, TiltDeg(ToQuaternion(x.q).toRotationMatrix()));
    }
  }
  return figures;
}

TargetCommand HoverAt(const Eigen::Vector3d& p_W) {
  TargetCommand c;
  c.p_W = p_W;
  return c;
}

// ---- Closed-loop behaviour -------------------------------------------------------------------

class ClosedLoopTest : public ::testing::TestWithParam<double> {};  // parameter: rate lag [s]

// From a 3 m offset (2, −2, 1) the vehicle settles on a hover target.
TEST_P(ClosedLoopTest, ConvergesFromAThreeMetreOffset) {
  const PathFollowingController controller;
  PlantState x;
  x.p_W = Eigen::Vector3d(2.0, -2.0, 3.0);
  const Eigen::Vector3d target(0.0, 0.0, 2.0);
  ASSERT_NEAR((x.p_W - target).norm(), 3.0, 1e-12);
  constexpr double kSettled = 0.05;  // [m] after 6 s
  // The body lags R_c, whose tilt is limited: allow the lag's overshoot beyond the limit.
  constexpr double kTiltOvershootDeg = 2.0;
  const RunFigures f =
      Fly(controller, GetParam(), x, [&](double) { return HoverAt(target); }, 6.0, 6.0);
  EXPECT_TRUE(f.all_finite);
  EXPECT_LT(f.final_error, kSettled);
  const double limit = controller.params().max_tilt_deg;
  EXPECT_LE(f.max_command_tilt_deg, limit + 1e-9);
  EXPECT_GT(f.max_command_tilt_deg, limit - 1e-6);  // the offset is large enough to saturate
  EXPECT_LE(f.max_tilt_deg, limit + kTiltOvershootDeg);
  EXPECT_LE(f.max_rate, controller.params().max_rate);
  RecordProperty("max_tilt_deg", std::to_string(f.max_tilt_deg));
}

// Following the curved trajectory at the planned pace from its start, at rest.
TEST_P(ClosedLoopTest, TracksTheCurvedTrajectory) {
  const PathFollowingController controller;
  VirtualTarget target;
  ASSERT_FALSE(target.SetTrajectory(test::CurvedTrajectory()).has_value());
  PlantState x;
  x.p_W = target.trajectory().Evaluate(0.0).p_W;
  ASSERT_TRUE(target.SetHoldPoint(x.p_W));
  constexpr double kTracking = 0.1;  // [m], after 1 s of transients
  const double T = target.duration();
  const RunFigures f = Fly(
      controller, GetParam(), x,
      [&](double t) { return target.Evaluate(VirtualTime{t, 1.0, 0.0}, true); }, T, 1.0);
  EXPECT_TRUE(f.all_finite);
  EXPECT_LT(f.max_error_after, kTracking);
  EXPECT_LE(f.max_tilt_deg, controller.params().max_tilt_deg);
  RecordProperty("max_error_after_1s", std::to_string(f.max_error_after));
}

// Through the braking arc and the hold: the vehicle ends at the stop point.
TEST_P(ClosedLoopTest, StopsAtTheEndOfTheBrakingArc) {
  const PathFollowingController controller;
  VirtualTarget target;
  ASSERT_FALSE(target.SetTrajectory(test::CurvedTrajectory()).has_value());
  PlantState x;
  x.p_W = target.trajectory().Evaluate(0.0).p_W;
  constexpr double kBrakingError = 0.3;  // [m]: the a_c step at the end is felt through the lags
  constexpr double kSettled = 0.05;      // [m], 6 s after the end (the stop takes 1.5 |v_f| / a_brake ≈ 3.5 s)
  const double T = target.duration();
  const RunFigures f = Fly(
      controller, GetParam(), x,
      [&](double t) { return target.Evaluate(VirtualTime{t, 1.0, 0.0}, true); }, T + 6.0, 1.0);
  EXPECT_TRUE(f.all_finite);
  EXPECT_LT(f.max_error_after, kBrakingError);
  EXPECT_LT(f.final_error, kSettled);
}

INSTANTIATE_TEST_SUITE_P(RateLag, ClosedLoopTest, ::testing::Values(0.0, kRateLag),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return info.param == 0.0 ? std::string("Perfect")
                                                    : std::string("Lag30ms");
                         });

// ---- Single ticks ----------------------------------------------------------------------------

TEST(PathFollowingControllerTest, HoversAtEquilibrium) {
  const PathFollowingController controller;
  VehicleState s;
  s.p_W = Eigen::Vector3d(1, 2, 3);
  const PathFollowingOutput out = controller.Compute(s, HoverAt(s.p_W));
  EXPECT_EQ(out.status, ControllerStatus::kOk);
  EXPECT_NEAR(out.command.thrust, 1.5 * 9.81, kRounding);
  EXPECT_LT(out.command.w_B.norm(), kRounding);
}

// A small roll error is corrected: e_R = sin φ e_x for a roll φ about x, so w_c = −k_R sin φ e_x,
// and flying those rates brings the roll back to zero.
TEST(PathFollowingControllerTest, AttitudeFeedbackReducesARollError) {
  const PathFollowingController controller;
  const double k_R = controller.params().k_R;
  for (double phi : {0.1, -0.1}) {
    VehicleState s;
    s.q_WB = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX());
    const PathFollowingOutput out = controller.Compute(s, HoverAt(s.p_W));
    EXPECT_NEAR(out.command.w_B.x(), -k_R * std::sin(phi), kRounding) << "phi " << phi;
    EXPECT_NEAR(out.command.w_B.y(), 0.0, kRounding);
    EXPECT_NEAR(out.command.w_B.z(), 0.0, kRounding);
    // The thrust is F · (R e_z) = m g cos φ.
    EXPECT_NEAR(out.command.thrust, 1.5 * 9.81 * std::cos(phi), kRounding);

    // Apply the rates to Ṙ = R [w]× (attitude only, 1 ms Euler-on-the-group steps) for 1 s:
    // the roll decays like e^{−k_R t}.
    Eigen::Quaterniond q = s.q_WB;
    for (int k = 0; k < 100; ++k) {
      VehicleState sk;
      sk.q_WB = q;
      const Eigen::Vector3d w = controller.Compute(sk, HoverAt(sk.p_W)).command.w_B;
      for (int i = 0; i < 10; ++i) {
        q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * kDtPhys,
                                                      w.norm() > 0 ? w.normalized()
                                                                   : Eigen::Vector3d::UnitX())))
                .normalized();
      }
    }
    const double roll_left = Eigen::AngleAxisd(q).angle();
    constexpr double kDecayBound = 2.0 * 0.1 * 3.4e-4;  // 2 · |φ₀| e^{−8}: e^{−k_R · 1 s} with margin
    EXPECT_LT(roll_left, kDecayBound) << "phi " << phi;
  }
}

// Pitch and yaw have the same sign convention: every axis of e_R opposes the error.
TEST(PathFollowingControllerTest, AttitudeFeedbackOpposesEveryAxis) {
  const PathFollowingController controller;
  const double k_R = controller.params().k_R;
  for (int axis = 0; axis < 3; ++axis) {
    VehicleState s;
    s.q_WB = Eigen::AngleAxisd(0.2, Eigen::Vector3d::Unit(axis));
    const Eigen::Vector3d w = controller.Compute(s, HoverAt(s.p_W)).command.w_B;
    EXPECT_NEAR(w(axis), -k_R * std::sin(0.2), kRounding) << "axis " << axis;
    EXPECT_NEAR(w.norm(), k_R * std::sin(0.2), kRounding) << "axis " << axis;
  }
}

TEST(PathFollowingControllerTest, TurnsTowardTheCommandedHeading) {
  PathFollowingParams params;
  params.yaw_deg = 90.0;
  const PathFollowingController controller(params);
  VehicleState s;  // heading 0
  const PathFollowingOutput out = controller.Compute(s, HoverAt(s.p_W));
  // e_R = −sin 90° e_z → w_z = +k_R, saturated at max_rate.
  EXPECT_NEAR(out.command.w_B.z(), params.max_rate, kRounding);
  EXPECT_TRUE(out.rate_limited);
  // At the commanded heading, nothing to correct.
  s.q_WB = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ());
  EXPECT_LT(controller.Compute(s, HoverAt(s.p_W)).command.w_B.norm(), kRounding);
}

TEST(PathFollowingControllerTest, LimitsTiltKeepingTheVerticalForce) {
  const PathFollowingController controller;
  const double m = controller.params().mass;
  VehicleState s;
  TargetCommand c;
  c.a_W = Eigen::Vector3d(30.0, -20.0, 1.0);  // far beyond 45°
  const PathFollowingOutput out = controller.Compute(s, c);
  EXPECT_TRUE(out.tilt_limited);
  EXPECT_NEAR(out.F_W.z(), m * (9.81 + 1.0), kRounding);
  EXPECT_NEAR(TiltDeg(out.F_W), controller.params().max_tilt_deg, 1e-9);
  // The horizontal direction is kept.
  EXPECT_NEAR(out.F_W.y() / out.F_W.x(), -20.0 / 30.0, kRounding);
}

TEST(PathFollowingControllerTest, KeepsAMinimumVerticalThrust) {
  const PathFollowingController controller;
  const double m = controller.params().mass;
  VehicleState s;
  TargetCommand c;
  c.a_W = Eigen::Vector3d(3.0, 0.0, -25.0);  // asks to fall faster than g
  const PathFollowingOutput out = controller.Compute(s, c);
  EXPECT_TRUE(out.vertical_limited);
  EXPECT_NEAR(out.F_W.z(), controller.params().min_vertical_fraction * m * 9.81, kRounding);
  EXPECT_GT(out.command.thrust, 0.0);
  EXPECT_LE(TiltDeg(out.F_W), controller.params().max_tilt_deg + 1e-9);
}

TEST(PathFollowingControllerTest, ClampsThrustAndRates) {
  const PathFollowingController controller;
  const PathFollowingParams& p = controller.params();
  VehicleState s;
  TargetCommand up;
  up.a_W = Eigen::Vector3d(0.0, 0.0, 100.0);
  const PathFollowingOutput high = controller.Compute(s, up);
  EXPECT_TRUE(high.thrust_limited);
  EXPECT_DOUBLE_EQ(high.command.thrust, p.thrust_max);

  // Nearly upside down relative to a hover command: F · (R e_z) < 0 is clamped to 0.
  s.q_WB = Eigen::AngleAxisd(2.5, Eigen::Vector3d(1, 1, 0).normalized());
  const PathFollowingOutput flipped = controller.Compute(s, HoverAt(s.p_W));
  EXPECT_EQ(flipped.command.thrust, 0.0);
  EXPECT_TRUE(flipped.thrust_limited);
  EXPECT_LE(flipped.command.w_B.cwiseAbs().maxCoeff(), p.max_rate);

  // A 1.2 rad roll asks for k_R sin 1.2 ≈ 7.5 rad/s: clamped to max_rate, sign kept.
  s.q_WB = Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitX());
  ASSERT_GT(p.k_R * std::sin(1.2), p.max_rate);
  const PathFollowingOutput rolled = controller.Compute(s, HoverAt(s.p_W));
  EXPECT_TRUE(rolled.rate_limited);
  EXPECT_NEAR(rolled.command.w_B.x(), -p.max_rate, kRounding);
}

// A large error about a skew axis: the rate command is scaled as a vector, so it keeps the
// axis of −e_R (a per-axis clamp would turn it towards the diagonal).
TEST(PathFollowingControllerTest, RateLimitKeepsTheRotationAxis) {
  const PathFollowingController controller;
  const PathFollowingParams& p = controller.params();
  VehicleState s;
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 0.25, 0.0).normalized();
  s.q_WB = Eigen::AngleAxisd(1.2, axis);
  const PathFollowingOutput out = controller.Compute(s, HoverAt(s.p_W));
  ASSERT_GT(p.k_R * out.e_R.norm(), p.max_rate);  // saturates
  EXPECT_TRUE(out.rate_limited);
  EXPECT_NEAR(out.command.w_B.norm(), p.max_rate, 1e-9);
  const Eigen::Vector3d unlimited = -p.k_R * out.e_R;
  EXPECT_NEAR(out.command.w_B.normalized().dot(unlimited.normalized()), 1.0, 1e-12);
  // Per axis, the x component alone (k_R · 0.97 · sin 1.2 ≈ 7.2) exceeds the limit: a clamp
  // would have left |w_y| unscaled and turned the vector.
  EXPECT_LT(std::abs(out.command.w_B.y()), std::abs(unlimited.y()));
}

// The believed drag at the target's velocity is fed forward: level, at the target, moving with it.
TEST(PathFollowingControllerTest, FeedsTheBelievedDragForward) {
  PathFollowingParams params;
  params.linear_drag = Eigen::Vector3d(0.2, 0.3, 0.4);
  const PathFollowingController controller(params);
  VehicleState s;
  s.v_W = Eigen::Vector3d(5.0, -2.0, 1.0);
  TargetCommand c;
  c.v_W = s.v_W;
  const PathFollowingOutput out = controller.Compute(s, c);
  const Eigen::Vector3d expected(0.2 * 5.0, 0.3 * -2.0, 0.4 * 1.0 + params.mass * 9.81);
  EXPECT_LT((out.F_W - expected).norm(), 1e-12);
}

// Far from the target the vehicle closes in at v_max, not with an unbounded acceleration.
TEST(PathFollowingControllerTest, LimitsTheVelocityReference) {
  PathFollowingParams params;
  params.v_max = 4.0;
  const PathFollowingController controller(params);
  VehicleState s;
  TargetCommand c;
  c.p_W = Eigen::Vector3d(0.0, 20.0, 0.0);  // v_ref = (kp/kv) 20 ≈ 22.9 m/s before the limit
  const PathFollowingOutput out = controller.Compute(s, c);
  EXPECT_TRUE(out.velocity_limited);
  // F_y = m kv v_max (below the tilt limit: 1.5 · 3.5 · 4 = 21 N against F_z tan 45° = 14.7 N,
  // so it is then tilt-limited to F_z): the direction is +y.
  EXPECT_GT(out.F_W.y(), 0.0);
  EXPECT_NEAR(out.F_W.x(), 0.0, 1e-12);
  // Moving at v_max towards the target: nothing more to accelerate for.
  s.v_W = Eigen::Vector3d(0.0, 4.0, 0.0);
  const PathFollowingOutput cruising = controller.Compute(s, c);
  EXPECT_NEAR(cruising.F_W.y(), 0.0, 1e-9);
}

// Integral action: a straight line at 6 m/s flown by a plant 30 % heavier and with 30 % more drag
// than the controller believes. Without the integral the along-track error stays (drag and
// weight mismatch acting through kp); with it the error goes to zero.
TEST(PathFollowingControllerTest, IntegralRemovesTheSteadyErrorOfAWrongModel) {
  static constexpr double kSpeed = 6.0;   // [m/s]
  constexpr double kSettledError = 2e-3;  // [m] after 20 s (e^{-t} modes: 1 m/s² · e^{-20} ≪ 1 mm)
  const auto line = [](double t) {
    TargetCommand c;
    c.p_W = Eigen::Vector3d(kSpeed * t, 0.0, 5.0);
    c.v_W = Eigen::Vector3d(kSpeed, 0.0, 0.0);
    c.mode = TargetMode::kFollowing;
    return c;
  };
  PlantState x;
  x.p_W = Eigen::Vector3d(0.0, 0.0, 5.0);
  x.v_W = Eigen::Vector3d(kSpeed, 0.0, 0.0);
  PathFollowingParams with_integral;
  PathFollowingParams without = with_integral;
  without.ki = 0.0;
  const Plant truth(1.3 * with_integral.mass, kRateLag, 1.3 * with_integral.linear_drag);
  const RunFigures a = Fly(PathFollowingController(with_integral), kRateLag, x, line, 20.0, 15.0, truth);
  const RunFigures b = Fly(PathFollowingController(without), kRateLag, x, line, 20.0, 15.0, truth);
  EXPECT_TRUE(a.all_finite);
  EXPECT_LT(a.final_error, kSettledError);
  // The control: 30 % drag left unmodelled is 0.3 · 0.1 · 6 / 1.5 = 0.12 m/s² along track, and
  // the 0.45 kg of unbelieved mass sags: an error of centimetres without the integral.
  EXPECT_GT(b.final_error, 10 * kSettledError);
  RecordProperty("final_error_with_integral", std::to_string(a.final_error));
  RecordProperty("final_error_without", std::to_string(b.final_error));
}

TEST(PathFollowingControllerTest, IntegralWindsUpOnlyNearTheTargetAndWithinItsLimit) {
  PathFollowingParams params;
  params.integral_limit = 0.5;
  params.integral_zone = 1.0;
  PathFollowingController controller(params);
  VehicleState s;
  TargetCommand c = HoverAt(Eigen::Vector3d(0.0, 0.0, 0.5));  // 0.5 m above: inside the zone
  for (int k = 0; k < 1000; ++k) controller.Integrate(controller.Compute(s, c), 0.01);
  EXPECT_NEAR(controller.integral_W().norm(), params.integral_limit, 1e-12);  // clamped
  EXPECT_GT(controller.integral_W().z(), 0.0);
  controller.ResetIntegral();
  c = HoverAt(Eigen::Vector3d(0.0, 0.0, 1.5));  // outside the zone: frozen
  controller.Integrate(controller.Compute(s, c), 0.01);
  EXPECT_EQ(controller.integral_W().norm(), 0.0);
  // A saturated output (tilt limit) does not wind the integral up either.
  c = HoverAt(Eigen::Vector3d(0.9, 0.0, 0.0));
  c.a_W = Eigen::Vector3d(50.0, 0.0, 0.0);
  const PathFollowingOutput limited = controller.Compute(s, c);
  ASSERT_TRUE(limited.tilt_limited);
  controller.Integrate(limited, 0.01);
  EXPECT_EQ(controller.integral_W().norm(), 0.0);
  // And it enters the force: the vertical part as a mass correction s = (g + I_z)/g of the whole
  // law, the horizontal part on top: F = m s (kp e_p + g e_z) + m (I_x, I_y, 0) here.
  c = HoverAt(Eigen::Vector3d(0.3, 0.0, 0.5));
  controller.Integrate(controller.Compute(s, c), 0.01);
  const Eigen::Vector3d I = controller.integral_W();
  EXPECT_NEAR(I.z(), params.ki * 0.5 * 0.01, 1e-15);
  EXPECT_NEAR(I.x(), params.ki * 0.3 * 0.01, 1e-15);
  const double scale = (9.81 + I.z()) / 9.81;
  const PathFollowingOutput out = controller.Compute(s, c);
  EXPECT_NEAR(out.F_W.z(), params.mass * scale * (9.81 + params.kp * 0.5), 1e-9);
  EXPECT_NEAR(out.F_W.x(), params.mass * (scale * params.kp * 0.3 + I.x()), 1e-9);
}

// Sets component i of field f (0..6: p, v, q, w of the state; p, v, a of the command).
void Corrupt(int field, int i, double value, VehicleState& s, TargetCommand& c) {
  switch (field) {
    case 0: s.p_W(i) = value; break;
    case 1: s.v_W(i) = value; break;
    case 2: s.q_WB.coeffs()(i) = value; break;
    case 3: s.w_B(i) = value; break;
    case 4: c.p_W(i) = value; break;
    case 5: c.v_W(i) = value; break;
    default: c.a_W(i) = value; break;
  }
}

TEST(PathFollowingControllerTest, NonFiniteInputGivesTheSafeOutput) {
  const PathFollowingController controller;
  const double hover = controller.params().mass * 9.81;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {nan, inf, -inf}) {
    for (int field = 0; field < 7; ++field) {
      for (int i = 0; i < 3; ++i) {
        VehicleState s;
        TargetCommand c = HoverAt(Eigen::Vector3d::Zero());
        Corrupt(field, i, bad, s, c);
        const PathFollowingOutput out = controller.Compute(s, c);
        EXPECT_EQ(out.status, ControllerStatus::kNotFinite)
            << "field " << field << " i " << i << " value " << bad;
        EXPECT_EQ(out.command.thrust, hover);
        EXPECT_EQ(out.command.w_B, Eigen::Vector3d::Zero());
      }
    }
  }
  VehicleState zero_q;
  zero_q.q_WB.coeffs().setZero();
  const PathFollowingOutput out = controller.Compute(zero_q, HoverAt(Eigen::Vector3d::Zero()));
  EXPECT_EQ(out.status, ControllerStatus::kNotFinite);
  EXPECT_EQ(out.command.thrust, hover);
}

// Finite values so large that the force overflows never produce a NaN or infinite command:
// either a saturated command or the safe output.
TEST(PathFollowingControllerTest, OverflowingInputNeverGivesNaN) {
  const PathFollowingController controller;
  const double hover = controller.params().mass * 9.81;
  int fallbacks = 0;
  for (double huge : {1e308, -1e308}) {
    for (int field = 0; field < 7; ++field) {
      for (int i = 0; i < 3; ++i) {
        VehicleState s;
        TargetCommand c = HoverAt(Eigen::Vector3d::Zero());
        Corrupt(field, i, huge, s, c);
        const PathFollowingOutput out = controller.Compute(s, c);
        EXPECT_TRUE(std::isfinite(out.command.thrust) && out.command.w_B.allFinite())
            << "field " << field << " i " << i << " value " << huge;
        EXPECT_GE(out.command.thrust, 0.0);
        EXPECT_LE(out.command.thrust, controller.params().thrust_max);
        if (out.status == ControllerStatus::kNotFinite) {
          EXPECT_EQ(out.command.thrust, hover);
          EXPECT_EQ(out.command.w_B, Eigen::Vector3d::Zero());
          ++fallbacks;
        }
      }
    }
  }
  EXPECT_GT(fallbacks, 0);  // some of these do overflow to inf/NaN inside
}

TEST(PathFollowingControllerTest, NormalisesTheMeasuredQuaternion) {
  const PathFollowingController controller;
  VehicleState unit;
  unit.q_WB = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized());
  VehicleState scaled = unit;
  scaled.q_WB.coeffs() *= 1.7;
  const TargetCommand c = HoverAt(Eigen::Vector3d(1, 0, 0));
  const PathFollowingOutput a = controller.Compute(unit, c);
  const PathFollowingOutput b = controller.Compute(scaled, c);
  EXPECT_NEAR(a.command.thrust, b.command.thrust, kRounding);
  EXPECT_LT((a.command.w_B - b.command.w_B).norm(), kRounding);
}

TEST(PathFollowingControllerTest, RejectsBadParameters) {
  const auto with = [](const std::function<void(PathFollowingParams&)>& change) {
    PathFollowingParams p;
    change(p);
    return p;
  };
  EXPECT_THROW(PathFollowingController(with([](auto& p) { p.mass = 0; })), std::invalid_argument);
  EXPECT_THROW(PathFollowingController(with([](auto& p) { p.kp = -1; })), std::invalid_argument);
  EXPECT_THROW(PathFollowingController(with([](auto& p) { p.k_R = std::nan(""); })),
               std::invalid_argument);
  EXPECT_THROW(PathFollowingController(with([](auto& p) { p.max_tilt_deg = 90; })),
               std::invalid_argument);
  EXPECT_THROW(PathFollowingController(with([](auto& p) { p.max_rate = 0; })),
               std::invalid_argument);
  EXPECT_THROW(PathFollowingController(with([](auto& p) { p.thrust_max = 10; })),  // < m g
               std::invalid_argument);
  EXPECT_THROW(PathFollowingController(with([](auto& p) { p.min_vertical_fraction = 1.5; })),
               std::invalid_argument);
  EXPECT_THROW(PathFollowingController(with([](auto& p) { p.ki = 14.0; })),  // = kp kv: unstable
               std::invalid_argument);
  EXPECT_THROW(PathFollowingController(with([](auto& p) { p.v_max = 0; })), std::invalid_argument);
  EXPECT_THROW(PathFollowingController(with([](auto& p) { p.linear_drag.y() = -1; })),
               std::invalid_argument);
  EXPECT_THROW(PathFollowingController(with([](auto& p) { p.integral_limit = std::nan(""); })),
               std::invalid_argument);
  EXPECT_NO_THROW(PathFollowingController{PathFollowingParams{}});
}

TEST(PathFollowingControllerTest, ComputeDoesNotAllocate) {
  const PathFollowingController controller;
  VehicleState s;
  s.q_WB = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized());
  TargetCommand c;
  c.p_W = Eigen::Vector3d(3, -1, 2);
  c.a_W = Eigen::Vector3d(1, 1, 0);
  const std::size_t before = test::AllocationCount();
  const PathFollowingOutput out = controller.Compute(s, c);
  s.p_W.x() = std::nan("");
  const PathFollowingOutput safe = controller.Compute(s, c);
  const std::size_t after = test::AllocationCount();
  EXPECT_EQ(after, before);
  EXPECT_EQ(out.status, ControllerStatus::kOk);
  EXPECT_EQ(safe.status, ControllerStatus::kNotFinite);
}

}  // namespace
}  // namespace fleet::vehicle
