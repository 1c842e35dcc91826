#include "planner/solver/route_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "planner/trajectory/ph_quintic.hpp"
#include "planner/trajectory/timing_law.hpp"
#include "planner/solver/transition_problem.hpp"

namespace fleet::planner {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kAngleGrid = 8;                                   // φ_0, φ_2 ∈ {−π + kπ/4}
constexpr double kMagnitudes[] = {1.0, 1.5, 0.75, 2.0, 3.0};    // |d| / chord candidates
constexpr double kDurationStep = 1.05;                          // scan factor of T
constexpr int kBisections = 30;                                 // T_lo to ~1e-9 relative
constexpr double kEndTurnShare = 0.8;  // end turns may use this much of a_d_max
constexpr double kMaxSlowdown = 1e3;  // T ≤ this × chord / v_d_max when θ_1 ≥ 0 sets no bound

std::string Num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

struct Candidate {
  PhQuintic path;
  double theta_0 = 0.0;
  double theta_2 = 0.0;
  double duration_low = std::numeric_limits<double>::infinity();  // shortest feasible T
  double duration_high = 0.0;                                      // θ_1 ≥ 0 bound
};

TimingCoefficients Timing(const Candidate& c, double duration) {
  return {c.theta_0, 3.0 / duration - c.theta_0 - c.theta_2, c.theta_2};
}

bool Feasible(const Candidate& c, double duration, const mission::Limits& limits, double speed, double margin) {
  return FlightWithinLimits(c.path, Timing(c, duration), duration, limits, margin, speed);
}

}  // namespace

std::vector<Eigen::Vector3d> RouteTangents(const std::vector<Eigen::Vector3d>& points,
                                           const Eigen::Vector3d& t_first) {
  std::vector<Eigen::Vector3d> tangents(points.size(), t_first.normalized());
  const std::size_t n = points.size();
  const auto chord = [&](std::size_t k) { return Eigen::Vector3d((points[k + 1] - points[k]).normalized()); };
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const Eigen::Vector3d bisector = chord(k - 1) + chord(k);
    // A reversal (chords opposite) has no bisector: leave along the next chord.
    tangents[k] = bisector.norm() > 1e-6 ? Eigen::Vector3d(bisector.normalized()) : chord(k);
  }
  if (n >= 2) tangents[n - 1] = chord(n - 2);
  return tangents;
}

