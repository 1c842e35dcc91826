#include "vehicle/core/task_leg.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <Eigen/QR>

#include "planner/trajectory/bezier.hpp"
#include "planner/trajectory/inspection_leg.hpp"
#include "planner/trajectory/min_distance.hpp"
#include "planner/trajectory/trajectory_curves.hpp"
#include "vehicle/core/leg_certificate.hpp"

namespace fleet::vehicle {

const char* ToString(TaskKind kind) { return kind == TaskKind::kInspect ? "inspect" : "road"; }

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr int kRoadDegree = planner::kMaxDetourPoints - 1;
constexpr std::array<double, 4> kRoadEntries = {2.0, 3.0, 1.5, 4.0};    // [s] before the lane's closest approach
constexpr std::array<double, 5> kRoadSpeeds = {0.8, 0.7, 0.6, 0.9, 0.5};  // u / (f v_d_max)
constexpr double kReturnSpeed = 0.9;     // u_back / (f v_d_max): the way back to the lane
constexpr double kRoadSettle = 1.5;      // [s] on the lane again before the leg ends
constexpr double kRoadSpacing = 0.5;     // [m] between the coverage points
constexpr int kFitSamples = 160;
constexpr double kRoadWeight = 4.0;      // of the road's own samples in the fit
constexpr double kSmoothing = 1e-3;      // of the control points' second differences, per sample

std::string Num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", value);
  return buffer;
}

double Bernstein(int n, int k, double s) {
  return planner::Binomial(n, k) * std::pow(s, k) * std::pow(1.0 - s, n - k);
}

// The certified closest approach of the trajectory (after `from`) to a point: its time and distance.
std::pair<double, double> ClosestApproach(const planner::TrajectoryCurves& curves, double from, double to,
                                          const Eigen::Vector3d& point, double tolerance) {
  std::vector<double> cuts;
  curves.Breakpoints(from, to, nullptr, cuts);
  double best = kInfinity, at = from;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const planner::PointDistance d = planner::MinDistanceToPoint(curves.Curve(0, cuts[i], cuts[i + 1]), point, tolerance);
    if (d.distance_upper < best) {
      best = d.distance_upper;
      at = cuts[i] + d.s * (cuts[i + 1] - cuts[i]);
    }
  }
  return {at, best};
}

Eigen::Vector2d Horizontal(const Eigen::Vector3d& p) { return p.head<2>(); }

class Certifier {
 public:
  Certifier(const planner::Trajectory& flown, double gamma_now, double t_now, const TaskLegParams& params,
            const std::vector<planner::Trajectory>& others, const std::vector<std::uint16_t>& other_ids,
            const std::vector<ObstaclePrediction>& obstacles, const PaceProfile* pace)
      : flown_(flown),
        curves_(flown),
        gamma_now_(gamma_now),
        t_now_(t_now),
        params_(params),
        other_ids_(other_ids),
        obstacles_(obstacles),
        pace_(pace),
        fleet_(curves_, others, params.E + params.fleet_margin, params.tolerance),
        lane_c2_(!flown.Check(planner::Trajectory::Continuity::kC2).has_value()) {}

  const planner::TrajectoryCurves& curves() const { return curves_; }

