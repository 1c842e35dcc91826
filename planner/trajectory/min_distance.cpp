#include "planner/trajectory/min_distance.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "planner/trajectory/bezier.hpp"

namespace fleet::planner {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kEpsilon = std::numeric_limits<double>::epsilon();
// Halving de Casteljau steps round each control point by ≤ 1 ulp per level; 1024 ulps of the
// largest coordinate covers ~60 levels with margin, so the lower bounds stay valid.
constexpr double kRoundingSlackUlps = 1024.0;
// Below this parameter width a split no longer changes the control points meaningfully.
constexpr double kMinParameterWidth = 1e-15;
constexpr int kPolishIterations = 40;
constexpr int kPolishRetries = 12;

// Curves are stored row by row: x_0..x_n, y_0..y_n, z_0..z_n ("rows" below).

struct Box {
  double lo[3];
  double hi[3];
};

Box BoundingBox(const double* rows, int cols) {
  Box box{};
  for (int d = 0; d < 3; ++d) {
    const double* row = rows + d * cols;
    const auto [lo, hi] = std::minmax_element(row, row + cols);
    box.lo[d] = *lo;
    box.hi[d] = *hi;
  }
  return box;
}

double LargestSide(const Box& box) {
  return std::max({box.hi[0] - box.lo[0], box.hi[1] - box.lo[1], box.hi[2] - box.lo[2]});
}

Eigen::Vector3d Column(const double* rows, int cols, int k) {
  return {rows[k], rows[cols + k], rows[2 * cols + k]};
}

double MinProjection(const double* rows, int cols, const Eigen::Vector3d& u) {
  const double* x = rows;
  const double* y = rows + cols;
  const double* z = rows + 2 * cols;
  double value = kInfinity;
  for (int k = 0; k < cols; ++k) value = std::min(value, u.x() * x[k] + u.y() * y[k] + u.z() * z[k]);
  return value;
}

double MaxProjection(const double* rows, int cols, const Eigen::Vector3d& u) {
  const double* x = rows;
  const double* y = rows + cols;
  const double* z = rows + 2 * cols;
  double value = -kInfinity;
  for (int k = 0; k < cols; ++k) value = std::max(value, u.x() * x[k] + u.y() * y[k] + u.z() * z[k]);
  return value;
}

// A lower bound of |c(s)| over a sub-curve (distance to the origin): the larger of the
// distance to the control points' box and the separating-direction bound along the direction
// of the chord's closest point. *extent receives the box's largest side.
double PointLowerBound(const double* rows, int cols, double* extent) {
  const Box box = BoundingBox(rows, cols);
  *extent = LargestSide(box);
  double gap_squared = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double gap = std::max({0.0, box.lo[d], -box.hi[d]});
    gap_squared += gap * gap;
  }
  double bound = std::sqrt(gap_squared);
  const Eigen::Vector3d a = Column(rows, cols, 0);
  const Eigen::Vector3d ab = Column(rows, cols, cols - 1) - a;
  const double length_squared = ab.squaredNorm();
  const double t = length_squared > 0.0 ? std::clamp(-a.dot(ab) / length_squared, 0.0, 1.0) : 0.0;
  const Eigen::Vector3d closest = a + t * ab;
  const double distance = closest.norm();
  if (distance > 0.0 && std::isfinite(distance)) {
    bound = std::max(bound, MinProjection(rows, cols, closest / distance));
  }
  return bound;
}

// Parameters (s, t) of the closest points of the segments [p1, q1] and [p2, q2]; degenerate
// (point) segments and parallel segments are handled by clamping.
void ClosestSegmentParameters(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                              const Eigen::Vector3d& p2, const Eigen::Vector3d& q2, double* s,
                              double* t) {
  const Eigen::Vector3d d1 = q1 - p1;
  const Eigen::Vector3d d2 = q2 - p2;
  const Eigen::Vector3d r = p1 - p2;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  if (!(a > 0.0) && !(e > 0.0)) {
    *s = 0.0;
    *t = 0.0;
    return;
  }
  if (!(a > 0.0)) {
    *s = 0.0;
    *t = std::clamp(f / e, 0.0, 1.0);
    return;
  }
  const double c = d1.dot(r);
  if (!(e > 0.0)) {
    *t = 0.0;
    *s = std::clamp(-c / a, 0.0, 1.0);
    return;
  }
  const double b = d1.dot(d2);
  const double denominator = a * e - b * b;
  double ss = denominator > 0.0 ? std::clamp((b * f - c * e) / denominator, 0.0, 1.0) : 0.0;
  double tt = (b * ss + f) / e;
  if (tt < 0.0) {
    tt = 0.0;
    ss = std::clamp(-c / a, 0.0, 1.0);
  } else if (tt > 1.0) {
    tt = 1.0;
    ss = std::clamp((b - c) / a, 0.0, 1.0);
  }
  *s = ss;
  *t = tt;
}

