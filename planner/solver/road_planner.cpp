#include "planner/solver/road_planner.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>

#include "planner/trajectory/ph_quintic.hpp"
#include "planner/trajectory/timing_law.hpp"
#include "planner/solver/plan_check.hpp"
#include "planner/solver/transition_problem.hpp"

namespace fleet::planner {

namespace {

using Complex = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kStraightTurn = 1e-9;        // [rad] a smaller turn is no corner
constexpr double kWindowGrowth = 1.15;        // R scan factor
constexpr double kMinWindow = 1.0;            // [m] beyond the inner lane's geometric minimum
constexpr double kDurationScales[] = {1.0, 1.1, 0.92, 1.2, 0.85, 1.3, 0.8, 1.45};
constexpr double kShapeRatioLow = 0.2;        // k_b = w_1/w_0 grid
constexpr double kShapeRatioHigh = 3.0;
constexpr int kShapeRatioSteps = 29;
constexpr double kEndRatioLow = 0.05;         // k = |w_2|/w_0 scan for roots
constexpr double kEndRatioHigh = 5.0;
constexpr int kEndRatioSteps = 150;
constexpr int kBisections = 60;
constexpr double kSeparationTolerance = 1e-6;  // relative to E_d

std::string Num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", value);
  return buffer;
}

Eigen::Vector3d Lift(const Eigen::Vector2d& p, double z) { return {p.x(), p.y(), z}; }

// A straight stretch at speed v: w_0 = w_1 = w_2 = √length, so σ = length, θ = v/length.
Segment Straight(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double v) {
  const double length = (to - from).norm();
  Segment s;
  s.duration = length / v;
  for (int k = 0; k < 6; ++k) s.spatial[static_cast<std::size_t>(k)] = from + (to - from) * (k / 5.0);
  s.timing = {v / length, v / length, v / length};
  return s;
}

// The first half of a left turn by Δ in the lane's local frame, for shape (k_b, k).
struct HalfShape {
  double scale2 = 0.0;  // s² [m]
  double kb = 0.0;
  double k = 0.0;
  TimingCoefficients theta{};
  double residual = 0.0;  // end tangential acceleration × T / s² (zero for a valid half)
};

std::optional<HalfShape> Shape(double delta, double window, double offset, double v, double T, double kb, double k) {
  const double beta = delta / 4.0;
  const Complex c = std::polar(k, beta);
  const Complex chord = (1.0 + kb + (2.0 * kb * kb + c) / 3.0 + kb * c + c * c) / 5.0;  // (P_5 − P_0)/s²
  const Complex t_mid = std::polar(1.0, delta / 2.0);
  const double along = (chord * std::conj(t_mid)).real();
  // Distance from the half's start to the bisector, along the tangent at the bisector.
  const double reach = window * std::cos(delta / 2.0) - offset * std::sin(delta / 2.0);
  if (!(along > 0.0) || !(reach > 0.0)) return std::nullopt;
  HalfShape h;
  h.scale2 = reach / along;
  h.kb = kb;
  h.k = k;
  const double s0 = h.scale2;
  const double s1 = h.scale2 * kb;
  const double s3 = h.scale2 * kb * k * std::cos(beta);
  const double s4 = h.scale2 * k * k;
  const double t0 = v / s0;                                           // speed v at the start
  const double t1 = t0 - 2.0 * (s1 - s0) * t0 * t0 * T / s0;          // dv/dt = 0 at the start
  const double t2 = 3.0 / T - t0 - t1;                                // ζ(1) = 1
  h.theta = {t0, t1, t2};
  h.residual = (4.0 * (s4 - s3) * t2 * t2 + 2.0 * s4 * (t2 - t1) / T) / h.scale2;  // dv/dt at the end
  return h;
}

struct LaneFrame {
  Eigen::Vector3d start;   // A: on the lane, R before the corner
  Eigen::Vector3d x_axis;  // incoming direction
  Eigen::Vector3d y_axis;  // towards the inside of the turn
  double offset = 0.0;     // towards the inside [m]
  double delta = 0.0;      // |Δ| [rad]
};

struct HalfTurn {
  Segment segment;
  double peak_acceleration = kInfinity;
  double peak_speed = kInfinity;
  double arc_length = 0.0;
};

HalfTurn Build(const LaneFrame& f, const HalfShape& h, double T) {
  const double s = std::sqrt(h.scale2);
  const PhQuintic path = PlanarPhQuintic(f.start, f.x_axis, f.y_axis, Complex(s, 0.0), Complex(s * h.kb, 0.0),
                                         s * std::polar(h.k, f.delta / 4.0));
  HalfTurn out;
  out.segment = MakeSegment(path, h.theta, T);
  out.arc_length = path.arc_length;
  return out;
}

// The certified peaks of a half, or +inf when its timing law runs backwards.
void Certify(HalfTurn& half, const mission::Limits& limits) {
  const TimingCoefficients& theta = half.segment.timing;
  if (!(theta[0] >= 0.0 && theta[1] >= 0.0 && theta[2] >= 0.0)) return;
  Eigen::Matrix<double, 3, 6> points;
  for (int k = 0; k < 6; ++k) points.col(k) = half.segment.spatial[static_cast<std::size_t>(k)];
  const double a_limit = limits.a_d_max;
  const BernsteinExtremum a2 =
      CertifiedMax(AccelerationSquaredPolynomial(points, theta, half.segment.duration), a_limit * a_limit, 1e-6);
  const ControlPoints<3> velocity = VelocityCurve(points, theta, half.segment.duration);
  const BernsteinExtremum v2 = CertifiedMax(DotBezier(velocity, velocity), limits.v_d_max * limits.v_d_max, 1e-6);
  half.peak_acceleration = std::sqrt(std::max(0.0, a2.upper));
  half.peak_speed = std::sqrt(std::max(0.0, v2.upper));
}

// The lane's half with the least certified peak acceleration, or nullopt.
std::optional<HalfTurn> BestHalf(const LaneFrame& f, double window, double v, double T, const mission::Limits& limits) {
  std::optional<HalfTurn> best;
  for (int i = 0; i < kShapeRatioSteps; ++i) {
    const double kb = kShapeRatioLow + (kShapeRatioHigh - kShapeRatioLow) * i / (kShapeRatioSteps - 1);
    std::optional<HalfShape> previous;
    double k_previous = 0.0;
    for (int j = 0; j < kEndRatioSteps; ++j) {
      const double k = kEndRatioLow + (kEndRatioHigh - kEndRatioLow) * j / (kEndRatioSteps - 1);
      const std::optional<HalfShape> shape = Shape(f.delta, window, f.offset, v, T, kb, k);
      if (shape && previous && (shape->residual <= 0.0) != (previous->residual <= 0.0)) {
        double lo = k_previous;
        double hi = k;
        const bool lo_negative = previous->residual <= 0.0;
        for (int b = 0; b < kBisections; ++b) {
          const double mid = 0.5 * (lo + hi);
          const std::optional<HalfShape> m = Shape(f.delta, window, f.offset, v, T, kb, mid);
          if (!m) break;
          ((m->residual <= 0.0) == lo_negative ? lo : hi) = mid;
        }
        const std::optional<HalfShape> root = Shape(f.delta, window, f.offset, v, T, kb, 0.5 * (lo + hi));
        if (root && root->theta[1] >= 0.0 && root->theta[2] >= 0.0) {
          HalfTurn half = Build(f, *root, T);
          Certify(half, limits);
          if (!best || half.peak_acceleration < best->peak_acceleration) best = half;
        }
      }
      previous = shape;
      k_previous = k;
    }
  }
  return best;
}

// Mirror image of a half about the corner's bisector (a vertical plane through `corner` along
// `axis`), flown backwards: the second half of the turn.
Segment MirrorReversed(const Segment& half, const Eigen::Vector3d& corner, const Eigen::Vector3d& axis) {
  Segment out = half;
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d d = half.spatial[static_cast<std::size_t>(5 - k)] - corner;
    const Eigen::Vector3d horizontal(d.x(), d.y(), 0.0);
    const Eigen::Vector3d mirrored = 2.0 * horizontal.dot(axis) * axis - horizontal;
    out.spatial[static_cast<std::size_t>(k)] = corner + Eigen::Vector3d(mirrored.x(), mirrored.y(), d.z());
  }
  out.timing = {half.timing[2], half.timing[1], half.timing[0]};
  return out;
}

