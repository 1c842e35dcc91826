#include "planner/solver/transition_problem.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "planner/trajectory/bernstein_bounds.hpp"
#include "planner/trajectory/bezier.hpp"
#include "planner/trajectory/min_distance.hpp"

namespace fleet::planner {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;
constexpr double kIpoptInfinity = 1e19;  // Ipopt's default nlp_upper_bound_inf

// Variable bounds in scaled units. |d|/L below 0.02 makes the path's end parametric speed (and
// θ = v/|d|) degenerate; above 10 the quintic loops far outside the chord.
constexpr double kMinMagnitude = 0.02;
constexpr double kMaxMagnitude = 10.0;
constexpr double kAngleRange = 3.0 * kPi;  // free angles: no artificial bound near any seed
constexpr double kMinDurationScale = 0.02;  // T_d / T_ref
constexpr double kMaxDurationScale = 50.0;

// Central-difference step relative to max(1, |x|): truncation O(h²) ≈ 1e-12 and rounding
// O(ε/h) ≈ 1e-10 on O(1) scaled quantities.
constexpr double kDifferenceStep = 1e-6;

// The distance bounder cannot converge below ~1e-12 of the largest coordinate (min_distance.hpp).
constexpr double kDistanceRoundingFloor = 1e-10;

constexpr double kHessianStep = 1e-4;  // second differences: O(h²) ≈ 1e-8 truncation, ε/h² ≈ 2e-8 rounding
constexpr double kParameterInterior = 1e-9;  // an extremiser this close to its piece's end is at the end

constexpr int kSpatialPieces = 2;  // each path split in halves: 4 rows per spatial pair

// The curve (or scalar polynomial) split into `pieces` equal parameter intervals: (start of the
// interval, control points of the piece reparameterised to [0, 1]).
template <typename Curve>
std::vector<std::pair<double, Curve>> SplitEvenly(const Curve& curve, int pieces) {
  std::vector<std::pair<double, Curve>> out;
  Curve rest = curve;
  for (int k = 0; k + 1 < pieces; ++k) {
    auto halves = SubdivideBezier(rest, 1.0 / (pieces - k));
    out.emplace_back(static_cast<double>(k) / pieces, std::move(halves.first));
    rest = std::move(halves.second);
  }
  out.emplace_back(static_cast<double>(pieces - 1) / pieces, std::move(rest));
  return out;
}

// Unit vector perpendicular to `v` (any, deterministic).
Eigen::Vector3d Perpendicular(const Eigen::Vector3d& v) {
  Eigen::Vector3d u = v.cross(Eigen::Vector3d::UnitZ());
  if (u.norm() < 1e-9 * (1.0 + v.norm())) u = v.cross(Eigen::Vector3d::UnitX());
  const double n = u.norm();
  return n > 0.0 ? Eigen::Vector3d(u / n) : Eigen::Vector3d::UnitZ();
}

// de Casteljau for the small fixed-size curves of the inner loops (the generic EvaluateBezier
// sets up a work buffer per call, which dominated the derivative evaluations).
template <int Rows, int Cols>
Eigen::Matrix<double, Rows, 1> Casteljau(const Eigen::Matrix<double, Rows, Cols>& points, double s) {
  Eigen::Matrix<double, Rows, Cols> work = points;
  const double r = 1.0 - s;
  for (int level = 1; level < Cols; ++level) {
    for (int k = 0; k < Cols - level; ++k) work.col(k) = r * work.col(k) + s * work.col(k + 1);
  }
  return work.col(0);
}

// ζ(τ), θ(τ), θ'(τ)/T of a timing law (Eqs. 4–5) by the Bernstein forms written out.
struct TimingAt {
  double zeta = 0.0;
  double theta = 0.0;
  double theta_dot = 0.0;  // dθ/dt_d [1/s²]
};

TimingAt EvaluateTiming(const TimingCoefficients& th, double duration, double tau) {
  const double r = 1.0 - tau;
  TimingAt out;
  const double c1 = th[0];
  const double c2 = th[0] + th[1];
  const double c3 = th[0] + th[1] + th[2];
  out.zeta = duration / 3.0 * (3.0 * r * r * tau * c1 + 3.0 * r * tau * tau * c2 + tau * tau * tau * c3);
  out.theta = th[0] * r * r + 2.0 * th[1] * r * tau + th[2] * tau * tau;
  out.theta_dot = (2.0 * (th[1] - th[0]) * r + 2.0 * (th[2] - th[1]) * tau) / duration;
  return out;
}

// a(τ) = p''(ζ) θ² + p'(ζ) θ'/T [m/s²], world frame (Eq. 10).
Eigen::Vector3d AccelerationAt(const TransitionFlight& f, double tau) {
  const TimingAt t = EvaluateTiming(f.theta, f.duration, tau);
  Eigen::Matrix<double, 3, 4> second;
  for (int k = 0; k < 4; ++k) second.col(k) = 4.0 * (f.path.hodograph.col(k + 1) - f.path.hodograph.col(k));
  const Eigen::Vector3d p1 = Casteljau(f.path.hodograph, t.zeta);
  const Eigen::Vector3d p2 = Casteljau(second, t.zeta);
  return p2 * t.theta * t.theta + p1 * t.theta_dot;
}

}  // namespace

Eigen::Vector3d TangentFromAngles(double course, double flight_path) {
  return {std::cos(flight_path) * std::cos(course), std::cos(flight_path) * std::sin(course),
          std::sin(flight_path)};
}

Eigen::Matrix3d FrameAlong(const Eigen::Vector3d& direction) {
  const double n = direction.norm();
  if (!(n > 0.0)) return Eigen::Matrix3d::Identity();
  const Eigen::Vector3d x = direction / n;
  const Eigen::Vector3d y = Perpendicular(x);  // horizontal when x is not vertical
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = x.cross(y);
  return R;
}

PhQuintic PhQuinticHermiteInFrame(const Eigen::Matrix3d& R_WL, const Eigen::Vector3d& p_i,
                                  const Eigen::Vector3d& p_f, const Eigen::Vector3d& d_i,
                                  const Eigen::Vector3d& d_f, double phi_0, double phi_2) {
  const Eigen::Matrix3d R_LW = R_WL.transpose();
  PhQuintic local = PhQuinticHermite(Eigen::Vector3d::Zero(), R_LW * (p_f - p_i), R_LW * d_i,
                                     R_LW * d_f, phi_0, phi_2);
  PhQuintic world = local;
  world.control_points = R_WL * local.control_points;
  world.control_points.colwise() += p_i;
  world.control_points.col(0) = p_i;  // exact end points, as PhQuinticHermite guarantees
  world.control_points.col(5) = p_f;
  world.hodograph = R_WL * local.hodograph;
  return world;
}

