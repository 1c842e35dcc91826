#include "planner/solver/plan_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "planner/trajectory/bernstein_bounds.hpp"
#include "planner/trajectory/bezier.hpp"
#include "planner/trajectory/min_distance.hpp"
#include "planner/trajectory/timing_law.hpp"
#include "planner/trajectory/trajectory.hpp"
#include "planner/trajectory/trajectory_curves.hpp"
#include "planner/solver/transition_problem.hpp"

namespace fleet::planner {

namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;
// The distance bounder cannot converge below ~1e-12 of the largest coordinate (min_distance.hpp).
constexpr double kDistanceRoundingFloor = 1e-10;

std::string Num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

Eigen::Matrix<double, 3, 6> Spatial(const Segment& s) {
  Eigen::Matrix<double, 3, 6> m;
  for (int k = 0; k < 6; ++k) m.col(k) = s.spatial[static_cast<std::size_t>(k)];
  return m;
}

// Velocity at the start / end of a segment: p'(0) θ_0 and p'(1) θ_2 (5 (P_1 − P_0) θ_0 ...).
Eigen::Vector3d StartVelocity(const Segment& s) { return 5.0 * (s.spatial[1] - s.spatial[0]) * s.timing[0]; }
Eigen::Vector3d EndVelocity(const Segment& s) { return 5.0 * (s.spatial[5] - s.spatial[4]) * s.timing[2]; }
// Acceleration at the end of a segment (Eq. 10 at τ = 1): p''(1) θ_2² + p'(1) 2 (θ_2 − θ_1) / T.
Eigen::Vector3d EndAcceleration(const Segment& s) {
  const Eigen::Vector3d first = 5.0 * (s.spatial[5] - s.spatial[4]);
  const Eigen::Vector3d second = 20.0 * (s.spatial[5] - 2.0 * s.spatial[4] + s.spatial[3]);
  return second * s.timing[2] * s.timing[2] + first * (2.0 * (s.timing[2] - s.timing[1]) / s.duration);
}

// The part of a degree-n curve in τ ∈ [a, b] ⊂ [0, 1], reparameterised to [0, 1].
Eigen::Matrix3Xd SubCurve(const Eigen::Matrix3Xd& curve, double a, double b) {
  if (a <= 0.0 && b >= 1.0) return curve;
  Eigen::Matrix3Xd left = b >= 1.0 ? curve : Eigen::Matrix3Xd(SubdivideBezier(curve, b).first);
  if (a <= 0.0) return left;
  return SubdivideBezier(left, a / b).second;
}

// Upper bounds of max_τ |v| and max_τ |a| over a segment, certified to kCheckRelativeTolerance of
// `limit` (see CertifiedMax).
double MaxSpeedBound(const Segment& s, double limit) {
  const ControlPoints<3> velocity = VelocityCurve(Spatial(s), s.timing, s.duration);
  const BernsteinPolynomial v2 = DotBezier(velocity, velocity);  // |v|², valid for any path, PH or not
  const BernsteinExtremum e = CertifiedMax(v2, limit * limit, 2.0 * kCheckRelativeTolerance);
  return std::sqrt(std::max(0.0, e.upper));
}

double MaxAccelerationBound(const Segment& s, double limit) {
  const BernsteinPolynomial a2 = AccelerationSquaredPolynomial(Spatial(s), s.timing, s.duration);  // Eq. (11)
  const BernsteinExtremum e = CertifiedMax(a2, limit * limit, 2.0 * kCheckRelativeTolerance);
  return std::sqrt(std::max(0.0, e.upper));
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

double CertifiedSeparation(const std::vector<Segment>& a, const std::vector<Segment>& b,
                           mission::Deconfliction deconfliction, double tolerance, double* at_time) {
  double best = std::numeric_limits<double>::infinity();
  if (a.empty() || b.empty()) return best;
  if (deconfliction == mission::Deconfliction::kSpatial) {
    for (const Segment& sa : a) {
      for (const Segment& sb : b) {
        const Eigen::Matrix<double, 3, 6> ca = Spatial(sa);
        const Eigen::Matrix<double, 3, 6> cb = Spatial(sb);
        const double floor = kDistanceRoundingFloor * std::max(ca.cwiseAbs().maxCoeff(), cb.cwiseAbs().maxCoeff());
        best = std::min(best, MinDistanceBetweenCurves(ca, cb, std::max(tolerance, floor)).distance_lower);
      }
    }
    return best;
  }
  // Temporal (Eq. 12): merge both vehicles' segment boundaries so that on each interval both
  // trajectories are single polynomials p(ζ(τ)), then bound the distance of their difference.
  struct Piece {
    double t0 = 0.0;
    double t1 = 0.0;
    Eigen::Matrix3Xd curve;
  };
  const auto pieces = [](const std::vector<Segment>& segments) {
    std::vector<Piece> out;
    double t = 0.0;
    for (const Segment& s : segments) {
      out.push_back({t, t + s.duration, TrajectoryCurve(s)});
      t += s.duration;
    }
    return out;
  };
  const std::vector<Piece> pa = pieces(a);
  const std::vector<Piece> pb = pieces(b);
  const double end = std::min(pa.back().t1, pb.back().t1);
  std::vector<double> cuts = {0.0, end};
  for (const auto* ps : {&pa, &pb}) {
    for (const Piece& p : *ps) {
      if (p.t1 < end) cuts.push_back(p.t1);
    }
  }
  std::sort(cuts.begin(), cuts.end());
  const auto find = [](const std::vector<Piece>& ps, double t) -> const Piece& {
    for (const Piece& p : ps) {
      if (t <= p.t1) return p;
    }
    return ps.back();
  };
  const double kMinInterval = 1e-9 * std::max(1.0, end);  // merged boundaries closer than this are one
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double t0 = cuts[k];
    const double t1 = cuts[k + 1];
    if (t1 - t0 <= kMinInterval) continue;
    const double mid = 0.5 * (t0 + t1);
    const Piece& qa = find(pa, mid);
    const Piece& qb = find(pb, mid);
    const auto local = [](const Piece& p, double t) { return std::clamp((t - p.t0) / (p.t1 - p.t0), 0.0, 1.0); };
    const Eigen::Matrix3Xd ca = SubCurve(qa.curve, local(qa, t0), local(qa, t1));
    const Eigen::Matrix3Xd cb = SubCurve(qb.curve, local(qb, t0), local(qb, t1));
    const Eigen::Matrix3Xd relative = RelativeTrajectory(ca, cb);
    const double floor = kDistanceRoundingFloor * relative.cwiseAbs().maxCoeff();
    const PointDistance d = MinDistanceToPoint(relative, Eigen::Vector3d::Zero(), std::max(tolerance, floor));
    if (d.distance_lower < best) {
      best = d.distance_lower;
      if (at_time != nullptr) *at_time = t0 + d.s * (t1 - t0);
    }
  }
  return best;
}

PlanMeasures MeasurePlan(const mission::FleetPlan& plan, mission::Deconfliction deconfliction) {
  PlanMeasures m;
  for (const mission::VehiclePlan& v : plan.vehicles) {
    double speed = 0.0;
    double accel = 0.0;
    for (const Segment& s : v.segments) {
      speed = std::max(speed, MaxSpeedBound(s, v.limits.v_d_max));
      accel = std::max(accel, MaxAccelerationBound(s, v.limits.a_d_max));
    }
    m.max_speed.push_back(speed);
    m.max_acceleration.push_back(accel);
  }
  for (std::size_t i = 0; i < plan.vehicles.size(); ++i) {
    for (std::size_t j = i + 1; j < plan.vehicles.size(); ++j) {
      double t = 0.0;
      const double d = CertifiedSeparation(plan.vehicles[i].segments, plan.vehicles[j].segments, deconfliction,
                                           1e-9, &t);
      if (d < m.min_separation) {
        m.min_separation = d;
        m.closest_a = plan.vehicles[i].id;
        m.closest_b = plan.vehicles[j].id;
        m.closest_time = t;
      }
    }
  }
  return m;
}

WindowFigures CertifyWindow(const Trajectory& trajectory, const std::vector<Trajectory>& others, double t_a,
                            double t_b, double tolerance) {
  WindowFigures figures;
  const TrajectoryCurves own(trajectory);
  std::vector<double> cuts;
  own.Breakpoints(t_a, t_b, nullptr, cuts);
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const Eigen::Matrix3Xd v = own.Curve(1, cuts[k], cuts[k + 1]);
    const Eigen::Matrix3Xd a = own.Curve(2, cuts[k], cuts[k + 1]);
    figures.max_speed = std::max(figures.max_speed, std::sqrt(std::max(0.0, MaxBernstein(DotBezier(v, v), tolerance).upper)));
    figures.max_acceleration =
        std::max(figures.max_acceleration, std::sqrt(std::max(0.0, MaxBernstein(DotBezier(a, a), tolerance).upper)));
  }
  for (const Trajectory& other : others) {
    const TrajectoryCurves theirs(other);
    std::vector<double> their_cuts;
    std::vector<double> merged = cuts;
    theirs.Breakpoints(t_a, t_b, nullptr, their_cuts);
    merged.insert(merged.end(), their_cuts.begin(), their_cuts.end());
    std::sort(merged.begin(), merged.end());
    merged.erase(std::unique(merged.begin(), merged.end(), [](double x, double y) { return y - x < 1e-12; }), merged.end());
    for (std::size_t k = 0; k + 1 < merged.size(); ++k) {
      const Eigen::Matrix3Xd relative =
          SubtractBezier(own.Curve(0, merged[k], merged[k + 1]), theirs.Curve(0, merged[k], merged[k + 1]));
      figures.min_separation = std::min(
          figures.min_separation, MinDistanceToPoint(relative, Eigen::Vector3d::Zero(), tolerance).distance_lower);
    }
  }
  return figures;
}

