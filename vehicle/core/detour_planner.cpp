#include "vehicle/core/detour_planner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <memory>
#include <sstream>
#include <vector>

#include <Eigen/Geometry>

#include "planner/trajectory/bernstein_bounds.hpp"
#include "planner/trajectory/bezier.hpp"
#include "planner/trajectory/min_distance.hpp"
#include "planner/trajectory/trajectory_curves.hpp"
#include "vehicle/core/leg_certificate.hpp"
#include "vehicle/core/motion_clearance.hpp"
#include "vehicle/core/speed_adjustment.hpp"

namespace fleet::vehicle {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Bump degrees tried: a higher degree has a wider plateau for its window but steeper ramps.
constexpr std::array<int, 3> kDegrees = {10, 16, 22};
// Window widths, relative to the narrowest (1.5 × the time the obstacle spends within the
// required distance, or the least the Δv, Δa bounds allow), tried in turn.
constexpr std::array<double, 4> kWindowFactors = {1.5, 2.5, 4.0, 6.0};
constexpr int kHeightSteps = 6;  // peak deviations from the estimate up to Δp
constexpr int kPatternEvaluations = 64;     // the continuous search's candidates, at most
constexpr double kPatternResolution = 0.01;  // [m]: its offset steps stop below this
constexpr double kEstimateFactor = 1.1;  // the bump is not flat at its peak: aim a little wider
constexpr double kSlowestRelativeSpeed = 0.1;  // [m/s], floors the conflict-duration estimate
constexpr double kBoundTolerance = 1e-4;       // relative, of the Bernstein maxima

// b(s) = Σ_{k=3}^{n−3} b^n_k(s) and certified max |b|, |b'|, |b''| on [0, 1] (s-derivatives).
struct BumpShape {
  int degree = 0;
  planner::BernsteinPolynomial b;
  std::array<double, 3> max_abs{};
};

double MaxAbs(const planner::BernsteinPolynomial& f) {
  const double scale = std::max(1.0, f.cwiseAbs().maxCoeff());
  const double tol = kBoundTolerance * scale;
  return std::max(planner::MaxBernstein(f, tol).upper, -planner::MinBernstein(f, tol).lower);
}

BumpShape MakeShape(int degree) {
  BumpShape shape;
  shape.degree = degree;
  shape.b = planner::BernsteinPolynomial::Zero(1, degree + 1);
  for (int k = 3; k <= degree - 3; ++k) shape.b(0, k) = 1.0;
  planner::BernsteinPolynomial f = shape.b;
  for (int order = 0; order < 3; ++order) {
    shape.max_abs[static_cast<std::size_t>(order)] = MaxAbs(f);
    f = planner::DerivativeBezier(f);
  }
  return shape;
}

// Unit directions ⟂ the tangent to try, best first: away from the obstacle, the horizontal
// perpendicular (signed away), the perpendicular to tangent and relative velocity, then the
// opposite senses.
std::vector<Eigen::Vector3d> Directions(const Eigen::Vector3d& tangent, const Eigen::Vector3d& away,
                                        const Eigen::Vector3d& v_relative, double degenerate) {
  std::vector<Eigen::Vector3d> out;
  const auto add = [&](Eigen::Vector3d n) {
    n -= n.dot(tangent) * tangent;
    if (n.norm() < 1e-6) return;
    n.normalize();
    for (const Eigen::Vector3d& m : out) {
      if (m.dot(n) > 0.99) return;
    }
    out.push_back(n);
  };
  const auto signed_away = [&](Eigen::Vector3d n) { return n.dot(away) < 0.0 ? Eigen::Vector3d(-n) : n; };
  const Eigen::Vector3d perp = away - away.dot(tangent) * tangent;
  if (perp.norm() > degenerate) add(perp);
  Eigen::Vector3d horizontal = Eigen::Vector3d::UnitZ().cross(tangent);
  if (horizontal.norm() < 1e-6) horizontal = Eigen::Vector3d::UnitX();  // a vertical path
  Eigen::Vector3d across = tangent.cross(v_relative);
  if (across.norm() < 1e-6) across = tangent.cross(horizontal);
  if (across.dot(away) == 0.0 && across.z() < 0.0) across = -across;  // up rather than down
  add(signed_away(horizontal));
  add(signed_away(across));
  add(-signed_away(horizontal));
  add(-signed_away(across));
  return out;
}

}  // namespace