double EndTurnAcceleration(const PhQuintic& path, double v_0, double v_1) {
  const auto curvature = [](const Eigen::Vector3d& d1, const Eigen::Vector3d& d2) {
    const double n = d1.norm();
    return n > 0.0 ? d1.cross(d2).norm() / (n * n * n) : 0.0;
  };
  const auto& w = path.hodograph;  // p' = Σ w_k b⁴_k: p'(0) = w_0, p''(0) = 4 (w_1 − w_0), ...
  const double k0 = curvature(w.col(0), 4.0 * (w.col(1) - w.col(0)));
  const double k1 = curvature(w.col(4), 4.0 * (w.col(4) - w.col(3)));
  return std::max(k0 * v_0 * v_0, k1 * v_1 * v_1);
}

BernsteinExtremum CertifiedMax(const Eigen::Ref<const BernsteinPolynomial>& polynomial, double limit,
                               double relative_tolerance) {
  const double scale = polynomial.cwiseAbs().maxCoeff();
  // bernstein_bounds.hpp: tolerances below ~2e-13 × max |b_k| cannot converge.
  const double tolerance = std::max(relative_tolerance * std::max(std::abs(limit), scale), 1e-11 * scale);
  return MaxBernstein(polynomial, tolerance > 0.0 ? tolerance : relative_tolerance);
}

bool FlightWithinLimits(const PhQuintic& path, const TimingCoefficients& theta, double duration,
                        const mission::Limits& limits, double margin, double boundary_speed) {
  if (theta[1] < 0.0) return false;
  const double v_limit = std::max((1.0 - margin) * limits.v_d_max, std::min(boundary_speed, limits.v_d_max));
  const BernsteinExtremum v = CertifiedMax(SpeedPolynomial(path, theta, duration), limits.v_d_max, 1e-9);
  if (!(v.upper <= v_limit)) return false;
  const double a_limit = (1.0 - margin) * limits.a_d_max;
  const BernsteinExtremum a2 =
      CertifiedMax(AccelerationSquaredPolynomial(path.control_points, theta, duration), a_limit * a_limit, 1e-9);
  return a2.upper <= a_limit * a_limit;
}

TransitionProblem::TransitionProblem(const mission::Mission& mission, const TransitionProblemOptions& options,
                                     const std::optional<std::vector<std::pair<int, int>>>& pairs)
    : deconfliction_(mission.deconfliction), cost_(mission.cost), E_d_(mission.E_d), options_(options) {
  int next = 0;
  total_length_ = 0.0;
  reference_duration_ = 0.0;
  for (const mission::VehicleSpec& spec : mission.vehicles) {
    Vehicle v;
    v.id = spec.id;
    v.p_start = spec.start.position;
    v.p_goal = spec.goal.position;
    v.v_start = spec.start.speed;
    v.v_goal = spec.goal.speed;
    v.flight_path_start = spec.start.flight_path_deg * kDegree;
    v.flight_path_goal = spec.goal.flight_path_deg * kDegree;
    v.limits = spec.limits;
    v.zero_acceleration = spec.goal.zero_acceleration;
    const Eigen::Vector3d chord = v.p_goal - v.p_start;
    v.length = std::max(chord.norm(), kMinReferenceLength);
    // Start = goal: the frame follows the start tangent instead of the (zero) chord.
    const double chord_course = std::atan2(chord.y(), chord.x());
    v.course_start = spec.start.course_deg ? *spec.start.course_deg * kDegree : chord_course;
    v.course_goal = spec.goal.course_deg ? *spec.goal.course_deg * kDegree : chord_course;
    v.R_WL = FrameAlong(chord.norm() > 0.0 ? chord : TangentFromAngles(v.course_start, v.flight_path_start));
    v.index.d_i = next++;
    v.index.d_f = next++;
    v.index.phi_0 = next++;
    v.index.phi_2 = next++;
    v.index.all = {v.index.d_i, v.index.d_f, v.index.phi_0, v.index.phi_2};
    if (!spec.start.course_deg) {
      v.index.course_start = next++;
      v.index.all.push_back(v.index.course_start);
    }
    if (!spec.goal.course_deg) {
      v.index.course_goal = next++;
      v.index.all.push_back(v.index.course_goal);
    }
    total_length_ += v.length;
    // T_d of the order of the chord at 60 % of the planning speed limit.
    reference_duration_ = std::max(reference_duration_, v.length / (0.6 * v.limits.v_d_max));
    vehicles_.push_back(v);
  }
  num_variables_ = next + 1;
  if (pairs) {
    pairs_ = *pairs;
  } else {
    for (int i = 0; i < num_vehicles(); ++i) {
      for (int j = i + 1; j < num_vehicles(); ++j) pairs_.emplace_back(i, j);
    }
  }
  // Rows and the coordinates each depends on (its Jacobian columns, ascending).
  const auto vehicle_coordinates = [&](int i, int slot, std::vector<Coordinate>* out) {
    const auto& all = vehicles_[static_cast<std::size_t>(i)].index.all;
    for (std::size_t k = 0; k < all.size(); ++k) out->push_back({all[k], slot, static_cast<int>(k)});
  };
  const int pieces = std::max(1, options_.pieces);
  for (int i = 0; i < num_vehicles(); ++i) {
    vehicle_row_.push_back(static_cast<int>(rows_.size()));
    std::vector<Coordinate> coordinates;
    vehicle_coordinates(i, 0, &coordinates);
    coordinates.push_back({duration_index(), -1, -1});
    rows_.push_back({RowKind::kTheta, i, 0, 0, coordinates});
    for (int k = 0; k < pieces; ++k) rows_.push_back({RowKind::kSpeed, i, 0, k, coordinates});
    for (int k = 0; k < pieces; ++k) rows_.push_back({RowKind::kAcceleration, i, 0, k, coordinates});
    if (vehicles_[static_cast<std::size_t>(i)].zero_acceleration) {
      for (int c = 0; c < 3; ++c) rows_.push_back({RowKind::kGoalAcceleration, i, 0, c, coordinates});
    }
  }
  vehicle_rows_ = static_cast<int>(rows_.size());
  vehicle_row_.push_back(vehicle_rows_);
  rows_per_pair_ = temporal() ? std::max(1, options_.separation_pieces) : kSpatialPieces * kSpatialPieces;
  for (int p = 0; p < static_cast<int>(pairs_.size()); ++p) {
    std::vector<Coordinate> coordinates;
    vehicle_coordinates(pairs_[static_cast<std::size_t>(p)].first, 0, &coordinates);
    vehicle_coordinates(pairs_[static_cast<std::size_t>(p)].second, 1, &coordinates);
    if (temporal()) coordinates.push_back({duration_index(), -1, -1});  // spatial paths do not depend on T_d
    for (int k = 0; k < rows_per_pair_; ++k) rows_.push_back({RowKind::kSeparation, 0, p, k, coordinates});
  }
  hessian_position_.assign(static_cast<std::size_t>(num_variables_ * num_variables_), -1);
  const auto add_hessian = [&](int r, int c) {
    if (r < c) std::swap(r, c);
    int& position = hessian_position_[static_cast<std::size_t>(r * num_variables_ + c)];
    if (position >= 0) return;
    position = static_cast<int>(hessian_structure_.size());
    hessian_structure_.emplace_back(r, c);
  };
  for (int row = 0; row < num_constraints(); ++row) {
    const auto& coordinates = rows_[static_cast<std::size_t>(row)].coordinates;
    for (const Coordinate& c : coordinates) jacobian_structure_.emplace_back(row, c.x_index);
    for (const Coordinate& a : coordinates) {
      for (const Coordinate& b : coordinates) add_hessian(a.x_index, b.x_index);
    }
  }
  for (int k = 0; k < num_variables_; ++k) add_hessian(k, k);  // the cost's (and a full diagonal)
}