// A lower bound of |c1(s) − c2(t)| over a pair of sub-curves: the larger of the distance
// between the control points' boxes and the separating-direction bound along the direction
// between the closest points of the two chords.
double PairLowerBound(const double* rows1, int cols1, const double* rows2, int cols2,
                      double* extent1, double* extent2) {
  const Box box1 = BoundingBox(rows1, cols1);
  const Box box2 = BoundingBox(rows2, cols2);
  *extent1 = LargestSide(box1);
  *extent2 = LargestSide(box2);
  double gap_squared = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double gap = std::max({0.0, box2.lo[d] - box1.hi[d], box1.lo[d] - box2.hi[d]});
    gap_squared += gap * gap;
  }
  double bound = std::sqrt(gap_squared);
  const Eigen::Vector3d p1 = Column(rows1, cols1, 0);
  const Eigen::Vector3d q1 = Column(rows1, cols1, cols1 - 1);
  const Eigen::Vector3d p2 = Column(rows2, cols2, 0);
  const Eigen::Vector3d q2 = Column(rows2, cols2, cols2 - 1);
  double s = 0.0;
  double t = 0.0;
  ClosestSegmentParameters(p1, q1, p2, q2, &s, &t);
  const Eigen::Vector3d v = (p2 + t * (q2 - p2)) - (p1 + s * (q1 - p1));
  const double distance = v.norm();
  if (distance > 0.0 && std::isfinite(distance)) {
    const Eigen::Vector3d u = v / distance;
    bound = std::max(bound, MinProjection(rows2, cols2, u) - MaxProjection(rows1, cols1, u));
  }
  return bound;
}

// De Casteljau at 1/2 in place: `rows` becomes the right half, `left` receives the left half.
void SplitHalf(double* rows, double* left, int cols) {
  const int n = cols - 1;
  for (int d = 0; d < 3; ++d) {
    double* r = rows + d * cols;
    double* l = left + d * cols;
    l[0] = r[0];
    for (int level = 1; level <= n; ++level) {
      for (int k = 0; k + level <= n; ++k) r[k] = 0.5 * (r[k] + r[k + 1]);
      l[level] = r[0];
    }
  }
}

// c(s), c'(s), c''(s) of a curve stored as rows; scratch holds cols doubles.
void Evaluate3(const double* rows, int cols, double s, double* scratch, Eigen::Vector3d* c,
               Eigen::Vector3d* c1, Eigen::Vector3d* c2) {
  for (int d = 0; d < 3; ++d) {
    detail::EvaluateBernsteinDerivatives(rows + d * cols, cols, s, scratch, &(*c)(d), &(*c1)(d),
                                         &(*c2)(d));
  }
}

double ScaleOf(const Eigen::Ref<const Eigen::Matrix3Xd>& m) {
  return m.size() > 0 ? m.cwiseAbs().maxCoeff() : 0.0;
}

}  // namespace

MinDistanceSolver::MinDistanceSolver(int max_expansions) : max_expansions_(max_expansions) {}

void MinDistanceSolver::Reserve(std::size_t nodes, std::size_t columns) {
  nodes_.reserve(nodes);
  free_slots_.reserve(nodes);
  heap_.reserve(nodes);
  pool_.reserve(nodes * 3 * columns);
  curve1_.reserve(3 * columns);
  curve2_.reserve(3 * columns);
  scratch_.reserve(3 * columns);
}

void MinDistanceSolver::Reset(std::size_t stride) {
  stride_ = stride;
  pool_.clear();
  nodes_.clear();
  free_slots_.clear();
  heap_.clear();
  best_ = kInfinity;
  best_s1_ = 0.0;
  best_s2_ = 0.0;
  dropped_lower_ = kInfinity;
}