DetourPlan PlanDetour(const planner::Trajectory& original, double gamma_start_min, double gamma_now,
                      double t_now, const ObstaclePrediction& obstacle, const CollisionPrediction& collision,
                      const DetourParams& params, const std::vector<planner::Trajectory>& others,
                      const PaceProfile* pace, const std::vector<ObstaclePrediction>& also_clear) {
  DetourPlan plan;
  std::ostringstream why;
  if (original.empty()) {
    plan.why = "no trajectory";
    return plan;
  }
  if (!(params.max_position > 0.0) || !(params.max_velocity > 0.0) || !(params.max_acceleration > 0.0) ||
      !(params.v_limit > 0.0) || !(params.a_limit > 0.0) || !(params.tolerance > 0.0) ||
      !(params.margin >= 0.0) || !(params.d_safe >= 0.0) || !(params.horizon > 0.0)) {
    plan.why = "bad parameters (deviation bounds, limits, tolerance, horizon must be > 0)";
    return plan;
  }
  if (!std::isfinite(gamma_now) || !std::isfinite(t_now) || !std::isfinite(gamma_start_min) ||
      !obstacle.curve.allFinite() || !std::isfinite(obstacle.radius)) {
    plan.why = "non-finite input";
    return plan;
  }
  const bool with_plans = !others.empty();
  const double max_position = with_plans ? params.max_position_with_plans : params.max_position;
  if (!with_plans && params.E_d < params.E + params.max_position) {
    why << "E_d = " << params.E_d << " m < E + dp = " << params.E << " + " << params.max_position
        << " m: a detour could bring another vehicle closer than E";
    plan.why = why.str();
    return plan;
  }
  const double duration = original.duration();
  const double gamma_0 = std::clamp(gamma_now, 0.0, duration);
  const double gamma_low = std::clamp(std::max(gamma_start_min, gamma_now), 0.0, duration);
  const double check_end = std::min(duration, gamma_0 + params.horizon);
  if (!(check_end > gamma_low)) {
    plan.why = "no trajectory left to detour on";
    return plan;
  }
  TrajectoryCurves curves(original);
  const ObstacleClearance context{curves, obstacle, gamma_0, t_now, params.tolerance, pace};
  // The clearance aimed for: `margin` beyond d_safe; a vehicle already closer than that (stopped
  // by its StopGuard just outside d_safe + its margin) aims for what it has, down to floor_margin.
  double margin = params.margin;
  {
    const double here = context.Lower(gamma_0, std::max(gamma_low, std::min(duration, gamma_0 + 1e-3)), nullptr) -
                        obstacle.radius - params.d_safe - 2.0 * params.tolerance;
    if (here < margin) margin = std::max(params.floor_margin, here);
  }
  const double required = params.d_safe + obstacle.radius + margin;  // centre distance

  // Nothing can be changed before gamma_low: it must already be clear there.
  if (gamma_low > gamma_0) {
    const double before = context.Lower(gamma_0, gamma_low, nullptr);
    if (before < required) {
      why << "conflict before the detour can begin (gamma " << gamma_low << " s): clearance " << before - obstacle.radius
          << " m < " << params.d_safe + margin << " m";
      plan.why = why.str();
      return plan;
    }
  }

  // Time-aligned closest approach γ* of the original (Eq. 31 at γ̇ = 1).
  double gamma_star = std::clamp(collision.gamma_col, gamma_low, check_end);
  Eigen::Vector3d d_star = Eigen::Vector3d::Zero();
  context.Lower(gamma_0, check_end, nullptr, &gamma_star, &d_star);
  plan.gamma_closest = gamma_star;
  const planner::TrajectoryPoint at_star = original.Evaluate(gamma_star);
  Eigen::Vector3d tangent = at_star.v_W;
  if (tangent.norm() < 1e-6) tangent = original.Evaluate(std::min(duration, gamma_star + 0.1)).v_W;
  if (tangent.norm() < 1e-6) tangent = Eigen::Vector3d::UnitX();
  tangent.normalize();
  const Eigen::Vector3d v_relative = at_star.v_W - (obstacle.is_static ? Eigen::Vector3d::Zero() : obstacle.v_W);
  const Eigen::Vector3d perp = d_star - d_star.dot(tangent) * tangent;
  const std::vector<Eigen::Vector3d> directions =
      Directions(tangent, d_star, v_relative, 1e-3 + 0.02 * required);

  // The obstacle stays within `required` for about 2 required / |v_rel|: the plateau must cover it.
  const double conflict_half = required / std::max(v_relative.norm(), kSlowestRelativeSpeed);
  // Searched by the bump's peak deviation D = h max b (≤ Δp), from the lateral distance
  // missing at γ* up to Δp.
  const double deviation_estimate = std::clamp(kEstimateFactor * (required - perp.norm()) + params.tolerance,
                                               0.1 * max_position, max_position);
  std::vector<double> deviations;
  for (int j = 0; j < kHeightSteps; ++j) {
    const double D = deviation_estimate + (max_position - deviation_estimate) * j / (kHeightSteps - 1);
    if (deviations.empty() || D > deviations.back() + 1e-9) deviations.push_back(D);
  }
  std::vector<BumpShape> shapes;
  for (const int degree : kDegrees) shapes.push_back(MakeShape(degree));
  const bool original_c2 = !original.Check(planner::Trajectory::Continuity::kC2).has_value();

  int fail_deviation = 0, fail_overlap = 0, fail_clearance = 0, fail_speed = 0, fail_accel = 0, fail_check = 0;
  int fail_fleet = 0, fail_other_obstacles = 0;
  const FleetCheck fleet(curves, others, params.E + params.fleet_margin, params.tolerance);
  double best_clearance = -kInfinity;
  // The best candidate by clearance so far (where the continuous search starts).
  struct Candidate {
    Eigen::Vector3d peak = Eigen::Vector3d::Zero();  // D n̂: the plateau's offset [m]
    double centre = 0.0;                             // γ the window is centred on [s]
    double width = 0.0;                              // T [s]
    std::size_t shape = 0;
    double clearance = -kInfinity;                   // certified, to the surface [m]; -∞: not evaluated
  };
  Candidate best;

  // One candidate, certified in full; true (and `plan` filled) when it passes everything.
  const auto attempt = [&](Candidate& c) {
    ++plan.candidates_tried;
    const BumpShape& shape = shapes[c.shape];
    const double peak_norm = c.peak.norm();
    if (!(peak_norm > 0.0)) return false;
    // The peak within its bound up to the Bernstein bound's tolerance.
    const double h = std::min(peak_norm, max_position) / shape.max_abs[0] * (1.0 - kBoundTolerance);
    const Eigen::Vector3d n = c.peak / peak_norm;
    double gamma_a = std::max(gamma_low, c.centre - 0.5 * c.width);
    double gamma_b = gamma_a + c.width;
    if (gamma_b > duration) {
      gamma_b = duration;
      gamma_a = std::max(gamma_low, duration - c.width);
    }
    const double T = gamma_b - gamma_a;
    if (!(T > 0.0)) return false;
    const double deviation = h * shape.max_abs[0];
    const double velocity_deviation = h * shape.max_abs[1] / T;
    const double acceleration_deviation = h * shape.max_abs[2] / (T * T);
    if (deviation > max_position || velocity_deviation > params.max_velocity ||
        acceleration_deviation > params.max_acceleration) {
      ++fail_deviation;
      return false;
    }
    for (const planner::Detour& d : original.detours()) {
      if (d.start < gamma_b && d.start + d.duration > gamma_a) {
        ++fail_overlap;
        return false;
      }
    }
    planner::Detour detour;
    detour.start = gamma_a;
    detour.duration = T;
    detour.offset = (h * n) * shape.b;  // 3 × (n+1): zero first/last three columns
    const double clearance = context.Lower(gamma_0, std::max(gamma_b, check_end), &detour) - obstacle.radius;
    c.clearance = clearance;
    best_clearance = std::max(best_clearance, clearance);
    if (clearance > best.clearance) best = c;
    if (clearance < params.d_safe + margin) {
      ++fail_clearance;
      return false;
    }
    for (const ObstaclePrediction& other : also_clear) {
      // On the window (the trajectory is unchanged outside it): clear of it, or no closer than before.
      const ObstacleClearance beside{curves, other, gamma_0, t_now, params.tolerance, pace};
      const double before = beside.Lower(gamma_a, gamma_b, nullptr) - other.radius;
      const double after = beside.Lower(gamma_a, gamma_b, &detour) - other.radius;
      if (after < std::min(params.d_safe + params.margin, before - params.tolerance)) {
        ++fail_other_obstacles;
        return false;
      }
    }
    const double speed = MaxDerivativeNorm(curves, 1, gamma_a, gamma_b, &detour, params.v_limit);
    if (speed > params.v_limit) {
      ++fail_speed;
      return false;
    }
    const double acceleration = MaxDerivativeNorm(curves, 2, gamma_a, gamma_b, &detour, params.a_limit);
    if (acceleration > params.a_limit) {
      ++fail_accel;
      return false;
    }
    if (with_plans && !fleet.Clear(gamma_a, gamma_b, detour)) {
      ++fail_fleet;
      return false;
    }
    planner::Trajectory replanned = original.WithDetour(detour);
    if (pace != nullptr) {
      // The line pieces above follow t(γ) only at a constant pace: certified once more
      // against the motion the pace makes (subdivision in time).
      const TrajectoryCurves replanned_curves(replanned);
      const PaceMotion motion(t_now, gamma_0, pace);
      const double t_end = std::max(t_now + params.horizon, context.TimeAt(gamma_b) + 1.0);
      if (MotionClearance(replanned_curves, replanned, motion, obstacle, t_now, t_end, required, params.tolerance) <
          required) {
        ++fail_clearance;
        return false;
      }
    }
    if (replanned.Check(original_c2 ? planner::Trajectory::Continuity::kC2 : planner::Trajectory::Continuity::kC0)) {
      ++fail_check;
      return false;
    }
    plan.trajectory = std::move(replanned);
    plan.detour = std::move(detour);
    plan.clearance_lower = clearance;
    plan.deviation_bound = deviation;
    plan.velocity_deviation_bound = velocity_deviation;
    plan.acceleration_deviation_bound = acceleration_deviation;
    plan.speed_bound = speed;
    plan.acceleration_bound = acceleration;
    return true;
  };
  // The narrowest window the deviation bounds allow for a peak D with `shape`: D B1/(B0 T) ≤ Δv,
  // D B2/(B0 T²) ≤ Δa.
  const auto dynamic_width = [&](double peak, const BumpShape& shape) {
    const double h = peak / shape.max_abs[0];
    return 1.001 * std::max(h * shape.max_abs[1] / params.max_velocity,
                            std::sqrt(h * shape.max_abs[2] / params.max_acceleration));
  };

  // 1. A coarse grid: peak deviation, direction, window width, bump degree.
  for (const double peak : deviations) {
    for (const Eigen::Vector3d& n : directions) {
      for (const double factor : kWindowFactors) {
        for (std::size_t k = 0; k < shapes.size(); ++k) {
          // Wider windows trade a wider plateau and gentler ramps for a longer detour; they
          // also make room below v_d,max and a_d,max.
          Candidate c;
          c.peak = std::min(peak, max_position) * n;
          c.centre = gamma_star;
          c.shape = k;
          c.width = factor / kWindowFactors[0] *
                    std::max(kWindowFactors[0] * 2.0 * conflict_half, dynamic_width(peak, shapes[k]));
          if (attempt(c)) return plan;
        }
      }
    }
  }
  // 2. What the grid cannot reach: a continuous pattern search (Hooke–Jeeves) from its best
  // candidate over the plateau's offset in the plane across the path (two coordinates, |D| ≤ the
  // bound), the window's centre and its width (never below what Δv, Δa allow), maximising the
  // certified clearance; every point is certified in full, the first that passes is the detour.
  if (params.continuous_search && best.clearance > -kInfinity) {
    Eigen::Vector3d across_1 = Eigen::Vector3d::UnitZ().cross(tangent);
    if (across_1.norm() < 1e-6) across_1 = Eigen::Vector3d::UnitX();
    across_1.normalize();
    const Eigen::Vector3d across_2 = tangent.cross(across_1).normalized();
    std::array<double, 4> x = {best.peak.dot(across_1), best.peak.dot(across_2), best.centre, std::log(best.width)};
    std::array<double, 4> step = {0.25 * max_position, 0.25 * max_position, 0.25 * best.width, 0.3};
    const auto candidate_at = [&](const std::array<double, 4>& y) {
      Candidate c;
      c.peak = y[0] * across_1 + y[1] * across_2;
      if (c.peak.norm() > max_position) c.peak *= max_position / c.peak.norm();
      c.centre = std::clamp(y[2], gamma_low, check_end);
      c.shape = best.shape;
      c.width = std::max(std::exp(y[3]), dynamic_width(c.peak.norm(), shapes[c.shape]));
      return c;
    };
    double value = best.clearance;
    int evaluations = 0;
    while (evaluations < kPatternEvaluations && step[0] > kPatternResolution) {
      bool improved = false;
      for (std::size_t i = 0; i < x.size() && evaluations < kPatternEvaluations; ++i) {
        for (const double sign : {1.0, -1.0}) {
          std::array<double, 4> y = x;
          y[i] += sign * step[i];
          Candidate c = candidate_at(y);
          ++evaluations;
          if (attempt(c)) return plan;
          if (c.clearance > value) {
            value = c.clearance;
            x = y;
            improved = true;
            break;
          }
        }
      }
      if (!improved) {
        for (double& s : step) s *= 0.5;
      }
    }
  }
  why << "no detour found in " << plan.candidates_tried << " candidates (dp " << max_position << " m, dv "
      << params.max_velocity << " m/s, da " << params.max_acceleration << " m/s^2): ";
  if (best_clearance > -kInfinity) {
    why << "best certified clearance " << best_clearance << " m (needs " << params.d_safe + margin << " m); ";
  }
  why << "rejected for deviation bounds " << fail_deviation << ", overlap with a detour " << fail_overlap
      << ", clearance " << fail_clearance << ", speed " << fail_speed << ", acceleration " << fail_accel
      << ", separation from the others' plans " << fail_fleet << ", the other obstacles " << fail_other_obstacles
      << ", trajectory check " << fail_check;
  plan.why = why.str();
  return plan;
}

}  // namespace fleet::vehicle