TransitionProblem::~TransitionProblem() = default;

template <typename F>
void TransitionProblem::ForEachIndex(int count, const F& body) const {
  const int threads = std::min(std::max(1, options_.threads), count);
  if (threads <= 1) {
    for (int k = 0; k < count; ++k) body(k);
    return;
  }
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int k = 0; k < count; ++k) body(k);
}

double TransitionProblem::ChordCourse(int i) const {
  const Vehicle& v = vehicles_[static_cast<std::size_t>(i)];
  const Eigen::Vector3d chord = v.p_goal - v.p_start;
  return std::atan2(chord.y(), chord.x());
}

void TransitionProblem::VariableBounds(double* lower, double* upper) const {
  for (const Vehicle& v : vehicles_) {
    for (int k : {v.index.d_i, v.index.d_f}) {
      lower[k] = kMinMagnitude;
      upper[k] = kMaxMagnitude;
    }
    for (int k : {v.index.phi_0, v.index.phi_2}) {
      lower[k] = -kAngleRange;
      upper[k] = kAngleRange;
    }
    for (int k : {v.index.course_start, v.index.course_goal}) {
      if (k < 0) continue;
      const double centre = ChordCourse(static_cast<int>(&v - vehicles_.data()));
      lower[k] = centre - kAngleRange;
      upper[k] = centre + kAngleRange;
    }
  }
  lower[duration_index()] = kMinDurationScale;
  upper[duration_index()] = kMaxDurationScale;
}

void TransitionProblem::ConstraintBounds(double* lower, double* upper) const {
  const double m = options_.margin;
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const Row& row = rows_[r];
    lower[r] = -kIpoptInfinity;
    upper[r] = kIpoptInfinity;
    if (row.kind == RowKind::kSeparation) {
      const Vehicle& a = vehicles_[static_cast<std::size_t>(pairs_[static_cast<std::size_t>(row.pair)].first)];
      const Vehicle& b = vehicles_[static_cast<std::size_t>(pairs_[static_cast<std::size_t>(row.pair)].second)];
      // The end points bound the separation from above; never ask for more than they allow.
      double boundary = std::min((a.p_start - b.p_start).norm(), (a.p_goal - b.p_goal).norm());
      if (!temporal()) {
        boundary = std::min({boundary, (a.p_start - b.p_goal).norm(), (a.p_goal - b.p_start).norm()});
      }
      lower[r] = std::min(1.0 + m, std::max(1.0, boundary / E_d_));
      continue;
    }
    const Vehicle& v = vehicles_[static_cast<std::size_t>(row.vehicle)];
    if (row.kind == RowKind::kTheta) {
      upper[r] = 1.0 - options_.theta_margin;
    } else if (row.kind == RowKind::kSpeed) {
      // The boundary speeds are attained exactly, so the tightened bound never goes below them.
      const double boundary_speed = std::max(v.v_start, v.v_goal) / v.limits.v_d_max;
      upper[r] = std::max(1.0 - m, std::min(1.0, boundary_speed));
    } else if (row.kind == RowKind::kGoalAcceleration) {
      lower[r] = 0.0;  // an equality: the sweep begins straight at constant speed
      upper[r] = 0.0;
    } else {
      upper[r] = (1.0 - m) * (1.0 - m);
    }
  }
}

TransitionFlight TransitionProblem::Flight(int i, const double* x) const {
  const Vehicle& v = vehicles_[static_cast<std::size_t>(i)];
  TransitionFlight f;
  const double course_start = v.index.course_start >= 0 ? x[v.index.course_start] : v.course_start;
  const double course_goal = v.index.course_goal >= 0 ? x[v.index.course_goal] : v.course_goal;
  f.t_start = TangentFromAngles(course_start, v.flight_path_start);
  f.t_goal = TangentFromAngles(course_goal, v.flight_path_goal);
  const double magnitude_i = x[v.index.d_i] * v.length;
  const double magnitude_f = x[v.index.d_f] * v.length;
  f.path = PhQuinticHermiteInFrame(v.R_WL, v.p_start, v.p_goal, magnitude_i * f.t_start,
                                   magnitude_f * f.t_goal, x[v.index.phi_0], x[v.index.phi_2]);
  f.duration = x[duration_index()] * reference_duration_;
  f.theta[0] = v.v_start / magnitude_i;
  f.theta[2] = v.v_goal / magnitude_f;
  f.theta[1] = 3.0 / f.duration - f.theta[0] - f.theta[2];  // ζ(1) = 1 (Eq. 5)
  return f;
}

double TransitionProblem::Cost(const double* x) const {
  double length = 0.0;
  for (int i = 0; i < num_vehicles(); ++i) length += Flight(i, x).path.arc_length;
  length /= total_length_;
  if (cost_ == mission::Cost::kLength) return length + kLengthCostTimeWeight * x[duration_index()];
  return x[duration_index()] + kTimeCostLengthWeight * length;
}

void TransitionProblem::CostGradient(const double* x, double* gradient) const {
  const double length_weight = cost_ == mission::Cost::kLength ? 1.0 : kTimeCostLengthWeight;
  for (int i = 0; i < num_vehicles(); ++i) {
    const generic::Dual arc = DualFlight(i, x).arc_length;  // exact, forward-mode AD
    const auto& all = vehicles_[static_cast<std::size_t>(i)].index.all;
    for (std::size_t k = 0; k < all.size(); ++k) {
      gradient[all[k]] = length_weight * arc.derivatives()(static_cast<Eigen::Index>(k)) / total_length_;
    }
  }
  gradient[duration_index()] = cost_ == mission::Cost::kLength ? kLengthCostTimeWeight : 1.0;
}

void TransitionProblem::CostGradientByDifferences(const double* x, double* gradient) const {
  std::vector<double> probe(x, x + num_variables_);
  const double length_weight = cost_ == mission::Cost::kLength ? 1.0 : kTimeCostLengthWeight;
  for (int i = 0; i < num_vehicles(); ++i) {
    for (int k : vehicles_[static_cast<std::size_t>(i)].index.all) {
      const double h = kDifferenceStep * std::max(1.0, std::abs(x[k]));
      probe[static_cast<std::size_t>(k)] = x[k] + h;
      const double plus = Flight(i, probe.data()).path.arc_length;
      probe[static_cast<std::size_t>(k)] = x[k] - h;
      const double minus = Flight(i, probe.data()).path.arc_length;
      probe[static_cast<std::size_t>(k)] = x[k];
      gradient[k] = length_weight * (plus - minus) / (2.0 * h) / total_length_;
    }
  }
  gradient[duration_index()] = cost_ == mission::Cost::kLength ? kLengthCostTimeWeight : 1.0;
}