  // Certifies the leg over [a, b]; fills `leg` and returns true when it passes, else sets `last`.
  // `extra` is the task's own check on the trajectory with the leg (pass distance, coverage).
  template <class TaskCheck>
  bool Certify(const planner::Detour& detour, TaskLeg& leg, std::string& last, TaskCheck&& task_check) {
    ++leg.candidates;
    const double a = detour.start, b = detour.start + detour.duration;
    for (const planner::Detour& d : flown_.detours()) {
      if (d.start < b && d.start + d.duration > a) {
        last = "it would overlap the avoidance detour over [" + Num(d.start) + ", " + Num(d.start + d.duration) + "] s";
        return false;
      }
    }
    planner::Trajectory with_leg = flown_.WithDetour(detour);
    if (auto why = with_leg.Check(lane_c2_ ? planner::Trajectory::Continuity::kC2 : planner::Trajectory::Continuity::kC0)) {
      last = "the trajectory check: " + *why;
      return false;
    }
    if (!task_check(with_leg, last)) return false;
    const double f = params_.settings.speed_fraction;
    const double speed = MaxDerivativeNorm(curves_, 1, a, b, &detour, params_.v_limit);
    if (speed > f * params_.v_limit) {
      last = "speed up to " + Num(speed) + " m/s (the leg may fly " + Num(f * params_.v_limit) + ")";
      return false;
    }
    const double acceleration = MaxDerivativeNorm(curves_, 2, a, b, &detour, params_.a_limit);
    if (acceleration > f * params_.a_limit) {
      last = "acceleration up to " + Num(acceleration) + " m/s^2 (the leg may fly " + Num(f * params_.a_limit) + ")";
      return false;
    }
    double clearance = kInfinity;
    for (const ObstaclePrediction& o : obstacles_) {
      const ObstacleClearance near{curves_, o, gamma_now_, t_now_, params_.tolerance, pace_};
      const double before = near.Lower(a, b, nullptr) - o.radius;
      const double after = near.Lower(a, b, &detour) - o.radius;
      if (after < std::min(params_.d_safe + params_.obstacle_margin, before - params_.tolerance)) {
        last = "it would pass " + Num(after) + " m from obstacle " + std::to_string(o.id) + " (d_safe " +
               Num(params_.d_safe) + " m)";
        return false;
      }
      clearance = std::min(clearance, after);
    }
    const FleetCheck::Result fleet = fleet_.Check(a, b, detour);
    if (!fleet.clear) {
      const std::string who = fleet.other < other_ids_.size() ? "vehicle " + std::to_string(other_ids_[fleet.other])
                                                              : "another vehicle";
      last = "it would break separation: it would come " + Num(fleet.distance) + " m from the surface midway to " +
             who + "'s plan (it must stay " + Num(fleet.required) + " m on its side: (E + margin)/2)";
      return false;
    }
    leg.trajectory = std::move(with_leg);
    leg.detour = detour;
    leg.speed_bound = speed;
    leg.acceleration_bound = acceleration;
    leg.obstacle_clearance = clearance;
    leg.max_offset = detour.offset.colwise().norm().maxCoeff();
    return true;
  }

 private:
  const planner::Trajectory& flown_;
  planner::TrajectoryCurves curves_;
  double gamma_now_, t_now_;
  const TaskLegParams& params_;
  const std::vector<std::uint16_t>& other_ids_;
  const std::vector<ObstaclePrediction>& obstacles_;
  const PaceProfile* pace_;
  FleetCheck fleet_;
  bool lane_c2_;
};

TaskLeg PlanInspect(const planner::Trajectory& flown, double gamma_low, const Task& task, Certifier& certifier) {
  TaskLeg leg;
  const double duration = flown.duration();
  const std::pair<double, double> approach = ClosestApproach(certifier.curves(), gamma_low, duration, task.point, 1e-4);
  const double t_star = approach.first;
  const double lane_distance = approach.second;
  leg.closest_time = t_star;
  const Eigen::Vector3d reach = task.point - flown.Evaluate(t_star).p_W;
  std::string last = "no window of 4 s or more fits before the plan ends";
  for (const double window : planner::kInspectionWindows) {
    if (window > duration - gamma_low) break;
    const double begin = std::clamp(t_star - 0.5 * window, gamma_low, duration - window);
    const std::optional<planner::Detour> inspection = planner::InspectionLeg(flown, begin, window, t_star, task.point);
    if (!inspection) {
      last = "the point's nearest place on the lane is too close to where the leg can begin (t = " + Num(t_star) + " s)";
      continue;
    }
    const planner::Detour& detour = *inspection;
    std::string why;
    const auto passes = [&](const planner::Trajectory& with_leg, std::string& out) {
      leg.pass_distance = (with_leg.Evaluate(t_star).p_W - task.point).norm();
      if (leg.pass_distance <= task.radius) return true;
      out = "it passes " + Num(leg.pass_distance) + " m from the point (radius " + Num(task.radius) + " m)";
      return false;
    };
    if (certifier.Certify(detour, leg, why, passes)) return leg;
    last = "window " + Num(window) + " s: " + why;
  }
  leg.why = "point " + Num(reach.norm()) + " m off the lane at t = " + Num(t_star) + " s (lane " + Num(lane_distance) +
            " m from it) is out of reach within the limits before the plan ends: " + last;
  return leg;
}

