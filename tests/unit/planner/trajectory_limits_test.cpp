// CheckReceivedTrajectory (planner/trajectory/trajectory_limits.hpp): a received trajectory is refused
// when it is malformed, of absurd size, or certainly faster or harder than its stated limits —
// checked here against dense sampling of Trajectory::Evaluate, the independent evaluation.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "planner/trajectory/trajectory.hpp"
#include "planner/trajectory/trajectory_limits.hpp"

namespace fleet::planner {
namespace {

Segment Curved(double T) {
  Segment s;
  s.duration = T;
  s.spatial = {Eigen::Vector3d(0, 0, 2),   Eigen::Vector3d(4, 0, 2),  Eigen::Vector3d(8, 1, 2.5),
               Eigen::Vector3d(11, 4, 3), Eigen::Vector3d(12, 8, 3), Eigen::Vector3d(12, 12, 3)};
  s.timing = {0.0, 1.5 / T, 1.5 / T};
  return s;
}

Detour Bump(double start, double duration, const Eigen::Vector3d& bump) {
  Detour d;
  d.start = start;
  d.duration = duration;
  d.offset = Eigen::Matrix3Xd::Zero(3, 10);
  for (int k = 3; k < 7; ++k) d.offset.col(k) = bump;
  return d;
}

struct Sampled {
  double speed = 0.0;
  double acceleration = 0.0;
};

Sampled DenseMax(const Trajectory& t) {
  Sampled m;
  const int n = 20000;
  for (int i = 0; i <= n; ++i) {
    const TrajectoryPoint p = t.Evaluate(t.duration() * i / n);
    m.speed = std::max(m.speed, p.v_W.norm());
    m.acceleration = std::max(m.acceleration, p.a_W.norm());
  }
  return m;
}

TEST(TrajectoryLimitsTest, DecidesLikeDenseSamplingOnEitherSideOfTheMaximum) {
  for (const Trajectory& t : {Trajectory({Curved(6.0)}), Trajectory({Curved(6.0)}, {Bump(1.0, 3.0, {0, 0, 1.5})})}) {
    const Sampled m = DenseMax(t);
    ASSERT_GT(m.speed, 1.0);
    ASSERT_GT(m.acceleration, 0.5);
    // Comfortably above both: accepted; just below either: refused (the maximum is attained).
    EXPECT_EQ(CheckReceivedTrajectory(t, 1.001 * m.speed, 1.001 * m.acceleration), std::nullopt);
    const auto slow = CheckReceivedTrajectory(t, 0.999 * m.speed, 10.0 * m.acceleration);
    ASSERT_TRUE(slow);
    EXPECT_NE(slow->find("speed"), std::string::npos) << *slow;
    const auto soft = CheckReceivedTrajectory(t, 10.0 * m.speed, 0.999 * m.acceleration);
    ASSERT_TRUE(soft);
    EXPECT_NE(soft->find("acceleration"), std::string::npos) << *soft;
  }
}

TEST(TrajectoryLimitsTest, TheDetourCountsInTheSpeed) {
  const Trajectory base({Curved(6.0)});
  const Trajectory detoured = base.WithDetour(Bump(1.0, 1.5, {0, 0, 4.0}));
  const Sampled without = DenseMax(base);
  const Sampled with = DenseMax(detoured);
  ASSERT_GT(with.speed, 1.01 * without.speed);
  EXPECT_EQ(CheckReceivedTrajectory(base, 1.001 * without.speed, 10.0 * with.acceleration), std::nullopt);
  EXPECT_TRUE(CheckReceivedTrajectory(detoured, 1.001 * without.speed, 10.0 * with.acceleration));
}

TEST(TrajectoryLimitsTest, RefusesWhatIsMalformedOrOfAbsurdSize) {
  const Trajectory good({Curved(6.0)});
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(CheckReceivedTrajectory(good, 0.0, 4.28), "limits v_d_max/a_d_max must be finite and > 0");
  EXPECT_EQ(CheckReceivedTrajectory(good, 6.76, inf), "limits v_d_max/a_d_max must be finite and > 0");
  EXPECT_EQ(CheckReceivedTrajectory(Trajectory(), 6.76, 4.28), "no segments");

  Segment far = Curved(6.0);
  for (auto& p : far.spatial) p.x() += 2.0 * kMaxTrajectoryCoordinate;
  const auto why = CheckReceivedTrajectory(Trajectory({far}), 6.76, 4.28);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("segment 0: spatial[0] farther than"), std::string::npos) << *why;

  // As long as the limits allow (a slow, long plan): refused only for its length.
  Segment slow = Curved(2.0 * kMaxTrajectoryDuration);
  const auto long_why = CheckReceivedTrajectory(Trajectory({slow}), 6.76, 4.28);
  ASSERT_TRUE(long_why);
  EXPECT_NE(long_why->find("duration 2e+06 s"), std::string::npos) << *long_why;
  EXPECT_EQ(CheckReceivedTrajectory(Trajectory({Curved(0.5 * kMaxTrajectoryDuration)}), 6.76, 4.28), std::nullopt);

  Detour huge = Bump(1.0, 2.0, {0, 0, 1});
  huge.offset(1, 4) = 2.0 * kMaxTrajectoryCoordinate;
  const auto detour_why = CheckReceivedTrajectory(good.WithDetour(huge), 1e9, 1e9);
  ASSERT_TRUE(detour_why);
  EXPECT_NE(detour_why->find("detour 0: offset[4] larger than"), std::string::npos) << *detour_why;
}

TEST(TrajectoryLimitsTest, AnOverflowingTimingLawIsRefusedNotAccepted) {
  // ζ(1) = 1 with a tiny duration: speeds of ~1e300 m/s, whose squares are not finite.
  Segment fast = Curved(1e-300);
  fast.timing = {1e300, 1e300, 1e300};
  fast.duration = 1.0 / 1e300;
  const Trajectory t({fast});
  if (t.Check()) GTEST_SKIP() << "not a well-formed segment here: " << *t.Check();
  EXPECT_TRUE(CheckReceivedTrajectory(t, 6.76, 4.28));
}

}  // namespace
}  // namespace fleet::planner