RoutePlan PlanRoutes(const std::vector<RouteVehicle>& vehicles, double margin) {
  RoutePlan plan;
  plan.segments.resize(vehicles.size());
  if (vehicles.empty()) return plan;
  const std::size_t legs = vehicles.front().points.size() - 1;
  std::vector<std::vector<Eigen::Vector3d>> tangents;
  for (const RouteVehicle& v : vehicles) tangents.push_back(RouteTangents(v.points, v.t_goal));

  for (std::size_t leg = 0; leg < legs; ++leg) {
    // Candidate segments per vehicle, each with the duration range it can fly.
    std::vector<std::vector<Candidate>> candidates(vehicles.size());
    double common = 0.0;  // the slowest vehicle's shortest duration
    for (std::size_t i = 0; i < vehicles.size(); ++i) {
      const RouteVehicle& v = vehicles[i];
      const Eigen::Vector3d& p_a = v.points[leg];
      const Eigen::Vector3d& p_b = v.points[leg + 1];
      const double chord = (p_b - p_a).norm();
      const Eigen::Matrix3d R_WL = FrameAlong(p_b - p_a);
      double best_low = std::numeric_limits<double>::infinity();
      for (double lambda : kMagnitudes) {
        const double magnitude = lambda * chord;
        // The shortest shape whose end turns (κ v² at the join speed) fit inside a_d_max; if
        // none does, the one with the mildest turns (it will fail below, with the message).
        Candidate best;
        bool best_fits = false;
        double best_score = std::numeric_limits<double>::infinity();
        for (int a = 0; a < kAngleGrid; ++a) {
          for (int b = 0; b < kAngleGrid; ++b) {
            const double phi_0 = -kPi + a * 2.0 * kPi / kAngleGrid;
            const double phi_2 = -kPi + b * 2.0 * kPi / kAngleGrid;
            PhQuintic path = PhQuinticHermiteInFrame(R_WL, p_a, p_b, magnitude * tangents[i][leg],
                                                     magnitude * tangents[i][leg + 1], phi_0, phi_2);
            const double turn = EndTurnAcceleration(path, v.speed, v.speed);
            const bool fits = turn <= kEndTurnShare * v.limits.a_d_max;
            const double score = fits ? path.arc_length : turn;
            if ((fits && !best_fits) || (fits == best_fits && score < best_score)) {
              best.path = path;
              best_fits = fits;
              best_score = score;
            }
          }
        }
        best.theta_0 = v.speed / magnitude;
        best.theta_2 = v.speed / magnitude;
        best.duration_high = v.speed > 0.0 ? 3.0 / (best.theta_0 + best.theta_2)
                                            : kMaxSlowdown * best.path.arc_length / v.limits.v_d_max;
        // No segment is flown faster than its arc at v_d_max: scan up from there, then bisect.
        double low = best.path.arc_length / v.limits.v_d_max;
        double t = low;
        while (t <= best.duration_high && !Feasible(best, t, v.limits, v.speed, margin)) {
          low = t;
          t *= kDurationStep;
        }
        if (t > best.duration_high) {
          if (Feasible(best, best.duration_high, v.limits, v.speed, margin)) {
            t = best.duration_high;
          } else {
            continue;  // this magnitude cannot be flown within the limits at any duration
          }
        }
        double high = t;
        for (int k = 0; k < kBisections && high - low > 1e-9 * high; ++k) {
          const double mid = 0.5 * (low + high);
          (Feasible(best, mid, v.limits, v.speed, margin) ? high : low) = mid;
        }
        best.duration_low = high;
        best_low = std::min(best_low, high);
        candidates[i].push_back(best);
      }
      if (candidates[i].empty()) {
        plan.error = "vehicle " + std::to_string(v.id) + " route leg " + std::to_string(leg + 1) +
                     " (" + Num(chord) + " m at " + Num(v.speed) +
                     " m/s at the joins): no segment within v_d_max/a_d_max at any duration";
        return plan;
      }
      common = std::max(common, best_low);
    }
    // The common duration: from the slowest vehicle's shortest one up, until every vehicle has a
    // candidate that flies it (shortest arc first).
    double duration_cap = 0.0;
    for (const auto& list : candidates) {
      for (const Candidate& c : list) duration_cap = std::max(duration_cap, c.duration_high);
    }
    std::vector<const Candidate*> chosen(vehicles.size(), nullptr);
    bool found = false;
    for (double t = common; t <= duration_cap * (1.0 + 1e-12); t *= kDurationStep) {
      bool all = true;
      for (std::size_t i = 0; i < vehicles.size() && all; ++i) {
        std::vector<const Candidate*> order;
        for (const Candidate& c : candidates[i]) order.push_back(&c);
        std::sort(order.begin(), order.end(),
                  [](const Candidate* a, const Candidate* b) { return a->path.arc_length < b->path.arc_length; });
        chosen[i] = nullptr;
        for (const Candidate* c : order) {
          if (t >= c->duration_low && t <= c->duration_high &&
              Feasible(*c, t, vehicles[i].limits, vehicles[i].speed, margin)) {
            chosen[i] = c;
            break;
          }
        }
        all = chosen[i] != nullptr;
      }
      if (all) {
        for (std::size_t i = 0; i < vehicles.size(); ++i) {
          plan.segments[i].push_back(MakeSegment(chosen[i]->path, Timing(*chosen[i], t), t));
        }
        found = true;
        break;
      }
    }
    if (!found) {
      std::string detail;
      for (std::size_t i = 0; i < vehicles.size(); ++i) {
        double lo = std::numeric_limits<double>::infinity();
        double hi = 0.0;
        for (const Candidate& c : candidates[i]) {
          lo = std::min(lo, c.duration_low);
          hi = std::max(hi, c.duration_high);
        }
        detail += (detail.empty() ? "" : ", ") + std::string("vehicle ") + std::to_string(vehicles[i].id) + " " +
                  Num(lo) + "-" + Num(hi) + " s";
      }
      plan.error = "route leg " + std::to_string(leg + 1) +
                   ": no duration common to all vehicles within their limits (feasible ranges: " + detail + ")";
      return plan;
    }
  }
  return plan;
}

}  // namespace fleet::planner
