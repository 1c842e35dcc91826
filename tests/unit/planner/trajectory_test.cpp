// Trajectory evaluation (Eqs. 2–5, 9–10) against a hand-computed curve and finite differences.
#include "planner/trajectory/trajectory.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace fleet::planner {
namespace {

// Rounding only: every value below is a short sum of exactly representable terms.
constexpr double kExact = 1e-12;
// Central differences with h = 1e-4 s on smooth polynomials: O(h²) truncation, far below this.
constexpr double kFiniteDifference = 1e-6;

/// The quintic with control points (k, k(k−1)/4, 2), k = 0..5. By the Bernstein identities
/// Σ k b⁵_k(ζ) = 5ζ and Σ k(k−1) b⁵_k(ζ) = 20ζ², it is exactly p(ζ) = (5ζ, 5ζ², 2).
Segment HandSegment(double duration, std::array<double, 3> timing) {
  Segment s;
  s.duration = duration;
  for (int k = 0; k < 6; ++k) {
    s.spatial[static_cast<std::size_t>(k)] = Eigen::Vector3d(k, k * (k - 1) / 4.0, 2.0);
  }
  s.timing = timing;
  return s;
}

TEST(TrajectoryTest, HandComputedCurveWithUniformTiming) {
  // θ ≡ 1/T: ζ = t/T, so p(t) = (5t/T, 5t²/T², 2), v = (5/T, 10t/T², 0), a = (0, 10/T², 0).
  const double T = 4.0;
  const Segment s = HandSegment(T, {1 / T, 1 / T, 1 / T});
  ASSERT_FALSE(CheckSegment(s).has_value());
  for (double t : {0.0, 0.5, 1.3, 2.0, 3.7, 4.0}) {
    const TrajectoryPoint p = EvaluateSegment(s, t);
    EXPECT_NEAR(p.zeta, t / T, kExact);
    EXPECT_NEAR((p.p_W - Eigen::Vector3d(5 * t / T, 5 * t * t / (T * T), 2.0)).norm(), 0.0, kExact)
        << "t = " << t << ": " << p.p_W.transpose();
    EXPECT_NEAR((p.v_W - Eigen::Vector3d(5 / T, 10 * t / (T * T), 0)).norm(), 0.0, kExact) << "t = " << t;
    EXPECT_NEAR((p.a_W - Eigen::Vector3d(0, 10 / (T * T), 0)).norm(), 0.0, kExact) << "t = " << t;
  }
}

TEST(TrajectoryTest, HandComputedTimingLaw) {
  // θ = (0, 3/T, 0): θ(τ) = 6τ(1−τ)/T, ζ(τ) = 3τ² − 2τ³ (smoothstep), dζ/dt = θ, d²ζ/dt² = (6 − 12τ)/T².
  const double T = 5.0;
  const Segment s = HandSegment(T, {0.0, 3.0 / T, 0.0});
  ASSERT_FALSE(CheckSegment(s).has_value());
  for (double t : {0.0, 1.0, 2.5, 4.2, 5.0}) {
    const double tau = t / T;
    const double zeta = 3 * tau * tau - 2 * tau * tau * tau;
    const double zeta_dot = 6 * tau * (1 - tau) / T;
    const double zeta_ddot = (6 - 12 * tau) / (T * T);
    const TrajectoryPoint p = EvaluateSegment(s, t);
    EXPECT_NEAR(p.zeta, zeta, kExact);
    // p(ζ) = (5ζ, 5ζ², 2): v = p'(ζ) ζ̇, a = p''(ζ) ζ̇² + p'(ζ) ζ̈.
    const Eigen::Vector3d p_zeta(5, 10 * zeta, 0), p_zeta_zeta(0, 10, 0);
    EXPECT_NEAR((p.p_W - Eigen::Vector3d(5 * zeta, 5 * zeta * zeta, 2)).norm(), 0.0, kExact);
    EXPECT_NEAR((p.v_W - p_zeta * zeta_dot).norm(), 0.0, kExact) << "t = " << t;
    EXPECT_NEAR((p.a_W - (p_zeta_zeta * zeta_dot * zeta_dot + p_zeta * zeta_ddot)).norm(), 0.0, kExact);
  }
  // Starting from rest: the timing law's θ₀ = 0 gives zero speed at both ends.
  EXPECT_NEAR(EvaluateSegment(s, 0.0).v_W.norm(), 0.0, kExact);
  EXPECT_NEAR(EvaluateSegment(s, T).v_W.norm(), 0.0, kExact);
}

TEST(TrajectoryTest, VelocityAndAccelerationMatchFiniteDifferences) {
  Segment s;
  s.duration = 7.0;
  s.spatial = {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(3, -1, 1), Eigen::Vector3d(6, 4, 2),
               Eigen::Vector3d(9, 9, 4), Eigen::Vector3d(14, 10, 5), Eigen::Vector3d(18, 10, 5)};
  s.timing = {0.1, 0.2, 3.0 / 7.0 - 0.3};
  ASSERT_FALSE(CheckSegment(s).has_value());
  const double h = 1e-4;
  for (double t = 0.01; t < 6.99; t += 0.37) {
    const TrajectoryPoint p = EvaluateSegment(s, t);
    const TrajectoryPoint before = EvaluateSegment(s, t - h), after = EvaluateSegment(s, t + h);
    EXPECT_LT((p.v_W - (after.p_W - before.p_W) / (2 * h)).norm(), kFiniteDifference) << "t = " << t;
    EXPECT_LT((p.a_W - (after.v_W - before.v_W) / (2 * h)).norm(), kFiniteDifference) << "t = " << t;
  }
}

TEST(TrajectoryTest, SegmentsFollowEachOtherInTime) {
  const Segment first = HandSegment(4.0, {0.25, 0.25, 0.25});
  Segment second = HandSegment(2.0, {0.5, 0.5, 0.5});
  for (auto& point : second.spatial) point += first.spatial[5] - second.spatial[0];
  const Trajectory trajectory({first, second});
  ASSERT_FALSE(trajectory.Check().has_value());
  EXPECT_DOUBLE_EQ(trajectory.duration(), 6.0);
  EXPECT_EQ(trajectory.Evaluate(3.9).segment, 0u);
  EXPECT_EQ(trajectory.Evaluate(4.1).segment, 1u);
  EXPECT_NEAR((trajectory.Evaluate(4.0).p_W - first.spatial[5]).norm(), 0.0, kExact);
  // Clamped outside [0, duration].
  EXPECT_NEAR((trajectory.Evaluate(-1.0).p_W - first.spatial[0]).norm(), 0.0, kExact);
  EXPECT_NEAR((trajectory.Evaluate(99.0).p_W - second.spatial[5]).norm(), 0.0, kExact);
}

TEST(TrajectoryTest, CheckVerifiesC1AndC2AtTheJoinsWhenAsked) {
  // First segment: p = (5ζ, 5ζ², 2), T = 4, ζ = t/4: ends with v = (1.25, 2.5, 0), a = (0, 0.625, 0).
  const Segment first = HandSegment(4.0, {0.25, 0.25, 0.25});
  const Eigen::Vector3d end = first.spatial[5];
  const Eigen::Vector3d v_end(1.25, 2.5, 0.0);
  // Second, a straight line at exactly that velocity: C¹, but its acceleration is 0 (not C²).
  Segment line;
  line.duration = 2.0;
  for (int k = 0; k < 6; ++k) line.spatial[static_cast<std::size_t>(k)] = end + v_end * (2.0 * k / 5.0);
  line.timing = {0.5, 0.5, 0.5};
  const Trajectory c1({first, line});
  EXPECT_FALSE(c1.Check(Trajectory::Continuity::kC1).has_value());
  const auto not_c2 = c1.Check(Trajectory::Continuity::kC2);
  ASSERT_TRUE(not_c2.has_value());
  EXPECT_NE(not_c2->find("acceleration 0.625"), std::string::npos) << *not_c2;
  // The hand segment again, moved to the end: position continuous, velocity (2.5, 0, 0) ≠ v_end.
  Segment second = HandSegment(2.0, {0.5, 0.5, 0.5});
  for (auto& point : second.spatial) point += end - second.spatial[0];
  const Trajectory c0({first, second});
  EXPECT_FALSE(c0.Check().has_value()) << "C⁰ by default: a received plan's velocity jumps are the plan check's";
  const auto not_c1 = c0.Check(Trajectory::Continuity::kC1);
  ASSERT_TRUE(not_c1.has_value());
  EXPECT_NE(not_c1->find("not C1"), std::string::npos) << *not_c1;
}

/// A degree-9 detour whose middle four control points are `bump` (C² joins: three zeros each side).
Detour Bump(double start, double duration, const Eigen::Vector3d& bump) {
  Detour d;
  d.start = start;
  d.duration = duration;
  d.offset = Eigen::Matrix3Xd::Zero(3, 10);
  for (int k = 3; k < 7; ++k) d.offset.col(k) = bump;
  return d;
}

TEST(TrajectoryTest, DetourAddsItsBezierCurveWithC2Joins) {
  const Trajectory base({HandSegment(4.0, {0.25, 0.25, 0.25})});
  const Trajectory detoured = base.WithDetour(Bump(1.0, 2.0, Eigen::Vector3d(0.0, 0.0, 1.0)));
  ASSERT_FALSE(detoured.Check(Trajectory::Continuity::kC2).has_value());
  for (double t = 0.0; t <= 4.0; t += 0.01) {
    // Independently: Δ(s) = Σ_k D_k C(9,k) s^k (1−s)^(9−k).
    Eigen::Vector3d delta = Eigen::Vector3d::Zero();
    if (t > 1.0 && t < 3.0) {
      const double u = (t - 1.0) / 2.0;
      for (int k = 3; k < 7; ++k) {
        double c = 1.0;
        for (int j = 1; j <= k; ++j) c = c * (9 - k + j) / j;
        delta.z() += c * std::pow(u, k) * std::pow(1.0 - u, 9 - k);
      }
    }
    EXPECT_NEAR((detoured.Evaluate(t).p_W - base.Evaluate(t).p_W - delta).norm(), 0.0, 1e-12) << "t = " << t;
    // Velocity and acceleration by central differences of the position.
    const double h = 1e-4;
    // (Not astride a join: Δ is C² there, its third derivative jumps, and so would the difference.)
    if (t > h && t < 4.0 - h && std::abs(t - 1.0) > h && std::abs(t - 3.0) > h) {
      const Eigen::Vector3d v = (detoured.Evaluate(t + h).p_W - detoured.Evaluate(t - h).p_W) / (2 * h);
      const Eigen::Vector3d a =
          (detoured.Evaluate(t + h).p_W - 2.0 * detoured.Evaluate(t).p_W + detoured.Evaluate(t - h).p_W) / (h * h);
      EXPECT_NEAR((detoured.Evaluate(t).v_W - v).norm(), 0.0, 1e-6) << "t = " << t;
      EXPECT_NEAR((detoured.Evaluate(t).a_W - a).norm(), 0.0, 1e-4) << "t = " << t;
    }
  }
  // At the joins Δ, Δ' and Δ'' vanish: position, velocity and acceleration are the base's.
  for (const double t : {1.0, 3.0}) {
    for (const double e : {-1e-9, 1e-9}) {
      EXPECT_NEAR((detoured.Evaluate(t + e).v_W - base.Evaluate(t + e).v_W).norm(), 0.0, 1e-6);
      EXPECT_NEAR((detoured.Evaluate(t + e).a_W - base.Evaluate(t + e).a_W).norm(), 0.0, 1e-6);
    }
  }
}

TEST(TrajectoryTest, BadDetoursAreNamed) {
  const Trajectory base({HandSegment(4.0, {0.25, 0.25, 0.25})});
  Detour jump = Bump(1.0, 2.0, Eigen::Vector3d(0.0, 0.0, 1.0));
  jump.offset.col(2) = Eigen::Vector3d(0.0, 0.1, 0.0);
  const auto c2 = base.WithDetour(jump).Check();
  ASSERT_TRUE(c2.has_value());
  EXPECT_NE(c2->find("control point 2"), std::string::npos) << *c2;
  const auto overlap = base.WithDetour(Bump(0.5, 2.0, Eigen::Vector3d::UnitZ()))
                           .WithDetour(Bump(2.0, 1.0, Eigen::Vector3d::UnitZ()))
                           .Check();
  ASSERT_TRUE(overlap.has_value());
  EXPECT_NE(overlap->find("overlaps detour 1"), std::string::npos) << *overlap;
  const auto outside = base.WithDetour(Bump(3.0, 2.0, Eigen::Vector3d::UnitZ())).Check();
  ASSERT_TRUE(outside.has_value());
  EXPECT_NE(outside->find("inside [0, 4]"), std::string::npos) << *outside;
  Detour small = Bump(1.0, 2.0, Eigen::Vector3d::UnitZ());
  small.offset = Eigen::Matrix3Xd::Zero(3, 5);
  ASSERT_TRUE(base.WithDetour(small).Check().has_value());
}

TEST(TrajectoryTest, BadSegmentsAreNamed) {
  Segment s = HandSegment(4.0, {0.25, 0.25, 0.25});
  s.timing[1] = 0.3;  // ζ(1) = 4 (0.8)/3 ≠ 1
  ASSERT_TRUE(CheckSegment(s).has_value());
  EXPECT_NE(CheckSegment(s)->find("zeta"), std::string::npos);
  s = HandSegment(-1.0, {0.25, 0.25, 0.25});
  EXPECT_NE(CheckSegment(s)->find("duration"), std::string::npos);
  s = HandSegment(4.0, {0.25, 0.25, 0.25});
  s.spatial[2].x() = std::nan("");
  EXPECT_NE(CheckSegment(s)->find("spatial[2]"), std::string::npos);
  s = HandSegment(4.0, {-0.25, 0.5, 0.5});
  EXPECT_NE(CheckSegment(s)->find("timing[0]"), std::string::npos);
  // A gap at a join.
  const Segment a = HandSegment(4.0, {0.25, 0.25, 0.25});
  const Trajectory gap({a, a});
  ASSERT_TRUE(gap.Check().has_value());
  EXPECT_NE(gap.Check()->find("segment 1"), std::string::npos);
  EXPECT_TRUE(Trajectory().Check().has_value());
}

}  // namespace
}  // namespace fleet::planner