int MinDistanceSolver::AllocateSlot() {
  if (!free_slots_.empty()) {
    const int slot = free_slots_.back();
    free_slots_.pop_back();
    return slot;
  }
  const int slot = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  pool_.resize(nodes_.size() * stride_);
  return slot;
}

void MinDistanceSolver::Drop(double lower, int slot) {
  dropped_lower_ = std::min(dropped_lower_, lower);
  free_slots_.push_back(slot);
}

void MinDistanceSolver::PushOrDrop(double lower, int slot, double tolerance) {
  if (lower >= best_ - tolerance) {
    Drop(lower, slot);
  } else {
    heap_.emplace_back(lower, slot);
    std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
  }
}

void MinDistanceSolver::OfferPoint(double distance, double s) {
  if (distance < best_) {
    best_ = distance;
    best_s1_ = s;
  }
}

void MinDistanceSolver::OfferPair(double distance, double s1, double s2) {
  if (distance < best_) {
    best_ = distance;
    best_s1_ = s1;
    best_s2_ = s2;
  }
}

// Damped Newton on ½|c(s)|²; only decreases are accepted, so any end state is an attained value.
void MinDistanceSolver::PolishPoint(double* s) {
  Eigen::Vector3d c, c1, c2;
  Evaluate3(curve1_.data(), cols1_, *s, scratch_.data(), &c, &c1, &c2);
  double f = c.squaredNorm();
  for (int iteration = 0; iteration < kPolishIterations && f > 0.0; ++iteration) {
    const double g = c.dot(c1);
    double h = c1.squaredNorm() + c.dot(c2);
    if (!(h > 0.0)) h = c1.squaredNorm();  // Gauss–Newton where the curvature term dominates
    if (!(h > 0.0)) break;
    double step = -g / h;
    bool accepted = false;
    for (int retry = 0; retry < kPolishRetries; ++retry, step *= 0.5) {
      const double s_new = std::clamp(*s + step, 0.0, 1.0);
      if (s_new == *s) break;
      Eigen::Vector3d n, n1, n2;
      Evaluate3(curve1_.data(), cols1_, s_new, scratch_.data(), &n, &n1, &n2);
      const double f_new = n.squaredNorm();
      if (f_new < f) {
        *s = s_new;
        c = n;
        c1 = n1;
        c2 = n2;
        f = f_new;
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
  }
  OfferPoint(std::sqrt(f), *s);
}

// Levenberg–Marquardt on ½|c1(s1) − c2(s2)|² in the box [0, 1]², with a bound variable frozen
// when the gradient pushes it outwards. Only decreases are accepted.
void MinDistanceSolver::PolishPair(double* s1, double* s2) {
  Eigen::Vector3d p, p1, p2, q, q1, q2;
  auto evaluate = [&](double a, double b, Eigen::Vector3d* c, Eigen::Vector3d* c1,
                      Eigen::Vector3d* c2, Eigen::Vector3d* d, Eigen::Vector3d* d1,
                      Eigen::Vector3d* d2) {
    Evaluate3(curve1_.data(), cols1_, a, scratch_.data(), c, c1, c2);
    Evaluate3(curve2_.data(), cols2_, b, scratch_.data(), d, d1, d2);
  };
  evaluate(*s1, *s2, &p, &p1, &p2, &q, &q1, &q2);
  double f = (p - q).squaredNorm();
  for (int iteration = 0; iteration < kPolishIterations && f > 0.0; ++iteration) {
    const Eigen::Vector3d r = p - q;
    const double g0 = r.dot(p1);
    const double g1 = -r.dot(q1);
    double h00 = p1.squaredNorm() + r.dot(p2);
    double h11 = q1.squaredNorm() - r.dot(q2);
    const double h01 = -p1.dot(q1);
    if (!(h00 > 0.0 && h11 > 0.0 && h00 * h11 - h01 * h01 > 0.0)) {
      h00 = p1.squaredNorm();  // Gauss–Newton: J^T J is positive semi-definite
      h11 = q1.squaredNorm();
    }
    const bool free0 = !((*s1 <= 0.0 && g0 > 0.0) || (*s1 >= 1.0 && g0 < 0.0));
    const bool free1 = !((*s2 <= 0.0 && g1 > 0.0) || (*s2 >= 1.0 && g1 < 0.0));
    if (!free0 && !free1) break;
    const double floor = 1e-12 * (h00 + h11) + 1e-300;
    double mu = 0.0;
    bool accepted = false;
    for (int retry = 0; retry < kPolishRetries; ++retry, mu = mu > 0.0 ? 10.0 * mu : 1e-6) {
      const double m00 = h00 + mu * std::max(h00, floor);
      const double m11 = h11 + mu * std::max(h11, floor);
      double delta0 = 0.0;
      double delta1 = 0.0;
      if (free0 && free1) {
        const double det = m00 * m11 - h01 * h01;
        if (!(det > 0.0)) continue;
        delta0 = -(m11 * g0 - h01 * g1) / det;
        delta1 = -(m00 * g1 - h01 * g0) / det;
      } else if (free0) {
        if (!(m00 > 0.0)) continue;
        delta0 = -g0 / m00;
      } else {
        if (!(m11 > 0.0)) continue;
        delta1 = -g1 / m11;
      }
      const double a = std::clamp(*s1 + delta0, 0.0, 1.0);
      const double b = std::clamp(*s2 + delta1, 0.0, 1.0);
      if (a == *s1 && b == *s2) break;
      Eigen::Vector3d np, np1, np2, nq, nq1, nq2;
      evaluate(a, b, &np, &np1, &np2, &nq, &nq1, &nq2);
      const double f_new = (np - nq).squaredNorm();
      if (f_new < f) {
        *s1 = a;
        *s2 = b;
        p = np;
        p1 = np1;
        p2 = np2;
        q = nq;
        q1 = nq1;
        q2 = nq2;
        f = f_new;
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
  }
  OfferPair(std::sqrt(f), *s1, *s2);
}

PointDistance MinDistanceSolver::ToPoint(const Eigen::Ref<const Eigen::Matrix3Xd>& curve,
                                         const Eigen::Vector3d& point, double tolerance) {
  PointDistance result;
  const int cols = static_cast<int>(curve.cols());
  if (cols == 0) {
    result.distance_upper = kInfinity;
    return result;
  }
  cols1_ = cols;
  cols2_ = 0;
  const auto ucols = static_cast<std::size_t>(cols);
  curve1_.resize(3 * ucols);
  scratch_.resize(ucols);
  for (int d = 0; d < 3; ++d) {
    for (int k = 0; k < cols; ++k) curve1_[static_cast<std::size_t>(d * cols + k)] = curve(d, k) - point(d);
  }
  const double slack =
      kRoundingSlackUlps * kEpsilon * std::max(ScaleOf(curve), point.cwiseAbs().maxCoeff());
  Reset(3 * ucols);

  const double* rows = curve1_.data();
  OfferPoint(Column(rows, cols, 0).norm(), 0.0);
  OfferPoint(Column(rows, cols, cols - 1).norm(), 1.0);
  if (cols >= 2) {
    // Seed the polish at the control point nearest the point (its Greville abscissa k/n).
    int nearest = 0;
    double nearest_distance = kInfinity;
    for (int k = 0; k < cols; ++k) {
      const double distance = Column(rows, cols, k).squaredNorm();
      if (distance < nearest_distance) {
        nearest_distance = distance;
        nearest = k;
      }
    }
    double s = static_cast<double>(nearest) / (cols - 1);
    PolishPoint(&s);
  }
  double best_at_last_polish = best_;

  auto bound_and_queue = [&](int slot) {
    double extent = 0.0;
    const double lower = std::max(0.0, PointLowerBound(Slot(slot), cols, &extent) - slack);
    Node& node = nodes_[static_cast<std::size_t>(slot)];
    node.extent1 = extent;
    if (cols == 1 || !(extent > 0.0) || node.b1 - node.a1 < kMinParameterWidth) {
      Drop(lower, slot);  // a point: the bound is exact, nothing left to split
    } else {
      PushOrDrop(lower, slot, tolerance);
    }
  };
  const int root = AllocateSlot();
  std::copy(curve1_.begin(), curve1_.end(), Slot(root));
  nodes_[static_cast<std::size_t>(root)] = Node{};
  bound_and_queue(root);

  double lower = kInfinity;
  for (;;) {
    if (heap_.empty()) break;
    const double top = heap_.front().first;
    if (top >= best_ - tolerance || result.expansions >= max_expansions_) {
      lower = top;
      break;
    }
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
    const int slot = heap_.back().second;
    heap_.pop_back();
    ++result.expansions;

    const int left = AllocateSlot();  // may move pool_: take pointers afterwards
    double* right_rows = Slot(slot);
    SplitHalf(right_rows, Slot(left), cols);
    const Node parent = nodes_[static_cast<std::size_t>(slot)];
    const double mid = 0.5 * (parent.a1 + parent.b1);
    OfferPoint(Column(right_rows, cols, 0).norm(), mid);
    nodes_[static_cast<std::size_t>(left)] = Node{parent.a1, mid};
    nodes_[static_cast<std::size_t>(slot)] = Node{mid, parent.b1};
    bound_and_queue(left);
    bound_and_queue(slot);
    if (best_ < best_at_last_polish - tolerance) {
      double s = best_s1_;
      PolishPoint(&s);
      best_at_last_polish = best_;
    }
  }
  result.distance_upper = best_;
  result.distance_lower = std::min({lower, dropped_lower_, best_});
  result.s = best_s1_;
  result.converged = result.distance_upper - result.distance_lower <= tolerance;
  return result;
}

CurveDistance MinDistanceSolver::BetweenCurves(const Eigen::Ref<const Eigen::Matrix3Xd>& curve_1,
                                               const Eigen::Ref<const Eigen::Matrix3Xd>& curve_2,
                                               double tolerance) {
  CurveDistance result;
  const int cols1 = static_cast<int>(curve_1.cols());
  const int cols2 = static_cast<int>(curve_2.cols());
  if (cols1 == 0 || cols2 == 0) {
    result.distance_upper = kInfinity;
    return result;
  }
  cols1_ = cols1;
  cols2_ = cols2;
  const auto size1 = static_cast<std::size_t>(3 * cols1);
  const auto size2 = static_cast<std::size_t>(3 * cols2);
  curve1_.resize(size1);
  curve2_.resize(size2);
  scratch_.resize(static_cast<std::size_t>(std::max(cols1, cols2)));
  for (int d = 0; d < 3; ++d) {
    for (int k = 0; k < cols1; ++k) curve1_[static_cast<std::size_t>(d * cols1 + k)] = curve_1(d, k);
    for (int k = 0; k < cols2; ++k) curve2_[static_cast<std::size_t>(d * cols2 + k)] = curve_2(d, k);
  }
  const double slack =
      kRoundingSlackUlps * kEpsilon * std::max(ScaleOf(curve_1), ScaleOf(curve_2));
  Reset(size1 + size2);

  const double* rows1 = curve1_.data();
  const double* rows2 = curve2_.data();
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      const Eigen::Vector3d p = Column(rows1, cols1, i * (cols1 - 1));
      const Eigen::Vector3d q = Column(rows2, cols2, j * (cols2 - 1));
      OfferPair((p - q).norm(), i, j);
    }
  }
  {
    // Seed the polish at the nearest pair of control points (Greville abscissae).
    int nearest1 = 0;
    int nearest2 = 0;
    double nearest_distance = kInfinity;
    for (int k = 0; k < cols1; ++k) {
      const Eigen::Vector3d p = Column(rows1, cols1, k);
      for (int l = 0; l < cols2; ++l) {
        const double distance = (p - Column(rows2, cols2, l)).squaredNorm();
        if (distance < nearest_distance) {
          nearest_distance = distance;
          nearest1 = k;
          nearest2 = l;
        }
      }
    }
    double s1 = cols1 > 1 ? static_cast<double>(nearest1) / (cols1 - 1) : 0.0;
    double s2 = cols2 > 1 ? static_cast<double>(nearest2) / (cols2 - 1) : 0.0;
    PolishPair(&s1, &s2);
  }
  double best_at_last_polish = best_;

  auto splittable1 = [&](const Node& node) {
    return cols1 > 1 && node.extent1 > 0.0 && node.b1 - node.a1 >= kMinParameterWidth;
  };
  auto splittable2 = [&](const Node& node) {
    return cols2 > 1 && node.extent2 > 0.0 && node.b2 - node.a2 >= kMinParameterWidth;
  };
  auto bound_and_queue = [&](int slot) {
    const double* rows = Slot(slot);
    Node& node = nodes_[static_cast<std::size_t>(slot)];
    const double lower = std::max(
        0.0, PairLowerBound(rows, cols1, rows + size1, cols2, &node.extent1, &node.extent2) - slack);
    if (!splittable1(node) && !splittable2(node)) {
      Drop(lower, slot);  // two points: the bound is exact
    } else {
      PushOrDrop(lower, slot, tolerance);
    }
  };
  const int root = AllocateSlot();
  std::copy(curve1_.begin(), curve1_.end(), Slot(root));
  std::copy(curve2_.begin(), curve2_.end(), Slot(root) + size1);
  nodes_[static_cast<std::size_t>(root)] = Node{};
  bound_and_queue(root);

  double lower = kInfinity;
  for (;;) {
    if (heap_.empty()) break;
    const double top = heap_.front().first;
    if (top >= best_ - tolerance || result.expansions >= max_expansions_) {
      lower = top;
      break;
    }
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
    const int slot = heap_.back().second;
    heap_.pop_back();
    ++result.expansions;

    const Node parent = nodes_[static_cast<std::size_t>(slot)];
    const bool split_first =
        splittable1(parent) && (!splittable2(parent) || parent.extent1 >= parent.extent2);
    const int left = AllocateSlot();  // may move pool_: take pointers afterwards
    double* right_rows = Slot(slot);
    double* left_rows = Slot(left);
    std::copy(right_rows, right_rows + stride_, left_rows);
    Node left_node = parent;
    Node right_node = parent;
    if (split_first) {
      SplitHalf(right_rows, left_rows, cols1);
      const double mid = 0.5 * (parent.a1 + parent.b1);
      left_node.b1 = mid;
      right_node.a1 = mid;
      const Eigen::Vector3d m = Column(right_rows, cols1, 0);
      const double* other = right_rows + size1;
      OfferPair((m - Column(other, cols2, 0)).norm(), mid, parent.a2);
      OfferPair((m - Column(other, cols2, cols2 - 1)).norm(), mid, parent.b2);
    } else {
      SplitHalf(right_rows + size1, left_rows + size1, cols2);
      const double mid = 0.5 * (parent.a2 + parent.b2);
      left_node.b2 = mid;
      right_node.a2 = mid;
      const Eigen::Vector3d m = Column(right_rows + size1, cols2, 0);
      OfferPair((m - Column(right_rows, cols1, 0)).norm(), parent.a1, mid);
      OfferPair((m - Column(right_rows, cols1, cols1 - 1)).norm(), parent.b1, mid);
    }
    nodes_[static_cast<std::size_t>(left)] = left_node;
    nodes_[static_cast<std::size_t>(slot)] = right_node;
    bound_and_queue(left);
    bound_and_queue(slot);
    if (best_ < best_at_last_polish - tolerance) {
      double s1 = best_s1_;
      double s2 = best_s2_;
      PolishPair(&s1, &s2);
      best_at_last_polish = best_;
    }
  }
  result.distance_upper = best_;
  result.distance_lower = std::min({lower, dropped_lower_, best_});
  result.s1 = best_s1_;
  result.s2 = best_s2_;
  result.converged = result.distance_upper - result.distance_lower <= tolerance;
  return result;
}

namespace {

// The per-thread solvers of the control tick: room reserved up front for the searches the
// detection and the StopGuard make (pieces of up to kMaxPieceColumns against a line), so that
// their first deep search does not allocate mid-flight.
constexpr std::size_t kReservedNodes = 512;
constexpr std::size_t kReservedColumns = 40;

MinDistanceSolver& ThreadSolver() {
  thread_local MinDistanceSolver solver = [] {
    MinDistanceSolver s;
    s.Reserve(kReservedNodes, kReservedColumns);
    return s;
  }();
  return solver;
}

}  // namespace

PointDistance MinDistanceToPoint(const Eigen::Ref<const Eigen::Matrix3Xd>& curve,
                                 const Eigen::Vector3d& point, double tolerance) {
  return ThreadSolver().ToPoint(curve, point, tolerance);
}

CurveDistance MinDistanceBetweenCurves(const Eigen::Ref<const Eigen::Matrix3Xd>& curve_1,
                                       const Eigen::Ref<const Eigen::Matrix3Xd>& curve_2,
                                       double tolerance) {
  return ThreadSolver().BetweenCurves(curve_1, curve_2, tolerance);
}

}  // namespace fleet::planner
