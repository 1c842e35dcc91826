#include "vehicle/core/obstacle_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "planner/trajectory/trajectory_curves.hpp"

namespace fleet::vehicle {

Eigen::Vector3d ObstaclePrediction::At(double t) const {
  return is_static ? Eigen::Vector3d(curve.col(0)) : planner::LinearAt(curve, t0, t1, t);
}

ObstacleTracker::ObstacleTracker(double static_speed, double forget_after, double window,
                                 double velocity_weight, std::size_t capacity)
    : static_speed_(static_speed),
      forget_after_(forget_after),
      window_(std::max(window, 1e-3)),
      velocity_weight_(std::max(velocity_weight, 1e-9)) {
  ids_.reserve(capacity);
  filters_.reserve(capacity);
}

const ObstacleTracker::Filter* ObstacleTracker::Find(std::uint16_t id) const {
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    if (ids_[i] == id) return &filters_[i];
  }
  return nullptr;
}

bool ObstacleTracker::Update(const ObstacleTrack& track) {
  if (!std::isfinite(track.t) || !track.p_W.allFinite() || !track.v_W.allFinite() ||
      !std::isfinite(track.radius) || track.radius < 0.0) {
    return false;
  }
  Filter* filter = Find(track.id);
  if (filter == nullptr) {
    ids_.push_back(track.id);
    filters_.emplace_back();
    filter = &filters_.back();
  } else if (!(track.t > filter->t)) {
    return false;  // stale or duplicate
  }
  filter->samples[filter->head] = Sample{track.t, track.p_W, track.v_W};
  filter->head = (filter->head + 1) % kMaxSamples;
  filter->count = std::min(filter->count + 1, kMaxSamples);
  filter->t = track.t;
  filter->radius = track.radius;
  Fit(*filter);
  return true;
}

void ObstacleTracker::Fit(Filter& filter) const {
  // Normal equations of the fit in (p, v) at t_ref = filter.t, one 2 × 2 matrix for all axes:
  // [n, Στ; Στ, Στ² + λn] [p; v] = [Σp_i; Στ p_i + λ Σv_i].
  double n = 0.0, sum_tau = 0.0, sum_tau2 = 0.0;
  Eigen::Vector3d sum_p = Eigen::Vector3d::Zero(), sum_tau_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_v = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < filter.count; ++k) {
    const Sample& sample = filter.samples[(filter.head + kMaxSamples - 1 - k) % kMaxSamples];
    const double tau = sample.t - filter.t;
    if (tau < -window_) break;  // newest first: the rest are older still
    n += 1.0;
    sum_tau += tau;
    sum_tau2 += tau * tau;
    sum_p += sample.p_W;
    sum_tau_p += tau * sample.p_W;
    sum_v += sample.v_W;
  }
  const double a = n, b = sum_tau, d = sum_tau2 + velocity_weight_ * n;
  const double determinant = a * d - b * b;  // > 0: λ n² > 0 and Cauchy–Schwarz
  const Eigen::Vector3d rhs_v = sum_tau_p + velocity_weight_ * sum_v;
  filter.p_W = (d * sum_p - b * rhs_v) / determinant;
  filter.v_W = (a * rhs_v - b * sum_p) / determinant;
}

std::optional<ObstaclePrediction> ObstacleTracker::Predict(std::uint16_t id, double t_now,
                                                           double horizon) const {
  const Filter* filter = Find(id);
  if (filter == nullptr) return std::nullopt;
  ObstaclePrediction prediction;
  prediction.id = id;
  prediction.t0 = t_now;
  prediction.t1 = t_now + std::max(horizon, 1e-3);
  prediction.radius = filter->radius;
  prediction.is_static = filter->v_W.norm() < static_speed_;
  if (prediction.is_static) {
    prediction.p_W = filter->p_W;
    prediction.v_W.setZero();
  } else {
    prediction.p_W = filter->p_W + (t_now - filter->t) * filter->v_W;
    prediction.v_W = filter->v_W;
  }
  prediction.curve.col(0) = prediction.p_W;
  prediction.curve.col(1) = prediction.p_W + (prediction.t1 - prediction.t0) * prediction.v_W;
  return prediction;
}

void ObstacleTracker::Forget(double t_now) {
  for (std::size_t i = 0; i < ids_.size();) {
    if (t_now - filters_[i].t > forget_after_) {
      ids_[i] = ids_.back();
      filters_[i] = filters_.back();
      ids_.pop_back();
      filters_.pop_back();
    } else {
      ++i;
    }
  }
}

}  // namespace fleet::vehicle
