// Spatial PH quintic Hermite interpolation: the PH identity, the Hermite data, the arc length
// and degenerate data, each against an independent evaluation of the control points.

#include "planner/trajectory/ph_quintic.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "bernstein_reference.hpp"

namespace fleet::planner {
namespace {

using testing::ExplicitBernstein;

// Data are O(10 m); the construction is a handful of quaternion products, so its results are
// exact to ~1e-13 m. kExact bounds identities that hold exactly in real arithmetic.
constexpr double kExact = 1e-11;

// 5 (P_{k+1} − P_k): the hodograph of the control points, computed here, not by the library.
Eigen::Matrix<double, 3, 5> ControlPolygonHodograph(const Eigen::Matrix<double, 3, 6>& p) {
  Eigen::Matrix<double, 3, 5> w;
  for (int k = 0; k < 5; ++k) w.col(k) = 5.0 * (p.col(k + 1) - p.col(k));
  return w;
}

struct HermiteData {
  Eigen::Vector3d p_i, p_f, d_i, d_f;
  double phi_0, phi_2;
};

HermiteData RandomData(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  auto v = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)); };
  return {v(), v() + Eigen::Vector3d(30.0, 0.0, 0.0), v(), v(), angle(rng), angle(rng)};
}

void ExpectHermiteAndPh(const PhQuintic& ph, const HermiteData& data, const std::string& context) {
  ASSERT_TRUE(ph.control_points.allFinite()) << context;
  ASSERT_TRUE(ph.sigma.allFinite()) << context;
  const Eigen::Matrix<double, 3, 5> w = ControlPolygonHodograph(ph.control_points);
  // Hermite end conditions from the control points.
  EXPECT_EQ(ph.control_points.col(0), data.p_i) << context;
  EXPECT_EQ(ph.control_points.col(5), data.p_f) << context;
  EXPECT_LT((ExplicitBernstein(w, 0.0) - data.d_i).norm(), kExact) << context;
  EXPECT_LT((ExplicitBernstein(w, 1.0) - data.d_f).norm(), kExact) << context;
  // The stored hodograph is the control polygon's.
  EXPECT_LT((w - ph.hodograph).norm(), kExact) << context;
  // PH identity |p'(ζ)|² = σ(ζ)², sampled.
  for (int i = 0; i <= 200; ++i) {
    const double zeta = i / 200.0;
    const double speed = ExplicitBernstein(w, zeta).norm();
    const double sigma = ExplicitBernstein(ph.sigma, zeta)(0);
    ASSERT_NEAR(speed * speed, sigma * sigma, kExact * (1.0 + sigma * sigma)) << context << " ζ " << zeta;
    ASSERT_GE(sigma, -kExact) << context;
  }
}

TEST(PhQuinticTest, QuaternionPreimageSolvesAiAstarEqualsD) {
  std::mt19937 rng(61);
  std::normal_distribution<double> n(0.0, 5.0);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d d(n(rng), n(rng), n(rng));
    const double phi = angle(rng);
    const Eigen::Quaterniond a = QuaternionPreimage(d, phi);
    EXPECT_LT((QuaternionImage(a) - d).norm(), 1e-13 * (1.0 + d.norm()));
    EXPECT_NEAR(a.squaredNorm(), d.norm(), 1e-13 * (1.0 + d.norm()));
    // The family is Q(d, 0) exp(iφ).
    const Eigen::Quaterniond rotation(std::cos(phi), std::sin(phi), 0.0, 0.0);
    EXPECT_LT(((QuaternionPreimage(d, 0.0) * rotation).coeffs() - a.coeffs()).norm(), 1e-13 * (1.0 + d.norm()));
  }
  // Near and exactly along −x (Farouki's form is singular there), tiny and huge, and zero.
  for (const Eigen::Vector3d& d :
       {Eigen::Vector3d(-3.0, 1e-9, -2e-9), Eigen::Vector3d(-3.0, 1e-170, 0.0), Eigen::Vector3d(-3.0, 0.0, 0.0),
        Eigen::Vector3d(1e-200, -3e-200, 2e-200), Eigen::Vector3d(-1e150, 1e149, 0.0)}) {
    for (double phi : {0.0, 1.0, -2.5}) {
      const Eigen::Quaterniond a = QuaternionPreimage(d, phi);
      ASSERT_TRUE(a.coeffs().allFinite()) << d.transpose();
      const double scale = d.cwiseAbs().maxCoeff();  // relative error without under/overflow
      EXPECT_LT(((QuaternionImage(a) - d) / scale).norm(), 1e-14) << d.transpose();
    }
  }
  const Eigen::Quaterniond zero = QuaternionPreimage(Eigen::Vector3d::Zero(), 0.7);
  EXPECT_EQ(zero.coeffs().norm(), 0.0);
}

TEST(PhQuinticTest, RandomHermiteDataAreInterpolatedByAPhCurve) {
  std::mt19937 rng(62);
  for (int trial = 0; trial < 50; ++trial) {
    const HermiteData data = RandomData(rng);
    const PhQuintic ph = PhQuinticHermite(data.p_i, data.p_f, data.d_i, data.d_f, data.phi_0, data.phi_2);
    ExpectHermiteAndPh(ph, data, "trial " + std::to_string(trial));
  }
}