std::vector<ConstraintPoint> TransitionProblem::Constraints(const double* x) const {
  const int n = num_vehicles();
  const int pieces = std::max(1, options_.pieces);
  const int separation_pieces = std::max(1, options_.separation_pieces);
  std::vector<ConstraintPoint> points(rows_.size());
  std::vector<TransitionFlight> flights(static_cast<std::size_t>(n));
  // Per vehicle, the pieces its pair rows compare: p_i(ζ_i(τ)) of degree 15 (Eq. 12, temporal)
  // or halves of p_i(s) (spatial).
  std::vector<std::vector<Eigen::Matrix3Xd>> curves(static_cast<std::size_t>(n));
  // Each vehicle, then each pair row, writes only its own rows: the same values in any order.
  ForEachIndex(n, [&](int i) {
    TransitionFlight& f = flights[static_cast<std::size_t>(i)];
    f = Flight(i, x);
    const mission::Limits& limits = vehicles_[static_cast<std::size_t>(i)].limits;
    std::size_t r = static_cast<std::size_t>(vehicle_row(i));
    points[r++].value = f.duration * (f.theta[0] + f.theta[2]) / 3.0;

    const BernsteinPolynomial speed = SpeedPolynomial(f.path, f.theta, f.duration);  // Eq. (9)
    for (const auto& piece : SplitEvenly(speed, pieces)) {
      const BernsteinExtremum v = CertifiedMax(piece.second, limits.v_d_max, options_.relative_tolerance);
      points[r].value = v.lower / limits.v_d_max;  // attained at v.s: consistent with Danskin
      points[r].interior1 = v.s > kParameterInterior && v.s < 1.0 - kParameterInterior;
      points[r++].s1 = piece.first + v.s / pieces;
    }
    const double a2_limit = limits.a_d_max * limits.a_d_max;
    const BernsteinPolynomial a2 =
        AccelerationSquaredPolynomial(f.path.control_points, f.theta, f.duration);  // Eq. (11)
    for (const auto& piece : SplitEvenly(a2, pieces)) {
      const BernsteinExtremum a = CertifiedMax(piece.second, a2_limit, options_.relative_tolerance);
      points[r].value = a.lower / a2_limit;
      points[r].interior1 = a.s > kParameterInterior && a.s < 1.0 - kParameterInterior;
      points[r++].s1 = piece.first + a.s / pieces;
    }
    if (vehicles_[static_cast<std::size_t>(i)].zero_acceleration) {
      const Eigen::Vector3d a_goal = AccelerationAt(f, 1.0);  // pointwise: no extremiser
      for (int c = 0; c < 3; ++c) {
        points[r].value = a_goal(c) / limits.a_d_max;
        points[r++].s1 = 1.0;
      }
    }
    std::vector<Eigen::Matrix3Xd>& split = curves[static_cast<std::size_t>(i)];
    if (temporal()) {
      for (auto& piece : SplitEvenly(TrajectoryCurve(f.path.control_points, f.theta, f.duration), separation_pieces)) {
        split.push_back(std::move(piece.second));
      }
    } else {
      for (auto& piece : SplitEvenly(Eigen::Matrix3Xd(f.path.control_points), kSpatialPieces)) {
        split.push_back(std::move(piece.second));
      }
    }
  });

  const double tolerance = options_.relative_tolerance * E_d_;
  ForEachIndex(num_constraints() - vehicle_rows_, [&](int pair_index) {
    const auto r = static_cast<std::size_t>(vehicle_rows_ + pair_index);
    const Row& row = rows_[r];
    const auto [i, j] = pairs_[static_cast<std::size_t>(row.pair)];
    ConstraintPoint& point = points[r];
    if (temporal()) {
      const ControlPoints<3> relative =
          RelativeTrajectory(curves[static_cast<std::size_t>(i)][static_cast<std::size_t>(row.piece)],
                             curves[static_cast<std::size_t>(j)][static_cast<std::size_t>(row.piece)]);
      const double floor = kDistanceRoundingFloor * relative.cwiseAbs().maxCoeff();
      const PointDistance d =
          MinDistanceToPoint(relative, Eigen::Vector3d::Zero(), std::max(tolerance, floor));  // Eq. (12)
      point.value = d.distance_upper / E_d_;
      point.s1 = (row.piece + d.s) / separation_pieces;
      point.interior1 = d.s > kParameterInterior && d.s < 1.0 - kParameterInterior;
      const Eigen::Vector3d delta = EvaluateBezier(relative, d.s);
      if (delta.norm() > 1e-9 * E_d_) {
        point.direction = delta / delta.norm();
      } else {  // collision: any direction across the relative motion separates them
        point.direction = Perpendicular(EvaluateBezier(DerivativeBezier(relative), d.s));
      }
    } else {
      const int piece_a = row.piece / kSpatialPieces;
      const int piece_b = row.piece % kSpatialPieces;
      const auto& ci = curves[static_cast<std::size_t>(i)][static_cast<std::size_t>(piece_a)];
      const auto& cj = curves[static_cast<std::size_t>(j)][static_cast<std::size_t>(piece_b)];
      const double floor = kDistanceRoundingFloor * std::max(ci.cwiseAbs().maxCoeff(), cj.cwiseAbs().maxCoeff());
      const CurveDistance d = MinDistanceBetweenCurves(ci, cj, std::max(tolerance, floor));
      point.value = d.distance_upper / E_d_;
      point.s1 = (piece_a + d.s1) / kSpatialPieces;
      point.s2 = (piece_b + d.s2) / kSpatialPieces;
      point.interior1 = d.s1 > kParameterInterior && d.s1 < 1.0 - kParameterInterior;
      point.interior2 = d.s2 > kParameterInterior && d.s2 < 1.0 - kParameterInterior;
      const TransitionFlight& fi = flights[static_cast<std::size_t>(i)];
      const TransitionFlight& fj = flights[static_cast<std::size_t>(j)];
      const Eigen::Vector3d delta =
          EvaluateBezier(fi.path.control_points, point.s1) - EvaluateBezier(fj.path.control_points, point.s2);
      if (delta.norm() > 1e-9 * E_d_) {
        point.direction = delta / delta.norm();
      } else {  // crossing paths: the common normal of the two tangents
        const Eigen::Vector3d ti = EvaluateBezier(fi.path.hodograph, point.s1);
        const Eigen::Vector3d tj = EvaluateBezier(fj.path.hodograph, point.s2);
        const Eigen::Vector3d normal = ti.cross(tj);
        point.direction = normal.norm() > 1e-9 * (ti.norm() * tj.norm() + 1e-300)
                              ? Eigen::Vector3d(normal.normalized())
                              : Perpendicular(ti);
      }
    }
  });
  return points;
}