std::vector<std::string> CheckPlanConstraints(const mission::FleetPlan& plan, const mission::Mission& mission) {
  std::vector<std::string> problems = mission::CheckPlanAgainstMission(plan, mission);
  struct Usable {
    const mission::VehiclePlan* plan;
    const mission::VehicleSpec* spec;
  };
  std::vector<Usable> usable;  // vehicles whose trajectory is well-formed
  for (const mission::VehiclePlan& v : plan.vehicles) {
    const mission::VehicleSpec* spec = mission.FindVehicle(v.id);
    if (spec == nullptr || v.segments.empty() || Trajectory(v.segments).Check()) continue;
    usable.push_back({&v, spec});
  }

  for (const Usable& u : usable) {
    const std::string name = "vehicle " + std::to_string(u.spec->id);
    const std::vector<Segment>& segments = u.plan->segments;
    const mission::Limits& limits = u.spec->limits;
    const Segment& first = segments.front();

    // Boundary conditions (Eq. 7) of the transition segment.
    const double v0 = StartVelocity(first).norm();
    const double v1 = EndVelocity(first).norm();
    if (std::abs(v0 - u.spec->start.speed) > kSpeedTolerance) {
      problems.push_back(name + ": start speed " + Num(v0) + " m/s (mission: " + Num(u.spec->start.speed) + " m/s)");
    }
    if (std::abs(v1 - u.spec->goal.speed) > kSpeedTolerance) {
      problems.push_back(name + ": goal speed " + Num(v1) + " m/s (mission: " + Num(u.spec->goal.speed) + " m/s)");
    }
    const auto check_direction = [&](const mission::BoundaryState& state, const Eigen::Vector3d& tangent,
                                     const char* which) {
      if (!state.course_deg) return;  // free: the planner chose it
      const Eigen::Vector3d wanted = TangentFromAngles(*state.course_deg * kDegree, state.flight_path_deg * kDegree);
      if (!(tangent.norm() > 0.0)) {
        problems.push_back(name + ": " + which + " tangent is zero (direction undefined)");
        return;
      }
      const double angle = AngleBetween(tangent, wanted);
      if (!(angle <= kDirectionTolerance)) {
        problems.push_back(name + ": " + which + " direction is " + Num(angle / kDegree) +
                           " deg off course " + Num(*state.course_deg) + " deg / flight_path " +
                           Num(state.flight_path_deg) + " deg");
      }
    };
    check_direction(u.spec->start, first.spatial[1] - first.spatial[0], "start");
    check_direction(u.spec->goal, first.spatial[5] - first.spatial[4], "goal");
    if (u.spec->goal.zero_acceleration) {  // the transition's end, whatever segments follow
      const double accel = EndAcceleration(first).norm();
      if (!(accel <= kGoalAccelerationTolerance * limits.a_d_max)) {
        problems.push_back(name + ": acceleration " + Num(accel) +
                           " m/s^2 at the goal (must be 0: the sweep begins straight at constant speed)");
      }
    }

    // C¹ joins: velocity continuous from one segment into the next.
    for (std::size_t k = 0; k + 1 < segments.size(); ++k) {
      const Eigen::Vector3d out = EndVelocity(segments[k]);
      const Eigen::Vector3d in = StartVelocity(segments[k + 1]);
      const double jump = (out - in).norm();
      if (!(jump <= kJoinVelocityTolerance * std::max(1.0, out.norm()))) {
        problems.push_back(name + ": velocity jumps by " + Num(jump) + " m/s at the join of segments " +
                           std::to_string(k) + " and " + std::to_string(k + 1));
      }
    }

    // Flyability (Eqs. 9–11), certified upper bounds.
    for (std::size_t k = 0; k < segments.size(); ++k) {
      const double speed = MaxSpeedBound(segments[k], limits.v_d_max);
      if (!(speed <= limits.v_d_max)) {
        problems.push_back(name + " segment " + std::to_string(k) + ": max speed " + Num(speed) +
                           " m/s > v_d_max " + Num(limits.v_d_max) + " m/s");
      }
      const double accel = MaxAccelerationBound(segments[k], limits.a_d_max);
      if (!(accel <= limits.a_d_max)) {
        problems.push_back(name + " segment " + std::to_string(k) + ": max acceleration " + Num(accel) +
                           " m/s^2 > a_d_max " + Num(limits.a_d_max) + " m/s^2");
      }
    }
  }

  // Deconfliction (Eq. 12 or spatial), certified lower bounds.
  const double tolerance = kCheckRelativeTolerance * std::max(1.0, mission.E_d);
  // Detours (points of interest) over their windows: the segments' bounds above do not see them.
  for (const Usable& u : usable) {
    if (u.plan->detours.empty()) continue;
    const std::string name = "vehicle " + std::to_string(u.spec->id);
    const Trajectory own = u.plan->trajectory();
    if (const auto why = own.Check()) {
      problems.push_back(name + ": " + *why);
      continue;
    }
    std::vector<Trajectory> others;
    for (const Usable& o : usable) {
      if (o.plan != u.plan) others.push_back(o.plan->trajectory());
    }
    for (const Detour& d : u.plan->detours) {
      const WindowFigures f = CertifyWindow(own, others, d.start, d.start + d.duration, 1e-6);
      const std::string where = name + " detour at t_d = " + Num(d.start) + " s";
      if (!(f.max_speed <= u.spec->limits.v_d_max)) {
        problems.push_back(where + ": max speed " + Num(f.max_speed) + " m/s > v_d_max " + Num(u.spec->limits.v_d_max) + " m/s");
      }
      if (!(f.max_acceleration <= u.spec->limits.a_d_max)) {
        problems.push_back(where + ": max acceleration " + Num(f.max_acceleration) + " m/s^2 > a_d_max " +
                           Num(u.spec->limits.a_d_max) + " m/s^2");
      }
      if (!(f.min_separation >= mission.E_d)) {
        problems.push_back(where + ": separation from the others " + Num(f.min_separation) + " m < E_d " +
                           Num(mission.E_d) + " m");
      }
    }
  }
  for (std::size_t a = 0; a < usable.size(); ++a) {
    for (std::size_t b = a + 1; b < usable.size(); ++b) {
      double t = 0.0;
      const double d = CertifiedSeparation(usable[a].plan->segments, usable[b].plan->segments,
                                           mission.deconfliction, tolerance, &t);
      if (!(d >= mission.E_d)) {
        const std::string pair = "vehicles " + std::to_string(usable[a].spec->id) + "-" +
                                 std::to_string(usable[b].spec->id);
        if (mission.deconfliction == mission::Deconfliction::kTemporal) {
          std::size_t segment = 0;  // which segment (of the first vehicle) the closest approach is in
          double end = 0.0;
          for (const Segment& s : usable[a].plan->segments) {
            end += s.duration;
            if (t <= end || segment + 1 == usable[a].plan->segments.size()) break;
            ++segment;
          }
          problems.push_back(pair + ": separation " + Num(d) + " m < E_d " + Num(mission.E_d) + " m (at t_d = " +
                             Num(t) + " s, segment " + std::to_string(segment) + ")");
        } else {
          problems.push_back(pair + ": path separation " + Num(d) + " m < E_d " + Num(mission.E_d) + " m");
        }
      }
    }
  }
  return problems;
}

}  // namespace fleet::planner