TEST(PhQuinticTest, FreeAnglesChangeTheShapeButNotTheEndData) {
  std::mt19937 rng(63);
  HermiteData data = RandomData(rng);
  const PhQuintic a = PhQuinticHermite(data.p_i, data.p_f, data.d_i, data.d_f, 0.0, 0.0);
  data.phi_0 = 0.8;
  data.phi_2 = -1.3;
  const PhQuintic b = PhQuinticHermite(data.p_i, data.p_f, data.d_i, data.d_f, data.phi_0, data.phi_2);
  ExpectHermiteAndPh(b, data, "rotated");
  // With the middle angle fixed, φ_0 and φ_2 are genuine shape parameters.
  EXPECT_GT((a.control_points - b.control_points).norm(), 1e-3);
  EXPECT_GT(std::abs(a.arc_length - b.arc_length), 1e-9);
}

TEST(PhQuinticTest, ArcLengthMatchesQuadrature) {
  std::mt19937 rng(64);
  for (int trial = 0; trial < 10; ++trial) {
    const HermiteData data = RandomData(rng);
    const PhQuintic ph = PhQuinticHermite(data.p_i, data.p_f, data.d_i, data.d_f, data.phi_0, data.phi_2);
    const Eigen::Matrix<double, 3, 5> w = ControlPolygonHodograph(ph.control_points);
    // Composite Simpson on |p'(ζ)| from the control points: the integrand is smooth
    // (σ is a polynomial), error ~ h⁴ |σ⁗| / 180 ≲ 1e-10 m with 2000 intervals.
    constexpr int kIntervals = 2000;
    double length = 0.0;
    for (int i = 0; i <= kIntervals; ++i) {
      const double weight = (i == 0 || i == kIntervals) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      length += weight * ExplicitBernstein(w, static_cast<double>(i) / kIntervals).norm();
    }
    length /= 3.0 * kIntervals;
    EXPECT_NEAR(ph.arc_length, length, 1e-8 * length) << trial;
    // The arc length is at least the chord.
    EXPECT_GE(ph.arc_length, (data.p_f - data.p_i).norm() - 1e-12);
  }
}

TEST(PhQuinticTest, ZeroEndDerivativesGiveNoNan) {
  const Eigen::Vector3d p_i(0.0, 0.0, 1.0);
  const Eigen::Vector3d p_f(20.0, 5.0, 3.0);
  const Eigen::Vector3d d(10.0, 10.0, 0.0);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  for (const auto& [d_i, d_f] : {std::pair{zero, d}, std::pair{d, zero}, std::pair{zero, zero}}) {
    const HermiteData data{p_i, p_f, d_i, d_f, 0.4, -0.2};
    const PhQuintic ph = PhQuinticHermite(p_i, p_f, d_i, d_f, 0.4, -0.2);
    ExpectHermiteAndPh(ph, data, "zero derivative");
    if (d_i.isZero()) {
      EXPECT_EQ(ph.sigma(0), 0.0);  // starts at rest in ζ; σ > 0 right after
      EXPECT_EQ(ph.quaternion_coefficients[0].coeffs().norm(), 0.0);
    }
  }
  // A point: p_i = p_f and zero derivatives give the constant curve.
  const PhQuintic point = PhQuinticHermite(p_i, p_i, zero, zero, 0.0, 0.0);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(point.control_points.col(k), p_i);
  EXPECT_EQ(point.arc_length, 0.0);
}

TEST(PhQuinticTest, CollinearDataGiveTheStraightLine) {
  const Eigen::Vector3d p_i(1.0, 2.0, 3.0);
  for (const Eigen::Vector3d& delta :
       {Eigen::Vector3d(30.0, 10.0, -5.0), Eigen::Vector3d(-40.0, 0.0, 0.0) /* along −x: singular branch */,
        Eigen::Vector3d(0.0, 0.0, 12.0)}) {
    const Eigen::Vector3d p_f = p_i + delta;
    // Uniform speed: p(ζ) = p_i + ζ Δp exactly.
    const PhQuintic uniform = PhQuinticHermite(p_i, p_f, delta, delta, 0.0, 0.0);
    ExpectHermiteAndPh(uniform, {p_i, p_f, delta, delta, 0.0, 0.0}, "uniform line");
    for (int k = 0; k <= 5; ++k) {
      EXPECT_LT((uniform.control_points.col(k) - (p_i + k / 5.0 * delta)).norm(), kExact) << k;
    }
    EXPECT_NEAR(uniform.arc_length, delta.norm(), kExact);
    // Different end speeds along the line: still on the line, with length |Δp|.
    const PhQuintic line = PhQuinticHermite(p_i, p_f, 0.3 * delta, 2.0 * delta, 0.0, 0.0);
    ExpectHermiteAndPh(line, {p_i, p_f, 0.3 * delta, 2.0 * delta, 0.0, 0.0}, "line");
    const Eigen::Vector3d direction = delta.normalized();
    for (int k = 0; k <= 5; ++k) {
      const Eigen::Vector3d r = line.control_points.col(k) - p_i;
      EXPECT_LT((r - r.dot(direction) * direction).norm(), kExact) << "off the line at P_" << k;
    }
    EXPECT_NEAR(line.arc_length, delta.norm(), kExact);
  }
}

TEST(PhQuinticTest, EndDerivativeAlongMinusX) {
  // d_i exactly along −x exercises the λ = −1 fallback for A_0.
  const HermiteData data{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 10, 0), Eigen::Vector3d(-8, 0, 0),
                         Eigen::Vector3d(0, 12, 0), 0.3, 1.1};
  const PhQuintic ph = PhQuinticHermite(data.p_i, data.p_f, data.d_i, data.d_f, data.phi_0, data.phi_2);
  ExpectHermiteAndPh(ph, data, "minus x");
}

}  // namespace
}  // namespace fleet::planner