// A vehicle's flights at x, at x perturbed in one of its local coordinates (its variables, then
// the duration as local index d − 1) by ±step · max(1, |x_k|), and in two of them by the same
// sign (++ and −−: all SecondDifferences asks for).
struct TransitionProblem::FlightSet {
  int d = 0;          // local coordinates: the vehicle's variables and T_d
  std::vector<double> steps;
  std::vector<TransitionFlight> flights;  // base, singles (2d), pairs (++ and −− per a < b)

  static int PairIndex(int a, int b, int d) { return a * (2 * d - a - 1) / 2 + (b - a - 1); }  // a < b
  const TransitionFlight& Get(int a, int sa, int b, int sb) const {
    if (a < 0 && b < 0) return flights[0];
    if (a < 0 || b < 0) {
      const int k = a < 0 ? b : a;
      const int sk = a < 0 ? sb : sa;
      return flights[static_cast<std::size_t>(1 + 2 * k + (sk > 0 ? 0 : 1))];
    }
    if (a > b) {
      std::swap(a, b);
      std::swap(sa, sb);
    }
    assert(sa == sb);  // SecondDifferences' stencil
    return flights[static_cast<std::size_t>(1 + 2 * d + 2 * PairIndex(a, b, d) + (sa > 0 ? 0 : 1))];
  }
};

TransitionProblem::FlightSet TransitionProblem::BuildFlightSet(int i, const double* x, double step,
                                                               bool pairs) const {
  const auto& all = vehicles_[static_cast<std::size_t>(i)].index.all;
  FlightSet set;
  set.d = static_cast<int>(all.size()) + 1;
  std::vector<int> index(all.begin(), all.end());
  index.push_back(duration_index());
  for (int k : index) set.steps.push_back(step * std::max(1.0, std::abs(x[k])));
  std::vector<double> probe(x, x + num_variables_);
  set.flights.reserve(static_cast<std::size_t>(1 + 2 * set.d + (pairs ? set.d * (set.d - 1) : 0)));
  set.flights.push_back(Flight(i, x));
  for (int a = 0; a < set.d; ++a) {
    const auto ka = static_cast<std::size_t>(index[static_cast<std::size_t>(a)]);
    for (int sa : {1, -1}) {
      probe[ka] = x[ka] + sa * set.steps[static_cast<std::size_t>(a)];
      set.flights.push_back(Flight(i, probe.data()));
    }
    probe[ka] = x[ka];
  }
  if (!pairs) return set;
  for (int a = 0; a < set.d; ++a) {
    for (int b = a + 1; b < set.d; ++b) {
      const auto ka = static_cast<std::size_t>(index[static_cast<std::size_t>(a)]);
      const auto kb = static_cast<std::size_t>(index[static_cast<std::size_t>(b)]);
      for (int sign : {1, -1}) {
        probe[ka] = x[ka] + sign * set.steps[static_cast<std::size_t>(a)];
        probe[kb] = x[kb] + sign * set.steps[static_cast<std::size_t>(b)];
        set.flights.push_back(Flight(i, probe.data()));
      }
      probe[ka] = x[ka];
      probe[kb] = x[kb];
    }
  }
  return set;
}

namespace {

// A symmetric term V Λ Vᵀ with its negative eigenvalues scaled by `weight` (1: unchanged; 0: its
// positive semi-definite part).
Eigen::MatrixXd WeighNegativeCurvature(const Eigen::MatrixXd& term, double weight) {
  if (weight == 1.0 || term.size() == 0) return term;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(term);
  const Eigen::VectorXd& values = eigen.eigenvalues();
  const Eigen::VectorXd weighed = values.cwiseMax(0.0) + weight * values.cwiseMin(0.0);
  return eigen.eigenvectors() * weighed.asDiagonal() * eigen.eigenvectors().transpose();
}

double SpeedAt(const TransitionFlight& f, double tau) {
  const TimingAt t = EvaluateTiming(f.theta, f.duration, tau);
  return Casteljau(f.path.sigma, t.zeta)(0) * t.theta;  // Eq. (9)
}

double AccelerationSquaredAt(const TransitionFlight& f, double tau) {
  return AccelerationAt(f, tau).squaredNorm();  // Eq. (10)
}

Eigen::Vector3d PositionAtTime(const TransitionFlight& f, double tau) {
  return Casteljau(f.path.control_points, EvaluateTiming(f.theta, f.duration, tau).zeta);
}

// Second differences of f over m coordinates (f(p, sp, q, sq): perturb coordinate p by sign sp
// and q by sq, −1 none) with steps h: the m × m Hessian. Mixed entries from the ++ and −−
// corners and the singles, (f₊₊ + f₋₋ − f₊₀ − f₋₀ − f₀₊ − f₀₋ + 2 f₀₀) / (2 h_a h_b): O(h²)
// like the four-corner stencil (the odd terms cancel), with half its evaluations.
template <typename F>
Eigen::MatrixXd SecondDifferences(int m, const std::vector<double>& h, const F& f) {
  Eigen::MatrixXd H(m, m);
  const double f0 = f(-1, 0, -1, 0);
  Eigen::VectorXd singles(m);  // f₊ + f₋ of each coordinate
  for (int a = 0; a < m; ++a) {
    const double ha = h[static_cast<std::size_t>(a)];
    singles(a) = f(a, 1, -1, 0) + f(a, -1, -1, 0);
    H(a, a) = (singles(a) - 2.0 * f0) / (ha * ha);
    for (int b = 0; b < a; ++b) {
      const double hb = h[static_cast<std::size_t>(b)];
      H(a, b) = (f(a, 1, b, 1) + f(a, -1, b, -1) - singles(a) - singles(b) + 2.0 * f0) / (2.0 * ha * hb);
      H(b, a) = H(a, b);
    }
  }
  return H;
}


}  // namespace

