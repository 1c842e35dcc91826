#include "vehicle/core/guidance_core.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace fleet::vehicle {

namespace {

// A tick starts the mission when t is at mission_start to within rounding of t = k dt_ctrl.
constexpr double kStartTolerance = 1e-9;  // [s]
// Measurements older than this are not extrapolated further: a prediction over a long gap is
// worse than the stale value (the edge reports such ages as overruns).
constexpr double kMaxPredictedAge = 0.2;  // [s]
// A thrust direction that turns more than this in one tick jumped (hover → following, the end
// of the plan): differentiating it would kick the attitude, so there is no feed-forward then.
constexpr double kMaxFeedForwardTurn = 0.03;  // [rad per tick], 3 rad/s at 10 ms

GuidanceMode ModeOf(TargetMode mode) {
  switch (mode) {
    case TargetMode::kHover: return GuidanceMode::kWaiting;
    case TargetMode::kFollowing: return GuidanceMode::kFollowing;
    case TargetMode::kBraking: return GuidanceMode::kBraking;
    case TargetMode::kHolding: return GuidanceMode::kHolding;
  }
  return GuidanceMode::kFailsafe;
}

/// The state `age` seconds after it was measured, with the acceleration a_W held (latency
/// compensation: a delayed position lags by v age, which the integral would turn into a lead).
VehicleState Predict(const VehicleState& measured, double age, const Eigen::Vector3d& a_W) {
  if (!(age > 0.0)) return measured;
  const double tau = std::min(age, kMaxPredictedAge);
  VehicleState s = measured;
  s.p_W += measured.v_W * tau + 0.5 * tau * tau * a_W;
  s.v_W += a_W * tau;
  const Eigen::Vector3d turn = measured.w_B * tau;
  const double angle = turn.norm();
  if (angle > 0.0 && std::isfinite(angle)) {
    s.q_WB = measured.q_WB * Eigen::Quaterniond(Eigen::AngleAxisd(angle, turn / angle));
  }
  return s;
}

}  // namespace

GuidanceCore::GuidanceCore(const GuidanceParams& params)
    : params_(params), target_(params.target), controller_(params.path_following), law_(params.coordination) {
  if (!std::isfinite(params_.start_delay) || params_.start_delay < 0.0) {
    throw std::invalid_argument("GuidanceCore: start_delay = " + std::to_string(params_.start_delay) +
                                " (must be finite and >= 0)");
  }
  if (!std::isfinite(params_.dt_ctrl) || params_.dt_ctrl <= 0.0) {
    throw std::invalid_argument("GuidanceCore: dt_ctrl = " + std::to_string(params_.dt_ctrl) +
                                " (must be finite and > 0)");
  }
}

std::optional<std::string> GuidanceCore::SetTrajectory(planner::Trajectory trajectory) {
  if (auto why = target_.SetTrajectory(std::move(trajectory))) return why;
  arrived_ = false;  // a new plan has its own end
  return std::nullopt;
}

bool HasSetOff(double t, double mission_start, double start_delay) {
  return t >= mission_start + start_delay - kStartTolerance;
}

bool GuidanceCore::Started(double t, double mission_start) const {
  return HasSetOff(t, mission_start, params_.start_delay);
}

bool GuidanceCore::SetVirtualTime(const VirtualTime& time) {
  if (!std::isfinite(time.gamma) || !std::isfinite(time.gamma_dot) || !std::isfinite(time.gamma_ddot)) return false;
  time_ = time;
  return true;
}

GuidanceOutput GuidanceCore::Step(const GuidanceInput& input) {
  GuidanceOutput out;
  out.started = Started(input.t, input.mission_start);
  if (!out.started) time_ = CoordinationLaw::InitialTime();  // Eq. (25) until the start
  out.missing_trajectory = out.started && !target_.has_trajectory();

  VirtualTime now = time_;
  now.gamma_ddot = 0.0;  // this tick's γ̈ comes from the law below and enters through the tangent
  TargetCommand target = target_.Evaluate(now, out.started && target_.has_trajectory());

  CoordinationInput law_input;
  law_input.gamma_dot_d = input.gamma_dot_d;
  law_input.gamma_ddot_d = input.gamma_ddot_d;
  law_input.gamma_ddot_bound = input.gamma_ddot_bound;
  law_input.gamma_neighbours = input.neighbours;

  std::optional<VehicleState> state;
  if (input.state != nullptr) state = Predict(*input.state, input.state_age, last_a_c_W_);
  out.missing_state = !state.has_value();
  if (state) {
    out.e_p_W = target.p_W - state->p_W;  // Eq. (20)
    law_input.e_p_W = out.e_p_W;
    law_input.v_c_W = target.v_W;
  }
  // Without a measurement ᾱ is 0 (e_p, v_c zero): γ keeps the fleet's pace, nobody waits.

  if (out.started) {
    out.coordination = law_.Step(time_, law_input, params_.dt_ctrl);  // Eq. (24)
    now.gamma_ddot = out.coordination.gamma_ddot;  // 0 on a bad step
    time_ = out.coordination.time;
  }
  const Eigen::Vector3d thrust_dir_W = (target.a_W + kGravity * Eigen::Vector3d::UnitZ()).normalized();
  if (last_thrust_dir_W_ && thrust_dir_W.allFinite()) {
    const Eigen::Vector3d turn = last_thrust_dir_W_->cross(thrust_dir_W);
    if (turn.norm() < kMaxFeedForwardTurn) target.w_W = turn / params_.dt_ctrl;
  }
  last_thrust_dir_W_ = thrust_dir_W.allFinite() ? std::optional<Eigen::Vector3d>(thrust_dir_W) : std::nullopt;
  target.a_W += target.tangent_W * now.gamma_ddot;  // Eq. (14) with this tick's γ̈
  out.time = now;
  out.target = target;
  last_a_c_W_ = target.a_W.allFinite() ? target.a_W : Eigen::Vector3d::Zero();

  if (!state) {
    out.command = controller_.HoverCommand();
    out.mode = GuidanceMode::kFailsafe;
  } else {
    out.control = controller_.Compute(*state, target);
    controller_.Integrate(out.control, params_.dt_ctrl);
    out.command = out.control.command;
    const bool ok = out.control.status == ControllerStatus::kOk && target.status == TargetStatus::kOk;
    out.mode = ok ? ModeOf(target.mode) : GuidanceMode::kFailsafe;
    out.path_error = std::isfinite(out.e_p_W.norm()) ? out.e_p_W.norm() : 0.0;
  }

  if (!arrived_ && (target.mode == TargetMode::kBraking || target.mode == TargetMode::kHolding)) {
    arrived_ = true;
    out.arrived_now = true;
  }
  out.arrived = arrived_;
  return out;
}

}  // namespace fleet::vehicle