// The road leg's path: piecewise linear in time through (times[k], points[k]), then the lane.
struct RoadPath {
  std::vector<double> times;
  std::vector<Eigen::Vector3d> points;
  double rejoin = 0.0;  // when it is on the lane again
  Eigen::Vector3d At(double t, const planner::Trajectory& lane) const {
    if (t >= rejoin) return lane.Evaluate(t).p_W;
    if (t <= times.front()) return points.front();
    const auto it = std::upper_bound(times.begin(), times.end(), t);
    const std::size_t k = static_cast<std::size_t>(it - times.begin());
    if (k >= times.size()) return lane.Evaluate(t).p_W;  // between the last point and the lane
    const double w = (t - times[k - 1]) / (times[k] - times[k - 1]);
    return (1.0 - w) * points[k - 1] + w * points[k];
  }
};

TaskLeg PlanRoad(const planner::Trajectory& flown, double gamma_low, const Task& task, Certifier& certifier,
                 const TaskLegParams& params) {
  TaskLeg leg;
  const double duration = flown.duration();
  const Eigen::Vector3d first_guess(task.road.front().x(), task.road.front().y(), flown.Evaluate(gamma_low).p_W.z());
  const double t_branch = ClosestApproach(certifier.curves(), gamma_low, duration, first_guess, 1e-4).first;
  const double z = flown.Evaluate(t_branch).p_W.z();
  std::vector<Eigen::Vector3d> road;
  for (const Eigen::Vector2d& q : task.road) road.emplace_back(q.x(), q.y(), z);
  double road_length = 0.0;
  for (std::size_t i = 1; i < road.size(); ++i) road_length += (road[i] - road[i - 1]).norm();
  const double f = params.settings.speed_fraction;
  const double covered_within = 0.5 * params.footprint_width - params.settings.track_margin;
  std::string last = "no entry to the road before the plan ends";
  for (const double entry : kRoadEntries) {
    const double gamma_a = std::max(gamma_low, t_branch - entry);
    for (const double fraction : kRoadSpeeds) {
      const double u = fraction * f * params.v_limit;
      RoadPath path;
      path.times.push_back(gamma_a);
      path.points.push_back(flown.Evaluate(gamma_a).p_W);
      for (const Eigen::Vector3d& q : road) {
        path.times.push_back(path.times.back() + (q - path.points.back()).norm() / u);
        path.points.push_back(q);
      }
      // Back on the lane at γ_r, faster: u_back (γ_r − τ_m) = |lane(γ_r) − road end| (bisection;
      // the lane is slower).
      const double u_back = std::max(u, kReturnSpeed * f * params.v_limit);
      const double t_end_road = path.times.back();
      const auto gap = [&](double g) { return u_back * (g - t_end_road) - (flown.Evaluate(g).p_W - road.back()).norm(); };
      if (!(t_end_road + kRoadSettle < duration) || gap(duration - kRoadSettle) < 0.0) {
        last = "the plan ends before the vehicle could be back on its lane at " + Num(u_back) + " m/s";
        continue;
      }
      double lo = t_end_road, hi = duration - kRoadSettle;
      for (int i = 0; i < 60; ++i) (gap(0.5 * (lo + hi)) < 0.0 ? lo : hi) = 0.5 * (lo + hi);
      path.rejoin = hi;
      path.times.push_back(hi);
      path.points.push_back(flown.Evaluate(hi).p_W);
      const double gamma_b = hi + kRoadSettle;
      const double T = gamma_b - gamma_a;
      // Δ's interior control points: least squares of (path − lane), weighted on the road, smoothed.
      const int n = kRoadDegree;
      const int unknowns = n - 5;
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(kFitSamples + n - 1, unknowns);
      Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(kFitSamples + n - 1, 3);
      const double t_road_start = path.times[1];
      for (int j = 0; j < kFitSamples; ++j) {
        const double s = (j + 0.5) / kFitSamples;
        const double t = gamma_a + s * T;
        const double w = std::sqrt((t >= t_road_start && t <= t_end_road) ? kRoadWeight : 1.0);
        for (int k = 0; k < unknowns; ++k) A(j, k) = w * Bernstein(n, k + 3, s);
        Y.row(j) = w * (path.At(t, flown) - flown.Evaluate(t).p_W).transpose();
      }
      const double smooth = std::sqrt(kSmoothing * kFitSamples);
      for (int i = 1; i < n; ++i) {  // D_{i−1} − 2 D_i + D_{i+1}; D_k unknown for 3 ≤ k ≤ n − 3
        const int row = kFitSamples + i - 1;
        for (const auto& [k, c] : {std::pair{i - 1, 1.0}, std::pair{i, -2.0}, std::pair{i + 1, 1.0}}) {
          if (k >= 3 && k <= n - 3) A(row, k - 3) += smooth * c;
        }
      }
      const Eigen::MatrixXd X = A.colPivHouseholderQr().solve(Y);
      planner::Detour detour;
      detour.start = gamma_a;
      detour.duration = T;
      detour.leg = true;
      detour.offset = Eigen::Matrix3Xd::Zero(3, n + 1);
      for (int k = 0; k < unknowns; ++k) detour.offset.col(k + 3) = X.row(k).transpose();
      // Coverage: points every kRoadSpacing along the road, each with its time on the path.
      const auto covers = [&](const planner::Trajectory& with_leg, std::string& out) {
        double covered = 0.0;
        for (std::size_t i = 1; i < road.size(); ++i) {
          const double length = (road[i] - road[i - 1]).norm();
          const int pieces = std::max(1, static_cast<int>(std::ceil(length / kRoadSpacing)));
          const double h = length / pieces;
          for (int p = 0; p < pieces; ++p) {
            const double w = (p + 0.5) / pieces;
            const Eigen::Vector3d q = (1.0 - w) * road[i - 1] + w * road[i];
            const double t = path.times[i] + w * (path.times[i + 1] - path.times[i]);
            const double off = (Horizontal(with_leg.Evaluate(t).p_W) - Horizontal(q)).norm();
            if (off <= covered_within - 0.5 * h) covered += h;
          }
        }
        leg.coverage = road_length > 0.0 ? covered / road_length : 0.0;
        if (leg.coverage >= params.settings.coverage) return true;
        out = "its footprint covers " + Num(100.0 * leg.coverage) + " % of the road (needs " +
              Num(100.0 * params.settings.coverage) + " %)";
        return false;
      };
      std::string why;
      if (certifier.Certify(detour, leg, why, covers)) return leg;
      last = "entering " + Num(entry) + " s early at " + Num(u) + " m/s: " + why;
    }
  }
  leg.why = "the road (" + Num(road_length) + " m from (" + Num(task.road.front().x()) + ", " +
            Num(task.road.front().y()) + ")) is out of reach within the limits before the plan ends: " + last;
  return leg;
}

}  // namespace