double TransitionProblem::RowValue(const Row& row, const ConstraintPoint& point, const std::vector<FlightSet>& sets,
                                   Perturbation a, Perturbation b, bool projected, double parameter_step) const {
  const int m = static_cast<int>(row.coordinates.size());
  // Map the perturbations onto each involved vehicle's local coordinates and the parameters.
  int local[2][2] = {{-1, -1}, {-1, -1}};
  int sign[2][2] = {{0, 0}, {0, 0}};
  double p1 = point.s1;
  double p2 = point.s2;
  int which = 0;
  for (const Perturbation& p : {a, b}) {
    if (p.coordinate < 0) {
      ++which;
      continue;
    }
    if (p.coordinate >= m) {  // a parameter: the first interior one, then the second
      const int k = p.coordinate - m;
      const bool first = k == 0 && (point.interior1 || !point.interior2);
      (first ? p1 : p2) += p.sign * parameter_step;
      ++which;
      continue;
    }
    const Coordinate& c = row.coordinates[static_cast<std::size_t>(p.coordinate)];
    for (int slot = 0; slot < 2; ++slot) {
      if (c.slot != slot && c.slot != -1) continue;
      const int vehicle = row.kind == RowKind::kSeparation
                              ? (slot == 0 ? pairs_[static_cast<std::size_t>(row.pair)].first
                                           : pairs_[static_cast<std::size_t>(row.pair)].second)
                              : row.vehicle;
      local[slot][which] = c.slot == -1 ? sets[static_cast<std::size_t>(vehicle)].d - 1 : c.local;
      sign[slot][which] = p.sign;
    }
    ++which;
  }
  if (row.kind != RowKind::kSeparation) {
    const Vehicle& v = vehicles_[static_cast<std::size_t>(row.vehicle)];
    const TransitionFlight& f =
        sets[static_cast<std::size_t>(row.vehicle)].Get(local[0][0], sign[0][0], local[0][1], sign[0][1]);
    if (row.kind == RowKind::kTheta) return f.duration * (f.theta[0] + f.theta[2]) / 3.0;
    if (row.kind == RowKind::kSpeed) return SpeedAt(f, p1) / v.limits.v_d_max;
    if (row.kind == RowKind::kGoalAcceleration) return AccelerationAt(f, 1.0)(row.piece) / v.limits.a_d_max;
    return AccelerationSquaredAt(f, p1) / (v.limits.a_d_max * v.limits.a_d_max);
  }
  const auto [i, j] = pairs_[static_cast<std::size_t>(row.pair)];
  const TransitionFlight& fi = sets[static_cast<std::size_t>(i)].Get(local[0][0], sign[0][0], local[0][1], sign[0][1]);
  const TransitionFlight& fj = sets[static_cast<std::size_t>(j)].Get(local[1][0], sign[1][0], local[1][1], sign[1][1]);
  const Eigen::Vector3d delta =
      temporal() ? Eigen::Vector3d(PositionAtTime(fi, p1) - PositionAtTime(fj, p1))
                 : Eigen::Vector3d(Casteljau(fi.path.control_points, p1) - Casteljau(fj.path.control_points, p2));
  // Danskin for a distance: d|Δ|/dx = u·dΔ/dx at the fixed closest parameters (informative even
  // where |Δ| = 0); the Hessian needs the norm itself.
  return (projected ? point.direction.dot(delta) : delta.norm()) / E_d_;
}

generic::FlightConstants TransitionProblem::Constants(int i) const {
  const Vehicle& v = vehicles_[static_cast<std::size_t>(i)];
  generic::FlightConstants k;
  k.R_WL = v.R_WL;
  k.p_start = v.p_start;
  k.p_goal = v.p_goal;
  k.v_start = v.v_start;
  k.v_goal = v.v_goal;
  k.flight_path_start = v.flight_path_start;
  k.flight_path_goal = v.flight_path_goal;
  k.length = v.length;
  k.reference_duration = reference_duration_;
  return k;
}

generic::Flight<generic::Dual> TransitionProblem::DualFlight(int i, const double* x) const {
  const Vehicle& v = vehicles_[static_cast<std::size_t>(i)];
  const auto& all = v.index.all;
  // Local coordinate k of the vehicle is all[k]; T_d is the last one (FlightSet's order).
  const auto local = [&](int index) {
    const auto found = std::find(all.begin(), all.end(), index);
    return found == all.end() ? -1 : static_cast<int>(found - all.begin());
  };
  const auto variable = [&](int index) { return generic::Seed(x[index], local(index)); };
  using generic::Dual;
  const Dual course_start = v.index.course_start >= 0 ? variable(v.index.course_start) : Dual(v.course_start);
  const Dual course_goal = v.index.course_goal >= 0 ? variable(v.index.course_goal) : Dual(v.course_goal);
  return generic::BuildFlight<Dual>(Constants(i), variable(v.index.d_i), variable(v.index.d_f), variable(v.index.phi_0),
                                    variable(v.index.phi_2), course_start, course_goal,
                                    generic::Seed(x[duration_index()], static_cast<int>(all.size())));
}

void TransitionProblem::Jacobian(const double* x, const std::vector<ConstraintPoint>& points, double* values) const {
  // Forward-mode AD: each vehicle's flight once, with derivatives in its local coordinates; each
  // row's pointwise function at its fixed extremiser (Danskin) then costs one evaluation.
  std::vector<generic::Flight<generic::Dual>> flights;
  flights.reserve(vehicles_.size());
  for (int i = 0; i < num_vehicles(); ++i) flights.push_back(DualFlight(i, x));
  const auto duration_local = [&](int i) {  // T_d's local coordinate: after the vehicle's variables
    return static_cast<int>(vehicles_[static_cast<std::size_t>(i)].index.all.size());
  };
  std::size_t entry = 0;
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const Row& row = rows_[r];
    const ConstraintPoint& point = points[r];
    if (row.kind != RowKind::kSeparation) {
      const auto& f = flights[static_cast<std::size_t>(row.vehicle)];
      const mission::Limits& limits = vehicles_[static_cast<std::size_t>(row.vehicle)].limits;
      generic::Dual value;
      if (row.kind == RowKind::kTheta) {
        value = f.duration * (f.theta[0] + f.theta[2]) / 3.0;
      } else if (row.kind == RowKind::kSpeed) {
        value = generic::SpeedAt(f, point.s1) / limits.v_d_max;  // Eq. (9)
      } else if (row.kind == RowKind::kGoalAcceleration) {
        value = generic::AccelerationAt(f, 1.0)(row.piece) / limits.a_d_max;
      } else {
        value = generic::AccelerationSquaredAt(f, point.s1) / (limits.a_d_max * limits.a_d_max);  // Eq. (10)
      }
      for (const Coordinate& c : row.coordinates) {
        values[entry++] = value.derivatives()(c.slot == -1 ? duration_local(row.vehicle) : c.local);
      }
      continue;
    }
    // Danskin for a distance: d|Δ|/dx = u·dΔ/dx at the fixed closest parameters, Δ = p_i − p_j,
    // each p depending on its own vehicle's coordinates (and T_d).
    const auto [i, j] = pairs_[static_cast<std::size_t>(row.pair)];
    const auto projected = [&](int vehicle, double parameter) {
      const auto& f = flights[static_cast<std::size_t>(vehicle)];
      const generic::Vec3<generic::Dual> p =
          temporal() ? generic::PositionAtTime(f, parameter) : generic::PositionOnPath(f, parameter);
      generic::Dual u_p = p(0) * point.direction(0) + p(1) * point.direction(1) + p(2) * point.direction(2);
      return generic::Gradient(u_p.derivatives() / E_d_);
    };
    const generic::Gradient g_i = projected(i, point.s1);
    const generic::Gradient g_j = projected(j, temporal() ? point.s1 : point.s2);
    for (const Coordinate& c : row.coordinates) {
      if (c.slot == 0) {
        values[entry++] = g_i(c.local);
      } else if (c.slot == 1) {
        values[entry++] = -g_j(c.local);
      } else {
        values[entry++] = g_i(duration_local(i)) - g_j(duration_local(j));
      }
    }
  }
}