struct Corner {
  std::size_t index = 0;
  Eigen::Vector2d point;
  Eigen::Vector2d in;   // incoming direction
  Eigen::Vector2d out;  // outgoing direction
  double delta = 0.0;   // signed turn [rad]
  double station = 0.0;
};

}  // namespace

RoadSweep PlanRoadSweep(const mission::RoadSpec& road, const std::vector<RoadLane>& lanes, double E_d, double margin) {
  RoadSweep sweep;
  sweep.segments.resize(lanes.size());
  const double v = road.speed;
  const auto& c = road.centreline;
  if (c.size() < 2 || lanes.empty() || !(v > 0.0)) {
    sweep.error = "road: needs at least 2 centreline points, a lane and a positive speed";
    return sweep;
  }
  for (const RoadLane& lane : lanes) {
    if (v > (1.0 - margin) * lane.limits.v_d_max) {
      sweep.error = "road.speed " + Num(v) + " m/s exceeds vehicle " + std::to_string(lane.id) +
                    "'s planning limit (1 - margin) v_d_max = " + Num((1.0 - margin) * lane.limits.v_d_max) + " m/s";
      return sweep;
    }
  }
  // Corners (collinear points are no corner) and the stations of every centreline point.
  std::vector<double> station(c.size(), 0.0);
  for (std::size_t k = 1; k < c.size(); ++k) station[k] = station[k - 1] + (c[k] - c[k - 1]).norm();
  std::vector<Corner> corners;
  for (std::size_t k = 1; k + 1 < c.size(); ++k) {
    Corner corner;
    corner.index = k;
    corner.point = c[k];
    corner.in = mission::RoadDirection(road, k - 1);
    corner.out = mission::RoadDirection(road, k);
    corner.delta = std::atan2(corner.in.x() * corner.out.y() - corner.in.y() * corner.out.x(), corner.in.dot(corner.out));
    corner.station = station[k];
    if (std::abs(corner.delta) > kStraightTurn) corners.push_back(corner);
  }

  // Each corner's window and halves, corner by corner (a window may use what the previous left).
  struct Planned {
    double window = 0.0;
    std::vector<Segment> first;   // per lane
    std::vector<Segment> second;  // per lane
  };
  std::vector<Planned> planned;
  double previous_end = 0.0;  // station where the previous window ends
  for (std::size_t j = 0; j < corners.size(); ++j) {
    const Corner& corner = corners[j];
    const double before = corner.station - previous_end;
    const double after_leg = (j + 1 < corners.size() ? corners[j + 1].station : station.back()) - corner.station;
    const double window_max = std::min(before, j + 1 < corners.size() ? 0.5 * after_leg : after_leg);
    const double delta = std::abs(corner.delta);
    const double turn_sign = corner.delta > 0.0 ? 1.0 : -1.0;
    double inner = 0.0;  // the largest offset towards the inside
    for (const RoadLane& lane : lanes) inner = std::max(inner, turn_sign * lane.offset);
    const double window_min = inner * std::tan(delta / 2.0) + kMinWindow;
    const Eigen::Vector3d x_axis = Lift(corner.in, 0.0);
    const Eigen::Vector3d y_axis = turn_sign * Lift(mission::LeftNormal(corner.in), 0.0);
    const Eigen::Vector3d corner_point = Lift(corner.point, road.altitude);
    // The bisector, in the turn's local frame at angle (π + Δ)/2 from the incoming direction.
    const Eigen::Vector3d axis = std::cos((kPi + delta) / 2.0) * x_axis + std::sin((kPi + delta) / 2.0) * y_axis;
    const auto frame = [&](double offset, double window) {
      LaneFrame f;
      f.x_axis = x_axis;
      f.y_axis = y_axis;
      f.offset = turn_sign * offset;
      f.delta = delta;
      f.start = corner_point - window * x_axis + f.offset * y_axis;
      return f;
    };
    std::string last_failure = "no window fits between its neighbours";
    std::vector<double> windows;
    for (double w = window_min; w < window_max; w *= kWindowGrowth) windows.push_back(w);
    if (window_max >= window_min) windows.push_back(window_max);
    bool found = false;
    for (const double window : windows) {
      if (found) break;
      // The centreline flying each half at the sweep speed on average sets the nominal T.
      mission::Limits loose = lanes.front().limits;
      loose.a_d_max = kInfinity;
      loose.v_d_max = kInfinity;
      double nominal = window / v;
      for (int iteration = 0; iteration < 4; ++iteration) {
        const std::optional<HalfTurn> centre = BestHalf(frame(0.0, window), window, v, nominal, loose);
        if (!centre) break;
        nominal = centre->arc_length / v;
      }
      for (double scale : kDurationScales) {
        const double T = nominal * scale;
        std::vector<Segment> halves;
        double peak_a = 0.0;
        double peak_v = 0.0;
        bool all = true;
        for (const RoadLane& lane : lanes) {
          const std::optional<HalfTurn> half = BestHalf(frame(lane.offset, window), window, v, T, lane.limits);
          if (!half || !(half->peak_acceleration <= (1.0 - margin) * lane.limits.a_d_max) ||
              !(half->peak_speed <= (1.0 - margin) * lane.limits.v_d_max)) {
            last_failure = "vehicle " + std::to_string(lane.id) + " at R = " + Num(window) + " m, T = " + Num(T) +
                           " s: " +
                           (half ? "peak speed " + Num(half->peak_speed) + " m/s, acceleration " +
                                       Num(half->peak_acceleration) + " m/s² (limits " + Num(lane.limits.v_d_max) +
                                       ", " + Num(lane.limits.a_d_max) + ")"
                                 : std::string("no half turn meets the boundary conditions"));
            all = false;
            break;
          }
          halves.push_back(half->segment);
          peak_a = std::max(peak_a, half->peak_acceleration);
          peak_v = std::max(peak_v, half->peak_speed);
        }
        if (!all) continue;
        // The mirror is one isometry for every lane, so the first halves' separation is the turn's.
        double separation = kInfinity;
        for (std::size_t a = 0; a < lanes.size(); ++a) {
          for (std::size_t b = a + 1; b < lanes.size(); ++b) {
            separation = std::min(separation, CertifiedSeparation({halves[a]}, {halves[b]}, mission::Deconfliction::kTemporal,
                                                                  kSeparationTolerance * E_d));
          }
        }
        if (!(separation >= (1.0 + margin) * E_d)) {
          last_failure = "lanes at R = " + Num(window) + " m, T = " + Num(T) + " s come " + Num(separation) +
                         " m close (< E_d " + Num(E_d) + " m)";
          continue;
        }
        Planned p;
        p.window = window;
        p.first = halves;
        for (const Segment& h : halves) p.second.push_back(MirrorReversed(h, corner_point, axis));
        planned.push_back(p);
        RoadTurn turn;
        turn.corner = corner.index;
        turn.turn_deg = corner.delta * 180.0 / kPi;
        turn.half_window = window;
        turn.half_duration = T;
        turn.peak_acceleration = peak_a;
        turn.peak_speed = peak_v;
        sweep.turns.push_back(turn);
        found = true;
        break;
      }
    }
    if (!found) {
      sweep.error = "road corner " + std::to_string(corner.index) + " (turn " + Num(corner.delta * 180.0 / kPi) +
                    " deg, room for R in [" + Num(window_min) + ", " + Num(window_max) +
                    "] m): no window within the limits and E_d; last: " + last_failure;
      return sweep;
    }
    previous_end = corner.station + planned.back().window;
  }

  // Assemble every lane: straight, turn halves, straight, ..., each straight at speed v.
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    const double offset = lanes[i].offset;
    const auto on_lane = [&](std::size_t leg, double s) {  // station s on centreline leg `leg`
      const Eigen::Vector2d d = mission::RoadDirection(road, leg);
      return Lift(c[leg] + (s - station[leg]) * d + offset * mission::LeftNormal(d), road.altitude);
    };
    const auto leg_of = [&](double s) {
      std::size_t leg = 0;
      while (leg + 2 < c.size() && s > station[leg + 1] + 1e-9) ++leg;
      return leg;
    };
    std::vector<Segment>& out = sweep.segments[i];
    double s = 0.0;
    std::size_t leg = 0;
    for (std::size_t j = 0; j <= corners.size(); ++j) {
      const double end = j < corners.size() ? corners[j].station - planned[j].window : station.back();
      leg = leg_of(s);
      // A straight stretch may pass collinear centreline points: one segment per leg.
      while (end - s > 1e-9) {
        const double leg_end = std::min(end, leg + 2 < c.size() ? station[leg + 1] : station.back());
        if (leg_end - s > 1e-9) out.push_back(Straight(on_lane(leg, s), on_lane(leg, leg_end), v));
        s = leg_end;
        if (leg + 2 < c.size() && s >= station[leg + 1] - 1e-9) ++leg;
      }
      if (j < corners.size()) {
        out.push_back(planned[j].first[i]);
        out.push_back(planned[j].second[i]);
        s = corners[j].station + planned[j].window;
      }
    }
    if (i == 0) {
      for (const Segment& segment : out) sweep.duration += segment.duration;
    }
    const Trajectory trajectory(out);
    if (const auto why = trajectory.Check(Trajectory::Continuity::kC2)) {
      sweep.error = "vehicle " + std::to_string(lanes[i].id) + "'s sweep: " + *why;
      return sweep;
    }
  }
  sweep.min_separation = kInfinity;
  for (std::size_t a = 0; a < lanes.size(); ++a) {
    for (std::size_t b = a + 1; b < lanes.size(); ++b) {
      sweep.min_separation =
          std::min(sweep.min_separation, CertifiedSeparation(sweep.segments[a], sweep.segments[b],
                                                             mission::Deconfliction::kTemporal, kSeparationTolerance * E_d));
    }
  }
  if (lanes.size() < 2) sweep.min_separation = 0.0;
  return sweep;
}

}  // namespace fleet::planner