TaskLeg PlanTaskLeg(const planner::Trajectory& flown, double gamma_low, double gamma_now, double t_now,
                    const Task& task, const TaskLegParams& params, const std::vector<planner::Trajectory>& others,
                    const std::vector<ObstaclePrediction>& obstacles, const PaceProfile* pace,
                    const std::vector<std::uint16_t>& other_ids) {
  TaskLeg leg;
  if (flown.empty()) {
    leg.why = "the vehicle holds no trajectory";
    return leg;
  }
  if (!std::isfinite(gamma_low) || !std::isfinite(gamma_now) || !std::isfinite(t_now)) {
    leg.why = "non-finite input";
    return leg;
  }
  gamma_low = std::clamp(std::max(gamma_low, gamma_now), 0.0, flown.duration());
  if (!(flown.duration() - gamma_low > 1.0)) {
    leg.why = "the plan ends before a leg could begin";
    return leg;
  }
  if (task.kind == TaskKind::kInspect && (!task.point.allFinite() || !(task.radius > 0.0))) {
    leg.why = "the point is not finite or the radius not > 0";
    return leg;
  }
  if (task.kind == TaskKind::kRoad && task.road.size() < 2) {
    leg.why = "a secondary road needs 2 points or more";
    return leg;
  }
  if (task.kind == TaskKind::kRoad && !(0.5 * params.footprint_width > params.settings.track_margin)) {
    leg.why = "the mission has no road, so no camera footprint to sweep a road with";
    return leg;
  }
  try {
    Certifier certifier(flown, gamma_now, t_now, params, others, other_ids, obstacles, pace);
    return task.kind == TaskKind::kInspect ? PlanInspect(flown, gamma_low, task, certifier)
                                           : PlanRoad(flown, gamma_low, task, certifier, params);
  } catch (const std::exception& e) {
    leg = TaskLeg{};
    leg.why = std::string("planning failed: ") + e.what();
    return leg;
  }
}

}  // namespace fleet::vehicle