void TransitionProblem::JacobianByDifferences(const double* x, const std::vector<ConstraintPoint>& points,
                                              double* values) const {
  std::vector<FlightSet> sets;
  sets.reserve(vehicles_.size());
  for (int i = 0; i < num_vehicles(); ++i) sets.push_back(BuildFlightSet(i, x, kDifferenceStep, false));
  std::size_t entry = 0;
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const Row& row = rows_[r];
    for (std::size_t k = 0; k < row.coordinates.size(); ++k, ++entry) {
      const Coordinate& c = row.coordinates[k];
      const int vehicle = row.kind == RowKind::kSeparation
                              ? (c.slot == 1 ? pairs_[static_cast<std::size_t>(row.pair)].second
                                             : pairs_[static_cast<std::size_t>(row.pair)].first)
                              : row.vehicle;
      const FlightSet& set = sets[static_cast<std::size_t>(vehicle)];
      const double h = set.steps[static_cast<std::size_t>(c.slot == -1 ? set.d - 1 : c.local)];
      const double plus = RowValue(row, points[r], sets, {static_cast<int>(k), 1}, {}, true, 0.0);
      const double minus = RowValue(row, points[r], sets, {static_cast<int>(k), -1}, {}, true, 0.0);
      values[entry] = (plus - minus) / (2.0 * h);
    }
  }
}

Eigen::MatrixXd TransitionProblem::PairRowHessian(const Row& row, const ConstraintPoint& point,
                                                  const std::vector<FlightSet>& sets, int parameters,
                                                  const std::vector<double>& steps) const {
  // F = |Δ| / E_d with Δ = p_i(z_i) − p_j(z_j):
  //   ∇²F = (Jᵀ (I − u uᵀ) J / |Δ| + ∇²(u·p_i) − ∇²(u·p_j)) / E_d,  J = ∂Δ/∂z, u = Δ/|Δ|,
  // and each p_v depends only on its own variables, T_d and its parameter, so the second
  // differences run per vehicle (far fewer evaluations than on F itself).
  const int m = static_cast<int>(row.coordinates.size());
  const int total = m + parameters;
  const auto [vi, vj] = pairs_[static_cast<std::size_t>(row.pair)];
  const int vehicle[2] = {vi, vj};
  // Which vehicles coordinate c moves (bit 0: i, bit 1: j), and its local index for a vehicle.
  const auto affects = [&](int c) {
    if (c < m) {
      const int slot = row.coordinates[static_cast<std::size_t>(c)].slot;
      return slot == -1 ? 3 : (1 << slot);
    }
    if (temporal()) return 3;  // τ moves both
    const bool first = c == m && point.interior1;
    return first ? 1 : 2;  // s for path i, u for path j
  };
  const auto position = [&](int slot, int a, int sa, int b, int sb) -> Eigen::Vector3d {
    const FlightSet& set = sets[static_cast<std::size_t>(vehicle[slot])];
    int local[2] = {-1, -1};
    int sign[2] = {0, 0};
    double parameter = temporal() ? point.s1 : (slot == 0 ? point.s1 : point.s2);
    const int coords[2] = {a, b};
    const int signs[2] = {sa, sb};
    for (int k = 0; k < 2; ++k) {
      const int c = coords[k];
      if (c < 0 || !(affects(c) & (1 << slot))) continue;
      if (c >= m) {
        parameter += signs[k] * kHessianStep;
        continue;
      }
      const Coordinate& coordinate = row.coordinates[static_cast<std::size_t>(c)];
      local[k] = coordinate.slot == -1 ? set.d - 1 : coordinate.local;
      sign[k] = signs[k];
    }
    const TransitionFlight& f = set.Get(local[0], sign[0], local[1], sign[1]);
    return temporal() ? PositionAtTime(f, parameter) : Casteljau(f.path.control_points, parameter);
  };
  const Eigen::Vector3d delta = position(0, -1, 0, -1, 0) - position(1, -1, 0, -1, 0);
  const double distance = delta.norm();
  const Eigen::Vector3d u = delta / distance;
  Eigen::Matrix3Xd J(3, total);
  for (int c = 0; c < total; ++c) {
    Eigen::Vector3d column = Eigen::Vector3d::Zero();
    for (int slot = 0; slot < 2; ++slot) {
      if (!(affects(c) & (1 << slot))) continue;
      const Eigen::Vector3d d = (position(slot, c, 1, -1, 0) - position(slot, c, -1, -1, 0)) /
                                (2.0 * steps[static_cast<std::size_t>(c)]);
      column += slot == 0 ? d : Eigen::Vector3d(-d);
    }
    J.col(c) = column;
  }
  const Eigen::Matrix3d projector = Eigen::Matrix3d::Identity() - u * u.transpose();
  Eigen::MatrixXd H = J.transpose() * projector * J / distance;
  for (int slot = 0; slot < 2; ++slot) {
    std::vector<int> mine;
    std::vector<double> h;
    for (int c = 0; c < total; ++c) {
      if (affects(c) & (1 << slot)) {
        mine.push_back(c);
        h.push_back(steps[static_cast<std::size_t>(c)]);
      }
    }
    const Eigen::MatrixXd G = SecondDifferences(static_cast<int>(mine.size()), h, [&](int a, int sa, int b, int sb) {
      return u.dot(position(slot, a < 0 ? -1 : mine[static_cast<std::size_t>(a)], sa,
                            b < 0 ? -1 : mine[static_cast<std::size_t>(b)], sb));
    });
    const double sign = slot == 0 ? 1.0 : -1.0;
    for (std::size_t a = 0; a < mine.size(); ++a) {
      for (std::size_t b = 0; b < mine.size(); ++b) {
        H(mine[a], mine[b]) += sign * G(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
      }
    }
  }
  return H / E_d_;
}

void TransitionProblem::LagrangianHessian(const double* x, const std::vector<ConstraintPoint>& points,
                                          double obj_factor, const double* lambda, double* values,
                                          double negative_curvature) const {
  std::fill(values, values + hessian_structure_.size(), 0.0);
  std::vector<FlightSet> sets(vehicles_.size());
  ForEachIndex(num_vehicles(), [&](int i) { sets[static_cast<std::size_t>(i)] = BuildFlightSet(i, x, kHessianStep, true); });
  const auto add = [&](int r, int c, double value) {
    if (r < c) std::swap(r, c);
    values[hessian_position_[static_cast<std::size_t>(r * num_variables_ + c)]] += value;
  };

  // The cost: Σ arc_i (closed form), from the same perturbed flights.
  const double length_weight =
      obj_factor * (cost_ == mission::Cost::kLength ? 1.0 : kTimeCostLengthWeight) / total_length_;
  for (int i = 0; i < num_vehicles(); ++i) {
    const FlightSet& set = sets[static_cast<std::size_t>(i)];
    const auto& all = vehicles_[static_cast<std::size_t>(i)].index.all;
    const int m = static_cast<int>(all.size());  // T_d does not change the path
    const Eigen::MatrixXd H = WeighNegativeCurvature(
        length_weight * SecondDifferences(m, set.steps, [&](int a, int sa, int b, int sb) {
          return set.Get(a, sa, b, sb).path.arc_length;
        }),
        negative_curvature);
    for (int a = 0; a < m; ++a) {
      for (int b = 0; b <= a; ++b) add(all[static_cast<std::size_t>(a)], all[static_cast<std::size_t>(b)], H(a, b));
    }
  }

  // Each row's envelope Hessian on its own (in parallel), then summed in row order: the same
  // values for any number of threads.
  std::vector<Eigen::MatrixXd> row_hessians(rows_.size());
  ForEachIndex(num_constraints(), [&](int row_index) {
    const auto r = static_cast<std::size_t>(row_index);
    if (!(std::abs(lambda[r]) > kHessianMultiplierFloor)) return;
    const Row& row = rows_[r];
    const ConstraintPoint& point = points[r];
    const int m = static_cast<int>(row.coordinates.size());
    // Interior extremisers are coordinates too (τ*, or s*, u* for spatial pairs).
    int parameters = 0;
    if (row.kind == RowKind::kSpeed || row.kind == RowKind::kAcceleration ||
        (row.kind == RowKind::kSeparation && temporal())) {
      parameters = point.interior1 ? 1 : 0;
    } else if (row.kind == RowKind::kSeparation) {
      parameters = (point.interior1 ? 1 : 0) + (point.interior2 ? 1 : 0);
    }
    if (row.kind == RowKind::kSeparation && point.value * E_d_ < 1e-6 * E_d_) return;  // |Δ| kink at 0
    std::vector<double> h;
    for (const Coordinate& c : row.coordinates) {
      const int vehicle = row.kind == RowKind::kSeparation
                              ? (c.slot == 1 ? pairs_[static_cast<std::size_t>(row.pair)].second
                                             : pairs_[static_cast<std::size_t>(row.pair)].first)
                              : row.vehicle;
      const FlightSet& set = sets[static_cast<std::size_t>(vehicle)];
      h.push_back(set.steps[static_cast<std::size_t>(c.slot == -1 ? set.d - 1 : c.local)]);
    }
    for (int p = 0; p < parameters; ++p) h.push_back(kHessianStep);
    const Eigen::MatrixXd full =
        row.kind == RowKind::kSeparation
            ? PairRowHessian(row, point, sets, parameters, h)
            : SecondDifferences(m + parameters, h, [&](int a, int sa, int b, int sb) {
                return RowValue(row, point, sets, {a, sa}, {b, sb}, false, kHessianStep);
              });
    Eigen::MatrixXd H = full.topLeftCorner(m, m);
    if (parameters > 0) {
      // Envelope of an extremum over p: H_xx − H_xp H_pp⁻¹ H_px, valid where H_pp is definite
      // with the extremum's sign (negative for a maximum, positive for a minimum).
      const Eigen::MatrixXd Hpp = full.bottomRightCorner(parameters, parameters);
      const Eigen::MatrixXd Hxp = full.topRightCorner(m, parameters);
      const double sign = row.kind == RowKind::kSeparation ? 1.0 : -1.0;
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(sign * Hpp);
      if (eigen.eigenvalues().minCoeff() > 1e-8 * std::max(1.0, eigen.eigenvalues().maxCoeff())) {
        H -= Hxp * Hpp.inverse() * Hxp.transpose();
      }
    }
    row_hessians[r] = WeighNegativeCurvature(lambda[r] * H, negative_curvature);
  });
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const Eigen::MatrixXd& H = row_hessians[r];
    const auto& coordinates = rows_[r].coordinates;
    for (Eigen::Index a = 0; a < H.rows(); ++a) {
      for (Eigen::Index b = 0; b <= a; ++b) {
        add(coordinates[static_cast<std::size_t>(a)].x_index, coordinates[static_cast<std::size_t>(b)].x_index, H(a, b));
      }
    }
  }
}

Eigen::Vector3d TransitionProblem::GoalAcceleration(int i, const double* x, Eigen::MatrixXd* jacobian) const {
  const Vehicle& v = vehicles_[static_cast<std::size_t>(i)];
  const generic::Vec3<generic::Dual> a = generic::AccelerationAt(DualFlight(i, x), 1.0);
  Eigen::Vector3d value;
  if (jacobian != nullptr) jacobian->setZero(3, num_variables_);
  for (int c = 0; c < 3; ++c) {
    value(c) = a(c).value() / v.limits.a_d_max;
    if (jacobian == nullptr) continue;
    for (std::size_t k = 0; k < v.index.all.size(); ++k) {
      (*jacobian)(c, v.index.all[k]) = a(c).derivatives()(static_cast<Eigen::Index>(k)) / v.limits.a_d_max;
    }
    (*jacobian)(c, duration_index()) =
        a(c).derivatives()(static_cast<Eigen::Index>(v.index.all.size())) / v.limits.a_d_max;
  }
  return value;
}

Eigen::VectorXd TransitionProblem::GoalAccelerations(const double* x, Eigen::MatrixXd* jacobian) const {
  int rows = 0;
  for (const Vehicle& v : vehicles_) rows += v.zero_acceleration ? 3 : 0;
  Eigen::VectorXd values(rows);
  if (jacobian != nullptr) jacobian->setZero(rows, num_variables_);
  Eigen::MatrixXd vehicle_jacobian;
  int r = 0;
  for (int i = 0; i < num_vehicles(); ++i) {
    if (!vehicles_[static_cast<std::size_t>(i)].zero_acceleration) continue;
    values.segment<3>(r) = GoalAcceleration(i, x, jacobian != nullptr ? &vehicle_jacobian : nullptr);
    if (jacobian != nullptr) jacobian->middleRows<3>(r) = vehicle_jacobian;
    r += 3;
  }
  return values;
}

std::string TransitionProblem::DescribeRow(int row) const {
  const Row& r = rows_[static_cast<std::size_t>(row)];
  const std::string piece = " (piece " + std::to_string(r.piece + 1) + ")";
  if (r.kind == RowKind::kSeparation) {
    const auto [i, j] = pairs_[static_cast<std::size_t>(r.pair)];
    return "vehicles " + std::to_string(vehicles_[static_cast<std::size_t>(i)].id) + "-" +
           std::to_string(vehicles_[static_cast<std::size_t>(j)].id) + " separation" + piece;
  }
  const std::string name = "vehicle " + std::to_string(vehicles_[static_cast<std::size_t>(r.vehicle)].id);
  if (r.kind == RowKind::kTheta) return name + " theta_1 >= 0";
  if (r.kind == RowKind::kGoalAcceleration) return name + " goal acceleration " + "xyz"[r.piece];
  return name + (r.kind == RowKind::kSpeed ? " speed" : " acceleration") + piece;
}

Segment TransitionProblem::MakeTransitionSegment(int i, const double* x) const {
  const TransitionFlight f = Flight(i, x);
  return MakeSegment(f.path, f.theta, f.duration);
}

}  // namespace fleet::planner
